"""Run a grid of training runs (algorithms × ids × seeds × hyperparameters) as Ray Tune trials.

From the repository root, with the ``sb3`` and ``sweep`` extras::

    python agents/sweep.py agents/sweeps/ppo-residual.yml                 # on this machine
    python agents/sweep.py agents/sweeps/ppo-residual.yml --address auto  # on a Ray cluster
    python agents/sweep.py agents/sweeps/ppo-residual.yml --resume        # continue it

A sweep file (YAML) names the grid and the stages of each trial::

    name: ppo-residual              # the experiment folder: <storage>/<name>
    storage: runs/sweeps            # relative to the repository root, or absolute / a URI
    cpus_per_trial: 1               # Ray resources of one trial (torch runs on one thread)
    eval_freq: 200000               # validation every N env steps (agents/train.py --eval-freq)
    eval_episodes: 100              # validation episodes per id
    grid:                           # Tune's grid_search over each list
      algo: [ppo]
      env: [PrismaticArm-RandomIC3-v0]
      seed: [0, 1, 2, 3, 4]
      hyperparams: [{}]             # overrides of the hyperparameter entry, one dict per point
    env_kwargs: {action_mode: residual, residual_scale: 0.35, max_episode_steps: 500}
    stages:                         # run in order; each continues the previous stage's model
      - {conf: agents/hyperparams/ppo.yml, n_timesteps: 1000000}
      - {conf: agents/hyperparams/ppo.yml, n_timesteps: 1000000, hyperparams: {learning_rate: 1e-4}}

A stage's ``conf`` may name the trial's algorithm as ``{algo}`` (``agents/hyperparams/{algo}.yml``).
A later stage continues the previous stage's final model (``model.zip``), or with ``start: best``
its best validation checkpoint (``best_model.zip``: for learners whose final policy may be worse
than an earlier one).
Each trial runs ``agents/train.py``'s ``main`` once per stage, in the run folder
``<storage>/<name>/runs/<algo>_<env>_<seed>_hp<k>/stage<j>``; after every validation it reports
the validation row (``prismatic_arm.protocol``: shares settled / meeting the target / on target,
median ratio to the baseline) to Tune with a checkpoint (the model, its ``VecNormalize``
statistics and the stage reached). ``--resume`` restores the experiment with
``Tuner.restore``: finished trials keep their results, unfinished and errored ones continue from
their latest checkpoint, not from scratch. When the grid is done, ``<storage>/<name>/results.md``
and ``results.csv`` hold one row per trial: its best validation row (last stage) and its run
folder. Nothing here touches the test episodes: ``agents/evaluate.py`` runs those on the
policies chosen from this table.

Ray runs locally (``ray.init()`` with this machine's CPUs) unless ``--address`` names a
cluster (``auto``: the cluster this machine belongs to; ``ray://host:10001``: a remote one).
Called as ``main(argv)`` in a process whose Ray is already started (with ``runtime_env()``),
it runs on that Ray and leaves it running.
On a cluster every node needs the package installed and this repository at the same path (the
trials put its root on ``PYTHONPATH`` to import ``agents/``), and ``storage`` must be a path
every node sees (a shared file system or a bucket URI).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import shutil
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import yaml  # noqa: E402

from agents.common import UserError, read_yaml, run_script  # noqa: E402

#: Keys a sweep file may hold, and those it must.
SWEEP_KEYS = {
    "name",
    "storage",
    "cpus_per_trial",
    "eval_freq",
    "eval_episodes",
    "eval_max_episode_steps",
    "grid",
    "env_kwargs",
    "stages",
}
REQUIRED_KEYS = {"name", "grid", "stages"}
GRID_KEYS = {"algo", "env", "seed", "hyperparams"}
STAGE_KEYS = {"conf", "n_timesteps", "hyperparams", "env_kwargs", "start"}
#: What a later stage continues: the previous stage's final model, or its best checkpoint.
STAGE_STARTS = {"last": "model.zip", "best": "best_model.zip"}
STATE_FILE = "sweep_state.json"


def load_sweep(path: str | Path) -> dict[str, Any]:
    """A sweep file, validated: unknown or missing keys and empty grids raise ``ValueError``, a
    missing file or bad YAML ``agents.common.UserError`` (a ``ValueError`` too), naming what is
    wrong."""
    spec = read_yaml(path)
    if not isinstance(spec, dict):
        raise ValueError(f"{path}: a sweep file is a mapping, got {type(spec).__name__}")
    unknown = set(spec) - SWEEP_KEYS
    missing = REQUIRED_KEYS - set(spec)
    if unknown or missing:
        raise ValueError(f"{path}: unknown keys {sorted(unknown)}, missing keys {sorted(missing)}")
    grid = spec["grid"]
    if (
        not isinstance(grid, dict)
        or set(grid) - GRID_KEYS
        or not {"algo", "env", "seed"} <= set(grid)
    ):
        raise ValueError(f"{path}: grid needs algo, env, seed (and may have hyperparams)")
    for key, values in grid.items():
        if not isinstance(values, list) or not values:
            raise ValueError(f"{path}: grid.{key} must be a non-empty list")
    stages = spec["stages"]
    if not isinstance(stages, list) or not stages:
        raise ValueError(f"{path}: stages must be a non-empty list")
    for stage in stages:
        if not isinstance(stage, dict) or "conf" not in stage:
            raise ValueError(f"{path}: every stage needs a conf (hyperparameter file)")
        if set(stage) - STAGE_KEYS:
            raise ValueError(
                f"{path}: unknown stage keys {sorted(set(stage) - STAGE_KEYS)}; a stage has "
                f"{sorted(STAGE_KEYS)}"
            )
        if stage.get("start", "last") not in STAGE_STARTS:
            raise ValueError(
                f"{path}: a stage's start is one of {sorted(STAGE_STARTS)}, got {stage['start']!r}"
            )
    spec.setdefault("storage", "runs/sweeps")
    spec.setdefault("cpus_per_trial", 1)
    spec.setdefault("eval_freq", 200_000)
    spec.setdefault("eval_episodes", 100)
    spec.setdefault("env_kwargs", {})
    grid.setdefault("hyperparams", [{}])
    return spec


def trial_name(config: dict[str, Any]) -> str:
    """The trial's folder name: ``<algo>_<env>_<seed>_hp<k>``."""
    return f"{config['algo']}_{config['env']}_{config['seed']}_hp{config['hp_index']}"


