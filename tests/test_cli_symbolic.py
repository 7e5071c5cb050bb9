"""`dynval equations` and `dynval check-model` (issue 5): exit codes 0 / 1 / 2, one-line errors."""

import textwrap

import pytest

from dynval.app.cli import main
from references import KELLY


def test_equations_prints_the_lecture_steps(capsys):
    assert main(["equations", "lecture_example1"]) == 0
    out = capsys.readouterr().out
    for piece in ("Step 1. Kinetic energy (Eq 2.1, 2.4)", "  T = l2**2*m2*qd1**2*cos(phi)**2/2",
                  "  V = g*(l1*m1 + l1*m2 + l2*m2*sin(phi))", "  L = T - V = ", "  dL/dq1 = 0",
                  "  l2**2*m2*qdd1*cos(phi)**2 = tau1", "State space (Eq 2.9)",
                  "  d/dt qd1 = tau1/(l2**2*m2*cos(phi)**2)"):
        assert piece in out, piece


def test_equations_latex_set_and_output_file(tmp_path, capsys):
    assert main(["equations", "lecture_example1", "--latex", "--set", "phi=0"]) == 0
    out = capsys.readouterr().out
    assert r"T &= \frac{l_{2}^{2} m_{2} \dot{q}_{1}^{2}}{2}" in out and r"&= \tau_{1}" in out and "% Step 4." in out
    # paste-ready: every equation inside an align* environment, one per step, lines joined by \\
    lines = out.splitlines()
    inside = False
    for line in lines:
        if line == r"\begin{align*}":
            assert not inside
            inside = True
        elif line == r"\end{align*}":
            assert inside
            inside = False
        else:
            assert inside == ("&=" in line), line
    assert not inside and out.count(r"\begin{align*}") == out.count("% Step") + 4  # EOM, matrix, state space, linear
    path = tmp_path / "pelican.txt"
    assert main(["equations", "pelican", "-o", str(path)]) == 0
    text = path.read_text()
    assert "M[1,1] = I1 + I2 + l1**2*m2 + 2*l1*lc2*m2*cos(q2) + lc1**2*m1 + lc2**2*m2" in text
    assert "C[2,1] = l1*lc2*m2*qd1*sin(q2)" in text and "State space" not in text


def test_equations_of_the_damper_spring_mass_is_eq_2_15(capsys):
    assert main(["equations", "spring_mass_damper"]) == 0
    out = capsys.readouterr().out
    assert "A = [[0, 1], [-k/m, -b/m]]" in out and "B = [[0], [p/m]]" in out and "tau1 = p*u1" in out


@pytest.mark.parametrize("args, message", [
    (["equations", "puma560"], "dynval: error: puma560: too large for symbolic derivation (6 DOF > 4)\n"),
    (["equations", "pelikan"], "did you mean 'pelican'"),
    (["equations", "pelican", "--set", "m9=1"], "no parameter 'm9'"),
    (["equations", "pelican", "--set", "m2=heavy"], "must be a number"),
])
def test_equations_bad_input_exit_2_one_line(args, message, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_check_model_passes_kellys_closed_form(tmp_path, capsys):
    model = tmp_path / "kelly.py"
    model.write_text(KELLY.format(c21="qd[0]"))
    assert main(["check-model", "pelican", str(model), "--samples", "100"]) == 0
    out = capsys.readouterr().out
    assert "checking M, C, g against Pinocchio" in out and "Mdot - 2C skew" in out and "PASS" in out


def test_check_model_catches_c21_with_the_wrong_velocity(tmp_path, capsys):
    model = tmp_path / "kelly_typo.py"
    model.write_text(KELLY.format(c21="qd[1]"))
    js = tmp_path / "r.json"
    assert main(["check-model", "pelican", str(model), "--samples", "100", "--json", str(js)]) == 1
    out = capsys.readouterr().out
    assert "FAIL (C qd [model vs pinocchio], C [model vs pinocchio], Mdot - 2C skew [model])" in out
    assert '"passed": false' in js.read_text()


@pytest.mark.parametrize("source, message", [
    (None, "no such model file"),
    ("x = 1\n", "defines none of the functions M(q), C(q, qd), g(q), tau(q, qd, qdd)"),
    ("def M(q:\n", "cannot be loaded: SyntaxError"),
    ("raise RuntimeError('no licence')\n", "cannot be loaded: RuntimeError: no licence"),
    ("import numpy as np\ndef M(q):\n    return np.eye(3)\n", "M(q) returned shape (3, 3); expected (2, 2)"),
])
def test_check_model_bad_input_exit_2_one_line(tmp_path, source, message, capsys):
    path = tmp_path / "model.py"
    if source is not None:
        path.write_text(textwrap.dedent(source))
    assert main(["check-model", "pelican", str(path), "--samples", "5"]) == 2
    err = capsys.readouterr().err
    assert message in err and err.startswith("dynval: error: ") and err.count("\n") == 1


def test_check_model_notes_a_number_named_like_a_function(tmp_path, capsys):
    model = tmp_path / "numbers.py"
    model.write_text(KELLY.format(c21="qd[0]").replace("g_value = 9.81", "tau = 9.81"))
    assert main(["check-model", "pelican", str(model), "--samples", "20", "-q"]) == 0
    captured = capsys.readouterr()
    assert "tau is a float, not a function; not checked" in captured.err
    assert "checking M, C, g against Pinocchio" in captured.out


@pytest.mark.parametrize("body", ["import sys\nsys.exit(0)\n",
                                  "import sys, numpy as np\ndef g(q):\n    sys.exit(0)\n"])
def test_check_model_file_that_exits_is_refused(body, tmp_path, capsys):
    """A model file (or function) calling sys.exit must not decide dynval's exit code."""
    path = tmp_path / "exits.py"
    path.write_text(body)
    assert main(["check-model", "pelican", str(path), "--samples", "5"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "SystemExit" in err[0]


def test_equations_print_the_urdf_decimals_exactly(tmp_path, capsys):
    """Issue 12.15: 0.04999999999999999 in the file is not printed as 0.05. Each printed M entry, read back
    with its decimals as exact rationals, is the derivation's exact M entry."""
    import sympy as sp
    from sympy.parsing.sympy_parser import parse_expr, rationalize, standard_transformations

    from dynval.engines import symbolic
    from dynval.model import catalogue

    path = tmp_path / "p.urdf"
    path.write_text(catalogue.get("pelican").render().replace('xyz="0 0 -0.26"', 'xyz="0 0 -0.04999999999999999"'))
    code = main(["equations", str(path)])
    out, err = capsys.readouterr()
    assert code == 0 and err == "", err
    eom = symbolic.derive(str(path))
    names = {str(s): s for s in (*eom.q, sp.Symbol("g"))}
    printed = {line.split(" = ")[0].strip(): line.split(" = ")[1] for line in out.splitlines() if "M[" in line}
    assert len(printed) == 4 and "0.0023424409999999995315118*cos(q2)" in printed["M[1,2]"], printed
    for i in range(2):
        for j in range(2):
            back = parse_expr(printed[f"M[{i + 1},{j + 1}]"], local_dict=names,
                              transformations=standard_transformations + (rationalize,))
            assert sp.expand(sp.expand_trig(back - eom.M[i, j])) == 0, (i, j)
