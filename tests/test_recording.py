"""Synthetic measurement logs (dynval.sim.recording, ``dynval record``): the plant, the controller, the sensors."""

import math

import numpy as np
import pytest

import dynval
from dynval.app.cli import main
from dynval.errors import InputError, ParameterError, UnsupportedModelError
from dynval.sim import recording

FV, FC = 0.15, 0.4  # N m s/rad, N m


def _trajectory(duration=2.0, rate=100.0):
    """A smooth two-joint reference that does not start at rest (pelican's joints q1, q2)."""
    t = np.arange(int(duration * rate) + 1) / rate
    return {"t": t, "q_q1": 0.6 * np.sin(2.1 * t) - 0.3, "qd_q1": 1.26 * np.cos(2.1 * t),
            "qdd_q1": -2.646 * np.sin(2.1 * t), "q_q2": 0.4 * np.cos(3.3 * t) + 0.2, "qd_q2": -1.32 * np.sin(3.3 * t),
            "qdd_q2": -4.356 * np.cos(3.3 * t)}


@pytest.fixture(scope="module")
def pelican():
    return dynval.load("pelican")


@pytest.fixture(scope="module")
def clean(pelican):
    """Noise-free, unquantised, with the plant's qd and qdd, at 200 Hz (RK4 at 400 Hz)."""
    return recording.record(pelican, _trajectory(), rate=200.0, internal_rate=400.0, friction=(FV, FC),
                            torque_noise=0, encoder_bits=None, derivatives=True)


def _matrix(rec, prefix, names=("q1", "q2")):
    return np.column_stack([rec[f"{prefix}_{n}"] for n in names])


def test_the_logged_torque_is_pinocchios_inverse_dynamics_of_the_logged_motion_plus_friction(pelican, clean):
    """tau - Fv qd - Fc tanh(qd / w) = rnea(q, qd, qdd) + B qd + K q at every sample. The plant's qdd is ABA of the
    same tau, so the two differ by the round trip's rounding: each algorithm is backward stable, O(n eps) on
    M's scale, amplified by cond(M) through the solve: bound 10 n^2 eps cond(M) max(|tau|, 1)."""
    q, qd, qdd, tau = (_matrix(clean, p) for p in ("q", "qd", "qdd", "tau"))
    friction = FV * qd + FC * np.tanh(qd / clean.coulomb_width)
    rigid = pelican.pinocchio.inverse_dynamics(q, qd, qdd)
    cond = max(np.linalg.cond(M) for M in pelican.pinocchio.mass_matrix(q[::20]))
    bound = 10 * 2**2 * np.finfo(float).eps * cond * max(np.abs(tau).max(), 1.0)
    assert np.abs(tau - friction - rigid).max() <= bound
    assert np.abs(friction).max() > 0.3  # the friction is there, and would show if it were left out (>> bound)


def test_the_logged_position_velocity_and_acceleration_are_one_motion(pelican, clean):
    """Central differences of the logged q against the logged qd, and of qd against qdd, at the sample step h:
    truncation h^2 / 6 max|x'''| with x''' estimated from second differences of the next derivative (times 2 for
    the estimate). Where qd crosses 0, the Coulomb term is stiff (lambda = Fc (M^-1)_jj / w per s): RK4's stage
    velocities are off the motion by up to h_int^2 / 8 max|q'''|, their accelerations by lambda times that, and
    qdd's differences may miss by as much (measured: 5.6e-3 against 6.3e-3 on joint 2). A log shifted by one
    sample misses by h max|qdd| (27x over the bound)."""
    h, h_int = 1 / 200.0, 1 / 400.0
    q, qd, qdd = (_matrix(clean, p) for p in ("q", "qd", "qdd"))
    Minv = np.diagonal(np.linalg.inv(pelican.pinocchio.mass_matrix(q)), axis1=1, axis2=2).max(axis=0)
    stiff = FC * Minv / clean.coulomb_width
    for x, dx, rk4 in ((q, qd, 0.0), (qd, qdd, stiff * h_int**2 / 8)):
        fd = (x[2:] - x[:-2]) / (2 * h)
        third = np.abs(np.diff(dx, 2, axis=0)).max(axis=0) / h**2
        q3 = np.abs(np.diff(qdd, 1, axis=0)).max(axis=0) / h
        assert np.all(np.abs(fd - dx[1:-1]).max(axis=0) <= 2 * (h**2 / 6 * third + rk4 * q3) + 1e-9)
    shifted = (q[3:] - q[1:-2]) / (2 * h)  # one sample late
    assert np.abs(shifted - qd[1:-2]).max() > 20 * (2 * h**2 / 6 * np.abs(np.diff(qdd, 2, axis=0)).max() / h**2)


