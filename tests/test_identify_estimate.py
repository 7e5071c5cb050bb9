"""dynval identify's signal chain and estimation, on data made here from PINOCCHIO's inverse dynamics (the
estimate uses the Lagrangian engine's regressor: the two stay independent) along a sum of sines, with known
friction and seeded noise."""

import numpy as np
import pytest

import dynval
from dynval import tolerances as tol
from dynval.identification.log import read_log
from dynval.identification.signals import derivatives, edge_samples, lowpass, prepare, spectral_cutoff

RATE, SECONDS, NOISE = 200.0, 30.0, 0.05
VISCOUS, COULOMB = 0.3, 0.5


def motion(n, seed, rate=RATE, seconds=SECONDS, base=0.1, harmonics=5, amplitude=0.6):
    """q, qd, qdd (N, n) of a seeded sum of sines (harmonics of ``base`` Hz, amplitudes falling as 1/k) and t."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(seconds * rate)) / rate
    q, qd, qdd = (np.zeros((len(t), n)) for _ in range(3))
    for k in range(1, harmonics + 1):
        w = 2 * np.pi * base * k
        a, b = rng.normal(size=(2, n)) * amplitude / k
        s, c = np.sin(np.outer(t, w * np.ones(n))), np.cos(np.outer(t, w * np.ones(n)))
        q += a * s + b * c
        qd += w * (a * c - b * s)
        qdd -= w * w * (a * s + b * c)
    return t, q, qd, qdd


def measured(truth, seed, friction=(VISCOUS, COULOMB), noise=NOISE, still=(), exact=False):
    """A log's columns: Pinocchio's tau of ``truth`` along :func:`motion`, plus friction and N(0, noise) noise;
    joints in ``still`` held at 0; ``exact`` adds the true qd, qdd columns."""
    t, q, qd, qdd = motion(truth.nv, seed)
    for j in still:
        q[:, j] = qd[:, j] = qdd[:, j] = 0.0
    tau = truth.pinocchio.inverse_dynamics(q, qd, qdd) + friction[0] * qd + friction[1] * np.sign(qd)
    tau += np.random.default_rng(1000 + seed).normal(size=tau.shape) * noise
    cols = {"t": t}
    for j, name in enumerate(truth.joint_names):
        cols |= {f"q_{name}": q[:, j], f"tau_{name}": tau[:, j]}
        if exact:
            cols |= {f"qd_{name}": qd[:, j], f"qdd_{name}": qdd[:, j]}
    return cols


@pytest.fixture(scope="module")
def pelican():
    return dynval.load("pelican")


def test_the_filter_and_differences_on_a_sine_within_their_error_bound():
    """qd and qdd of sin(w t) within the bound the signals docstring states: central differences (w h)^2 / 6 and
    / 12, plus the zero-phase Butterworth's attenuation (f / fc)^8, relative to w and w^2."""
    rate, f, fc = 1000.0, 2.0, 20.0
    t = np.arange(6000) / rate
    w, h = 2 * np.pi * f, 1.0 / rate
    q = lowpass(np.sin(w * t + 0.3), rate, fc)
    qd, qdd = derivatives(q, h)
    keep = slice(edge_samples(rate, fc), -edge_samples(rate, fc))
    e1 = np.abs(qd - w * np.cos(w * t + 0.3))[keep].max() / w
    e2 = np.abs(qdd + w * w * np.sin(w * t + 0.3))[keep].max() / w ** 2
    attenuation = (f / fc) ** (2 * tol.SIGNAL_FILTER_ORDER)
    assert e1 < 1.1 * ((w * h) ** 2 / 6 + attenuation) and e2 < 1.1 * ((w * h) ** 2 / 12 + attenuation)
    assert e1 > 0.5 * (w * h) ** 2 / 6  # the bound is the error's size, not a loose ceiling


