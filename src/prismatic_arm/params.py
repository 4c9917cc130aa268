"""Physical parameters of the paper's arms, declared once with unit, default and valid range.

Every parameter of the three-link R–R–P arm (the paper's Fig. 2) lives in :class:`ArmParams`, a
frozen dataclass validated at construction; the Fig. 1 R–P chain has :class:`RPChainParams`.
The compiled kernel never sees these objects: :meth:`ArmParams.packed` flattens them into the
float64 vector whose layout is given by the ``P_*`` indices below.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

Kinematics = Literal["chain", "paper"]
Friction = Literal["coulomb", "bearing", "paper", "none"]

KINEMATICS: tuple[str, ...] = ("chain", "paper")
FRICTION_MODELS: tuple[str, ...] = ("coulomb", "bearing", "paper", "none")

# Layout of the packed parameter vector read by the compiled kernel.
P_L1, P_L2, P_M1, P_M2, P_M3, P_IC1, P_IC2, P_IC3 = 0, 1, 2, 3, 4, 5, 6, 7
P_MU, P_MUS, P_G, P_KIN, P_FRIC, P_Q3MIN, P_Q3MAX = 8, 9, 10, 11, 12, 13, 14
# P_INV_ELL: 1 / l of the bearing's length l, 1/m; P_BEAR_W: 2 / l where friction feels the
# bearing's two contacts ("bearing"), 0 where it feels N alone (every other model: a bearing of
# unbounded length).
P_INV_ELL, P_BEAR_W = 15, 16
N_PARAMS = 17

KIN_CHAIN, KIN_PAPER = 0, 1
# "bearing" is packed as FRIC_COULOMB with P_BEAR_W = 2 / l: Coulomb friction is its limit l -> inf.
FRIC_NONE, FRIC_PAPER, FRIC_COULOMB = 0, 1, 2
_KIN_CODE = {"chain": KIN_CHAIN, "paper": KIN_PAPER}
_FRIC_CODE = {
    "none": FRIC_NONE,
    "paper": FRIC_PAPER,
    "coulomb": FRIC_COULOMB,
    "bearing": FRIC_COULOMB,
}
#: The friction models with stiction and located stick/slip events.
STICTION_MODELS: tuple[str, ...] = ("coulomb", "bearing")


# Magnitudes of the arm's lengths, masses and inertias (SI units). The kernel divides by
# det M(q) (the mass matrix's entries are sums of m L² and I terms) and by the bearing's length:
# within [MIN_MAGNITUDE, MAX_MAGNITUDE] every entry of M lies within about 1e-18 .. 1e36, det M
# within about 1e-54 .. 1e108 and 1/l within 1e-12 .. 1e6, far from float64's overflow (1e308)
# and underflow (2e-308), where a subnormal length (1/l = inf) or a mass of 1e300 (det M = inf,
# so M^-1 = 0 and the slider stands still under any force) would give non-finite or silently
# wrong physics with status "ok". The upper end leaves room for links of 1e12 kg·m² that hold
# still under the slider's reaction (the tests' held links).
MIN_MAGNITUDE = 1e-6
MAX_MAGNITUDE = 1e12


def _param(
    default: float, unit: str, low: float, *, strict: bool, doc: str, high: float = math.inf
) -> Any:
    """A float field carrying its unit and valid range [low, high] (``strict``: low itself is
    invalid)."""
    meta = {"unit": unit, "low": low, "strict": strict, "high": high, "doc": doc}
    return field(default=default, metadata=meta)


def _magnitude(default: float, unit: str, *, zero: bool, doc: str) -> Any:
    """A length, mass or inertia: in [MIN_MAGNITUDE, MAX_MAGNITUDE] ``unit``, or 0 where ``zero``
    (an inertia: nothing divides by it alone)."""
    low = 0.0 if zero else MIN_MAGNITUDE
    return _param(default, unit, low, strict=False, doc=doc, high=MAX_MAGNITUDE)


def check_number(
    name: str, value: Any, unit: str, low: float, strict: bool, high: float = math.inf
) -> float:
    """``value`` as a float: a finite real number (not a bool) >= ``low`` (> where ``strict``) and
    <= ``high``, in ``unit``. Raises ``ValueError`` naming ``name`` and the valid range
    otherwise."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ValueError(f"{name} must be a real number in {unit}, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {v!r} {unit}")
    if (strict and v <= low) or (not strict and v < low) or v > high:
        bound = ">" if strict else ">="
        rng = f"{bound} {low:g}" + ("" if high == math.inf else f" and <= {high:g}")
        raise ValueError(f"{name} must be {rng} {unit}, got {v!r}")
    return v


