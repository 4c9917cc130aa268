"""Text the documentation and the README take from the code and the committed results.

Each function returns Markdown; nothing here is typed by hand that the code or a results file
already says:

* :func:`env_page`: the env family's page, as Gymnasium's ``docs/_scripts/gen_mds.py`` writes
  one: a table of the spaces and the ``make`` line, the registered ids (``variants.VARIANTS``),
  the class docstring of :class:`~prismatic_arm.env.PrismaticArmEnv`, and in its Arguments
  section the keyword-argument table, generated from the fields of
  :class:`~prismatic_arm.settings.EnvSettings`.
* :func:`env_card`: the README's one-screen card, from the same sources.
* :func:`headline`: the README's headline table, from ``agents/results/results.csv`` and the
  baseline's test episodes in ``results/baseline_variants.csv``.
* :func:`time_to_solve`: the README's time to a solved policy of the headline's agents, from
  their committed learning curves.
* :func:`substitutions`: values the docs' prose quotes (``{{ name }}``), read from the package.

``python docs/_scripts/generate.py NAME`` prints one of them; ``--write`` rewrites the generated
blocks of the README and ``envs/README.md`` in place (``<!-- generated: COMMAND -->`` ...
``<!-- end generated -->``). ``tests/test_docs.py`` runs each block's command and compares the
block word for word.
"""

from __future__ import annotations

import argparse
import csv
import inspect
import math
import re
import sys
import typing
from dataclasses import MISSING, fields
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
#: A generated block: the command (group 1) and its text (group 2).
GENERATED = re.compile(r"<!-- generated: (.+?) -->\n(.*?)<!-- end generated -->", re.S)


def _env() -> Any:
    import gymnasium as gym

    import prismatic_arm  # noqa: F401  (registers the ids)

    return gym.make("PrismaticArm-v0")


def class_doc() -> str:
    """The class docstring of the env, dedented: the page's body."""
    from prismatic_arm.env import PrismaticArmEnv

    return inspect.cleandoc(PrismaticArmEnv.__doc__ or "")


def _allowed(annotation: Any) -> str:
    """The values a setting takes, from its type: the choices of a ``Literal``, else the type."""
    if typing.get_origin(annotation) is typing.Literal:
        return ", ".join(f'`"{v}"`' for v in typing.get_args(annotation))
    name = getattr(annotation, "__name__", None)
    return f"`{name}`" if name and typing.get_origin(annotation) is None else f"`{annotation}`"


def _default(value: Any) -> str:
    return f'`"{value}"`' if isinstance(value, str) else f"`{value!r}`"


def arguments_table() -> str:
    """The env's keyword arguments: every init field of ``EnvSettings`` (name, allowed values,
    default, its documentation line), then ``render_mode`` and ``make``'s horizon."""
    from prismatic_arm.env import PrismaticArmEnv
    from prismatic_arm.scenario import MAX_EPISODE_STEPS
    from prismatic_arm.settings import EnvSettings

    hints = typing.get_type_hints(EnvSettings)
    rows = ["| argument | values | default | what it sets |", "|---|---|---|---|"]
    for f in fields(EnvSettings):
        if not f.init:
            continue
        default = f.default if f.default is not MISSING else f.default_factory()  # type: ignore[misc]
        doc = str(f.metadata.get("doc", "")).replace("|", "\\|")
        cells = (_allowed(hints[f.name]), _default(default))
        values, shown = (c.replace("|", "\\|") for c in cells)  # a union's "|" in a table cell
        rows.append(f"| `{f.name}` | {values} | {shown} | {doc} |")
    modes = ", ".join(f'`"{m}"`' for m in PrismaticArmEnv.metadata["render_modes"])
    rows.append(f"| `render_mode` | {modes} | `None` | how `render()` shows a frame |")
    rows.append(
        f"| `max_episode_steps` | `int` | `{MAX_EPISODE_STEPS}` | the horizon "
        "(`gymnasium.make`'s own argument) |"
    )
    return "\n".join(rows)