def stage_argv(
    spec: dict[str, Any], config: dict[str, Any], stage: int, out: Path, previous: Path | None
) -> list[str]:
    """The ``agents/train.py`` command line of one stage of a trial."""
    st = spec["stages"][stage]
    argv = [
        "--algo",
        str(config["algo"]),
        "--env",
        str(config["env"]),
        "--seed",
        str(config["seed"]),
        "--conf-file",
        str(_path(str(st["conf"]).format(algo=config["algo"]))),
        "--eval-freq",
        str(spec["eval_freq"]),
        "--eval-episodes",
        str(spec["eval_episodes"]),
        "--save-freq",
        "0",
        "--no-progress",
        "--out",
        str(out),
    ]
    if spec.get("eval_max_episode_steps"):
        argv += ["--eval-max-episode-steps", str(int(spec["eval_max_episode_steps"]))]
    if "n_timesteps" in st:
        argv += ["-n", str(int(st["n_timesteps"]))]
    overrides = {**spec["grid"]["hyperparams"][config["hp_index"]], **st.get("hyperparams", {})}
    if overrides:
        argv += ["--hyperparams", *(f"{k}:{v!r}" for k, v in overrides.items())]
    kwargs = {**spec["env_kwargs"], **st.get("env_kwargs", {})}
    if kwargs:
        argv += ["--env-kwargs", *(f"{k}:{v!r}" for k, v in kwargs.items())]
    if previous is not None:
        argv += ["--trained-agent", str(previous / STAGE_STARTS[st.get("start", "last")])]
    return argv


