"""``derive``: the closed-form equations of motion of a robot, by the lecture's four steps.

Chapter 2 of the lecture notes (Perez-Cisneros, *Dynamics for Robotic Manipulators*,
2005), literally: forward kinematics of every centre of mass, the kinetic energy from
``v_c = d/dt p_c`` and ``[w]x = R^T dR/dt`` (Eq 2.1, 2.4), the potential energy
(Eq 2.5), the Lagrangian (Eq 2.6), Lagrange's equation with the damping as a
non-conservative force (Eq 2.3, 2.7, 2.8); then the matrix form, C from the
Christoffel symbols of M (Kelly, Santibanez & Loria 2005, ch. 3; Spong et al. 2006,
Eq 7.50). Joint rotations by Rodrigues' formula. The computation runs in the exact
ring of :mod:`dynval.engines.symbolic.ring` on a :mod:`dynval.engines.symbolic.tree`, built from a
catalogue robot's build with SymPy symbols for its parameters or from a URDF file's
numbers (:mod:`dynval.engines.symbolic.source`). Results are cached per catalogue name or URDF
content.
"""

from __future__ import annotations

import functools
import hashlib
from dataclasses import replace

import numpy as np
import sympy as sp

from ...constants import STANDARD_GRAVITY
from ...errors import DynvalError, ParameterError, UnsupportedModelError
from ...formats.urdf import load_model
from ...model import catalogue
from . import source
from .eom import EquationsOfMotion
from .exact import number, unit
from .ring import Ring, factor
from .tree import Tree, tree_from_model, tree_from_spec

#: largest number of joints :func:`derive` accepts (cost grows ~ exponentially beyond)
MAX_DOF = 4


def _axis_rotation(axis: sp.Matrix, c, s) -> sp.Matrix:
    """Rodrigues' formula ``I + s K + (1 - c) K^2`` with ``K = [axis]x``, c = cos q, s = sin q."""
    x, y, z = axis
    K = sp.Matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    return (sp.eye(3) + s * K + (1 - c) * K * K).applyfunc(sp.expand)


def _kinematics(tree: Tree, ring: Ring) -> tuple[list, list, list]:
    """(R, p, w): each body frame's world rotation and origin, and its angular velocity in body axes
    ([w]x = R^T dR/dt), in the ring."""
    n, q = ring.n, ring.q
    R, p = [], []
    for i in range(n):
        k = tree.parent[i]
        Rp, pp = (sp.eye(3), sp.zeros(3, 1)) if k < 0 else (R[k], p[k])
        X = tree.placement[i]
        R0 = ring.matrix(Rp * X[:3, :3])
        o = ring.matrix(pp + Rp * X[:3, 3])
        if ring.revolute[i]:
            R.append(ring.matrix(R0 * _axis_rotation(tree.axis[i], ring.c[i], ring.s[i])))
            p.append(o)
        else:
            R.append(R0)
            p.append(ring.matrix(o + R0 * tree.axis[i] * q[i]))
    w = []
    for i in range(n):
        S = ring.matrix(R[i].T * R[i].applyfunc(ring.ddt))
        w.append(sp.Matrix([S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]]) / 2)
    return R, p, w


def _lagrange(ring: Ring, L) -> list:
    """Step 4 without damping: d/dt dL/dqd_i - dL/dq_i, in the ring."""
    return [ring.reduce(ring.ddt(ring.reduce(sp.diff(L, x))) - ring.diff_q(L, i)) for i, x in enumerate(ring.qd)]