def test_the_cutoff_from_the_spectrum_and_the_default_decimation(pelican):
    t, q, _, _ = motion(2, 0, rate=500.0, seconds=40.0, harmonics=3)  # 0.1, 0.2, 0.3 Hz
    cutoff, rule = spectral_cutoff(t, q)
    assert 0.3 * tol.SIGNAL_CUTOFF_MARGIN <= cutoff <= 0.35 * tol.SIGNAL_CUTOFF_MARGIN and "99.9 %" in rule
    tau = np.zeros_like(q)
    log = read_log({"t": t, "q_q1": q[:, 0], "q_q2": q[:, 1], "tau_q1": tau[:, 0],
                                        "tau_q2": tau[:, 1]}, pelican)
    s = prepare(log)
    assert s.decimate == int(500.0 / (2 * cutoff)) and s.edge == edge_samples(500.0, cutoff)
    assert len(s.t) == len(range(s.edge, len(t) - s.edge, s.decimate))
    assert s.choices()["cutoff_rule"] == rule and prepare(log, cutoff=2.0, decimate=3).choices()["decimate"] == 3
    with pytest.raises(dynval.DynvalError, match=r"cutoff: 300.0 Hz; expected a frequency in \(0, 250\) Hz"):
        prepare(log, cutoff=300.0)
    for low, need in ((1e-308, "more than any log holds"), (0.01, "fewer than the 500002")):  # 1e-308: OverflowError
        with pytest.raises(dynval.DynvalError, match=f"samples, .*{need}.* for a {low:g} Hz cut-off.*raise the"):
            prepare(log, cutoff=low)
    with pytest.raises(dynval.DynvalError, match="decimate: 0; expected a whole number >= 1"):
        prepare(log, decimate=0)


def test_base_parameters_and_friction_recovered_within_3_sigma(pelican):
    result = dynval.identify(pelican, measured(pelican, seed=1))
    truth = {f"Fv {j}": VISCOUS for j in pelican.joint_names} | {f"Fc {j}": COULOMB for j in pelican.joint_names}
    for row in result.parameters:
        expected = truth.get(row["parameter"], row["urdf"])  # beta = K pi_truth: the URDF's inertias are the truth
        assert abs(row["identified"] - expected) < 3 * row["sigma"], row
    assert not result.consistent_with_urdf  # the URDF has no friction: the data contradict it, at the joints
    assert all(c.startswith("joint q") for c in result.contradicted) and len(result.contradicted) == 4
    for j, noise in zip(pelican.joint_names, result.noise):
        rms = result.held_out[j]["wls"][0]
        assert rms == pytest.approx(noise, rel=0.15)  # held-out error at the (filtered) noise level
        assert result.held_out[j]["urdf"][0] > 10 * rms  # the URDF misses the friction


def test_sigma_matches_the_spread_over_seeds(pelican):
    """Each parameter's stated sigma against the standard deviation of its estimates over seeds (noise and
    trajectory drawn anew): within a factor of 2 (6 seeds give the spread to about +-30 %)."""
    runs = [dynval.identify(pelican, measured(pelican, seed=s, friction=(0.0, 0.0)), consistent=False)
            for s in range(6)]
    x = np.array([[r["identified"] for r in res.parameters] for res in runs])
    sigma = np.array([[r["sigma"] for r in res.parameters] for res in runs]).mean(axis=0)
    ratio = x.std(axis=0, ddof=1) / sigma
    assert np.all((ratio > 0.4) & (ratio < 2.0)), ratio
    assert sum(res.consistent_with_urdf for res in runs) >= 5  # a test of level 0.01 accepts the right model


def test_the_urdf_accepted_on_its_own_data_and_rejected_on_a_heavier_link(pelican):
    ok = dynval.identify(pelican, measured(pelican, seed=3, friction=(0.0, 0.0)), consistent=False)
    assert ok.consistent_with_urdf and ok.contradicted == [] and ok.test["p_value"] > ok.test["chi2_level"]
    heavy = dynval.load("pelican", m2=2.4)  # link2 2.4 kg instead of 2.0458
    bad = dynval.identify(pelican, measured(heavy, seed=3, friction=(0.0, 0.0)), consistent=False)
    assert not bad.consistent_with_urdf and bad.test["p_value"] < 1e-10
    assert bad.contradicted and all("link2" in c.split(":")[0] for c in bad.contradicted)
    beta = dynval.base_parameters(pelican, engine="lagrangian").of(heavy.lagrangian.inertial_parameters())
    for row, truth in zip(bad.parameters, beta):  # the perturbation recovered: beta = K pi_truth within 3 sigma
        assert abs(row["identified"] - truth) < 3 * row["sigma"], row
    first = bad.parameters[1]  # mz link1 - 0.26 m link2 = -(m1 lc1 + m2 l1)
    assert first["combination"] == "mz link1 - 0.26 m link2" and first["contradicted"]
    assert first["identified"] == pytest.approx(-(6.5225 * 0.0983 + 2.4 * 0.26), abs=3 * first["sigma"])
    for j in pelican.joint_names:
        assert bad.held_out[j]["urdf"][0] > 3 * bad.held_out[j]["wls"][0]


