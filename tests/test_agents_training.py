"""agents/train.py as smoke tests: each algorithm for a few hundred steps from a copy of its
committed hyperparameter entry with tiny rollout and batch sizes (long runs belong to the
sweeps); the run folder is a policy that the protocol evaluates on its own features.
"""

from __future__ import annotations

import csv
import inspect
import math
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
import yaml

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.vec_env import VecNormalize  # noqa: E402

import prismatic_arm  # noqa: E402
from agents import common, train  # noqa: E402
from agents.policy import TrainedPolicy, load_policy  # noqa: E402
from agents.wrappers import Feature, GainActions  # noqa: E402
from prismatic_arm import protocol  # noqa: E402

torch.set_num_threads(1)

HYPERPARAM_FILES = sorted(p.stem for p in common.HYPERPARAMS_DIR.glob("*.yml"))
ENV_KWARGS = ["action_mode:residual", "residual_scale:0.35", "max_episode_steps:100"]
#: Validation during the smoke runs: one episode per id, 200 steps.
SMOKE_EVAL = ["--eval-episodes", "1", "--eval-max-episode-steps", "200"]
#: Keys rl-baselines3-zoo reads itself (the rest go to the algorithm's constructor).
ZOO_KEYS = {
    "n_timesteps", "policy", "n_envs", "normalize", "env_wrapper", "frame_stack", "callback",
    "vec_env_wrapper", "noise_type", "noise_std", "monitor_kwargs",
}  # fmt: skip
TINY = {
    "ppo": {"n_envs": 2, "n_steps": 64, "batch_size": 64, "n_epochs": 1},
    "sac": {"learning_starts": 100, "batch_size": 32, "buffer_size": 1000},
    "td3": {"learning_starts": 100, "batch_size": 32, "buffer_size": 1000},
}


def _tiny_entry(tmp_path: Path, algo: str, env_id: str = "PrismaticArm-v0") -> tuple[dict, Path]:
    """A copy of ``algo``'s committed PrismaticArm-v0 entry with :data:`TINY` sizes, written as
    the ``env_id`` entry of a hyperparameter file in ``tmp_path``: (entry, file)."""
    raw = common.read_hyperparams(common.HYPERPARAMS_DIR / f"{algo}.yml", "PrismaticArm-v0")
    raw.update(TINY[algo])
    conf = tmp_path / f"{algo}.yml"
    conf.write_text(yaml.safe_dump({env_id: raw}))
    return raw, conf


def _smoke_episode_length(policy: TrainedPolicy) -> int:
    """The length of one validation episode of 50 steps of ``policy`` through the protocol."""
    res = protocol.run_split(
        policy, protocol.EVAL_IDS[0], "validation", 1, policy.env_kwargs, max_episode_steps=50
    )
    return res.episodes[0].length


# ---- Hyperparameter files ----


@pytest.mark.parametrize("name", HYPERPARAM_FILES)
def test_hyperparameter_files_cover_every_id_with_zoo_keys_only(name: str) -> None:
    with open(common.HYPERPARAMS_DIR / f"{name}.yml") as f:
        table = yaml.safe_load(f)
    # Registered ids only, and every id the committed configurations train or are evaluated on.
    assert set(table) <= set(prismatic_arm.VARIANT_IDS)
    assert {*protocol.EVAL_IDS, "PrismaticArm-v0", "PrismaticArm-RandomIC3-v0"} <= set(table)
    algo = common.algo_class(name.split("_")[0])

    accepted = set(inspect.signature(algo.__init__).parameters) | ZOO_KEYS
    for env_id, entry in table.items():
        assert set(entry) <= accepted, (env_id, set(entry) - accepted)
        hp = common.preprocess(entry)
        assert hp.n_timesteps > 0 and "policy" in hp.algo_kwargs
        for wrapper, _ in hp.wrappers:  # every feature named is one of agents.wrappers
            assert issubclass(common.import_name(wrapper), Feature), wrapper