def _path(p: str | Path) -> Path:
    q = Path(p)
    return q if q.is_absolute() else ROOT / q


def run_trial(config: dict[str, Any]) -> None:
    """The Tune trainable: every stage of one trial, resumed from Tune's checkpoint if any."""
    from ray import tune

    from agents import train

    spec = config["spec"]
    folder = Path(config["experiment"]) / "runs" / trial_name(config)
    folder.mkdir(parents=True, exist_ok=True)
    state: dict[str, Any] = {"stage": 0, "in_progress": False}
    checkpoint = tune.get_checkpoint()
    if checkpoint is not None:
        with checkpoint.as_directory() as d:
            state = json.loads((Path(d) / STATE_FILE).read_text())
            if state["in_progress"]:
                # The stage in progress continues from its latest model and statistics.
                last = folder / f"stage{state['stage']}" / "last"
                last.mkdir(parents=True, exist_ok=True)
                for name in ("model.zip", "vecnormalize.pkl"):
                    if (Path(d) / name).exists():
                        shutil.copy2(Path(d) / name, last / name)
    for stage in range(int(state["stage"]), len(spec["stages"])):
        out = folder / f"stage{stage}"
        previous = folder / f"stage{stage - 1}" if stage > 0 else None
        argv = stage_argv(spec, config, stage, out, previous)
        last_row: dict[str, float] = {}

        def report(
            row: dict[str, Any], run: Path, stage: int = stage, last_row: dict = last_row
        ) -> None:
            last_row.update({k: float(v) for k, v in row.items()})
            _report(tune, run / "last", {**last_row, "stage": float(stage)}, stage, True)

        resuming = state["in_progress"] and stage == state["stage"]
        resume = out if resuming else None
        train.main(argv, report=report, resume=resume)
        # The stage is done: a checkpoint that says so, so a resumed trial starts the next one.
        _report(tune, out / "last", {**last_row, "stage": float(stage + 1)}, stage + 1, False)


def _report(
    tune: Any, last: Path, metrics: dict[str, float], stage: int, in_progress: bool
) -> None:
    """Report ``metrics`` with a checkpoint of ``last`` (model, statistics) and the state: the
    stage to run next, and whether it is under way (then ``last`` is where it continues)."""
    last.mkdir(parents=True, exist_ok=True)
    with open(last / STATE_FILE, "w") as f:
        json.dump({"stage": stage, "in_progress": in_progress}, f)
    tune.report(metrics, checkpoint=tune.Checkpoint.from_directory(str(last)))


def param_space(spec: dict[str, Any], experiment: Path) -> dict[str, Any]:
    from ray import tune

    grid = spec["grid"]
    return {
        "algo": tune.grid_search(list(grid["algo"])),
        "env": tune.grid_search(list(grid["env"])),
        "seed": tune.grid_search([int(s) for s in grid["seed"]]),
        "hp_index": tune.grid_search(list(range(len(grid["hyperparams"])))),
        "spec": spec,
        "experiment": str(experiment),
    }