def test_a_joint_that_does_not_move_leaves_its_parameters_unseen():
    """anthropomorphic3 with joint1 held still: its friction, and the inertias only its rotation shows (Izz link1
    + ..., the link inertias about the vertical), are named, fixed at the URDF's values, and left out of the test."""
    robot = dynval.load("anthropomorphic3")
    result = dynval.identify(robot, measured(robot, seed=3, still=(0,), friction=(0.0, 0.0), exact=True),
                             consistent=False)
    unseen = [r["parameter"] for r in result.parameters if r["identified"] is None]
    assert {"Izz link1", "Fv joint1", "Fc joint1"} <= set(unseen) and len(unseen) < len(result.parameters) / 2
    assert any(w.startswith(f"the data do not excite {len(unseen)} unknown") for w in result.warnings)
    assert result.consistent_with_urdf and result.test["dof"] == len(result.parameters) - len(unseen)


def test_exact_derivatives_skip_the_filter_and_too_short_a_log_is_refused(pelican):
    result = dynval.identify(pelican, measured(pelican, seed=4, exact=True), consistent=False)
    assert result.signals["cutoff_hz"] is None and result.signals["decimate"] == 1
    assert result.signals["samples"] == int(RATE * SECONDS)
    cols = {k: v[:45] for k, v in measured(pelican, seed=4, exact=True).items()}
    with pytest.raises(dynval.DynvalError, match="45 samples .90 equations after the signal chain. for 10 unknowns"):
        dynval.identify(pelican, cols)


def test_keeping_every_filtered_sample_scales_the_covariance_back(pelican):
    """decimate=1 keeps rows the filter has correlated (about rate / (2 cut-off) per independent one): sigma
    from least squares alone was ~sqrt(18) too small and the URDF was rejected on its own data (measured:
    xarm7, z up to 23); scaled by the noise's correlation, sigma is the decimated fit's and the URDF is accepted."""
    cols = measured(pelican, seed=3, friction=(0.0, 0.0))
    default = dynval.identify(pelican, cols, consistent=False)
    every = dynval.identify(pelican, cols, decimate=1, consistent=False)
    inflation = every.signals["covariance_inflation"] / default.signals["covariance_inflation"]
    assert inflation == pytest.approx(default.signals["decimate"], rel=0.1)  # each kept row stands for d of them
    ratio = np.array([a["sigma"] / b["sigma"] for a, b in zip(every.parameters, default.parameters)])
    assert np.all((ratio > 0.75) & (ratio < 1.33)), ratio
    assert every.consistent_with_urdf


def test_offsets_and_armature_recovered_when_asked():
    robot = dynval.load("anthropomorphic3")
    cols = measured(robot, seed=6, exact=True)
    offset, armature = np.array([0.2, -0.1, 0.05]), np.array([0.03, 0.02, 0.01])
    for j, name in enumerate(robot.joint_names):
        cols[f"tau_{name}"] = cols[f"tau_{name}"] + offset[j] + armature[j] * cols[f"qdd_{name}"]
    result = dynval.identify(robot, cols, offsets=True, armature=True, consistent=False)
    rows = {r["parameter"]: r for r in result.parameters}
    # a rotor on joint 1 or 2 adds to qdd_j in row j alone, exactly as Izz link1 (+ ...) and Izz link2 + 0.25 m
    # link3 do: not separable, named, the base parameter absorbs it
    assert [r["parameter"] for r in result.parameters if r["identified"] is None] == ["Ia joint1", "Ia joint2"]
    rows["Izz link1"]["urdf"] += armature[0]
    rows["Izz link2"]["urdf"] += armature[1]
    for j, name in enumerate(robot.joint_names):
        for label, truth in ((f"Fo {name}", offset[j]), (f"Ia {name}", armature[j]), (f"Fv {name}", VISCOUS),
                             (f"Fc {name}", COULOMB)):
            if rows[label]["identified"] is not None:
                assert abs(rows[label]["identified"] - truth) < 3 * rows[label]["sigma"], rows[label]
    for label in ("Izz link1", "Izz link2"):
        assert abs(rows[label]["identified"] - rows[label]["urdf"]) < 3 * rows[label]["sigma"], rows[label]
    plain = dynval.identify(robot, cols, consistent=False)  # without an offset column the 0.2 N m stays
    assert plain.held_out["joint1"]["wls"][0] > 2 * result.held_out["joint1"]["wls"][0]


