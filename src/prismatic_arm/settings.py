"""The env's settings: its keyword arguments, declared once with default, unit and validation.

:class:`EnvSettings` is a frozen dataclass whose fields are the keyword arguments of
:class:`~prismatic_arm.env.PrismaticArmEnv` (all but ``render_mode``), which the vector env
:class:`~prismatic_arm.vector.PrismaticArmVectorEnv` takes too. As in
:class:`~prismatic_arm.params.ArmParams`, each field carries its check and constructing the object
validates them all, raising ``ValueError`` naming the first invalid argument. Every field of
:class:`~prismatic_arm.params.ArmParams` is a keyword too, checked by ``ArmParams`` itself; the
slider's ``I_C3`` and ``m3`` and the friction coefficients ``mu`` and ``mu_s``
(:data:`RANGED_FIELDS`) also take a (low, high) range, drawn at every reset, each end checked as
``ArmParams`` checks the number. Both envs build ``EnvSettings(**kwargs)`` and read it through
read-only views, so that no setting is kept in two places.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from dataclasses import MISSING, dataclass, field, fields
from types import MappingProxyType
from typing import Any, Literal, cast

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from prismatic_arm import task
from prismatic_arm.law import PDGains
from prismatic_arm.params import (
    MAX_MAGNITUDE,
    MIN_MAGNITUDE,
    P_IC3,
    P_M3,
    P_MU,
    P_MUS,
    ArmParams,
    Friction,
    Kinematics,
    check_arm_number,
    check_number,
)
from prismatic_arm.scenario import ALIVE_BONUS, DEFAULT_EFFORT_LIMITS

ActionMode = Literal["effort", "residual"]
Controller = Literal["exact", "paper"]
Placement = Literal["paper", "random"]

ACTION_MODES: tuple[str, ...] = ("effort", "residual")
CONTROLLERS: tuple[str, ...] = ("exact", "paper")
#: Values of ``start`` and ``target``: the paper's manoeuvre, or drawn at every reset.
START_MODES: tuple[str, ...] = ("paper", "random")
#: Largest ``alive_bonus`` accepted: the float64 reward then still resolves the task's terms to
#: about 1e-10 (alive_bonus times 2**-52), and a return stays finite over any horizon.
MAX_ALIVE_BONUS = 1e6

#: The fields validated by ``ArmParams`` (passed to it under the same names): all of its fields.
ARM_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(ArmParams))
#: The arm's parameters that a (low, high) range makes drawn at every reset, with their entries
#: in the packed parameters; a reset draws I_C3 first, then (after the start and the target) m3,
#: mu and mu_s (``task.draw_initial_row``).
RANGED_FIELDS: Mapping[str, int] = MappingProxyType(
    {"I_C3": P_IC3, "m3": P_M3, "mu": P_MU, "mu_s": P_MUS}
)


def check_integer(name: str, value: Any, low: int = 1, high: int | None = None) -> int:
    """``value`` as an int: a Python or NumPy integer (not a bool) in [low, high]. Raises
    ``ValueError`` naming ``name`` otherwise."""
    if (
        isinstance(value, bool)
        or not isinstance(value, (int, np.integer))
        or value < low
        or (high is not None and value > high)
    ):
        bounds = f">= {low}" if high is None else f"in [{low}, {high}]"
        raise ValueError(f"{name} must be an integer {bounds}, got {value!r}")
    return int(value)


def _choice(allowed: tuple[str, ...]) -> Callable[[str, Any], str]:
    def check(name: str, value: Any) -> str:
        if not isinstance(value, str) or value not in allowed:
            raise ValueError(f"{name} must be one of {allowed}, got {value!r}")
        return value

    return check


def _positive(name: str, value: Any) -> float:
    """A factor in [MIN_MAGNITUDE, MAX_MAGNITUDE] (the controllers divide by it)."""
    return check_number(name, value, "1", MIN_MAGNITUDE, False, MAX_MAGNITUDE)


def _alive_bonus(name: str, value: Any) -> float:
    v = check_number(name, value, "reward units", 0.0, False)
    if v > MAX_ALIVE_BONUS:
        raise ValueError(
            f"{name} must be at most {MAX_ALIVE_BONUS:g} (larger values drown the task's reward "
            f"terms in the float64 reward), got {value!r}"
        )
    return v


def _positive_triple(name: str, value: Any) -> tuple[float, float, float]:
    """3 real numbers (no strings, not even of digits), each in [MIN_MAGNITUDE, MAX_MAGNITUDE]
    (the controllers and the evaluation divide by them)."""
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        arr = np.asarray(None)  # reported below
    if arr.shape != (3,) or arr.dtype.kind not in "iuf":
        raise ValueError(f"{name} must be 3 positive finite numbers, got {value!r}")
    for j, v in enumerate(arr.tolist()):
        check_number(f"{name}[{j}]", v, "N·m, N·m, N", MIN_MAGNITUDE, False, MAX_MAGNITUDE)
    return (float(arr[0]), float(arr[1]), float(arr[2]))


def _gains(name: str, value: Any) -> PDGains:
    if isinstance(value, PDGains):
        return value
    if isinstance(value, Mapping):
        try:
            return PDGains(**value)  # validates each gain, naming it
        except TypeError:
            pass
    raise ValueError(f"{name} must be a PDGains or a mapping of c1 .. c6, got {value!r}")


def _ranged(name: str, value: Any) -> Any:
    """A number (checked by ArmParams) or a (low, high) range whose ends are each checked as
    ``ArmParams`` checks the number ``name``, with low <= high."""
    if not isinstance(value, (tuple, list)):
        return value
    if len(value) != 2:
        raise ValueError(f"{name} must be a number or a (low, high) pair, got {value!r}")
    if name == "mu_s":  # no bounds of its own in ArmParams' metadata: >= 0 (and >= mu, below)
        lo, hi = (check_number(name, v, "1", 0.0, False) for v in value)
    else:
        lo, hi = (check_arm_number(name, v) for v in value)
    if hi < lo:
        raise ValueError(f"{name} range must have low <= high, got {value!r}")
    return (lo, hi)


def _setting(default: Any, check: Callable[[str, Any], Any] | None, doc: str) -> Any:
    """A field with its default, its check (None: checked by ArmParams) and a line of doc."""
    return field(default=default, metadata={"check": check, "doc": doc})


_ARM = ArmParams()
_ARM_META = {f.name: f for f in fields(ArmParams)}


def _arm(name: str, doc: str | None = None) -> Any:
    """The keyword of ArmParams' field ``name``: its default and doc (with its unit); a range
    where it is one of :data:`RANGED_FIELDS`."""
    f = _ARM_META[name]
    text = doc or f"{f.metadata['doc']}, {f.metadata['unit']}"
    if name in RANGED_FIELDS:
        return _setting(f.default, _ranged, f"{text}, or a (low, high) range drawn at every reset")
    return _setting(f.default, None, text)


@dataclass(frozen=True)
class EnvSettings:
    """The validated keyword arguments of the env (and of the vector env); see
    :class:`~prismatic_arm.env.PrismaticArmEnv` for what each one does.

    ``EnvSettings(**kwargs)`` checks every field, raising ``ValueError`` naming the first invalid
    one, and normalizes it (``gains`` to a :class:`PDGains`, ``effort_limits`` to a tuple of
    floats, the arm's numbers to floats and their ranges to (low, high) tuples of floats).
    ``params`` is the arm they describe; where a field is a range its value there is the
    range's low end, and each episode draws its own (:attr:`ranges`). Drawn friction
    coefficients must keep ``mu_s >= mu`` for every draw (``mu_s``'s low end at or above
    ``mu``'s high end) and a drawn ``mu_s`` must be > 0 (``mu_s = 0`` packs the joint as
    frictionless).
    """

    I_C3: float | tuple[float, float] = _arm("I_C3")
    kinematics: Kinematics = _setting(
        _ARM.kinematics,
        None,
        'reading of eq. 14: "chain", link 2 hangs from the moving joint A; "paper", eq. 14 read '
        "literally (as if links 2 and 3 turned about O), the reading that reproduces Table 1",
    )
    friction: Friction = _setting(
        _ARM.friction,
        None,
        'friction of the prismatic joint: "coulomb", with stiction; "bearing", Coulomb at the two '
        'ends of a bearing of length bearing_length; "paper", eq. 17 as printed; "none"',
    )
    bearing_length: float = _arm("bearing_length")
    L1: float = _arm("L1")
    L2: float = _arm("L2")
    m1: float = _arm("m1")
    m2: float = _arm("m2")
    m3: float | tuple[float, float] = _arm("m3")
    I_C1: float = _arm("I_C1")
    I_C2: float = _arm("I_C2")
    mu: float | tuple[float, float] = _arm("mu")
    mu_s: float | tuple[float, float] | None = _arm("mu_s")
    g: float = _arm("g")
    q3_min: float = _arm("q3_min")
    q3_max: float = _arm("q3_max")
    action_mode: ActionMode = _setting(
        "effort",
        _choice(ACTION_MODES),
        'what an action is: "effort", the efforts held over the step; "residual", an effort added '
        "to the in-the-loop law",
    )
    controller: Controller = _setting(
        "exact",
        _choice(CONTROLLERS),
        'residual mode\'s in-the-loop law: "exact", exact gravity and friction compensation with '
        'break-away; "paper", eq. 19 as printed',
    )
    gains: PDGains = _setting(PDGains(), _gains, "the in-the-loop law's gains")
    effort_limits: tuple[float, float, float] = _setting(
        DEFAULT_EFFORT_LIMITS, _positive_triple, "efforts at action ±1: N·m, N·m, N"
    )
    residual_scale: float = _setting(1.0, _positive, "factor on the residual's range, > 0")
    n_substeps: int = _setting(1, check_integer, "RK4 physics steps per control step, >= 1")
    start: Placement = _setting("random", _choice(START_MODES), "the start: drawn or the paper's")
    target: Placement = _setting("random", _choice(START_MODES), "the target: drawn or the paper's")
    alive_bonus: float = _setting(
        ALIVE_BONUS, _alive_bonus, "reward of every step that does not end the episode"
    )
    params: ArmParams = field(init=False, repr=False)

    def __post_init__(self) -> None:
        for f in fields(self):
            check = f.metadata.get("check")
            if check is not None:
                object.__setattr__(self, f.name, check(f.name, getattr(self, f.name)))
        arm = {name: getattr(self, name) for name in ARM_FIELDS}
        ranges = {name: arm[name] for name in RANGED_FIELDS if isinstance(arm[name], tuple)}
        for name, (lo, _) in ranges.items():
            arm[name] = lo
        params = ArmParams(**arm)  # validates every number of the arm (a range's low end)
        if "mu" in ranges or "mu_s" in ranges:
            if self.mu_s is None:
                raise ValueError(
                    "mu is drawn at every reset: give mu_s (a number, or a range at or above "
                    f"mu's {ranges['mu']!r})"
                )
            mu_high = ranges["mu"][1] if "mu" in ranges else params.mu
            mu_s_low = ranges["mu_s"][0] if "mu_s" in ranges else params.mu_s
            assert mu_s_low is not None
            if mu_s_low < mu_high:
                raise ValueError(
                    f"mu_s must be >= mu for every draw: mu_s's low end {mu_s_low!r} is below "
                    f"mu's high end {mu_high!r}"
                )
            if "mu_s" in ranges and mu_s_low <= 0.0:
                raise ValueError(
                    f"a drawn mu_s must be > 0 (0 packs the joint as frictionless), got "
                    f"{ranges['mu_s']!r}"
                )
        object.__setattr__(self, "params", params)
        for name in ARM_FIELDS:
            if name not in ranges:
                object.__setattr__(self, name, getattr(params, name))

    @property
    def I_C3_range(self) -> tuple[float, float] | None:
        """The (low, high) range I_C3 is drawn from at every reset, kg·m²; None if fixed."""
        return self.I_C3 if isinstance(self.I_C3, tuple) else None

    @property
    def ranges(self) -> dict[str, tuple[float, float]]:
        """The arm's parameters drawn at every reset (of :data:`RANGED_FIELDS`), each with its
        (low, high) range."""
        return {n: getattr(self, n) for n in RANGED_FIELDS if isinstance(getattr(self, n), tuple)}

    def arm_of(self, packed: NDArray[np.float64]) -> ArmParams:
        """The arm of an episode whose packed parameters (N_PARAMS,) are ``packed``: ``params``
        with the episode's I_C3 and its drawn parameters (:attr:`ranges`)."""
        changes = {n: float(packed[j]) for n, j in RANGED_FIELDS.items() if n in self.ranges}
        changes["I_C3"] = float(packed[P_IC3])  # drawn, or set by a reset option
        return self.params.replace(**changes)

    @property
    def law(self) -> str:
        """The in-the-loop law the kernel runs: the controller in residual mode, else "none"."""
        return self.controller if self.action_mode == "residual" else "none"

    def single_action_space(self) -> spaces.Space[NDArray[np.float32]]:
        """``Box(-1, 1, (3,), float32)``: the normalized efforts."""
        box = spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float32)
        return cast("spaces.Space[NDArray[np.float32]]", box)

    def single_observation_space(self) -> spaces.Space[NDArray[np.float32]]:
        """``Box(low, high, (11,), float32)`` with ``task.observation_bounds`` of the travel."""
        low, high = task.observation_bounds(self.params.q3_min, self.params.q3_max)
        return cast("spaces.Space[NDArray[np.float32]]", spaces.Box(low, high, dtype=np.float32))

    def config(self) -> NDArray[np.float64]:
        """The task's ``cfg`` vector (``task.make_config``) for these settings."""
        low, high = task.observation_bounds(self.params.q3_min, self.params.q3_max)
        residual = self.action_mode == "residual"
        limits = np.array(self.effort_limits, dtype=np.float64)
        return task.make_config(
            n_substeps=self.n_substeps,
            effort_scale=limits * (self.residual_scale if residual else 1.0),
            alive_bonus=self.alive_bonus,
            obs_low=low,
            obs_high=high,
        )

    def reset_spec(self) -> NDArray[np.float64]:
        """The task's reset spec (``task.make_reset_spec``): what a reset draws, and from where."""
        ranges = self.ranges
        arm = None
        if ranges.keys() - {"I_C3"}:
            p = self.params
            fixed = {"m3": (p.m3, p.m3), "mu": (p.mu, p.mu), "mu_s": (p.mu_s, p.mu_s)}
            arm = tuple(ranges.get(n, fixed[n]) for n in ("m3", "mu", "mu_s"))
        return task.make_reset_spec(
            I_C3=self.params.I_C3,
            I_C3_range=self.I_C3_range,
            start=self.start,
            target=self.target,
            arm_ranges=arm,  # type: ignore[arg-type]
        )


