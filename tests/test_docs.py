"""The README and the documentation say what the code says, and their examples run.

* every Python block of the README, of ``envs/README.md``, ``agents/README.md``, the
  documentation's pages and the env's docstring runs as written, each in a fresh interpreter;
* every generated block is what its command prints, word for word;
* the env's page is its docstring, with the keyword-argument table of ``EnvSettings``' fields;
* the results pages include the results files rather than copy them;
* no history, and no absolute path of a machine, in the product's text.

The documentation's build itself (``scripts/docs.sh``, warnings as errors) runs in ``.ci/run``.
"""

from __future__ import annotations

import importlib
import inspect
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import pytest
from readme_blocks import DOCS, GENERATED, ROOT, generated_blocks, product_pages, same_words

sys.path.insert(0, str(DOCS / "_scripts"))
import generate  # noqa: E402

_PYTHON = re.compile(r"^```python\n(.*?)^```", re.S | re.M)
#: Libraries a block may need beyond the test extras: skipped where missing, except in CI (set
#: by ``.ci/run``), where a missing library fails, so that no block passes by not running.
_OPTIONAL = ("torchrl", "skrl", "tianshou", "stable_baselines3")


def _require(name: str) -> ModuleType:
    if os.environ.get("CI"):
        return importlib.import_module(name)
    return pytest.importorskip(name)


def _python_blocks() -> list[tuple[str, str]]:
    blocks = []
    sources = [(p.relative_to(ROOT).as_posix(), p.read_text("utf-8")) for p in product_pages()]
    sources.append(("PrismaticArmEnv docstring", generate.class_doc()))
    for name, text in sources:
        for k, code in enumerate(_PYTHON.findall(text)):
            blocks.append((f"{name}[{k}]", code))
    return blocks


BLOCKS = _python_blocks()


def test_the_blocks_are_found() -> None:
    names = {n.split("[")[0] for n, _ in BLOCKS}
    for page in ("README.md", "docs/getting_started.md", "docs/rl_libraries.md"):
        assert page in names
    assert "PrismaticArmEnv docstring" in names


@pytest.mark.parametrize(("name", "code"), BLOCKS, ids=[n for n, _ in BLOCKS])
def test_code_block_runs(name: str, code: str) -> None:
    for lib in _OPTIONAL:
        if re.search(rf"^\s*(from|import) {lib}\b", code, re.M):
            _require(lib)
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=600, cwd=ROOT
    )
    assert proc.returncode == 0, f"{name}:\n{proc.stderr[-3000:]}"


def _commands() -> list[tuple[str, str, str]]:
    out = []
    for path in generate.GENERATED_FILES:
        for command, text in generated_blocks(path.read_text(encoding="utf-8")):
            out.append((path.relative_to(ROOT).as_posix(), command, text))
    return out


COMMANDS = _commands()


def test_the_generated_blocks_are_found() -> None:
    found = {(path, cmd.split()[-1]) for path, cmd, _ in COMMANDS}
    assert found == {
        ("README.md", "env-card"),
        ("README.md", "headline"),
        ("README.md", "time-to-solve"),
        ("envs/README.md", "ids"),
    }