def spaces_table() -> str:
    """Gymnasium's header table: the spaces of ``PrismaticArm-v0`` and its ``make`` line."""
    env = _env()
    try:
        obs = env.observation_space
        rows = [
            "| | |",
            "|---|---|",
            f"| Action Space | `{env.action_space}` |",
            f"| Observation Space | `Box(low, high, {obs.shape}, {obs.dtype})` |",
            f"| Observation low | `{_floats(obs.low)}` |",
            f"| Observation high | `{_floats(obs.high)}` |",
            '| import | `gymnasium.make("PrismaticArm-v0")` (after `import prismatic_arm`) |',
        ]
    finally:
        env.close()
    return "\n".join(rows)


def _floats(values: Any) -> str:
    return "[" + ", ".join(f"{float(v):.4g}" for v in values) + "]"


def ids_table() -> str:
    """The registered ids: ``variants.VARIANTS``, with their ``make`` kwargs and description."""
    from prismatic_arm.variants import VARIANTS

    rows = ["| id | `make` kwargs | what it is |", "|---|---|---|"]
    for v in VARIANTS:
        kwargs = ", ".join(f"{k}={val!r}" for k, val in v.kwargs.items())
        rows.append(f"| `{v.id}` | `{kwargs}` | {v.description} |")
    return "\n".join(rows)


def params_table() -> str:
    """The arm's parameters: every field of ``ArmParams``, with its default, unit and meaning."""
    from prismatic_arm.params import ArmParams

    hints = typing.get_type_hints(ArmParams)
    rows = ["| parameter | default | unit | what it is |", "|---|---|---|---|"]
    for f in fields(ArmParams):
        if not f.init:
            continue
        unit = f.metadata.get("unit", "")
        doc = str(f.metadata.get("doc", "")).replace("|", "\\|")
        doc = doc or f"one of {_allowed(hints[f.name])}"
        unit_cell = f"{unit}" if unit and unit != "1" else "—"
        rows.append(f"| `{f.name}` | {_default(f.default)} | {unit_cell} | {doc} |")
    return "\n".join(rows) + "\n"


def _sections(doc: str) -> dict[str, str]:
    """The docstring's ``## Title`` sections, by title."""
    parts = re.split(r"^## (.+)$", doc, flags=re.M)
    pairs = zip(parts[1::2], parts[2::2], strict=True)
    return {title.strip(): body.strip() for title, body in pairs}


def env_page() -> str:
    """The page of the env family, generated at build time (``docs/conf.py``)."""
    doc = class_doc()
    head, sep, rest = doc.partition("## Version History")
    if not sep:
        raise ValueError("the PrismaticArmEnv docstring has no '## Version History' section")
    body = f"{head.rstrip()}\n\n{arguments_table()}\n\n{sep}{rest}"
    return (
        "# PrismaticArm\n\n"
        "<!-- Generated by docs/_scripts/generate.py from the PrismaticArmEnv docstring, "
        "variants.VARIANTS and EnvSettings: edit those, not this file. -->\n\n"
        f"{spaces_table()}\n\n"
        "## Registered ids\n\n"
        f"{ids_table()}\n\n"
        f"{body}\n"
    )


def env_card() -> str:
    """The README's env card: ids, spaces, reward terms and episode end, from the code."""
    from prismatic_arm.variants import VARIANT_IDS

    sections = _sections(class_doc())
    rewards = sections["Rewards"].split("\n\n")
    terms = next(p for p in rewards if p.lstrip().startswith("*"))
    total = next(p for p in rewards if p.startswith("`reward ="))
    end = sections["Episode End"].split("\n\n")[0]
    ids = ", ".join(f"`{i}`" for i in VARIANT_IDS)
    return (
        f"{spaces_table()}\n\n"
        f"**Ids**: {ids}.\n\n"
        f"**Reward**. {rewards[0]}\n\n{terms}\n\n{total}\n\n"
        f"**Episode end**:\n\n{end}\n"
    )


def _trim_mean(values: list[float], cut: float = 0.25) -> float:
    """The interquartile mean, as ``scipy.stats.trim_mean(values, 0.25)`` computes it."""
    v = sorted(values)
    k = int(cut * len(v))
    kept = v[k : len(v) - k]
    return sum(kept) / len(kept)