def test_the_reference_is_scipys_quintic_hermite_of_the_trajectory():
    """The reference the controller tracks: at random knots and times, the values and two derivatives of scipy's
    BPoly.from_derivatives (the one quintic per interval through q, qd, qdd at both ends), to rounding."""
    from scipy.interpolate import BPoly

    rng = np.random.default_rng(7)
    t = np.cumsum(rng.uniform(0.01, 1.0, 40))
    y, yd, ydd = rng.normal(size=(3, 40, 2))
    s = np.concatenate([rng.uniform(t[0], t[-1], 500), t])  # the knots themselves too
    ours = recording.quintic_hermite(t, y, yd, ydd, s)
    for j in range(2):
        poly = BPoly.from_derivatives(t, np.stack([y[:, j], yd[:, j], ydd[:, j]], axis=1))
        for nu in range(3):
            np.testing.assert_allclose(ours[nu][:, j], poly(s, nu), rtol=0, atol=1e-11 * np.abs(poly(s, nu)).max())


def test_without_friction_the_motion_is_smooth_to_the_truncation_bound(pelican):
    rec = recording.record(pelican, _trajectory(), rate=200.0, internal_rate=400.0, torque_noise=0, encoder_bits=None,
                           derivatives=True)
    h = 1 / 200.0
    qd, qdd = _matrix(rec, "qd"), _matrix(rec, "qdd")
    third = np.abs(np.diff(qdd, 2, axis=0)).max() / h**2
    assert np.abs((qd[2:] - qd[:-2]) / (2 * h) - qdd[1:-1]).max() <= 2 * h**2 / 6 * third


def test_the_tracking_error_is_small_and_the_samples_are_on_the_rate(clean):
    assert clean.tracking_error.max() < 1e-5  # rad, against a motion of 0.6 rad amplitude
    np.testing.assert_allclose(np.diff(clean["t"]), 1 / 200.0, rtol=1e-9)
    assert len(clean["t"]) == 401 and clean["t"][-1] == pytest.approx(2.0, rel=1e-12)
    assert sorted(clean) == sorted(["t", "q_q1", "q_q2", "tau_q1", "tau_q2", "qd_q1", "qd_q2", "qdd_q1", "qdd_q2"])


def test_the_closed_loop_pulls_back_a_wrong_start(pelican):
    """The reference's own qd is not given (cubic splines of q): the PD loop absorbs the spline's mismatch."""
    traj = {k: v for k, v in _trajectory(duration=1.0).items() if not k.startswith("qd")}
    rec = recording.record(pelican, traj, rate=100.0, internal_rate=200.0, torque_noise=0, encoder_bits=None)
    assert rec.tracking_error.max() < 1e-3


