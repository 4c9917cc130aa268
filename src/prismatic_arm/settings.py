"""The env's settings: its keyword arguments, declared once with default, unit and validation.

:class:`EnvSettings` is a frozen dataclass whose fields are the keyword arguments of
:class:`~prismatic_arm.env.PrismaticArmEnv` (all but ``render_mode``), which the vector env
:class:`~prismatic_arm.vector.PrismaticArmVectorEnv` takes too. As in
:class:`~prismatic_arm.params.ArmParams`, each field carries its check and constructing the object
validates them all, raising ``ValueError`` naming the first invalid argument; the arm's own
parameters (``I_C3``, ``kinematics``, ``friction``, ``bearing_length``) are checked by
``ArmParams`` itself (an I_C3 range, for drawing I_C3 at every reset, by ``EnvSettings``). Both
envs build ``EnvSettings(**kwargs)`` and read it through read-only views, so that no setting is
kept in two places.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from dataclasses import MISSING, dataclass, field, fields
from typing import Any, Literal, cast

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from prismatic_arm import task
from prismatic_arm.law import PDGains
from prismatic_arm.params import ArmParams, Friction, Kinematics, check_arm_number, check_number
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

#: The fields validated by ``ArmParams`` (passed to it under the same names).
ARM_FIELDS: tuple[str, ...] = ("I_C3", "kinematics", "friction", "bearing_length")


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
    return check_number(name, value, "1", 0.0, True)


def _alive_bonus(name: str, value: Any) -> float:
    v = check_number(name, value, "reward units", 0.0, False)
    if v > MAX_ALIVE_BONUS:
        raise ValueError(
            f"{name} must be at most {MAX_ALIVE_BONUS:g} (larger values drown the task's reward "
            f"terms in the float64 reward), got {value!r}"
        )
    return v


def _positive_triple(name: str, value: Any) -> tuple[float, float, float]:
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be 3 positive finite numbers, got {value!r}") from None
    if arr.shape != (3,) or not np.all(np.isfinite(arr)) or not np.all(arr > 0.0):
        raise ValueError(f"{name} must be 3 positive finite numbers, got {value!r}")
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


def _i_c3(name: str, value: Any) -> float | tuple[float, float]:
    """A number (checked by ArmParams) or a (low, high) range of numbers >= 0 kg·m²."""
    if not isinstance(value, (tuple, list)):
        return cast(float, value)
    if len(value) != 2:
        raise ValueError(f"{name} must be a number or a (low, high) pair, got {value!r}")
    lo = check_arm_number("I_C3", value[0], name)
    hi = check_arm_number("I_C3", value[1], name)
    if hi < lo:
        raise ValueError(f"{name} range must have low <= high, got {value!r}")
    return (lo, hi)


def _setting(default: Any, check: Callable[[str, Any], Any] | None, doc: str) -> Any:
    """A field with its default, its check (None: checked by ArmParams) and a line of doc."""
    return field(default=default, metadata={"check": check, "doc": doc})


_ARM = ArmParams()


@dataclass(frozen=True)
class EnvSettings:
    """The validated keyword arguments of the env (and of the vector env); see
    :class:`~prismatic_arm.env.PrismaticArmEnv` for what each one does.

    ``EnvSettings(**kwargs)`` checks every field, raising ``ValueError`` naming the first invalid
    one, and normalizes it (``gains`` to a :class:`PDGains`, ``effort_limits`` to a tuple of
    floats, ``I_C3`` to a float or a (low, high) tuple of floats). ``params`` is the arm they
    describe; where ``I_C3`` is a range its ``I_C3`` is the range's low end, and each episode
    draws its own.
    """

    I_C3: float | tuple[float, float] = _setting(
        0.0, _i_c3, "slider inertia, kg·m², or a (low, high) range drawn at every reset"
    )
    kinematics: Kinematics = _setting(_ARM.kinematics, None, "reading of eq. 14")
    friction: Friction = _setting(_ARM.friction, None, "friction model of the prismatic joint")
    bearing_length: float = _setting(
        _ARM.bearing_length, None, "length of the slider's bearing on link 2, m"
    )
    action_mode: ActionMode = _setting("effort", _choice(ACTION_MODES), "what an action is")
    controller: Controller = _setting("exact", _choice(CONTROLLERS), "residual mode's law")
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
        if isinstance(self.I_C3, tuple):
            arm["I_C3"] = self.I_C3[0]
        params = ArmParams(**arm)  # validates I_C3, kinematics, friction, bearing_length
        object.__setattr__(self, "params", params)
        for name in ARM_FIELDS:
            if not (name == "I_C3" and isinstance(self.I_C3, tuple)):
                object.__setattr__(self, name, getattr(params, name))

    @property
    def I_C3_range(self) -> tuple[float, float] | None:
        """The (low, high) range I_C3 is drawn from at every reset, kg·m²; None if fixed."""
        return self.I_C3 if isinstance(self.I_C3, tuple) else None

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
        return task.make_reset_spec(
            I_C3=self.params.I_C3,
            I_C3_range=self.I_C3_range,
            start=self.start,
            target=self.target,
        )


#: The keyword arguments EnvSettings takes, in order (its init fields).
SETTINGS_NAMES: tuple[str, ...] = tuple(f.name for f in fields(EnvSettings) if f.init)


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
