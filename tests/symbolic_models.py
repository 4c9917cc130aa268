"""Independent symbolic derivations of the paper's two systems, for checking the numeric kernel.

Nothing here imports or copies ``prismatic_arm.dynamics``: the equations are re-derived from the
paper's description with ``sympy.physics.mechanics`` and turned into numeric callables once per
test session (``functools.lru_cache``).

* :func:`arm_model` — the Fig. 2 R–R–P arm by Kane's method (paper eqs. 14–27), for the
  ``"chain"`` reading (A moves with link 1) or the ``"paper"`` reading (eq. 14 literal, links 2
  and 3 placed from O). Generalized speeds u1..u3 = dq1..dq3; two auxiliary speeds bring the
  non-contributing joint reactions of the slider into evidence:

  - u4 along j2, added to the slider's velocity only (paper eqs. 23–24). Its auxiliary equation
    gives N, the force of link 2 on the slider along j2.
  - u5, an angular speed of the slider relative to link 2 (not in the paper; it exposes the
    constraint couple ``Mc`` that link 2 applies to the slider about C3). Because the normal
    force acts at P and not at C3, ``Mc = (p - q3) N``, so ``p = q3 + Mc / N`` — eq. 20 obtained
    without assuming it.

  Loads: gravity ``-m_i g y`` on every body; ``M_c01 - M_c12`` on link 1 and ``M_c12`` on link 2
  (``M_c12`` acts on link 2 from link 1, its reaction on link 1); ``(F_c23 + F) i2 + N j2`` on the
  slider at C3 and the opposite force on the point of link 2 that coincides with C3; ``Mc`` on the
  slider and ``-Mc`` on link 2. ``F`` is a free symbol standing for the friction force along i2.

  With u4 = u5 = 0 Kane's equations read ``M(q) a = forcing(q, v, efforts, F)``; N and Mc are
  linear in the accelerations ``a`` and are returned as functions of (q, v, a).

* :func:`bearing_model` — the same arm with the slider held in a bearing of length ``ell`` centred
  on C3 (friction model ``"bearing"``). The prismatic joint's two constraints (no motion across
  link 2, no rotation relative to it) are represented by two contact forces along j2 at the
  bearing's ends, points E1 and E2 of the slider at ``q3 -+ ell/2`` along i2 from C3. Two auxiliary
  speeds w1, w2 are the velocities along j2 of E1 and E2 relative to link 2 (so the slider's
  centre moves by ``(w1 + w2)/2`` along j2 and it turns by ``(w2 - w1)/ell`` relative to link 2).
  Loads: as in :func:`arm_model` except the slider's joint reaction, which is now
  ``N1 j2 + F1 i2`` at E1 and ``N2 j2 + F2 i2`` at E2 (and the opposite forces on the points of
  link 2 under them), ``F_c23 i2`` at C3 (opposite at link 2's point under C3). F1, F2 are free
  symbols standing for the friction at each contact. Kane's auxiliary equations of w1 and w2 give
  N1 and N2 directly, linear in the accelerations: ``N_i = K_i(q, v) . a + n_i(q, v)``.
  Nothing of ``arm_model``'s joint reaction (no N, no Mc) is reused; tests compare the two. The
  two links (frames, points, bodies, their gravity and motor loads) are set up once for both
  models, by ``_links``; the slider, its joint and the auxiliary speeds are each model's own.

* :func:`rp_chain_model` — the Fig. 1 R–P chain by Lagrange's equations with the coordinates
  (r, theta, phi) and the holonomic constraint ``theta - phi = 0`` (paper eqs. 4–5), with its
  multiplier lambda. Sympy's ``LagrangesMethod`` writes the equations as
  ``d/dt dL/dqdot - dL/dq - Q - lam_coeffs^T lam = 0`` with ``lam_coeffs = -d(coneq)/dqdot``;
  with ``coneq = theta - phi`` the theta equation is
  ``(I_C2 + m2 r^2) theta'' + 2 m2 r r' theta' + m2 g r cos(theta) = -lambda``:
  **the moment about O that the rod exerts on the slider is ``-lambda``** (and ``+lambda`` acts on
  the rod). That moment is ``p N`` (N at P, friction along the rod passes through O), and the
  slider's moment balance about its centre (eq. 12) gives ``p N = r N + I_C2 theta''``.
  :func:`rp_chain_model` returns ``constraint_moment = -lambda`` under that convention; a test
  re-checks the sign against the slider's angular-momentum balance.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache
from typing import NamedTuple

import numpy as np
import sympy as sp
from sympy.physics.mechanics import (
    KanesMethod,
    LagrangesMethod,
    Lagrangian,
    Point,
    ReferenceFrame,
    RigidBody,
    dynamicsymbols,
    inertia,
)

# Order of the parameter vector taken by every arm callable.
ARM_PARAM_NAMES = ("L1", "L2", "m1", "m2", "m3", "I_C1", "I_C2", "I_C3", "g")
# Order of the parameter vector taken by every bearing-model callable: the arm's and the bearing's
# length ell (m).
BEARING_PARAM_NAMES = ARM_PARAM_NAMES + ("ell",)
# Order of the parameter vector taken by every R-P chain callable.
RP_PARAM_NAMES = ("L", "m1", "m2", "I_C1", "I_C2", "g")


def arm_param_vector(params) -> np.ndarray:  # noqa: ANN001 - an ArmParams
    """The ARM_PARAM_NAMES values of an ``ArmParams``-like object."""
    return np.array([float(getattr(params, n)) for n in ARM_PARAM_NAMES])


def bearing_param_vector(params, ell: float | None = None) -> np.ndarray:  # noqa: ANN001
    """The BEARING_PARAM_NAMES values of an ``ArmParams``: its arm vector and ``bearing_length``
    (or ``ell`` where given)."""
    ell = float(params.bearing_length) if ell is None else float(ell)
    return np.append(arm_param_vector(params), ell)


def rp_param_vector(params) -> np.ndarray:  # noqa: ANN001 - an RPChainParams
    """The RP_PARAM_NAMES values of an ``RPChainParams``-like object."""
    return np.array([float(getattr(params, n)) for n in RP_PARAM_NAMES])


class ArmModel(NamedTuple):
    """Numeric callables of the Kane model; P is the ARM_PARAM_NAMES vector, q, v, a, e are (3,)."""

    kinematics: str
    mass_matrix: Callable[..., np.ndarray]  # (P, q) -> (3, 3)
    forcing: Callable[..., np.ndarray]  # (P, q, v, e, F) -> (3,): M a = forcing
    normal_force: Callable[..., float]  # (P, q, v, a) -> N (auxiliary equation of u4)
    constraint_couple: Callable[..., float]  # (P, q, v, a) -> Mc (auxiliary equation of u5)
    kinetic_energy: Callable[..., float]  # (P, q, v) -> T, sum of the bodies' kinetic energies
    potential_energy: Callable[..., float]  # (P, q) -> V = sum m g y_C
    symbolic: dict  # the sympy expressions, for inspection


def _lambdify(args, expr):  # type: ignore[no-untyped-def]
    return sp.lambdify(args, expr, modules=["numpy", "math"], cse=True)


class _Links(NamedTuple):
    """The two links of the Fig. 2 arm, shared by both of its models: symbols, frames, points,
    bodies, the links' gravity and motor loads, and the plain symbols for lambdify. The slider,
    its joint's reaction and the auxiliary speeds are each model's own."""

    P: tuple  # L1, L2, m1, m2, m3, I_C1, I_C2, I_C3, g
    efforts: tuple  # M_c01, M_c12, F_c23
    q: tuple  # q1, q2, q3 (dynamicsymbols)
    u: tuple  # u1, u2, u3
    Nf: ReferenceFrame
    B: ReferenceFrame
    O: Point
    Ap: Point  # joint A (chain) or O (paper reading)
    vA: object  # its velocity in Nf
    C1: Point
    C2: Point
    bodies: list  # link 1 and link 2
    loads: list  # their gravity and the two motor torques
    kd: list
    plain: tuple  # qs, vs, as_: plain symbols for q, v and the accelerations


def _links(kinematics: str) -> _Links:
    if kinematics not in ("chain", "paper"):
        raise ValueError(kinematics)
    P = sp.symbols("L1 L2 m1 m2 m3 I_C1 I_C2 I_C3 g", real=True)
    L1, L2, m1, m2, _m3, IC1, IC2, _IC3, g = P
    M01, M12, F23 = sp.symbols("M_c01 M_c12 F_c23", real=True)
    q1, q2, q3 = dynamicsymbols("q1 q2 q3")
    u1, u2, u3 = dynamicsymbols("u1 u2 u3")
    t = dynamicsymbols._t

    Nf = ReferenceFrame("Nf")  # ground: x right, y up
    A = Nf.orientnew("A", "Axis", [q1, Nf.z])  # link 1, absolute angle q1
    B = Nf.orientnew("B", "Axis", [q2, Nf.z])  # link 2, absolute angle q2 (not relative!)
    A.set_ang_vel(Nf, u1 * Nf.z)
    B.set_ang_vel(Nf, u2 * Nf.z)

    O = Point("O")
    O.set_vel(Nf, 0)
    C1 = O.locatenew("C1", L1 / 2 * A.x)
    C1.set_vel(Nf, u1 * L1 / 2 * A.y)
    if kinematics == "chain":
        # r_C2 = L1 i1 + L2/2 i2, r_C3 = L1 i1 + q3 i2
        Ap = O.locatenew("A", L1 * A.x)
        vA = u1 * L1 * A.y
    else:
        # eq. 14 literal: r_C2 = L2/2 i2, r_C3 = q3 i2 (from O)
        Ap = O
        vA = 0 * Nf.x
    Ap.set_vel(Nf, vA)
    C2 = Ap.locatenew("C2", L2 / 2 * B.x)
    C2.set_vel(Nf, vA + u2 * L2 / 2 * B.y)

    link1 = RigidBody("link1", C1, A, m1, (inertia(A, 0, 0, IC1), C1))
    link2 = RigidBody("link2", C2, B, m2, (inertia(B, 0, 0, IC2), C2))
    loads = [
        (C1, -m1 * g * Nf.y),
        (C2, -m2 * g * Nf.y),
        (A, (M01 - M12) * Nf.z),
        (B, M12 * Nf.z),
    ]
    kd = [q1.diff(t) - u1, q2.diff(t) - u2, q3.diff(t) - u3]
    qs = sp.symbols("qs1:4", real=True)
    vs = sp.symbols("vs1:4", real=True)
    as_ = sp.symbols("as1:4", real=True)
    return _Links(
        P, (M01, M12, F23), (q1, q2, q3), (u1, u2, u3), Nf, B, O, Ap, vA, C1, C2,
        [link1, link2], loads, kd, (qs, vs, as_),
    )  # fmt: skip


def _plain(links: _Links, auxiliary: tuple):  # type: ignore[no-untyped-def]
    """expr -> expr in plain symbols: accelerations, speeds, coordinates; auxiliary speeds 0."""
    qs, vs, as_ = links.plain
    t = dynamicsymbols._t
    sub_d = {u.diff(t): a for u, a in zip(links.u, as_, strict=True)}
    sub_d.update({w.diff(t): 0 for w in auxiliary})
    sub_f = {u: v for u, v in zip(links.u, vs, strict=True)}
    sub_f.update({q: x for q, x in zip(links.q, qs, strict=True)})
    sub_f.update({w: 0 for w in auxiliary})

    def plain(expr):  # type: ignore[no-untyped-def]
        # Derivatives first (they contain the functions), then functions.
        return expr.subs(sub_d).subs(sub_f)

    return plain


@lru_cache(maxsize=8)
def arm_model(kinematics: str) -> ArmModel:
    """Kane's equations of the Fig. 2 arm under ``kinematics`` ("chain" or "paper")."""
    links = _links(kinematics)
    Nf, B, O, Ap, vA, C1, C2 = links.Nf, links.B, links.O, links.Ap, links.vA, links.C1, links.C2
    L1, L2, m1, m2, m3, IC1, IC2, IC3, g = links.P
    M01, M12, F23 = links.efforts
    Ff, Nn, Mc = sp.symbols("F N M_c", real=True)
    q3 = links.q[2]
    u1, u2, u3 = links.u
    u4, u5 = dynamicsymbols("u4 u5")

    C = B.orientnew("C", "Axis", [0, B.z])  # slider frame, aligned with link 2
    C.set_ang_vel(Nf, (u2 + u5) * Nf.z)  # u5: auxiliary rotation of the slider on link 2
    # The slider's centre (C3) and the point of link 2 that coincides with it (P2).
    C3 = Ap.locatenew("C3", q3 * B.x)
    C3.set_vel(Nf, vA + u2 * q3 * B.y + u3 * B.x + u4 * B.y)  # eq. 24 with u4 along j2
    P2 = Ap.locatenew("P2", q3 * B.x)
    P2.set_vel(Nf, vA + u2 * q3 * B.y)

    slider = RigidBody("slider", C3, C, m3, (inertia(C, 0, 0, IC3), C3))
    bodies = [*links.bodies, slider]

    along = (F23 + Ff) * B.x + Nn * B.y  # link 2 -> slider, at C3 (N's offset is in Mc)
    loads = [
        *links.loads,
        (C3, -m3 * g * Nf.y),
        (C3, along),
        (P2, -along),
        (C, Mc * Nf.z),
        (B, -Mc * Nf.z),
    ]
    kane = KanesMethod(
        Nf, q_ind=list(links.q), u_ind=list(links.u), kd_eqs=links.kd, u_auxiliary=[u4, u5]
    )
    kane.kanes_equations(bodies, loads)
    MM = kane.mass_matrix
    forcing = kane.forcing
    aux = kane.auxiliary_eqs  # (u4 equation, u5 equation) = 0

    qs, vs, as_ = links.plain
    plain = _plain(links, (u4, u5))

    MMp = sp.simplify(plain(MM))
    Fp = sp.expand(plain(forcing))
    auxp = [sp.expand(plain(e)) for e in aux]
    for e in (MMp, Fp):
        assert not e.atoms(sp.Derivative), "leftover derivatives"
    assert all(Nn not in e.free_symbols for e in list(Fp) + list(MMp)), "N in the motion eqs"
    assert all(Mc not in e.free_symbols for e in list(Fp) + list(MMp)), "Mc in the motion eqs"
    N_expr = sp.solve(auxp[0], Nn)
    Mc_expr = sp.solve(auxp[1], Mc)
    assert len(N_expr) == 1 and len(Mc_expr) == 1
    N_expr = sp.simplify(N_expr[0])
    Mc_expr = sp.simplify(Mc_expr[0])

    # Energies with the auxiliary speeds at zero.
    T_expr = sum(b.kinetic_energy(Nf) for b in bodies)
    T_expr = sp.simplify(plain(T_expr))
    V_expr = sum(m * g * pt.pos_from(O).dot(Nf.y) for m, pt in ((m1, C1), (m2, C2), (m3, C3)))
    V_expr = sp.simplify(plain(V_expr))

    Ps = (L1, L2, m1, m2, m3, IC1, IC2, IC3, g)
    f_M = _lambdify([Ps, qs], MMp)
    f_F = _lambdify([Ps, qs, vs, (M01, M12, F23), Ff], Fp)
    f_N = _lambdify([Ps, qs, vs, as_], N_expr)
    f_Mc = _lambdify([Ps, qs, vs, as_], Mc_expr)
    f_T = _lambdify([Ps, qs, vs], T_expr)
    f_V = _lambdify([Ps, qs], V_expr)

    def mass_matrix(P, q):  # type: ignore[no-untyped-def]
        return np.array(f_M(tuple(P), tuple(q)), dtype=float)

    def forcing_fn(P, q, v, e=(0.0, 0.0, 0.0), F=0.0):  # type: ignore[no-untyped-def]
        return np.array(f_F(tuple(P), tuple(q), tuple(v), tuple(e), float(F)), dtype=float).reshape(
            3
        )

    def normal_force(P, q, v, a):  # type: ignore[no-untyped-def]
        return float(f_N(tuple(P), tuple(q), tuple(v), tuple(a)))

    def constraint_couple(P, q, v, a):  # type: ignore[no-untyped-def]
        return float(f_Mc(tuple(P), tuple(q), tuple(v), tuple(a)))

    def kinetic_energy(P, q, v):  # type: ignore[no-untyped-def]
        return float(f_T(tuple(P), tuple(q), tuple(v)))

    def potential_energy(P, q):  # type: ignore[no-untyped-def]
        return float(f_V(tuple(P), tuple(q)))

    symbolic = {
        "M": MMp,
        "forcing": Fp,
        "N": N_expr,
        "Mc": Mc_expr,
        "T": T_expr,
        "V": V_expr,
        "params": Ps,
        "q": qs,
        "v": vs,
        "a": as_,
    }
    return ArmModel(
        kinematics,
        mass_matrix,
        forcing_fn,
        normal_force,
        constraint_couple,
        kinetic_energy,
        potential_energy,
        symbolic,
    )


