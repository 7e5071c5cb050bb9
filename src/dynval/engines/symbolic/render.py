"""Printing a derivation: the lecture's four steps as text or LaTeX, and the 1-DOF state-space form.

:func:`render` writes an :class:`~dynval.engines.symbolic.eom.EquationsOfMotion` the way the
lecture notes (Perez-Cisneros, *Dynamics for Robotic Manipulators*, 2005) write
Example 1, Eq 2.4-2.9: energies, Lagrangian, Lagrange's equation, the equations of
motion and their matrix form; :func:`state_space` gives the state-space form of a
1-DOF model, ``x = (q1, qd1)`` (Eq 2.9), linear as ``xdot = A x + B u`` for the
damper-spring-mass system (Eq 2.12-2.15). Printing only: a long rational whose denominator is
2^a 5^b (every number made from the URDF's decimals) shows as its exact decimal, all digits kept;
other long rationals (from a rotation made exactly orthogonal) show as 15-digit decimals.
"""

from __future__ import annotations

import sympy as sp

from ...errors import UnsupportedModelError


def decimal_places(r) -> int | None:
    """Digits after the point of the rational ``r`` written as a decimal, or None if it does not end.

    >>> decimal_places(sp.Rational("0.04999999999999999")), decimal_places(sp.Rational(1, 3))
    (17, None)
    """
    q, twos, fives = int(r.q), 0, 0
    while q % 2 == 0:
        q, twos = q // 2, twos + 1
    while q % 5 == 0:
        q, fives = q // 5, fives + 1
    return max(twos, fives) if q == 1 else None