def _mode(label: str) -> str:
    """``"law"``, or the action mode of an agent's committed training config."""
    if label.startswith("law-"):
        return "law"
    for path in sorted((ROOT / "agents").glob(f"**/{label}/**/config.yml")):
        m = re.search(r"action_mode:\s*(\w+)", path.read_text(encoding="utf-8"))
        if m:
            return m.group(1)
    raise ValueError(f"no committed config.yml says the action mode of agent {label!r}")


#: The share of the pooled test episodes meeting every criterion that counts as meeting the
#: target (the agents' target: 95 %).
TARGET_SHARE = 0.95
#: The headline's kinds of controller: (action mode, what the table calls it).
KINDS = (
    ("law", "fixed law, no network"),
    ("effort", "RL from scratch (efforts)"),
    ("residual", "residual RL on a law"),
)


def headline_rows() -> list[dict[str, str]]:
    """The pooled rows of ``agents/results/results.csv`` the headline shows, one per kind of
    :data:`KINDS` that has one: among the labels of that kind meeting every criterion on at
    least :data:`TARGET_SHARE` of the pooled test episodes, the lowest IQM multiple of the
    bang-bang bound; where none does, the highest share meeting every criterion."""
    with open(ROOT / "agents" / "results" / "results.csv", newline="", encoding="utf-8") as f:
        pooled = [r for r in csv.DictReader(f) if r["env_id"] == "all"]
    chosen = []
    for mode, _ in KINDS:
        group = [r for r in pooled if _mode(r["label"]) == mode]
        meeting = [r for r in group if float(r["target"]) >= TARGET_SHARE]
        if meeting:
            chosen.append(min(meeting, key=lambda r: float(r["bb_multiple"])))
        elif group:
            chosen.append(max(group, key=lambda r: (float(r["target"]), -float(r["bb_multiple"]))))
    return chosen


def headline() -> str:
    """At most five rows: the baseline, then one fixed law, one agent trained from scratch
    (effort mode) and one residual agent (:func:`headline_rows`)."""
    from prismatic_arm.protocol import EVAL_IDS, split_seeds

    def fmt(point: float, low: float, high: float, digits: int) -> str:
        if low == high:
            return f"{point:.{digits}f}"
        return f"{point:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"

    seeds = {str(s) for s in split_seeds("test")}
    with open(ROOT / "results" / "baseline_variants.csv", newline="", encoding="utf-8") as f:
        base = [
            r
            for r in csv.DictReader(f)
            if r["control"] == "continuous" and r["env_id"] in EVAL_IDS and r["seed"] in seeds
        ]
    if len(base) != len(EVAL_IDS) * len(seeds):
        raise ValueError("results/baseline_variants.csv lacks baseline test episodes")
    bb = [float(r["bb_multiple"]) for r in base if math.isfinite(float(r["bb_multiple"]))]
    settled = sum(r["success"] == "True" for r in base) / len(base)
    rows = [
        "| controller | kind | × t_bb (IQM) | ratio to the baseline (IQM) | settled | meets "
        "every criterion |",
        "|---|---|---|---|---|---|",
        f"| baseline (`PDBaseline`, eq. 19 with exact compensation) | law in the loop | "
        f"{_trim_mean(bb):.2f} | 1 | {settled:.2f} | — |",
    ]
    kinds = dict(KINDS)
    for best in headline_rows():
        kind = kinds[_mode(best["label"])]
        rows.append(
            f"| `{best['label']}` | {kind} | "
            f"{fmt(*(float(best[f'bb_multiple{s}']) for s in ('', '_low', '_high')), 2)} | "
            f"{fmt(*(float(best[f'ratio{s}']) for s in ('', '_low', '_high')), 3)} | "
            f"{float(best['success']):.2f} | {float(best['target']):.2f} |"
        )
    return "\n".join(rows) + "\n"


def time_to_solve() -> str:
    """The headline's trained agents' time to a solved policy (``agents/time_to_solve.py``'s
    table, from the committed learning curves, for the labels of :func:`headline_rows` that
    were trained)."""
    sys.path.insert(0, str(ROOT))
    from agents import time_to_solve as tts

    configs = tts.collect_runs()
    labels = [r["label"] for r in headline_rows() if r["label"] in configs]
    return "\n".join(tts.time_table({k: configs[k] for k in labels})) + "\n"