def write_results(spec: dict[str, Any], experiment: Path) -> list[dict[str, Any]]:
    """``results.csv`` / ``results.md``: one row per trial of the grid, its best validation row of
    the last stage (``best.yml``, written by ``agents/train.py``), read from the run folders."""
    grid = spec["grid"]
    rows = []
    last = len(spec["stages"]) - 1
    for algo in grid["algo"]:
        for env in grid["env"]:
            for seed in grid["seed"]:
                for k in range(len(grid["hyperparams"])):
                    cfg = {"algo": algo, "env": env, "seed": seed, "hp_index": k}
                    run = experiment / "runs" / trial_name(cfg) / f"stage{last}"
                    row: dict[str, Any] = {**cfg, "hyperparams": json.dumps(grid["hyperparams"][k])}
                    best = run / "best.yml"
                    if best.exists():
                        row.update(yaml.safe_load(best.read_text()))
                        row["status"] = "done" if (run / "model.zip").exists() else "running"
                    else:
                        row["status"] = "missing"
                    row["run"] = str(run)
                    rows.append(row)
    fields: list[str] = []
    for row in rows:
        fields += [k for k in row if k not in fields]
    with open(experiment / "results.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    cols = ["algo", "env", "seed", "hp_index", "status", "timesteps", "success", "meets"]
    cols += ["on_target", "target", "median_ratio", "median_bb_multiple"]
    lines = [
        f"# Sweep `{spec['name']}`: best validation evaluation of each trial",
        "",
        "Validation episodes of `prismatic_arm.protocol` (every fixed-I_C3 id, "
        f"{spec['eval_episodes']} episodes each), the last stage's best evaluation. Shares of "
        "episodes; ratio: largest settling time over the baseline's on the same episode.",
        "",
        "| " + " | ".join(cols) + " |",
        "|" + "---|" * len(cols),
    ]
    for row in rows:
        cells = []
        for c in cols:
            v = row.get(c, "")
            cells.append(f"{v:.3g}" if isinstance(v, float) else str(v))
        lines.append("| " + " | ".join(cells) + " |")
    (experiment / "results.md").write_text("\n".join(lines) + "\n")
    return rows


def runtime_env() -> dict[str, Any]:
    """Ray's runtime environment for the trials: they import agents/ from the repository root
    (the package itself is installed)."""
    path = os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH", "")) if p)
    return {"env_vars": {"PYTHONPATH": path}}


def main(argv: list[str] | None = None) -> Path:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("sweep", help="sweep file (YAML), e.g. agents/sweeps/ppo-residual.yml")
    p.add_argument("--address", default=None, help="Ray cluster address (default: local Ray)")
    p.add_argument("--resume", action="store_true", help="continue an interrupted sweep")
    p.add_argument("--num-cpus", type=int, default=None, help="CPUs of the local Ray")
    p.add_argument("--debug", action="store_true", help="show the traceback of a user error")
    args = p.parse_args(argv)

    try:
        spec = load_sweep(args.sweep)
    except ValueError as e:
        raise UserError(str(e)) from e
    import ray
    from ray import tune

    storage = str(spec["storage"])
    storage_path = storage if "://" in storage else str(_path(storage))
    experiment = Path(storage_path) / str(spec["name"])
    # A Ray already started in this process (a notebook, a test session) is used as it is: it
    # must have been started with runtime_env() for the trials to import agents/.
    started = not ray.is_initialized()
    if started and args.address:
        ray.init(address=args.address, runtime_env=runtime_env())
    elif started:
        ray.init(num_cpus=args.num_cpus, include_dashboard=False, runtime_env=runtime_env())
    trainable = tune.with_resources(run_trial, {"cpu": float(spec["cpus_per_trial"])})
    if args.resume:
        if not tune.Tuner.can_restore(str(experiment)):
            raise SystemExit(f"nothing to resume at {experiment}")
        tuner = tune.Tuner.restore(str(experiment), trainable, resume_errored=True)
    else:
        tuner = tune.Tuner(
            trainable,
            param_space=param_space(spec, experiment),
            run_config=tune.RunConfig(
                name=str(spec["name"]),
                storage_path=storage_path,
                checkpoint_config=tune.CheckpointConfig(num_to_keep=1),
                failure_config=tune.FailureConfig(max_failures=0),
            ),
        )
    results = tuner.fit()
    write_results(spec, experiment)
    errors = [results[i].error for i in range(len(results)) if results[i].error is not None]
    if started:
        ray.shutdown()
    print(f"{len(results)} trials, {len(errors)} errored -> {experiment / 'results.md'}")
    if errors:
        raise SystemExit(f"{len(errors)} trials errored; first: {errors[0]!r}")
    return experiment


if __name__ == "__main__":
    sys.exit(run_script(main))
