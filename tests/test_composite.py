"""The compiled core (dynval.engines.lagrange.composite) against the numpy reference (CoM Jacobians, einsum).

The core computes M, dM/dq contracted with qd (R, P), Mdot, g, dg/dq, T and V from composite world-frame
inertias; the reference modules (kinematics, mass_matrix, gravity, energy) compute them from the CoM
Jacobians of every body, a different arrangement of the same sums. Both are hand-written and Pinocchio-free;
the equivalence suite compares the core (through the engine) with Pinocchio.
"""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

import dynval
from dynval.engines.lagrange import composite
from dynval.engines.lagrange.composite_loops import BLOCK
from dynval.engines.lagrange.energy import kinetic_energy, potential_energy
from dynval.engines.lagrange.gravity import gravity, gravity_jacobian
from dynval.engines.lagrange.kinematics import State
from dynval.engines.lagrange.mass_matrix import mass_matrix_partials_along, mass_matrix_rate
from references import GRIPPER, trees

#: inertial terms (kg m^2, their rates) and gravity terms (N m, J) are compared to rounding of their size
INERTIAL, GRAVITATIONAL = ("M", "R", "P", "Mdot", "T"), ("g", "dg", "V")


def _reference(model, x, xd, gravity_vector, root):
    s = State(model, x, xd, root)
    M, R, P = mass_matrix_partials_along(model, x, xd, state=s)
    return {"M": M, "R": R, "P": P, "Mdot": mass_matrix_rate(model, x, xd, state=s),
            "g": gravity(model, x, gravity_vector, state=s), "dg": gravity_jacobian(model, x, gravity_vector, state=s),
            "T": kinetic_energy(model, x, xd, state=s), "V": potential_energy(model, x, gravity_vector, state=s)}


def _states(robot, N, rng):
    """N random states (q, qd) in the engine's coordinates and the tree's: (tree, the core's input for the
    tree's own table (mimic joints as joints of their own; a floating base's pose in front), the tree's rates,
    the reference's x and root, gravity, q, qd)."""
    eng = robot.lagrangian
    q = rng.uniform(-1.5, 1.5, (N, eng.nq))
    if eng.floating:
        q[:, 3:7] /= np.linalg.norm(q[:, 3:7], axis=1, keepdims=True)
    qd = rng.uniform(-2.0, 2.0, (N, eng.nv))
    x, xd, root = eng.tree_state(q, qd)
    x_core = np.concatenate([q[:, :7], x[:, 6:]], axis=1) if eng.floating else x
    return eng.tree, x_core, xd, x, root, eng.gravity_vector, q, qd


def _terms(robot, tab, q, qd, g0, **kw):
    """composite.terms as the engine calls it (a URDF floating joint's origin as the placement)."""
    return composite.terms(tab, q, qd, g0, robot.lagrangian.model.floating_origin, **kw)


def assert_core_matches_reference(robot, rng, N=BLOCK + 3):
    """Every term on N states (more than one block, the last one partial) to 1e-12 of its family's size."""
    model, x_core, xd, x, root, g0, _, _ = _states(robot, N, rng)
    core = _terms(robot, composite.tables(model), x_core, xd, g0, derivatives=True, gravity_jacobian=True)
    ref = _reference(model, x, xd, g0, root)
    assert set(core) == set(ref)
    # rounding scales: of the inertial terms, their largest entry; of the gravity terms, the weight times the
    # reach (moments about the world origin: g can be exactly 0 while m |g| |c| is not)
    reach = np.linalg.norm(State(model, x, None, root).kin.c, axis=-1).max()
    scales = {INERTIAL: max(np.abs(ref[k]).max() for k in INERTIAL),
              GRAVITATIONAL: model.mass.sum() * np.linalg.norm(g0) * max(reach, 1.0)}
    for family, scale in scales.items():
        for k in family:
            np.testing.assert_allclose(core[k], ref[k], rtol=1e-12, atol=1e-13 * scale, err_msg=k)


def test_core_matches_reference(robot, rng):
    assert_core_matches_reference(robot, rng)


@pytest.mark.parametrize("name", ["solo12", "talos", "anymal"])
def test_core_matches_reference_floating(name, rng):
    """The chart's symmetric second derivatives among the six base coordinates (module docstring)."""
    robot = dynval.load(name)
    assert robot.lagrangian.floating
    assert_core_matches_reference(robot, rng)


@pytest.mark.slow
def test_zoo_core_matches_reference(zoo_robot, rng):
    """On 5 states, as the random trees: the zoo's trees are what it adds; the blocks of states (more than one,
    the last partial) are the catalogue's and the floating robots' above (tiago_dual, n = 101, took 56 s under
    load on BLOCK + 3 states, the numpy reference's share growing with each)."""
    assert_core_matches_reference(zoo_robot, rng, N=5)