def bearing_summary() -> str:
    """The paragraph on bearing friction, computed from the committed ``results/bearing_*.csv``
    by the benchmark's own summary (every number in it is read from those tables)."""
    from prismatic_arm import bearing, results

    summary = getattr(results, "bearing_summary_markdown", None) or bearing.summary_markdown

    def rows(name: str) -> list[dict[str, str]]:
        path = ROOT / "results" / f"bearing_{name}.csv"
        with open(path, newline="", encoding="utf-8") as f:
            return list(csv.DictReader(f))

    text = summary(rows("manoeuvre"), rows("lengths"), rows("speeds"), rows("painleve"))
    return str(text).rstrip("\n") + "\n"


#: Modules of the package that are not public API: the benchmark command's internals.
INTERNAL_MODULES = ("__main__", "benchmark", "cli", "figures", "results")


def public_modules() -> list[str]:
    """The package's public modules: every module not named with a leading underscore."""
    import pkgutil

    import prismatic_arm

    names = [m.name for m in pkgutil.iter_modules(prismatic_arm.__path__)]
    public = [n for n in sorted(names) if not n.startswith("_") and n not in INTERNAL_MODULES]
    return [f"prismatic_arm.{n}" for n in public]


def api_page() -> str:
    """The API reference: autodoc of every public module, found at build time."""
    parts = [
        "# API reference\n",
        "<!-- Generated by docs/_scripts/generate.py: one section per public module. -->\n",
    ]
    for name in public_modules():
        parts.append(f"## `{name}`\n\n```{{eval-rst}}\n.. automodule:: {name}\n```\n")
    return "\n".join(parts)


def substitutions() -> dict[str, str]:
    """Values that the docs' prose quotes as ``{{ name }}``, read from the package."""
    from prismatic_arm import protocol, scenario
    from prismatic_arm.variants import VARIANT_IDS

    return {
        "dt": f"{scenario.DT:g}",
        "max_episode_steps": f"{scenario.MAX_EPISODE_STEPS}",
        "horizon_s": f"{scenario.MAX_EPISODE_STEPS * scenario.DT:g}",
        "n_ids": f"{len(VARIANT_IDS)}",
        "n_episodes": f"{protocol.N_EPISODES}",
        "n_eval_ids": f"{len(protocol.EVAL_IDS)}",
        "training_seed_end": f"{protocol.TRAINING_SEEDS[1]:,}",
        "validation_seed": f"{protocol.SPLITS['validation'][0]:,}",
        "test_seed": f"{protocol.SPLITS['test'][0]:,}",
        "speedup_share": f"{protocol.SPEEDUP_SHARE:g}",
        "overshoot_bands": f"{protocol.OVERSHOOT_ALLOWANCE_BANDS:g}",
        "final_error_bands": f"{protocol.FINAL_ERROR_BANDS:g}",
        "final_window_s": f"{protocol.FINAL_WINDOW_S:g}",
    }


COMMANDS = {
    "env-page": env_page,
    "env-card": env_card,
    "headline": headline,
    "time-to-solve": time_to_solve,
    "ids": lambda: ids_table() + "\n",
}


#: The committed files with generated blocks.
GENERATED_FILES = (README, ROOT / "envs" / "README.md")


def write_blocks(path: Path) -> bool:
    """Rewrite the generated blocks of ``path`` from their commands; True if anything changed."""
    text = path.read_text(encoding="utf-8")

    def block(m: re.Match[str]) -> str:
        name = m.group(1).split()[-1]
        return f"<!-- generated: {m.group(1)} -->\n{COMMANDS[name]()}<!-- end generated -->"

    new = GENERATED.sub(block, text)
    if new != text:
        path.write_text(new, encoding="utf-8")
    return new != text


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("name", nargs="?", choices=sorted(COMMANDS))
    parser.add_argument("--write", action="store_true", help="rewrite the generated blocks")
    args = parser.parse_args(argv)
    if args.write:
        for path in GENERATED_FILES:
            done = "rewritten" if write_blocks(path) else "unchanged"
            print(f"{path.relative_to(ROOT)} {done}")
    elif args.name:
        sys.stdout.write(COMMANDS[args.name]())
    else:
        parser.error("give a NAME or --write")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