def moves_and_rests(n, rate=500.0, cycles=4):
    """t, q, qd, qdd (N, n): each cycle a quintic move of 2 s out, 1 s at rest, 2 s back, 1 s at rest (amplitudes
    0.8, -0.6, ... rad), the rests where sign(qd) is undefined."""
    T = np.array([0.0, 2.0, 3.0, 5.0, 6.0])
    t = np.arange(int(cycles * T[-1] * rate)) / rate
    u = t % T[-1]
    s, sd, sdd = (np.zeros_like(t) for _ in range(3))
    for a, b, sign, offset in ((T[0], T[1], 1.0, 0.0), (T[2], T[3], -1.0, 1.0)):
        inside = (u >= a) & (u < b)
        x = (u[inside] - a) / (b - a)
        s[inside] = offset + sign * (10 * x**3 - 15 * x**4 + 6 * x**5)
        sd[inside] = sign * (30 * x**2 - 60 * x**3 + 30 * x**4) / (b - a)
        sdd[inside] = sign * (60 * x - 180 * x**2 + 120 * x**3) / (b - a) ** 2
    s[(u >= T[1]) & (u < T[2])] = 1.0
    amplitude = np.array([0.8, -0.6, 0.5, -0.4][:n])
    return t, s[:, None] * amplitude, sd[:, None] * amplitude, sdd[:, None] * amplitude


def test_rows_at_rest_are_left_out_where_coulomb_friction_is_modelled(pelican, monkeypatch):
    """A robot that stops, its velocity measured with a little noise (1e-4 rad/s): at rest sign(qd) is that
    noise's sign while a smooth (tanh, 0.01 rad/s) Coulomb model gives zero. Those rows left out, friction is
    recovered within 3 sigma and the worst held-out error is under 5 times the noise; kept (SIGNAL_STILL_FRACTION
    = 0, the chain before), it was 9.5 times (measured)."""
    t, q, qd, qdd = moves_and_rests(2)
    tau = pelican.pinocchio.inverse_dynamics(q, qd, qdd) + VISCOUS * qd + COULOMB * np.tanh(qd / 0.01)
    rng = np.random.default_rng(7)
    tau += rng.normal(size=tau.shape) * NOISE
    qd_measured = qd + rng.normal(size=qd.shape) * 1e-4
    cols = {"t": t}
    for i, j in enumerate(pelican.joint_names):
        cols |= {f"q_{j}": q[:, i], f"qd_{j}": qd_measured[:, i], f"qdd_{j}": qdd[:, i], f"tau_{j}": tau[:, i]}
    result = dynval.identify(pelican, cols, consistent=False)
    assert all(k > len(t) / 4 for k in result.rows_at_rest)  # a third of the time at rest
    rows = {r["parameter"]: r for r in result.parameters}
    for j in pelican.joint_names:
        for label, truth in ((f"Fv {j}", VISCOUS), (f"Fc {j}", COULOMB)):
            assert abs(rows[label]["identified"] - truth) < 3 * rows[label]["sigma"], rows[label]
    assert max(result.held_out[j]["wls"][1] / s for j, s in zip(pelican.joint_names, result.noise)) < 5
    monkeypatch.setattr(tol, "SIGNAL_STILL_FRACTION", 0.0)
    kept = dynval.identify(pelican, cols, consistent=False)
    assert kept.rows_at_rest == (0, 0)
    assert max(kept.held_out[j]["wls"][1] / s for j, s in zip(pelican.joint_names, result.noise)) > 8