class BearingModel(NamedTuple):
    """Numeric callables of the bearing model; P is the BEARING_PARAM_NAMES vector (with ell)."""

    kinematics: str
    mass_matrix: Callable[..., np.ndarray]  # (P, q) -> (3, 3)
    forcing: Callable[..., np.ndarray]  # (P, q, v, e, F1, F2) -> (3,): M a = forcing
    contact_gain: Callable[..., np.ndarray]  # (P, q, v) -> K (2, 3): (N1, N2) = K a + n
    contact_bias: Callable[..., np.ndarray]  # (P, q, v) -> n (2,)
    contact_forces: Callable[..., np.ndarray]  # (P, q, v, a) -> (N1, N2)
    symbolic: dict


@lru_cache(maxsize=8)
def bearing_model(kinematics: str) -> BearingModel:
    """Kane's equations of the Fig. 2 arm with its slider in a two-contact bearing of length ell."""
    links = _links(kinematics)
    Nf, B, Ap, vA = links.Nf, links.B, links.Ap, links.vA
    L1, L2, m1, m2, m3, IC1, IC2, IC3, g = links.P
    ell = sp.Symbol("ell", positive=True)
    M01, M12, F23 = links.efforts
    N1, N2, F1, F2 = sp.symbols("N1 N2 F1 F2", real=True)
    q3 = links.q[2]
    u1, u2, u3 = links.u
    w1, w2 = dynamicsymbols("w1 w2")

    C = B.orientnew("C", "Axis", [0, B.z])  # the slider, aligned with link 2
    # The bearing ends move across link 2 by w1 and w2: the slider turns by (w2 - w1)/ell on it.
    C.set_ang_vel(Nf, (u2 + (w2 - w1) / ell) * Nf.z)
    C3 = Ap.locatenew("C3", q3 * B.x)
    C3.set_vel(Nf, vA + u2 * q3 * B.y + u3 * B.x + (w1 + w2) / 2 * B.y)
    # Bearing ends: points of the slider (velocities from its rigid motion about C3) ...
    E1 = C3.locatenew("E1", -ell / 2 * C.x)
    E2 = C3.locatenew("E2", ell / 2 * C.x)
    E1.v2pt_theory(C3, Nf, C)
    E2.v2pt_theory(C3, Nf, C)
    # ... and the material points of link 2 under them and under C3.
    L2E1 = Ap.locatenew("L2E1", (q3 - ell / 2) * B.x)
    L2E1.set_vel(Nf, vA + u2 * (q3 - ell / 2) * B.y)
    L2E2 = Ap.locatenew("L2E2", (q3 + ell / 2) * B.x)
    L2E2.set_vel(Nf, vA + u2 * (q3 + ell / 2) * B.y)
    L2C3 = Ap.locatenew("L2C3", q3 * B.x)
    L2C3.set_vel(Nf, vA + u2 * q3 * B.y)
    # The auxiliary speeds are what their names say: E_i's velocity across link 2.
    for E, L2E, w in ((E1, L2E1, w1), (E2, L2E2, w2)):
        rel = (E.vel(Nf) - L2E.vel(Nf)).express(B)
        assert sp.simplify(rel.dot(B.y) - w) == 0 and sp.simplify(rel.dot(B.x) - u3) == 0

    slider = RigidBody("slider", C3, C, m3, (inertia(C, 0, 0, IC3), C3))
    bodies = [*links.bodies, slider]

    c1 = N1 * B.y + F1 * B.x  # link 2 -> slider at bearing end 1
    c2 = N2 * B.y + F2 * B.x  # link 2 -> slider at bearing end 2
    loads = [
        *links.loads,
        (C3, -m3 * g * Nf.y),
        (C3, F23 * B.x),
        (L2C3, -F23 * B.x),
        (E1, c1),
        (L2E1, -c1),
        (E2, c2),
        (L2E2, -c2),
    ]
    kane = KanesMethod(
        Nf, q_ind=list(links.q), u_ind=list(links.u), kd_eqs=links.kd, u_auxiliary=[w1, w2]
    )
    kane.kanes_equations(bodies, loads)

    qs, vs, as_ = links.plain
    plain = _plain(links, (w1, w2))

    MMp = sp.simplify(plain(kane.mass_matrix))
    Fp = sp.expand(plain(kane.forcing))
    auxp = [sp.expand(plain(e)) for e in kane.auxiliary_eqs]
    for e in list(MMp) + list(Fp) + auxp:
        assert not e.atoms(sp.Derivative), "leftover derivatives"
    assert all(not ({N1, N2} & e.free_symbols) for e in list(Fp) + list(MMp)), "N_i in the EoM"
    assert all(ell not in e.free_symbols for e in list(Fp) + list(MMp)), "ell in the EoM"
    sol = sp.solve(auxp, [N1, N2], dict=True)
    assert len(sol) == 1
    N_expr = [sp.expand(sol[0][N1]), sp.expand(sol[0][N2])]
    assert all(not ({F1, F2, F23, M01, M12} & e.free_symbols) for e in N_expr)
    K_expr = sp.Matrix([[sp.diff(e, a) for a in as_] for e in N_expr])
    n_expr = sp.Matrix([e.subs({a: 0 for a in as_}) for e in N_expr])
    assert sp.expand(K_expr * sp.Matrix(as_) + n_expr - sp.Matrix(N_expr)) == sp.zeros(2, 1)

    Ps = (L1, L2, m1, m2, m3, IC1, IC2, IC3, g, ell)
    f_M = _lambdify([Ps, qs], MMp)
    f_F = _lambdify([Ps, qs, vs, (M01, M12, F23), F1, F2], Fp)
    f_K = _lambdify([Ps, qs, vs], K_expr)
    f_n = _lambdify([Ps, qs, vs], n_expr)
    f_N = _lambdify([Ps, qs, vs, as_], sp.Matrix(N_expr))

    def mass_matrix(P, q):  # type: ignore[no-untyped-def]
        return np.array(f_M(tuple(P), tuple(q)), dtype=float)

    def forcing_fn(P, q, v, e=(0.0, 0.0, 0.0), F1=0.0, F2=0.0):  # type: ignore[no-untyped-def]
        out = f_F(tuple(P), tuple(q), tuple(v), tuple(e), float(F1), float(F2))
        return np.array(out, dtype=float).reshape(3)

    def contact_gain(P, q, v):  # type: ignore[no-untyped-def]
        return np.array(f_K(tuple(P), tuple(q), tuple(v)), dtype=float).reshape(2, 3)

    def contact_bias(P, q, v):  # type: ignore[no-untyped-def]
        return np.array(f_n(tuple(P), tuple(q), tuple(v)), dtype=float).reshape(2)

    def contact_forces(P, q, v, a):  # type: ignore[no-untyped-def]
        return np.array(f_N(tuple(P), tuple(q), tuple(v), tuple(a)), dtype=float).reshape(2)

    symbolic = {
        "M": MMp,
        "forcing": Fp,
        "N1": N_expr[0],
        "N2": N_expr[1],
        "K": K_expr,
        "n": n_expr,
        "params": Ps,
        "q": qs,
        "v": vs,
        "a": as_,
    }
    return BearingModel(
        kinematics, mass_matrix, forcing_fn, contact_gain, contact_bias, contact_forces, symbolic
    )