@settings(max_examples=60, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                 HealthCheck.function_scoped_fixture])
@given(text=trees())
def test_core_matches_reference_on_random_trees(text, tmp_path_factory, rng):
    """Random trees of revolute, continuous, prismatic and fixed joints (the fuzzer's, tests/references.py)."""
    path = tmp_path_factory.mktemp("tree") / "fuzz.urdf"
    path.write_text(text)
    assert_core_matches_reference(dynval.load(str(path)), rng, N=5)


def test_configuration_terms_alone_equal_the_full_call(rng):
    """Without qd the core returns M, g, V (no T, R, P, Mdot), the same numbers as with qd."""
    robot = dynval.load("panda")
    model, x_core, xd, _, _, g0, _, _ = _states(robot, 7, rng)
    tab = composite.tables(model)
    alone = _terms(robot, tab, x_core, None, g0)
    full = _terms(robot, tab, x_core, xd, g0, derivatives=True)
    assert set(alone) == {"M", "g", "V"}
    assert set(full) == {"M", "g", "V", "T", "R", "P", "Mdot"}
    for k in alone:
        np.testing.assert_array_equal(alone[k], full[k])


def test_empty_batch_keeps_its_shapes():
    robot = dynval.load("ur5")
    tab = composite.tables(robot.lagrangian.tree)
    out = composite.terms(tab, np.zeros((0, 6)), np.zeros((0, 6)), robot.lagrangian.gravity_vector,
                          derivatives=True, gravity_jacobian=True)
    assert {k: v.shape for k, v in out.items()} == {
        "M": (0, 6, 6), "R": (0, 6, 6), "P": (0, 6, 6), "Mdot": (0, 6, 6), "dg": (0, 6, 6),
        "g": (0, 6), "V": (0,), "T": (0,)}