def test_velocities_without_accelerations_are_filtered_and_differenced(pelican):
    cols = measured(pelican, seed=8, friction=(0.0, 0.0), exact=True)
    for j in pelican.joint_names:
        del cols[f"qdd_{j}"]
    result = dynval.identify(pelican, cols, consistent=False)
    assert result.signals["derivatives"] == "qd from the log, filtered; qdd by central differences of it"
    assert result.consistent_with_urdf


@pytest.mark.parametrize("case", ["noise-free", "zero torques"])
def test_data_without_noise_are_refused_in_one_line(pelican, case, tmp_path, capsys):
    """Noise-free data (exact qd, qdd, no noise) and a log whose torques are all 0 (the channel not connected)
    leave no noise to test against: one line, not a LinAlgError from infinite weights (before: "internal error")."""
    from dynval.app.cli import main
    from dynval.errors import ParameterError

    cols = measured(pelican, 0, friction=(0.0, 0.0), noise=0.0, exact=(case == "noise-free"))
    if case == "zero torques":
        cols = {k: (np.zeros_like(v) if k.startswith("tau_") else v) for k, v in cols.items()}
    with pytest.raises(ParameterError, match="the model explains the torques to rounding"):
        dynval.identify(pelican, cols, friction=False)
    path = tmp_path / "log.npz"
    np.savez(path, **cols)
    assert main(["identify", "pelican", str(path), "--no-friction"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "noise-free or zero torques leave no noise" in err[0]


def test_a_held_joint_whose_encoder_toggles_one_count_does_not_set_the_cut_off(pelican):
    """Joint q1 held, its 16-bit encoder toggling one count at random: its flat spectrum took the cut-off to 0.8 x
    Nyquist and the decimation to 1, where the twice-differentiated quantisation swamped qdd (chi2 of 2e6 on
    anthropomorphic3's own data, the review's case). Now the moving joint sets the cut-off, as without the toggle,
    and the held-out error of the fit stays at the filtered noise (the toggle's qdd still enters the regressor:
    the test's chi2 is not asserted)."""
    clean = measured(pelican, 3, friction=(0.0, 0.0), still=(0,))
    jitter = dict(clean)
    step = 2 * np.pi / 2 ** 16
    jitter["q_q1"] = clean["q_q1"] + step * (np.random.default_rng(5).random(len(clean["t"])) < 0.5)
    a, b = (prepare(read_log(cols, pelican)) for cols in (clean, jitter))
    assert b.cutoff == pytest.approx(a.cutoff, rel=1e-12) and b.decimate == a.decimate
    assert "that move by more than 1 % of the largest swing" in b.cutoff_rule
    r = dynval.identify(pelican, jitter, friction=False)
    assert all(r.held_out[j]["wls"][0] < 1.5 * sigma for j, sigma in zip(r.joints, r.noise))
    assert r.test["chi2"] / r.test["dof"] < 10


@pytest.mark.parametrize("decimate", [None, 1], ids=["default", "every-sample"])
def test_the_covariance_factor_is_the_filtered_noises_own(decimate):
    """The mean of decimated, low-passed white noise (least squares with one constant column) over 6000 seeds:
    its variance over the naive sigma^2 / N is ``noise_correlation`` to 6 % (3.3 standard errors of the Monte
    Carlo). The brick-wall factor used before (rate / (decimate 2 cut-off), at least 1) is 8-9 % low on both."""
    from dynval.identification.signals import noise_correlation

    rate, cutoff, n = 200.0, 4.0, 6000
    d = decimate or int(rate / (tol.SIGNAL_DECIMATE_NYQUIST * cutoff))
    edge = edge_samples(rate, cutoff)
    rng = np.random.default_rng(11)
    means, variances = [], []
    for _ in range(4):  # 1500 seeds at a time (72 MB)
        x = lowpass(rng.normal(size=(n, 1500)), rate, cutoff)[edge:n - edge:d]
        means.append(x.mean(axis=0))
        variances.append(x.var() / len(x))
    ratio = np.concatenate(means).var() / np.mean(variances)
    assert ratio == pytest.approx(noise_correlation(rate, cutoff, d), rel=0.06)
    assert abs(ratio / max(1.0, rate / (d * 2 * cutoff)) - 1) > 0.06  # what the brick-wall factor missed