def regressor(name: str) -> tuple[sp.Matrix, tuple, Ring]:
    """(Y, pi, ring): catalogue robot ``name``'s regressor, tau - B qd - K q - armature qdd = Y pi, exactly.

    Its geometry keeps the catalogue's symbols; each body's inertial parameters are general symbols ``pi``
    (10 per body, :mod:`dynval.model.inertial`'s order, named like ``mz_2``), its energies written linear in them:
    T_k = 1/2 m |p'|^2 + p' . (R' h) + 1/2 w^T I_o w and V_k = -g^T (m p + R h) (h = m c, I_o about the
    body origin, w in body axes). Y (n, 10 n) holds d tau_i / d pi_j in the ring (cos q_i, sin q_i as the
    ring's c_i, s_i): polynomials in them, qd, qdd and g."""
    from ...model.inertial import NAMES

    tree, _, _ = _catalogue_tree(name)
    ring = Ring(tree.joint_types)
    R, p, w = _kinematics(tree, ring)
    pi = tuple(sp.Symbol(f"{x}_{k + 1}") for k in range(ring.n) for x in NAMES)
    T = V = sp.S.Zero
    for k in range(ring.n):
        m, hx, hy, hz, xx, xy, yy, xz, yz, zz = pi[10 * k:10 * k + 10]
        h = sp.Matrix([hx, hy, hz])
        I_o = sp.Matrix([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
        pdot = p[k].applyfunc(ring.ddt)
        Rh = ring.matrix(R[k] * h)
        T += m * (pdot.T * pdot)[0, 0] / 2 + (pdot.T * Rh.applyfunc(ring.ddt))[0, 0] + (w[k].T * I_o * w[k])[0, 0] / 2
        V -= (tree.gravity.T * (m * p[k] + Rh))[0, 0]
    tau = _lagrange(ring, ring.reduce(T - V))
    Y = sp.Matrix(ring.n, len(pi), lambda i, j: sp.diff(tau[i], pi[j]))
    return Y, pi, ring


def _derive_tree(tree: Tree) -> dict:
    """The four steps on a tree, in the exact ring; returns the terms (trig form)."""
    ring = Ring(tree.joint_types)
    n, q, qd, qdd = ring.n, ring.q, ring.qd, ring.qdd
    # forward kinematics: world pose (R_i, p_i) of each body frame; [w]x = R^T dR/dt (body frame)
    R, p, w = _kinematics(tree, ring)
    # step 1: kinetic energy, v_c = d/dt p_c
    T = sp.S.Zero
    V_gravity = sp.S.Zero
    for part in tree.parts:
        i = part.body
        c = ring.matrix(p[i] + R[i] * part.com)
        v = c.applyfunc(ring.ddt)
        T += part.mass * (v.T * v)[0, 0] / 2 + (w[i].T * part.inertia * w[i])[0, 0] / 2
        V_gravity -= part.mass * (tree.gravity.T * c)[0, 0]
    T += sum((a * x**2 / 2 for a, x in zip(tree.armature, qd)), sp.S.Zero)
    T = ring.reduce(T)
    # step 2: potential energy
    V_gravity = ring.reduce(V_gravity)
    V_spring = sum((k * x**2 / 2 for k, x in zip(tree.stiffness, q)), sp.S.Zero)
    V = V_gravity + V_spring
    # step 3: the Lagrangian
    L = ring.reduce(T - V)
    # step 4: Lagrange's equation d/dt dL/dqd - dL/dq = tau + Q, damping Q = -B qd
    dL_dqd = [ring.reduce(sp.diff(L, x)) for x in qd]
    ddt = [ring.ddt(e) for e in dL_dqd]
    dL_dq = [ring.diff_q(L, i) for i in range(n)]
    Q = [-b * x for b, x in zip(tree.damping, qd)]
    tau = [ring.reduce(ddt[i] - dL_dq[i] - Q[i]) for i in range(n)]
    # matrix form: M from tau, g and K q from the energies, C from Christoffel symbols of M
    M = sp.Matrix(n, n, lambda a, b: ring.reduce(sp.diff(tau[a], qdd[b])))
    dM = [M.applyfunc(lambda e, i=i: ring.diff_q(e, i)) for i in range(n)]
    C = sp.Matrix(n, n, lambda k, j: ring.reduce(
        sum(((dM[i][k, j] + dM[j][k, i] - dM[k][i, j]) * qd[i] / 2 for i in range(n)), sp.S.Zero)))
    g = [ring.diff_q(V_gravity, i) for i in range(n)]
    Mdot = M.applyfunc(ring.ddt)
    vel, acc = qd, qd + qdd
    col = lambda xs, rates=(): sp.Matrix([ring.to_trig(x, rates) for x in xs])  # noqa: E731
    return dict(
        q=q, qd=qd, qdd=qdd, tau_symbols=tuple(sp.Symbol(f"tau{i + 1}") for i in range(n)),
        T=ring.to_trig(T, vel), V_gravity=ring.to_trig(V_gravity), V_spring=factor(V_spring),
        V=ring.to_trig(V_gravity) + factor(V_spring), L=ring.to_trig(L, vel),
        dL_dqd=col(dL_dqd, vel), ddt_dL_dqd=col(ddt, acc), dL_dq=col(dL_dq, vel), Q=sp.Matrix(Q),
        tau=col(tau, acc), M=ring.trig_matrix(M), C=ring.trig_matrix(C, vel), Mdot=ring.trig_matrix(Mdot, vel),
        g=col(g), K_q=sp.Matrix([sp.diff(V_spring, x) for x in q]), B_qd=sp.Matrix([-x for x in Q]),
        input_gain=sp.Matrix(tree.input_gain),
    )


def _too_large(name: str, n: int) -> UnsupportedModelError:
    return UnsupportedModelError(f"{name}: too large for symbolic derivation ({n} DOF > {MAX_DOF})")


def _catalogue_tree(name: str) -> tuple:
    """(tree, parameter symbols, definition) of catalogue robot ``name`` with its parameters as symbols."""
    d = catalogue.get(name)
    params = {par.name: sp.Symbol(par.name) for par in d.parameters}
    spec = d.build(params)
    n = sum(j.type != "fixed" for j in spec.joints)
    if n > MAX_DOF:
        raise _too_large(name, n)
    clash = [k for k in params if k.rstrip("0123456789") in ("q", "qd", "qdd", "tau", "u") and k[-1:].isdigit()]
    if clash:
        raise ParameterError(f"{name}: parameter name(s) {', '.join(clash)} clash with the symbols "
                             "q_i, qd_i, qdd_i, tau_i, u_i")
    g = params.get("g", number(STANDARD_GRAVITY))  # 981/100
    return tree_from_spec(spec, d.springs(params), d.input_gains(params), sp.Matrix([0, 0, -g])), params, d


def inertial_parameters(name: str) -> tuple[sp.Matrix, dict]:
    """(pi, values): catalogue robot ``name``'s inertial parameters (10 n,) as expressions in its parameter
    symbols, body by body in joint order, each (m, m c, I about the body origin) in
    :mod:`dynval.model.inertial`'s order (fixed links merged), and the parameters' default values.

    >>> pi, values = inertial_parameters("pendulum")
    >>> list(pi[:4]), values["m"]
    ([m, 0, 0, -l*m], 1.0)
    """
    tree, params, d = _catalogue_tree(name)
    pi = []
    for k in range(len(tree.joint_names)):
        m, h, Io = sp.S.Zero, sp.zeros(3, 1), sp.zeros(3, 3)
        for part in (p for p in tree.parts if p.body == k):
            c = part.com
            m += part.mass
            h += part.mass * c
            Io += part.inertia + part.mass * ((c.T * c)[0, 0] * sp.eye(3) - c * c.T)
        pi += [m, *h, Io[0, 0], Io[0, 1], Io[1, 1], Io[0, 2], Io[1, 2], Io[2, 2]]
    return sp.Matrix([sp.expand(x) for x in pi]), {par.name: float(par.default) for par in d.parameters}


@functools.cache
def _derive_catalogue(name: str) -> EquationsOfMotion:
    """The symbolic model of catalogue robot ``name``; parameter values do not enter."""
    tree, params, d = _catalogue_tree(name)
    return EquationsOfMotion(
        name=name, joint_names=tree.joint_names, joint_types=tree.joint_types, params=params,
        values={par.name: float(par.default) for par in d.parameters}, summary=d.summary, source=d.source,
        units={par.name: par.unit for par in d.parameters}, **_derive_tree(tree))


@functools.lru_cache(maxsize=32)
def _derive_urdf(path: str, digest: str, name: str, stiffness: tuple, gravity: tuple) -> EquationsOfMotion:
    """The symbolic model of a URDF file (``digest`` of its bytes keys the cache)."""
    model = load_model(path)
    if model.n > MAX_DOF:
        raise _too_large(name, model.n)
    gvec = np.asarray(gravity, dtype=float)
    magnitude = float(np.linalg.norm(gvec))
    params, values = {}, {}
    if magnitude > 0:
        params["g"] = sp.Symbol("g")
        values["g"] = magnitude
        gravity_m = params["g"] * unit(gvec / magnitude)
    else:
        gravity_m = sp.zeros(3, 1)
    tree = tree_from_model(model, stiffness, gravity_m)
    return EquationsOfMotion(
        name=name, joint_names=tree.joint_names, joint_types=tree.joint_types, params=params, values=values,
        summary=f"URDF model {model.name!r}", source=path, units={"g": "m/s^2"} if params else {},
        **_derive_tree(tree))


def _derive_source(src: source.URDFSource) -> EquationsOfMotion:
    """The symbolic model of a URDF file with its springs and gravity."""
    if src.model.n > MAX_DOF:  # refuse before hashing or deriving anything
        raise _too_large(src.name, src.model.n)
    digest = hashlib.sha256(src.path.read_bytes()).hexdigest()
    return _derive_urdf(str(src.path), digest, src.name, src.stiffness, src.gravity)


def derive(name_or_robot, **params) -> EquationsOfMotion:
    """Derive the closed-form equations of motion, step by step (lecture ch. 2).

    Parameters
    ----------
    name_or_robot : str, path or dynval.Robot
        A catalogue name (its parameters become SymPy symbols), a URDF path or
        example-robot-data name (numbers become exact rationals, gravity the symbol ``g``;
        standard gravity, no springs, as :func:`dynval.load` reads them), or a loaded robot
        (a catalogue robot keeps its parameter values in ``eom.values``). A robot is
        anything with the attributes of :class:`dynval.Robot` (``model``, ``urdf_path``,
        ``name``, ``params``, ``joint_names``, ``stiffness``, ``gravity``).
    **params : float
        Catalogue parameter values (SI units) for ``eom.values``; the equations stay
        symbolic (use :meth:`EquationsOfMotion.substitute` for numbers in them).

    Returns
    -------
    EquationsOfMotion
        Cached: deriving the same catalogue robot again costs nothing.

    Raises
    ------
    dynval.errors.UnsupportedModelError
        More than :data:`MAX_DOF` joints ("too large for symbolic derivation").
    dynval.errors.DynvalError
        An unknown name, bad parameters, an unreadable URDF.

    Examples
    --------
    >>> eom = derive("pendulum", l=0.8)
    >>> eom.M, eom.g.T, eom.values["l"]
    (Matrix([[l**2*m]]), Matrix([[g*l*m*sin(q1)]]), 0.8)
    """
    defs = catalogue.definitions()
    if source.is_robot(name_or_robot):
        robot = name_or_robot
        if getattr(robot, "floating_base", False):
            raise UnsupportedModelError(f"{robot.name}: symbolic derivation handles fixed bases only "
                                        "(load it with floating_base=False)")
        if params:
            raise ParameterError("derive(robot) takes no parameters: pass them to dynval.load")
        d = defs.get(robot.name)
        if d is not None and robot.params and set(robot.params) == {p.name for p in d.parameters}:
            eom = replace(_derive_catalogue(robot.name), values=dict(robot.params))
        else:
            eom = _derive_source(source.from_robot(robot))
        if tuple(eom.joint_names) != tuple(robot.joint_names):
            raise DynvalError(f"{robot.name}: symbolic joint order {eom.joint_names} differs from the "
                              f"robot's {robot.joint_names}")
        return eom
    name = str(name_or_robot)
    if name in defs:
        return replace(_derive_catalogue(name), values=defs[name].resolve(params))
    return _derive_source(source.from_name(name_or_robot, params))


def cache_info() -> dict:
    """Hits and misses of the derivation caches, ``{"catalogue": ..., "urdf": ...}``
    (:func:`functools.lru_cache` ``CacheInfo`` each; catalogue derivations are keyed by name,
    URDF derivations by path, content digest, name, springs and gravity)."""
    return {"catalogue": _derive_catalogue.cache_info(), "urdf": _derive_urdf.cache_info()}


def cache_clear() -> None:
    """Forget every cached derivation (to time a fresh one, as ``benchmarks/bench_symbolic.py`` does)."""
    _derive_catalogue.cache_clear()
    _derive_urdf.cache_clear()
