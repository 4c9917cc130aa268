"""What ``protocol.run_split`` takes for a policy: an object with ``predict``, or a callable
``env -> policy``, a class included (as ``evaluation.evaluate`` takes it); anything else is
refused with an error naming it, before an env is made."""

from __future__ import annotations

from typing import Any

import pytest

from prismatic_arm import protocol, vector
from prismatic_arm.controllers import BrakingController, PDBaseline

ENV_ID = protocol.EVAL_IDS[0]
#: The braking law's env: its residual on top of the exact in-the-loop law.
RESIDUAL = {"action_mode": "residual"}
#: Two short episodes: the policies differ from the first steps on.
SHORT = {"n_episodes": 2, "max_episode_steps": 40}


def _rows(res: protocol.SplitResult) -> list[tuple[Any, ...]]:
    return [(o.seed, o.settling_time, o.overshoot, o.return_, o.length) for o in res.episodes]


def test_a_controller_class_is_a_factory() -> None:
    by_class = protocol.run_split(
        BrakingController, ENV_ID, "validation", env_kwargs=RESIDUAL, **SHORT
    )
    by_lambda = protocol.run_split(
        lambda env: BrakingController(env), ENV_ID, "validation", env_kwargs=RESIDUAL, **SHORT
    )
    assert _rows(by_class) == _rows(by_lambda)
    # And it is the braking law, not the baseline (the zero residual) under another name.
    baseline = protocol.run_split(
        lambda env: PDBaseline(env, "exact"), ENV_ID, "validation", env_kwargs=RESIDUAL, **SHORT
    )
    assert _rows(by_class) != _rows(baseline)


@pytest.mark.parametrize("policy", [3, "braking", None, [BrakingController]])
def test_a_policy_that_is_neither_is_refused_before_an_env_is_made(
    policy: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    made: list[Any] = []
    monkeypatch.setattr(vector, "make_vec", lambda *a, **k: made.append(a))
    with pytest.raises(TypeError, match=r"policy must have predict\(\) or be a callable"):
        protocol.run_split(policy, ENV_ID, "validation", env_kwargs=RESIDUAL, **SHORT)
    assert made == []


def test_a_factory_that_returns_no_policy_is_refused() -> None:
    with pytest.raises(TypeError, match=r"returned 'braking', which has no predict\(\)"):
        protocol.run_split(lambda env: "braking", ENV_ID, "validation", **SHORT)