@pytest.mark.parametrize("name, floating", [("panda", False), ("baxter", False), ("gripper", True)])
def test_core_projects_mimic_joints(name, floating, rng, tmp_path):
    """With the mimic map (G, b) the core reads the independent coordinates, x = G q + b, and its terms are
    those of the whole tree at x projected, G^T X G and G^T g. The gripper's finger mimics with gain -1.5
    and offset 0.001, on a floating base (the base rows' pairs weighted by the gain)."""
    from dynval.engines.lagrange.mimic import project_matrix, project_vector

    if name == "gripper":
        (tmp_path / "gripper.urdf").write_text(GRIPPER)
        name = tmp_path / "gripper.urdf"
    robot = dynval.load(name, floating_base=True if floating else None)
    eng = robot.lagrangian
    assert eng.G is not None and eng.floating == floating
    model, x_core, xd, _, _, g0, q, qd = _states(robot, 9, rng)
    kw = dict(derivatives=True, gravity_jacobian=True)
    tree = _terms(robot, composite.tables(model), x_core, xd, g0, **kw)
    reduced = _terms(robot, eng.tables, q, qd, g0, **kw)
    for k in ("M", "R", "P", "Mdot", "dg"):
        expected = project_matrix(eng.G, tree[k])
        np.testing.assert_allclose(reduced[k], expected, rtol=1e-13, atol=1e-14 * np.abs(expected).max(), err_msg=k)
    np.testing.assert_allclose(reduced["g"], project_vector(eng.G, tree["g"]), rtol=1e-13, atol=1e-12)
    # the same energies; x = G q + b is rounded once in the core (a fused multiply-add), twice in numpy's
    np.testing.assert_allclose(reduced["V"], tree["V"], rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(reduced["T"], tree["T"], rtol=1e-14, atol=1e-15)


def test_compiled_sincos_is_libms_to_two_ulp(rng):
    """The core's own sin/cos (Cody-Waite reduction, fdlibm polynomials) against numpy's (libm) over joint
    angles and far beyond, within 2 ulp of 1; a batch holding an angle beyond SINCOS_LIMIT is computed with numpy's
    (the compiled core itself, composite.terms, as the engine's choice of execution)."""
    from dynval.engines.lagrange.sincos import SINCOS_LIMIT, cos_sin_array

    x = np.concatenate([rng.uniform(-7.0, 7.0, 20000), rng.uniform(-1e5, 1e5, 20000), [0.0, np.pi / 4, -np.pi]])
    c, s = np.empty_like(x), np.empty_like(x)
    cos_sin_array(x, c, s)
    np.testing.assert_allclose(c, np.cos(x), rtol=0, atol=2 * np.spacing(1.0))
    np.testing.assert_allclose(s, np.sin(x), rtol=0, atol=2 * np.spacing(1.0))
    pend = dynval.load("pendulum").lagrangian  # a continuous joint: any angle
    angles = rng.uniform(-7.0, 7.0, (2 * BLOCK + 3, 1))
    angles[BLOCK + 5] = SINCOS_LIMIT * 2.0**20 + 0.5  # in the second block; the compiled reduction would be wrong
    weight = pend.gravity([np.pi / 2])[0]  # g(q) = m g l sin q
    np.testing.assert_allclose(pend.gravity(angles)[:, 0], weight * np.sin(angles[:, 0]), rtol=1e-13, atol=1e-13)
    g = composite.terms(pend.tables, angles, None, pend.gravity_vector, mass_matrix=False)["g"]
    np.testing.assert_allclose(g[:, 0], weight * np.sin(angles[:, 0]), rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize("name", ["ur5", "panda", "talos"])
def test_results_do_not_depend_on_what_memory_held(name, monkeypatch, rng):
    """The core stores M's entries (a dense M is not zeroed first, np.empty) and every other output it writes:
    with np.empty handing out NaN-filled memory the terms are the same numbers. ur5 and panda (a mimic finger
    adding to its source's entries) are dense, talos (two legs, two arms) is not."""
    robot = dynval.load(name)
    eng = robot.lagrangian
    tab = eng.tables
    assert tab.dense == (name != "talos")
    assert len(set(tab.stores[:, 0])) == len(tab.stores)  # one store per entry, any addition after it
    assert set(tab.adds[:, 0]) <= set(tab.stores[:, 0]) and (len(tab.adds) > 0) == (name == "panda")
    _, _, _, _, _, g0, q, qd = _states(robot, BLOCK + 3, rng)
    kw = dict(derivatives=True, gravity_jacobian=True)
    expected = _terms(robot, tab, q, qd, g0, **kw)
    monkeypatch.setattr(np, "empty", lambda shape, *a, **k: np.full(shape, np.nan))
    got = _terms(robot, tab, q, qd, g0, **kw)
    for k, v in expected.items():
        assert np.isfinite(got[k]).all(), k
        np.testing.assert_array_equal(got[k], v, err_msg=k)


@pytest.mark.parametrize("layout", ["JOINT", "WORK"])
def test_layout_blocks_tile_the_row_without_overlap(layout):
    """Each layout's blocks (declared once, offsets derived) are named once and tile [0, width) exactly: no two
    blocks share a slot and none is left out; the slot constants the loops read are those offsets."""
    from dynval.engines.lagrange import composite_loops as cl

    table = getattr(cl, layout)
    names = [b[0] for b in table.blocks]
    assert len(set(names)) == len(names)
    owner = np.full(table.width, -1)
    for k, name in enumerate(names):
        s = table.slice(name)
        assert 0 <= s.start < s.stop <= table.width
        assert (owner[s] == -1).all(), (name, names[owner[s].max()])
        owner[s] = k
    assert (owner >= 0).all()
    assert cl._ND == cl.WORK.width and cl._MASS == cl.JOINT.slice("mass").start
    assert cl._POSE == 12 and cl._P == cl._R + 9  # R then p: the pose a loop copies at once (_stage)
    assert all(type(getattr(cl, c)) is np.int64 for c in ("_R", "_IC", "_TK", "_COM", "_ARMATURE"))


def test_joint_table_columns_by_name():
    """tables writes each of the model's columns into its named block of the joint table (an edit to sincos.py
    or spatial_tuples.py renewing the cache key: tests/test_compiled_cache.py, the source stamp)."""
    from dynval.engines.lagrange.tables import JOINT, pack

    model = dynval.load("panda").lagrangian.tree
    joint = composite.tables(model).joint
    assert joint.shape == (model.n, JOINT.width)
    np.testing.assert_array_equal(joint[:, JOINT.slice("com")], model.com)
    np.testing.assert_array_equal(joint[:, JOINT.slice("mass")][:, 0], model.mass)
    np.testing.assert_array_equal(joint[:, JOINT.slice("inertia")], model.inertia.reshape(model.n, 9))
    with pytest.raises(ValueError, match="layout blocks"):
        pack(JOINT, model.n, mass=model.mass)


@pytest.mark.parametrize("name", ["ur5", "talos"])
def test_out_receives_the_same_mass_matrix(name, rng):
    """out= (numpy's convention): M is written into the caller's array, which is the result, the same numbers
    as a fresh M; talos's M is not dense (pairs leave entries), so a NaN-filled out is zeroed where no pair
    writes."""
    robot = dynval.load(name)
    tab = robot.lagrangian.tables
    _, _, _, _, _, g0, q, _ = _states(robot, BLOCK + 3, rng)
    fresh = _terms(robot, tab, q, None, g0)["M"]
    buffer = np.full_like(fresh, np.nan)
    got = _terms(robot, tab, q, None, g0, out=buffer, gravity_terms=False)
    assert got["M"] is buffer and set(got) == {"M"}
    np.testing.assert_array_equal(buffer, fresh)


@pytest.mark.parametrize("bad, words", [(np.zeros((3, 6, 6), dtype=np.float32), "float64"),
                                        (np.zeros((3, 6, 6)).transpose(0, 2, 1), "C-ordered"),
                                        (np.zeros((2, 6, 6)), "shape"), ([[0.0]], "shape")])
def test_out_of_the_wrong_kind_is_refused_by_name(bad, words):
    from dynval.errors import InputError

    robot = dynval.load("ur5")
    with pytest.raises(InputError, match=f"out=.*{words}"):
        _terms(robot, robot.lagrangian.tables, np.zeros((3, 6)), None, robot.lagrangian.gravity_vector, out=bad)