def test_torque_noise_is_seeded_gaussian_with_the_asked_deviation(pelican):
    kw = dict(rate=400.0, internal_rate=400.0, encoder_bits=None)
    traj = _trajectory(duration=1.0)
    sigma = np.array([0.2, 0.05])
    noisy = recording.record(pelican, traj, torque_noise=sigma, seed=7, **kw)
    again = recording.record(pelican, traj, torque_noise=sigma, seed=7, **kw)
    other = recording.record(pelican, traj, torque_noise=sigma, seed=8, **kw)
    clean = recording.record(pelican, traj, torque_noise=0, seed=7, **kw)
    e = _matrix(noisy, "tau") - _matrix(clean, "tau")
    N = len(e)
    assert np.all(np.abs(e.mean(axis=0)) < 4 * sigma / math.sqrt(N))
    assert np.all(np.abs(e.std(axis=0) / sigma - 1) < 4 / math.sqrt(2 * N))
    assert abs(np.corrcoef(e.T)[0, 1]) < 4 / math.sqrt(N)
    np.testing.assert_array_equal(_matrix(noisy, "tau"), _matrix(again, "tau"))
    assert not np.array_equal(_matrix(noisy, "tau"), _matrix(other, "tau"))
    np.testing.assert_array_equal(_matrix(noisy, "q"), _matrix(clean, "q"))  # the noise is the sensor's only


def test_encoder_quantisation_rounds_to_the_step(pelican):
    bits = 10
    step = 2 * math.pi / 2**bits
    kw = dict(rate=200.0, internal_rate=200.0, torque_noise=0)
    traj = _trajectory(duration=1.0)
    coarse = _matrix(recording.record(pelican, traj, encoder_bits=bits, **kw), "q")
    exact = _matrix(recording.record(pelican, traj, encoder_bits=None, **kw), "q")
    err = coarse - exact
    assert np.abs(err).max() <= step / 2 * (1 + 1e-9)
    np.testing.assert_allclose(coarse / step, np.round(coarse / step), rtol=0, atol=1e-6)
    assert np.all(np.abs(err.std(axis=0) / (step / math.sqrt(12)) - 1) < 0.2)  # uniform over a step


def test_a_prismatic_joint_is_quantised_in_metres():
    rec = recording.record("spring_mass_damper", {"t": [0, 0.5, 1.0, 1.5], "q_x": [0, 0.01, 0.02, 0.03]},
                           rate=100.0, internal_rate=100.0, torque_noise=0, encoder_bits=12)
    step = recording.PRISMATIC_REVOLUTION / 2**12
    np.testing.assert_allclose(rec["q_x"] / step, np.round(rec["q_x"] / step), rtol=0, atol=1e-6)


def test_mujoco_simulates_the_same_log(pelican, clean):
    """A second engine for the plant and the feedforward: the same torques and motion to 1e-9."""
    mj = recording.record(pelican, _trajectory(), rate=200.0, internal_rate=400.0, friction=(FV, FC), torque_noise=0,
                          encoder_bits=None, derivatives=True, engine="mujoco")
    for p in ("q", "qd", "tau"):
        np.testing.assert_allclose(_matrix(mj, p), _matrix(clean, p), rtol=0, atol=1e-9)


def test_a_stiff_coulomb_term_is_smoothed_so_rk4_stays_stable(pelican):
    """Coulomb friction of 5 N m on pelican's light forearm at h = 10 ms: tanh(qd / 0.01) would make RK4 unstable
    (Fc (M^-1)_jj h / w >> 2.78); the width is widened to Fc h / (RK4_SAFE m_j) and the motion stays on track."""
    rec = recording.record(pelican, _trajectory(), rate=100.0, internal_rate=100.0, friction=(0.0, 5.0),
                           torque_noise=0, encoder_bits=None)
    assert rec.coulomb_width[1] > recording.COULOMB_WIDTH and np.all(np.isfinite(_matrix(rec, "tau")))
    assert rec.tracking_error.max() < 1e-2
    assert any("tanh width" in line for line in rec.comments)


def test_logs_round_trip_through_csv_and_npz_exactly(clean, tmp_path):
    for name in ("log.csv", "log.npz"):
        recording.write_log(clean, tmp_path / name, comments=clean.comments)
        back = recording.read_trajectory(tmp_path / name)
        assert list(back) == list(clean)
        for k in clean:
            np.testing.assert_array_equal(back[k], clean[k])
    assert (tmp_path / "log.csv").read_text().startswith("# dynval record pelican")