def check_arm_number(field_name: str, value: Any, name: str | None = None) -> float:
    """``value`` checked against the unit and valid range of :class:`ArmParams`' float field
    ``field_name`` (the one rule for a value that becomes that field, such as a reset's I_C3);
    the error names ``name`` (default: the field's name)."""
    meta = _ARM_FIELDS[field_name].metadata
    return check_number(
        name or field_name, value, meta["unit"], meta["low"], meta["strict"], meta["high"]
    )


@dataclass(frozen=True)
class ArmParams:
    """Parameters of the three-link planar R–R–P arm of the paper's Fig. 2.

    Defaults are the paper's "Results" values; ``I_C3`` (the slider's central moment of inertia)
    is the quantity the paper varies (0, 0.05, 0.10, 0.15 kg·m² in Table 1).

    Conventions (the paper's): x to the right, y up, gravity ``-g`` along y. ``q1`` and ``q2`` are
    *absolute* angles of links 1 and 2 from the x axis, ``q3 = |A C3|`` is the slider's position
    along link 2 measured from the revolute joint A.

    ``kinematics`` selects how eq. 14 is read:

    * ``"chain"`` — link 2 hangs from A, which moves with link 1:
      ``r_C2 = L1 i1 + (L2/2) i2``, ``r_C3 = L1 i1 + q3 i2``. The physically consistent arm.
    * ``"paper"`` — eq. 14 read literally, ``r_C2 = (L2/2) i2``, ``r_C3 = q3 i2``, as if links 2
      and 3 turned about O. The reading under which the paper's Table 1 is reproduced.

    ``friction`` selects the model of the prismatic joint's friction force along link 2:

    * ``"coulomb"`` — ``-mu |N| sign(dq3)`` while sliding, stiction ``|F| <= mu_s |N|`` while
      stuck, with located stick/slip transitions.
    * ``"bearing"`` — the slider runs in a bearing of length ``bearing_length`` (l) centred on
      C3, touching link 2 along two lines at ``q3 -+ l/2``. Their normal forces ``N1 + N2 = N``
      and ``(l/2)(N2 - N1) = I_C3 dq2'`` carry the reaction and its couple (eq. 20's
      ``N (p - q3)``), and friction is Coulomb's on each: ``-mu (|N1| + |N2|) sign(dq3)``
      = ``-mu max(|N|, 2|I_C3 dq2'|/l) sign(dq3)`` while sliding, stiction
      ``|F| <= mu_s (|N1| + |N2|)``. While the reaction acts within the bearing
      (``|p - q3| <= l/2``) this is ``"coulomb"``; outside it the couple edge-loads the bearing
      and friction grows (the drawer effect).
    * ``"paper"`` — ``-mu N sign(dq3)`` with ``sign(0) = 0``, eq. 17 as printed (no stiction, and it
      pushes the slider along when ``N < 0``).
    * ``"none"`` — frictionless.

    ``bearing_length`` is a property of the joint under every model: the contact forces N1, N2 are
    reported for it whatever the friction model; only ``"bearing"`` makes friction depend on them.
    Its default, 26 mm, puts the reaction outside the bearing early in the paper's manoeuvre for
    I_C3 = 0.10 and 0.15 kg·m² (peak ``|p - q3|`` 13.5 and 14.1 mm under the chain reading) and
    inside it for 0.05 (12.2 mm): see ``results/bearing.md``.
    """

    L1: float = _magnitude(0.1, "m", zero=False, doc="length of link 1, |OA|")
    L2: float = _magnitude(0.1, "m", zero=False, doc="length of link 2")
    m1: float = _magnitude(1.0, "kg", zero=False, doc="mass of link 1")
    m2: float = _magnitude(1.0, "kg", zero=False, doc="mass of link 2")
    m3: float = _magnitude(0.2, "kg", zero=False, doc="mass of the slider (link 3)")
    I_C1: float = _magnitude(0.01, "kg·m²", zero=True, doc="central inertia of link 1")
    I_C2: float = _magnitude(0.01, "kg·m²", zero=True, doc="central inertia of link 2")
    I_C3: float = _magnitude(0.0, "kg·m²", zero=True, doc="central inertia of the slider")
    mu: float = _param(0.5, "1", 0.0, strict=False, doc="kinetic friction coefficient, joint 2-3")
    mu_s: float | None = field(
        default=None,
        metadata={"unit": "1", "doc": "static friction coefficient (>= mu); None means mu"},
    )
    g: float = _param(9.807, "m/s²", 0.0, strict=False, doc="gravitational acceleration")
    q3_min: float = field(default=0.0, metadata={"unit": "m", "doc": "slider travel, lower end"})
    q3_max: float = field(default=0.125, metadata={"unit": "m", "doc": "slider travel, upper end"})
    bearing_length: float = _magnitude(
        0.026, "m", zero=False, doc="length of the slider's bearing on link 2"
    )
    kinematics: Kinematics = "chain"
    friction: Friction = "coulomb"

    def __post_init__(self) -> None:
        for f in fields(self):
            meta = f.metadata
            if "low" in meta:
                v = check_arm_number(f.name, getattr(self, f.name))
                object.__setattr__(self, f.name, v)
        mu_s = self.mu if self.mu_s is None else check_number("mu_s", self.mu_s, "1", 0.0, False)
        if mu_s < self.mu:
            raise ValueError(f"mu_s must be >= mu ({self.mu!r}), got {mu_s!r}")
        object.__setattr__(self, "mu_s", mu_s)
        lo = check_number("q3_min", self.q3_min, "m", -math.inf, False)
        hi = check_number("q3_max", self.q3_max, "m", -math.inf, False)
        if not lo < hi:
            raise ValueError(f"q3_min must be < q3_max, got q3_min={lo!r} m, q3_max={hi!r} m")
        object.__setattr__(self, "q3_min", lo)
        object.__setattr__(self, "q3_max", hi)
        if self.kinematics not in KINEMATICS:
            raise ValueError(f"kinematics must be one of {KINEMATICS}, got {self.kinematics!r}")
        if self.friction not in FRICTION_MODELS:
            raise ValueError(f"friction must be one of {FRICTION_MODELS}, got {self.friction!r}")

    def replace(self, **changes: Any) -> ArmParams:
        """A copy with ``changes`` applied (validated like a new instance)."""
        if "mu" in changes and "mu_s" not in changes and self.mu_s == self.mu:
            changes["mu_s"] = None  # keep "mu_s defaults to mu" when only mu changes
        return replace(self, **changes)

    def packed(self) -> NDArray[np.float64]:
        """The float64 vector (length ``N_PARAMS``, layout ``P_*``) the kernel reads."""
        P = np.empty(N_PARAMS, dtype=np.float64)
        P[P_L1], P[P_L2] = self.L1, self.L2
        P[P_M1], P[P_M2], P[P_M3] = self.m1, self.m2, self.m3
        P[P_IC1], P[P_IC2], P[P_IC3] = self.I_C1, self.I_C2, self.I_C3
        P[P_MU] = self.mu
        P[P_MUS] = self.mu_s
        P[P_G] = self.g
        P[P_KIN] = _KIN_CODE[self.kinematics]
        # Coulomb friction with mu = mu_s = 0 is frictionless: pack it so, bitwise.
        frictionless = self.friction in STICTION_MODELS and self.mu_s == 0.0
        P[P_FRIC] = FRIC_NONE if frictionless else _FRIC_CODE[self.friction]
        P[P_Q3MIN], P[P_Q3MAX] = self.q3_min, self.q3_max
        P[P_INV_ELL] = 1.0 / self.bearing_length
        P[P_BEAR_W] = 2.0 / self.bearing_length if self.friction == "bearing" else 0.0
        return P