#: The keyword arguments EnvSettings takes, in order (its init fields).
SETTINGS_NAMES: tuple[str, ...] = tuple(f.name for f in fields(EnvSettings) if f.init)
#: Each setting's line of doc.
SETTING_DOCS: Mapping[str, str] = MappingProxyType(
    {f.name: f.metadata["doc"] for f in fields(EnvSettings) if f.init}
)
#: The settings an env shows as read-only attributes, by the attribute's name: all but the
#: arm's (an env's ``params`` holds those), ``target`` as ``target_mode`` (an env's ``target`` is
#: its episode's target itself).
SETTING_VIEWS: Mapping[str, str] = MappingProxyType(
    {n: "target_mode" if n == "target" else n for n in SETTINGS_NAMES if n not in ARM_FIELDS}
)


def with_settings_signature(init: Callable[..., None]) -> Callable[..., None]:
    """Give an ``__init__(..., **kwargs)`` that forwards ``kwargs`` to :class:`EnvSettings` the
    signature it really has: the settings' fields as keyword-only arguments with their defaults,
    for ``help()``, ``inspect.signature`` and editors."""
    sig = inspect.signature(init)
    kept = [p for p in sig.parameters.values() if p.kind is not inspect.Parameter.VAR_KEYWORD]
    for f in fields(EnvSettings):
        if not f.init:
            continue
        default: Any = f.default
        if default is MISSING:
            factory: Any = f.default_factory
            default = inspect.Parameter.empty if factory is MISSING else factory()
        kept.append(
            inspect.Parameter(
                f.name, inspect.Parameter.KEYWORD_ONLY, default=default, annotation=f.type
            )
        )
    init.__signature__ = sig.replace(parameters=kept)  # type: ignore[attr-defined]
    return init