@pytest.mark.parametrize("kwargs, error, words", [
    ({"engine": "lagrangian"}, ParameterError, "not the Lagrangian engine"),
    ({"rate": 0}, ParameterError, "rate must be a positive"),
    ({"internal_rate": float("nan")}, ParameterError, "internal_rate must be finite"),
    ({"friction": (0.1,)}, ParameterError, "friction must be"),
    ({"friction": (-0.1, 0.2)}, ParameterError, "friction \\(viscous\\) must be a non-negative"),
    ({"friction": ([0.1, 0.2, 0.3], 0.2)}, ParameterError, "or 2 of them"),
    ({"torque_noise": -1}, ParameterError, "torque_noise must be a non-negative"),
    ({"encoder_bits": 0}, ParameterError, "encoder_bits must be an integer from 1"),
    ({"encoder_bits": True}, ParameterError, "encoder_bits must be"),
    ({"seed": -2}, ParameterError, "seed must be"),
    ({"rate": 1e7}, ParameterError, "integrator steps, more than"),
])
def test_bad_arguments_are_refused_in_one_line(pelican, kwargs, error, words):
    with pytest.raises(error, match=words) as e:
        recording.record(pelican, _trajectory(), **kwargs)
    assert "\n" not in str(e.value)


@pytest.mark.parametrize("change, words", [
    (lambda d: d.pop("q_q2"), "no column 'q_q2'"),
    (lambda d: d.pop("t"), "no column 't'"),
    (lambda d: d["t"].__setitem__(5, 0.0), "'t' must increase"),
    (lambda d: d["q_q1"].__setitem__(5, np.nan), "NaN or inf"),
])
def test_a_bad_trajectory_is_refused_in_one_line(pelican, change, words):
    traj = _trajectory()
    change(traj)
    with pytest.raises(InputError, match=words):
        recording.record(pelican, traj)


def test_a_floating_base_is_refused():
    with pytest.raises(UnsupportedModelError, match="floating base cannot be recorded"):
        recording.record(dynval.load("pelican", floating_base=True), _trajectory())


def test_the_cli_records_an_excitation_and_refuses_bad_input(tmp_path, capsys):
    traj, log = tmp_path / "traj.csv", tmp_path / "log.csv"
    assert main(["excite", "pelican", "--duration", "1", "-o", str(traj), "--harmonics", "2", "--rate", "50",
                 "--evaluations", "0"]) == 0
    assert main(["record", "pelican", str(traj), "-o", str(log), "--friction", "0.1,0.2", "--rate", "100",
                 "--internal-rate", "100", "--torque-noise", "0.01", "--encoder-bits", "14", "--seed", "3"]) == 0
    said = capsys.readouterr().out
    assert "pinocchio's forward dynamics, RK4 at 100 Hz" in said and "14 bits per revolution" in said
    cols = recording.read_trajectory(log)
    assert list(cols) == ["t", "q_q1", "q_q2", "tau_q1", "tau_q2"] and len(cols["t"]) == 101
    for argv, words in ((["--friction", "0.1"], "expected FV,FC"), (["--torque-noise", "x"], "must be a number")):
        assert main(["record", "pelican", str(traj), "-o", str(tmp_path / "bad.csv"), *argv]) == 2
        err = capsys.readouterr().err
        assert words in err and len(err.strip().splitlines()) == 1
    assert main(["record", "pelican", str(tmp_path / "none.csv"), "-o", str(log)]) == 2
    assert "cannot read it" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:  # argparse's own refusal: one line, exit 2
        main(["record", "pelican", str(traj), "-o", str(log), "--engine", "lagrangian"])
    assert e.value.code == 2 and "invalid choice" in capsys.readouterr().err