class RPModel(NamedTuple):
    """Numeric callables of the Lagrange model of Fig. 1; P is the RP_PARAM_NAMES vector."""

    solve: Callable[..., tuple[np.ndarray, float]]
    # (P, (r, theta, phi), (rd, thetad, phid), M, F) -> ((r'', theta'', phi''), lambda)
    constraint_moment: Callable[..., float]  # same args -> -lambda, moment of rod on slider
    slider_moment_balance: Callable[..., float]
    # (P, q, qd, qdd) -> d/dt H_O(slider) - gravity moment about O: the moment the rod must exert
    symbolic: dict


@lru_cache(maxsize=8)
def rp_chain_model() -> RPModel:
    """Lagrange's equations of the Fig. 1 chain with the constraint theta = phi and multiplier."""
    L, m1, m2, IC1, IC2, g = sp.symbols("L m1 m2 I_C1 I_C2 g", real=True)
    Mt, Fs = sp.symbols("M F_s", real=True)
    r, th, ph = dynamicsymbols("r theta phi")
    t = dynamicsymbols._t
    Nf = ReferenceFrame("Nf")
    R = Nf.orientnew("R", "Axis", [ph, Nf.z])  # rod
    S = Nf.orientnew("S", "Axis", [th, Nf.z])  # slider (polar angle theta = its orientation)
    O = Point("O")
    O.set_vel(Nf, 0)
    Crod = O.locatenew("C1", L / 2 * R.x)
    Crod.v2pt_theory(O, Nf, R)
    Cs = O.locatenew("C2", r * S.x)
    Cs.set_vel(Nf, Cs.pos_from(O).dt(Nf))
    Prod = O.locatenew("Prod", r * R.x)  # the rod's point under the slider
    Prod.v2pt_theory(O, Nf, R)

    I_O = IC1 + m1 * (L / 2) ** 2
    rod = RigidBody("rod", Crod, R, m1, (inertia(R, 0, 0, I_O), O))  # inertia about O
    sl = RigidBody("slider", Cs, S, m2, (inertia(S, 0, 0, IC2), Cs))
    rod.potential_energy = m1 * g * Crod.pos_from(O).dot(Nf.y)
    sl.potential_energy = m2 * g * Cs.pos_from(O).dot(Nf.y)
    Lag = Lagrangian(Nf, rod, sl)
    forces = [(R, Mt * Nf.z), (Cs, Fs * R.x), (Prod, -Fs * R.x)]
    lm = LagrangesMethod(Lag, [r, th, ph], forcelist=forces, frame=Nf, hol_coneqs=[th - ph])
    eom = lm.form_lagranges_equations()
    lam = lm.lam_vec[0]
    # Sanity of the convention documented above: lam_coeffs = -d(coneq)/dqdot = (0, -1, 1).
    assert list(lm.lam_coeffs) == [0, -1, 1], lm.lam_coeffs

    qs = sp.symbols("r theta phi", real=True)
    qds = sp.symbols("rd thetad phid", real=True)
    qdds = sp.symbols("rdd thetadd phidd", real=True)
    lam_s = sp.Symbol("lam", real=True)
    sub_d2 = {c.diff(t, 2): s for c, s in zip((r, th, ph), qdds, strict=True)}
    sub_d1 = {c.diff(t): s for c, s in zip((r, th, ph), qds, strict=True)}
    sub_0 = {c: s for c, s in zip((r, th, ph), qs, strict=True)}

    def plain(expr):  # type: ignore[no-untyped-def]
        return expr.subs(sub_d2).subs(sub_d1).subs({lam: lam_s}).subs(sub_0)

    eq = [sp.expand(plain(e)) for e in eom]
    # Constraint at acceleration level: theta'' - phi'' = 0.
    eq.append(qdds[1] - qdds[2])
    unknowns = list(qdds) + [lam_s]
    Amat = sp.Matrix([[sp.diff(e, x) for x in unknowns] for e in eq])
    bvec = -sp.Matrix([e.subs({x: 0 for x in unknowns}) for e in eq])
    # eq = A x - b exactly (the equations are linear in the unknowns)
    assert sp.simplify(Amat * sp.Matrix(unknowns) - bvec - sp.Matrix(eq)) == sp.zeros(4, 1)

    # The slider's angular momentum about O and the gravity moment on it, written directly.
    H_O = (IC2 + m2 * r**2) * th.diff(t)
    grav_moment = -m2 * g * r * sp.cos(th)
    bal = plain(H_O.diff(t) - grav_moment)

    Ps = (L, m1, m2, IC1, IC2, g)
    f_A = _lambdify([Ps, qs, qds, Mt, Fs], Amat)
    f_b = _lambdify([Ps, qs, qds, Mt, Fs], bvec)
    f_bal = _lambdify([Ps, qs, qds, qdds], bal)

    def solve(P, q, qd, M=0.0, F=0.0):  # type: ignore[no-untyped-def]
        Am = np.array(f_A(tuple(P), tuple(q), tuple(qd), float(M), float(F)), dtype=float)
        bv = np.array(f_b(tuple(P), tuple(q), tuple(qd), float(M), float(F)), dtype=float).reshape(
            4
        )
        x = np.linalg.solve(Am, bv)
        return x[:3], float(x[3])

    def constraint_moment(P, q, qd, M=0.0, F=0.0):  # type: ignore[no-untyped-def]
        return -solve(P, q, qd, M, F)[1]

    def slider_moment_balance(P, q, qd, qdd):  # type: ignore[no-untyped-def]
        return float(f_bal(tuple(P), tuple(q), tuple(qd), tuple(qdd)))

    symbolic = {"eom": eq, "A": Amat, "b": bvec, "lam_coeffs": lm.lam_coeffs, "params": Ps}
    return RPModel(solve, constraint_moment, slider_moment_balance, symbolic)


__all__ = [
    "ARM_PARAM_NAMES",
    "BEARING_PARAM_NAMES",
    "RP_PARAM_NAMES",
    "ArmModel",
    "BearingModel",
    "RPModel",
    "arm_model",
    "arm_param_vector",
    "bearing_model",
    "bearing_param_vector",
    "rp_chain_model",
    "rp_param_vector",
]