def _as_decimal(r):
    """``r`` as a Float that prints every digit of its decimal expansion (15 digits if it never ends)."""
    places = decimal_places(r)
    if places is None:
        return sp.Float(r, 15)
    digits = len(str(abs(int(r.p) * 10**places // int(r.q))))
    return sp.Float(r, max(digits, 1))


def decimals(expr, every: bool = False):
    """Long rationals (``every``: all but integers) as decimals, for printing only: exact for the URDF's
    decimals (see module)."""
    big = {r: _as_decimal(r) for r in expr.atoms(sp.Rational)
           if r.q > 1 and (every or r.q > 10**6 or abs(r.p) > 10**9) or r.q > 10**6}
    if not big:
        return expr
    with sp.evaluate(False):  # no arithmetic on the low-precision Floats (0.0004 * 625 would print 0.3)
        return expr.xreplace(big)


def _names(eom) -> dict:
    out = {}
    for i in range(eom.n):
        out[eom.qd[i]] = rf"\dot{{q}}_{{{i + 1}}}"
        out[eom.qdd[i]] = rf"\ddot{{q}}_{{{i + 1}}}"
        out[eom.tau_symbols[i]] = rf"\tau_{{{i + 1}}}"
    return out


def state_space(eom) -> dict:
    """The state-space form of a 1-DOF model (lecture Eq 2.9 and 2.12-2.15).

    Returns
    -------
    dict
        ``x`` (q1, qd1), ``xdot`` (the right-hand side, with tau1 = p u1 when the
        catalogue gives an input gain p), ``input`` (tau1 or u1) and, when the system
        is linear in (x, input), ``A`` (2, 2) and ``B`` (2, 1) with ``xdot = A x + B input``.
    """
    if eom.n != 1:
        raise UnsupportedModelError(f"{eom.name}: the state-space form is printed for 1 DOF only, not {eom.n}")
    q, qd, qdd, tau = eom.q[0], eom.qd[0], eom.qdd[0], eom.tau_symbols[0]
    m = eom.M[0, 0]
    rest = sp.expand(eom.tau[0] - m * qdd)
    gain = eom.input_gain[0]
    u = tau if gain == 1 else sp.Symbol("u1")
    acc = sp.factor_terms(sp.expand((gain * u - rest) / m))
    x = sp.Matrix([q, qd])
    xdot = sp.Matrix([qd, acc])
    out = {"x": x, "xdot": xdot, "input": u, "tau": gain * u}
    A, B = xdot.jacobian(x), xdot.jacobian([u])
    if not (A.has(q, qd, u) or B.has(q, qd, u)):
        out["A"], out["B"] = A.applyfunc(sp.factor_terms), B.applyfunc(sp.factor_terms)
    return out


def render(eom, latex: bool = False) -> str:
    """The derivation as text, step by step, as the lecture writes Example 1 (Eq 2.4-2.9).

    Each step (kinetic energy, potential energy, Lagrangian, Lagrange's equation) gives
    its expressions, then the equations of motion, their matrix form and, for one DOF,
    the state-space form. ``latex=True`` writes paste-ready LaTeX: each step's equations in one
    ``align*`` environment (amsmath), ``lhs &= rhs``, headings as ``%`` comments.
    """
    names = _names(eom)

    def fx(e):
        e = decimals(e)
        if latex:
            return sp.latex(e, symbol_names=names)
        if isinstance(e, sp.MatrixBase):
            return sp.sstr(e.tolist(), full_prec=False)
        return sp.sstr(e, full_prec=False)

    def sym(s):
        return sp.latex(s, symbol_names=names) if latex else str(s)

    head = "% " if latex else ""
    eq = (lambda lhs, rhs: (lhs, rhs)) if latex else (lambda lhs, rhs: f"  {lhs} = {rhs}")  # LaTeX: see _aligned
    n = eom.n
    lines = [f"{head}Equations of motion of {eom.name}" + (f": {eom.summary}" if eom.summary else "")]
    if latex:
        lines.append(f"{head}paste-ready LaTeX: needs \\usepackage{{amsmath}} (align*)")
    if eom.source:
        lines.append(f"{head}source: {eom.source}")
    coords = ", ".join(f"q{i + 1}: joint {j!r} ({t}, {'m' if t == 'prismatic' else 'rad'})"
                       for i, (j, t) in enumerate(zip(eom.joint_names, eom.joint_types)))
    lines.append(f"{head}coordinates: {coords}; velocities qd_i, accelerations qdd_i, joint forces tau_i")
    if eom.params:
        lines.append(f"{head}parameters: " + ", ".join(
            f"{k}" + (f" [{eom.units[k]}]" if eom.units.get(k) else "") for k in eom.params))
    dL = r"\frac{\partial L}{\partial %s}" if latex else "dL/d%s"
    ddt = r"\frac{d}{dt} \frac{\partial L}{\partial %s}" if latex else "d/dt dL/d%s"
    lines += ["", f"{head}Step 1. Kinetic energy (Eq 2.1, 2.4): T = sum 1/2 m v_c^T v_c + 1/2 w^T I w",
              eq("T", fx(eom.T)),
              "", f"{head}Step 2. Potential energy (Eq 2.5): V = -sum m g^T p_c"
              + (" + sum 1/2 k q^2" if eom.V_spring != 0 else "")]
    if eom.V_spring != 0:
        lines += [eq(r"V_{\mathrm{gravity}}" if latex else "V_gravity", fx(eom.V_gravity)),
                  eq(r"V_{\mathrm{spring}}" if latex else "V_spring", fx(eom.V_spring))]
    lines += [eq("V", fx(eom.V)),
              "", f"{head}Step 3. Lagrangian (Eq 2.2, 2.6)", eq("L = T - V" if not latex else "L", fx(eom.L)),
              "", f"{head}Step 4. Lagrange's equation (Eq 2.3, 2.7): d/dt dL/dqd_i - dL/dq_i = tau_i"
              + (" + Q_i, Q_i = -b_i qd_i the damping (non-conservative)" if any(x != 0 for x in eom.Q) else "")]
    for i in range(n):
        lines += [eq(dL % sym(eom.qd[i]), fx(eom.dL_dqd[i])), eq(ddt % sym(eom.qd[i]), fx(eom.ddt_dL_dqd[i])),
                  eq(dL % sym(eom.q[i]), fx(eom.dL_dq[i]))]
        if eom.Q[i] != 0:
            lines.append(eq(f"Q_{{{i + 1}}}" if latex else f"Q{i + 1}", fx(eom.Q[i])))
    lines += ["", f"{head}Equations of motion (Eq 2.8)"]
    lines += [eq(fx(eom.tau[i]), sym(eom.tau_symbols[i])) for i in range(n)]
    passive = any(x != 0 for x in eom.passive)
    lines += ["", f"{head}Matrix form: M(q) qdd + C(q, qd) qd + g(q)" + (" + B qd + K q" if passive else "") + " = tau"]
    for i in range(n):
        for j in range(n):
            lines.append(eq(f"M_{{{i + 1}{j + 1}}}" if latex else f"M[{i + 1},{j + 1}]", fx(eom.M[i, j])))
    for i in range(n):
        for j in range(n):
            lines.append(eq(f"C_{{{i + 1}{j + 1}}}" if latex else f"C[{i + 1},{j + 1}]", fx(eom.C[i, j])))
    for i in range(n):
        lines.append(eq(f"g_{{{i + 1}}}" if latex else f"g[{i + 1}]", fx(eom.g[i])))
    if passive:
        for i in range(n):
            lines.append(eq(rf"(B \dot{{q}} + K q)_{{{i + 1}}}" if latex else f"(B qd + K q)[{i + 1}]",
                            fx(eom.passive[i])))
    if n == 1:
        ss = state_space(eom)
        x1, x2 = (sym(v) for v in ss["x"])
        lines += ["", f"{head}State space (Eq 2.9), x = ({x1}, {x2})" + (
            f", {sym(eom.tau_symbols[0])} = {fx(ss['tau'])}" if ss["input"] != eom.tau_symbols[0] else "")]
        lines += [eq(r"\frac{d}{dt} " + x1 if latex else f"d/dt {x1}", fx(ss["xdot"][0])),
                  eq(r"\frac{d}{dt} " + x2 if latex else f"d/dt {x2}", fx(ss["xdot"][1]))]
        if "A" in ss:
            lines += [f"{head}linear (Eq 2.15): d/dt x = A x + B {sym(ss['input'])}",
                      eq("A", fx(ss["A"])), eq("B", fx(ss["B"]))]
    return "\n".join(_aligned(lines) if latex else lines) + "\n"


def _aligned(lines: list) -> list[str]:
    """LaTeX lines: every run of (lhs, rhs) equations as one align* environment, ``lhs &= rhs \\``."""
    out, run = [], []
    for line in [*lines, ""]:
        if isinstance(line, tuple):
            run.append(line)
            continue
        if run:
            out += [r"\begin{align*}"] + [f"  {lhs} &= {rhs}" + (r" \\" if k < len(run) - 1 else "")
                                           for k, (lhs, rhs) in enumerate(run)] + [r"\end{align*}"]
            run = []
        out.append(line)
    return out[:-1]