def test_env_kwargs_parse_like_the_zoo() -> None:
    kw = common.parse_env_kwargs(["action_mode:residual", "residual_scale:0.4", "x:'a'"])
    assert kw == {"action_mode": "residual", "residual_scale": 0.4, "x": "a"}
    with pytest.raises(ValueError):
        common.parse_env_kwargs(["no_colon"])


# ---- Training (smoke) ----


@pytest.mark.parametrize("algo", ["ppo", "sac", "td3"])
def test_training_script_runs_and_writes_its_run_folder(algo: str, tmp_path: Path) -> None:
    raw, conf = _tiny_entry(tmp_path, algo)
    run = tmp_path / "run"
    argv = ["--algo", algo, "--env", "PrismaticArm-v0", "--seed", "3", "-n", "300"]
    argv += ["--conf-file", str(conf), "--out", str(run), "--eval-freq", "200", *SMOKE_EVAL]
    argv += ["--save-freq", "200", "--no-progress"]
    train.main(argv + ["--env-kwargs", *ENV_KWARGS])
    for name in ("config.yml", "model.zip", "vecnormalize.pkl", "learning_curve.png", "best.yml"):
        assert (run / name).is_file(), name
    assert list((run / "checkpoints").glob("*.zip"))
    cfg = common.load_config(run)
    assert cfg["seed"] == 3 and cfg["env_kwargs"]["action_mode"] == "residual"
    assert cfg["eval"]["split"] == "validation" and cfg["steps_per_s"] > 0
    with open(run / "learning_curve.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) >= 2 and rows[0].keys() == set(train.CURVE_FIELDS)
    assert all(0.0 <= float(r["success"]) <= 1.0 for r in rows)
    assert all(math.isfinite(float(r["median_ratio"])) for r in rows)
    # The run folder is a policy: it loads and goes through the protocol on its own features.
    policy = load_policy(run)
    assert policy.env_kwargs == {"action_mode": "residual", "residual_scale": 0.35}
    assert [n for n, _ in policy.wrappers] == [
        n for n, _ in common.wrapper_specs(raw["env_wrapper"])
    ]
    assert _smoke_episode_length(policy) == 50


def test_training_refuses_seeds_of_the_held_out_episodes(tmp_path: Path) -> None:
    argv = ["--algo", "ppo", "--env", "PrismaticArm-v0", "--seed", str(999_990)]
    argv += ["--out", str(tmp_path / "run"), "--no-progress"]
    with pytest.raises(ValueError, match="training range"):
        train.main(argv + ["--env-kwargs", *ENV_KWARGS])


def test_ppo_trains_on_the_native_vector_env_and_resumes(tmp_path: Path) -> None:
    pytest.importorskip("prismatic_arm.sb3")
    raw, conf = _tiny_entry(tmp_path, "ppo")
    run = tmp_path / "run"
    argv = ["--algo", "ppo", "--env", "PrismaticArm-v0", "-n", "256", "--conf-file", str(conf)]
    argv += ["--out", str(run), "--eval-freq", "128", *SMOKE_EVAL, "--save-freq", "0"]
    argv += ["--no-progress", "--env-kwargs", *ENV_KWARGS]
    reported: list[dict] = []
    train.main(argv, report=lambda row, _run: reported.append(row))
    assert (run / "model.zip").is_file() and (run / "vecnormalize.pkl").is_file()
    assert list((run / "monitor").glob("*.monitor.csv"))
    assert [r["timesteps"] for r in reported] == [128, 256, 256]
    assert (run / "last" / "model.zip").is_file()
    # Resuming with a larger budget continues the step counter from the last evaluation.
    argv[argv.index("-n") + 1] = "512"
    train.main(argv, report=lambda row, _run: reported.append(row), resume=run)
    assert [r["timesteps"] for r in reported[3:]] == [384, 512, 512]
    with open(run / "learning_curve.csv") as f:
        assert [int(r["timesteps"]) for r in csv.DictReader(f)] == [128, 256, 256, 384, 512, 512]


def test_training_arms_set_by_env_kwargs_leave_the_evaluated_ids_as_registered(
    tmp_path: Path,
) -> None:
    # An I_C3 range (and any arm keyword) sets the training arms only: the periodic evaluation
    # and the policy run each evaluated id's own arm, paired with the baseline's episodes.
    _, conf = _tiny_entry(tmp_path, "ppo", "PrismaticArm-RandomIC3-v0")
    run = tmp_path / "run"
    argv = ["--algo", "ppo", "--env", "PrismaticArm-RandomIC3-v0", "-n", "128"]
    argv += ["--conf-file", str(conf), "--out", str(run), "--eval-freq", "128", *SMOKE_EVAL]
    argv += ["--save-freq", "0", "--no-progress", "--env-kwargs", *ENV_KWARGS]
    reported: list[dict] = []
    train.main(argv + ["I_C3:(0.0,0.05)", "m3:0.25"], report=lambda row, _run: reported.append(row))
    assert [r["timesteps"] for r in reported] == [128, 128]
    assert common.load_config(run)["env_kwargs"]["I_C3"] == [0.0, 0.05]
    policy = load_policy(run)
    assert policy.env_kwargs == {"action_mode": "residual", "residual_scale": 0.35}
    assert set(common.TRAINING_ONLY_ENV_KWARGS) >= {"I_C3", "m3", "mu", "start", "target"}


def test_training_continues_a_best_checkpoint_with_its_own_statistics(tmp_path: Path) -> None:
    # --trained-agent best_model.zip: the statistics saved with that checkpoint
    # (best_vecnormalize.pkl), not the final model's (vecnormalize.pkl).
    raw, conf = _tiny_entry(tmp_path, "ppo")
    first = tmp_path / "first"
    argv = ["--algo", "ppo", "--env", "PrismaticArm-v0", "-n", "128", "--conf-file", str(conf)]
    argv += [*SMOKE_EVAL, "--eval-freq", "128", "--save-freq", "0", "--no-progress"]
    argv += ["--env-kwargs", *ENV_KWARGS]
    train.main([*argv, "--out", str(first)])
    venv = train.make_train_env(
        "PrismaticArm-v0", 2, 0, common.parse_env_kwargs(ENV_KWARGS),
        common.preprocess(raw).wrappers, tmp_path / "monitor",
    )  # fmt: skip

    def stats(path: Path) -> VecNormalize:
        return VecNormalize.load(str(path), venv)

    marked = stats(first / "best_vecnormalize.pkl")
    marked.obs_rms.count = 1e9  # a count no training reaches: which statistics continued
    marked.save(str(first / "best_vecnormalize.pkl"))

    def count(start: str) -> float:
        run = tmp_path / start
        train.main([*argv, "--out", str(run), "--trained-agent", str(first / start)])
        return float(stats(run / "vecnormalize.pkl").obs_rms.count)

    assert 1e9 < count("best_model.zip") < 1e9 + 1e4
    assert count("model.zip") < 1e4


def test_sac_trains_in_effort_mode_from_its_committed_entry(tmp_path: Path) -> None:
    # Effort mode: no law in the loop, the network's action is the three efforts; the entry's
    # low entropy target (the exploration noise below the settling band) reaches SAC.
    raw = common.read_hyperparams(common.HYPERPARAMS_DIR / "sac_effort.yml", "PrismaticArm-v0")
    assert raw["target_entropy"] == -9.0
    raw.update(TINY["sac"])
    conf = tmp_path / "sac_effort.yml"
    conf.write_text(yaml.safe_dump({"PrismaticArm-v0": raw}))
    run = tmp_path / "run"
    argv = ["--algo", "sac", "--env", "PrismaticArm-v0", "--seed", "3", "-n", "300"]
    argv += ["--conf-file", str(conf), "--out", str(run), "--eval-freq", "200", *SMOKE_EVAL]
    argv += ["--save-freq", "0", "--no-progress"]
    train.main(argv + ["--env-kwargs", "action_mode:effort", "max_episode_steps:100"])
    policy = load_policy(run)
    assert policy.env_kwargs == {"action_mode": "effort"}
    assert policy.model.action_space.shape == (3,)  # the network's action is the efforts
    assert float(policy.model.target_entropy) == -9.0
    assert 0 < _smoke_episode_length(policy) <= 50  # untrained in effort mode: may leave travel


@pytest.mark.parametrize("algo", list(common.SBX_ALGOS))
def test_sbx_learners_train_from_their_committed_entries(algo: str, tmp_path: Path) -> None:
    # sbx (SB3's API on JAX) through the same script: run folder, validation, a policy that
    # loads and goes through the protocol on its own features.
    pytest.importorskip("sbx")
    path = common.HYPERPARAMS_DIR / f"{algo}_effort.yml"  # TQC takes SAC's entry
    if not path.exists():
        path = common.HYPERPARAMS_DIR / "sbx-sac_effort.yml"
    entry = common.read_hyperparams(path, "PrismaticArm-v0")
    entry.update({**TINY["sac"], "n_envs": 2, "policy_kwargs": "dict(net_arch=[16, 16])"})
    conf = tmp_path / "entry.yml"
    conf.write_text(yaml.safe_dump({"PrismaticArm-v0": entry}))
    run = tmp_path / "run"
    argv = ["--algo", algo, "--env", "PrismaticArm-v0", "--seed", "3", "-n", "300"]
    argv += ["--conf-file", str(conf), "--out", str(run), "--eval-freq", "200", *SMOKE_EVAL]
    argv += ["--save-freq", "0", "--no-progress"]
    train.main(argv + ["--env-kwargs", "action_mode:effort", "max_episode_steps:100"])
    assert (run / "model.zip").is_file() and (run / "best.yml").is_file()
    policy = load_policy(run)
    assert type(policy.model) is common.algo_class(algo)
    assert policy.model.action_space.shape == (3,)
    assert 0 < _smoke_episode_length(policy) <= 50


def test_unknown_and_missing_learners_are_user_errors(monkeypatch: pytest.MonkeyPatch) -> None:
    with pytest.raises(common.UserError, match="unknown algo 'a2c'"):
        common.algo_class("a2c")
    monkeypatch.setitem(sys.modules, "sbx", None)  # as if sbx-rl were not installed
    with pytest.raises(common.UserError, match=r"needs sbx-rl: pip install"):
        common.algo_class("sbx-sac")


def test_sac_actor_init_starts_from_the_gain_law_and_round_trips(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # actor_init: the new actor's mean layer zeroed (deterministic action 0, the GainActions
    # law) and its log-std set; recorded in config.yml and not applied again on resume.
    # actor_lr_scale: the actor's rate a multiple of the critic's, on every start and resume.
    actor_init = {"mu_scale": 0.0, "log_std": -3.5}
    raw = common.read_hyperparams(common.HYPERPARAMS_DIR / "sac.yml", "PrismaticArm-v0")
    raw.update(TINY["sac"])
    conf = tmp_path / "sac.yml"
    conf.write_text(yaml.safe_dump({"PrismaticArm-v0": raw}))
    inits: list[dict] = []
    scaled: list = []

    def counted_init(model, **kwargs):  # type: ignore[no-untyped-def]
        inits.append(kwargs)
        common.init_actor_output(model, **kwargs)

    def counted_scale(model, scale):  # type: ignore[no-untyped-def]
        scaled.append(model)
        common.scale_actor_learning_rate(model, scale)

    monkeypatch.setattr(train, "init_actor_output", counted_init)
    monkeypatch.setattr(train, "scale_actor_learning_rate", counted_scale)
    base = ["--algo", "sac", "--env", "PrismaticArm-v0", "--seed", "3", "--conf-file", str(conf)]
    base += ["--eval-freq", "200", *SMOKE_EVAL, "--save-freq", "0", "--no-progress"]
    base += ["--env-kwargs", *ENV_KWARGS]
    # Step 0 (no training): the policy is the law, with the chosen std.
    run0 = tmp_path / "step0"
    train.main(
        base + ["--out", str(run0), "-params", f"actor_init:{actor_init!r}", "n_timesteps:0"]
    )
    assert inits == [actor_init] and not scaled
    policy = load_policy(run0)
    obs = np.stack([policy.model.observation_space.sample() for _ in range(64)])
    action, _ = policy.model.predict(obs, deterministic=True)
    assert action.shape == (64, GainActions.ACTION_DIM) and np.abs(action).max() < 1e-6
    with torch.no_grad():
        mean, log_std, _ = policy.model.actor.get_action_dist_params(torch.as_tensor(obs))
    assert float(mean.abs().max()) < 1e-6
    assert torch.allclose(log_std, torch.full_like(log_std, -3.5))
    # Trained, then resumed: config.yml keeps the options, the resumed actor is the saved one
    # (not re-initialised) and trains at the scaled rate again.
    run = tmp_path / "run"
    argv = base + ["--out", str(run), "-n", "300", "-params", f"actor_init:{actor_init!r}"]
    argv += ["actor_lr_scale:0.01", "learning_rate:0.001"]
    train.main(argv)
    assert len(inits) == 2 and len(scaled) == 1
    model = scaled[-1]
    assert model.actor.optimizer.param_groups[0]["lr"] == pytest.approx(1e-5)
    assert model.critic.optimizer.param_groups[0]["lr"] == pytest.approx(1e-3)
    cfg = common.load_config(run)
    assert cfg["hyperparams"]["actor_init"] == actor_init
    hp = common.preprocess(cfg["hyperparams"])
    assert hp.actor_init == actor_init and hp.actor_lr_scale == 0.01
    assert "actor_init" not in hp.algo_kwargs and "actor_lr_scale" not in hp.algo_kwargs
    saved = common.ALGOS["sac"].load(run / "last" / "model.zip", device="cpu").actor
    assert float(saved.mu.weight.detach().abs().max()) > 0  # trained away from zero
    argv[argv.index("-n") + 1] = "400"
    train.main(argv, resume=run)
    assert len(inits) == 2 and len(scaled) == 2  # not re-initialised, rate scaled again
    assert scaled[-1].actor.optimizer.param_groups[0]["lr"] == pytest.approx(1e-5)
    assert common.load_config(run)["hyperparams"]["actor_lr_scale"] == 0.01
    with open(run / "learning_curve.csv") as f:
        assert [int(r["timesteps"]) for r in csv.DictReader(f)] == [200, 300, 400]


def test_actor_init_is_checked_and_sac_only() -> None:
    raw = common.read_hyperparams(common.HYPERPARAMS_DIR / "sac.yml", "PrismaticArm-v0")
    assert common.preprocess(raw).actor_init is None  # the zoo file keeps SB3's initialisation
    raw["actor_init"] = "dict(mu_scale=0.1)"
    assert common.preprocess(raw).actor_init == {"mu_scale": 0.1}
    raw["actor_init"] = {"scale": 0.0}
    with pytest.raises(ValueError, match="actor_init"):
        common.preprocess(raw)
    env = gym.make("PrismaticArm-v0", action_mode="residual")

    ppo = PPO("MlpPolicy", env, n_steps=64, device="cpu")
    with pytest.raises(ValueError, match="SAC only"):
        common.init_actor_output(ppo, mu_scale=0.0)
    with pytest.raises(ValueError, match="SAC only"):
        common.scale_actor_learning_rate(ppo, 0.1)
    raw["actor_init"] = {"mu_scale": 0.0}
    raw["actor_lr_scale"] = 0.0
    with pytest.raises(ValueError, match="actor_lr_scale"):
        common.preprocess(raw)