#: ArmParams' fields by name (their metadata hold the unit and the valid range).
_ARM_FIELDS = {f.name: f for f in fields(ArmParams)}


@dataclass(frozen=True)
class RPChainParams:
    """Parameters of the paper's Fig. 1 R–P chain: a rod turning about O with a slider on it.

    The rod (link 1: length ``L``, mass ``m1``, central inertia ``I_C1``, so
    ``I_O = I_C1 + m1 (L/2)²``) turns about the fixed point O by the angle φ; the slider (link 2:
    mass ``m2``, central inertia ``I_C2``) sits at distance ``r = |O C2|`` along it. The paper gives
    no numbers for Fig. 1; the defaults are those of link 2 and the slider of the Fig. 2 arm.
    """

    L: float = _magnitude(0.1, "m", zero=False, doc="length of the rod")
    m1: float = _magnitude(1.0, "kg", zero=False, doc="mass of the rod")
    m2: float = _magnitude(0.2, "kg", zero=False, doc="mass of the slider")
    I_C1: float = _magnitude(0.01, "kg·m²", zero=True, doc="central inertia of the rod")
    I_C2: float = _magnitude(0.0, "kg·m²", zero=True, doc="central inertia of the slider")
    mu: float = _param(0.5, "1", 0.0, strict=False, doc="kinetic friction coefficient")
    mu_s: float | None = field(
        default=None, metadata={"unit": "1", "doc": "static friction coefficient (>= mu)"}
    )
    g: float = _param(9.807, "m/s²", 0.0, strict=False, doc="gravitational acceleration")
    r_min: float = field(default=0.0, metadata={"unit": "m", "doc": "slider travel, lower end"})
    r_max: float = field(default=0.125, metadata={"unit": "m", "doc": "slider travel, upper end"})
    bearing_length: float = _magnitude(
        0.026, "m", zero=False, doc="length of the slider's bearing on the rod"
    )
    friction: Friction = "coulomb"

    @property
    def I_O(self) -> float:
        """Moment of inertia of the rod about O, kg·m²."""
        return self.I_C1 + self.m1 * (self.L / 2.0) ** 2

    def as_arm(self) -> ArmParams:
        """The same mechanics as an :class:`ArmParams` under the ``paper`` reading.

        Under that reading link 2 and the slider turn about the fixed point O, uncoupled from
        link 1: exactly the Fig. 1 chain (rod = link 2, slider = link 3). Link 1 becomes an inert,
        decoupled rod that the R–P chain never drives. This is how the one kernel serves Fig. 1.
        """
        return ArmParams(
            L1=1.0,
            m1=1.0,
            I_C1=1.0,
            L2=self.L,
            m2=self.m1,
            I_C2=self.I_C1,
            m3=self.m2,
            I_C3=self.I_C2,
            mu=self.mu,
            mu_s=self.mu_s,
            g=self.g,
            q3_min=self.r_min,
            q3_max=self.r_max,
            bearing_length=self.bearing_length,
            kinematics="paper",
            friction=self.friction,
        )

    def __post_init__(self) -> None:
        # Validation is ArmParams'; re-raise with this class's parameter names.
        names = {
            "L2": "L",
            "m2": "m1",
            "I_C2": "I_C1",
            "m3": "m2",
            "I_C3": "I_C2",
            "q3_min": "r_min",
            "q3_max": "r_max",
        }
        try:
            arm = self.as_arm()
        except ValueError as exc:
            msg = str(exc)
            for arm_name, own in names.items():
                if msg.startswith(arm_name + " "):
                    msg = own + msg[len(arm_name) :]
                    break
            raise ValueError(msg.replace("q3_min", "r_min").replace("q3_max", "r_max")) from None
        object.__setattr__(self, "mu_s", arm.mu_s)
        for name in (
            "L",
            "m1",
            "m2",
            "I_C1",
            "I_C2",
            "mu",
            "g",
            "r_min",
            "r_max",
            "bearing_length",
        ):
            object.__setattr__(self, name, float(getattr(self, name)))