@pytest.mark.parametrize(("path", "command", "text"), COMMANDS, ids=[c for _, c, _ in COMMANDS])
def test_generated_block_is_its_commands_output(path: str, command: str, text: str) -> None:
    argv = shlex.split(command)
    assert argv[0] == "python"
    proc = subprocess.run(
        [sys.executable, *argv[1:]], capture_output=True, text=True, timeout=300, cwd=ROOT
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert same_words(text, proc.stdout), (
        f"{path}: the block of `{command}` is stale: run python docs/_scripts/generate.py --write"
    )


def test_a_stale_block_is_rewritten(tmp_path: Path) -> None:
    page = tmp_path / "page.md"
    page.write_text(
        "before\n<!-- generated: python docs/_scripts/generate.py ids -->\nstale\n"
        "<!-- end generated -->\nafter\n",
        encoding="utf-8",
    )
    assert generate.write_blocks(page)
    [(command, text)] = GENERATED.findall(page.read_text(encoding="utf-8"))
    assert same_words(text, generate.ids_table())
    assert not generate.write_blocks(page)  # and then it is current


def test_env_page_is_the_docstring_with_the_settings_table() -> None:
    from prismatic_arm.env import PrismaticArmEnv
    from prismatic_arm.settings import SETTINGS_NAMES, EnvSettings
    from prismatic_arm.variants import VARIANT_IDS

    page = generate.env_page()
    doc = inspect.cleandoc(PrismaticArmEnv.__doc__ or "")
    # The docstring, whole and in order, around the generated table.
    head, _, tail = doc.partition("## Version History")
    assert head.rstrip() in page and f"## Version History{tail}" in page
    table = generate.arguments_table()
    assert page.index(head.rstrip()) < page.index(table) < page.index("## Version History")
    # The table lists exactly the keyword arguments, each once, with its coded default.
    rows = table.splitlines()[2:]
    names = [re.match(r"\| `(\w+)` \|", r).group(1) for r in rows]  # type: ignore[union-attr]
    assert names == [*SETTINGS_NAMES, "render_mode", "max_episode_steps"]
    sig = inspect.signature(EnvSettings).parameters
    for name, row in zip(SETTINGS_NAMES, rows, strict=False):
        default = sig[name].default
        shown = f'`"{default}"`' if isinstance(default, str) else f"`{default!r}`"
        assert f"| {shown} |" in row, (name, row)
    for env_id in VARIANT_IDS:
        assert f"| `{env_id}` |" in page
    # Written once: the docstring does not list the settings itself.
    for name in SETTINGS_NAMES:
        assert not re.search(rf"^\s*\* `{name}`:", doc, re.M), name


def test_the_version_history_is_one_entry_and_the_rule() -> None:
    from prismatic_arm.env import PrismaticArmEnv

    history = (PrismaticArmEnv.__doc__ or "").split("## Version History", 1)[1]
    assert re.findall(r"^\s*\* (v\d+):", history, re.M) == ["v0"]
    assert "bumps the version" in history
    from prismatic_arm.variants import VARIANT_IDS

    assert all(i.endswith("-v0") for i in VARIANT_IDS)


def test_results_are_included_not_copied() -> None:
    pages = {p: p.read_text(encoding="utf-8") for p in product_pages()}
    included = set()
    for path, text in pages.items():
        for target in re.findall(r"^```\{include\} (\S+)", text, re.M):
            included.add((path.parent / target).resolve())
    results = [*(ROOT / "results").glob("*.md"), ROOT / "agents" / "results" / "results.md"]
    for path in results:
        assert path.resolve() in included, f"{path.relative_to(ROOT)} is on no page"
    assert (ROOT / "CHANGELOG.md").resolve() in included
    # No page holds a copy of a generated table: each would go stale on its own.
    headers = set()
    for path in results:
        headers |= {ln for ln in path.read_text(encoding="utf-8").splitlines() if ln[:2] == "| "}
    for path, text in pages.items():
        body = GENERATED.sub("", text)
        copied = [ln for ln in body.splitlines() if ln in headers and ln.count("|") > 3]
        assert not copied, f"{path.relative_to(ROOT)} copies a results table: {copied[0]}"


def test_the_readme_animation_is_made_by_its_script(tmp_path: Path) -> None:
    pil = pytest.importorskip("PIL.Image")
    out = tmp_path / "arm.gif"
    argv = ["--out", str(out), "--seconds", "0.3", "--every", "10", "--size", "64"]
    proc = subprocess.run(
        [sys.executable, "scripts/render_arm.py", *argv],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    with pil.open(out) as gif:
        assert gif.size == (64, 64) and gif.n_frames == 4  # t = 0, 0.1, 0.2, 0.3 s
    assert (ROOT / "docs" / "_static" / "arm.gif").exists()


def test_every_public_module_is_in_the_api_reference() -> None:
    page = generate.api_page()
    for name in generate.public_modules():
        assert f".. automodule:: {name}\n" in page
    assert "prismatic_arm.env" in generate.public_modules()


# Words of a product that narrates its own making.
HISTORY = (
    r"moonshot|previous headline|closing note|issue [0-9]+|until this release|this release|"
    r"ad-hoc|on quiet days|work note"
)
# The product's text: the pages, the package's sources and the agents' scripts and configs.
TEXT = ("README.md", "docs", "src", "envs", "agents/*.py", "agents/*.md", "agents/*.yml")


def _git_grep(pattern: str, *paths: str) -> list[str]:
    proc = subprocess.run(
        ["git", "grep", "-nIiE", pattern, "--", *paths],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    if proc.returncode not in (0, 1) or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    return proc.stdout.splitlines()


def test_no_history_in_the_product() -> None:
    found = _git_grep(HISTORY, *TEXT)
    assert not found, "\n".join(found[:20])


def test_the_history_check_catches_a_planted_word(tmp_path: Path) -> None:
    lines = ["The Moonshot is met.", "As in issue 25.", "An ad-hoc timing.", "The speed is met."]
    (tmp_path / "page.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    proc = subprocess.run(
        ["git", "grep", "--no-index", "-nIiE", HISTORY, "--", "page.md"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert [ln.split(":", 2)[1] for ln in proc.stdout.splitlines()] == ["1", "2", "3"]


#: An absolute path of a machine's home or work folder, as a recorded command would hold it.
ABSOLUTE_PATH = r"(^|[[:space:]'\"=(])/(root|home|Users|work)/"


def test_no_absolute_machine_path_is_committed() -> None:
    found = _git_grep(ABSOLUTE_PATH, ".")
    found = [ln for ln in found if not ln.startswith("tests/test_docs.py:")]
    assert not found, "\n".join(found[:20])


def test_the_path_check_catches_a_recorded_command(tmp_path: Path) -> None:
    (tmp_path / "config.yml").write_text(
        "command: python agents/train.py --conf-file /work/tree/agents/hyperparams/ppo.yml\n"
        "out: runs/sweeps/work/x\n",
        encoding="utf-8",
    )
    proc = subprocess.run(
        ["git", "grep", "--no-index", "-nIE", ABSOLUTE_PATH, "--", "config.yml"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert proc.stdout.splitlines() == [
        "config.yml:1:command: python agents/train.py --conf-file "
        "/work/tree/agents/hyperparams/ppo.yml"
    ]


def test_the_docs_toctree_reaches_every_page() -> None:
    index = (DOCS / "index.md").read_text(encoding="utf-8")
    listed = set(re.findall(r"^([\w/]+)$", index, re.M))
    pages = {
        p.relative_to(DOCS).with_suffix("").as_posix() for p in product_pages() if DOCS in p.parents
    }
    assert pages - {"index"} | {"environments/prismatic_arm", "api"} <= listed
