"""Every number in the README's prose comes from something the repository generates or defines.

The README's tables are checked row by row against the generated tables
(``tests/test_cli.py``), and its generated paragraphs word for word (the blocks below). What
remains is prose: here every number in it must occur in a generated result (``results/``,
``agents/results/``), in the committed policies and sweeps (``agents/``), or among the package's
documented constants (the scenario, the arm's parameters, the env's settings, the law). This is a
screen, not a proof of each value: a number typed by hand passes if the same digits occur in
one of those files by chance. What it catches is a figure copied from a run that no committed
file holds, or one that went stale when its source was regenerated.
"""

from __future__ import annotations

import re
from decimal import Decimal, InvalidOperation
from pathlib import Path

from readme_blocks import BLOCK

ROOT = Path(__file__).resolve().parents[1]

# Marked blocks of the README that another test checks whole; their numbers are not screened.
CHECKED_BLOCKS = {
    "bearing-summary": "tests/test_cli.py: the bearing paragraph is generated from the tables",
    "speed-summary": "tests/test_benchmark_scripts.py: summary_markdown of results/speed.csv",
    "memory": "tests/test_vector.py: the memory sentence against nbytes()",
    "cold-start-summary": "tests/test_compile_time.py: the paragraph of results/cold_start.md",
}

SOURCES = (
    "results/*.md",
    "results/*.csv",
    "agents/results/**/*.md",
    "agents/results/**/*.csv",
    "agents/results/**/*.json",
    "agents/**/*.yml",
    "src/prismatic_arm/scenario.py",
    "src/prismatic_arm/params.py",
    "src/prismatic_arm/settings.py",
    "src/prismatic_arm/law.py",
    "pyproject.toml",
    "tests/clients/*.py",
    "tests/test_derivation.py",
)

_NUMBER = re.compile(r"(?<![\w.\-−/])\d+(?:,\d{3})*(?:\.\d+)?(?![\w.]*\d)")


def _norm(token: str) -> str:
    try:
        return format(Decimal(token.replace(",", "").replace("_", "")).normalize(), "f")
    except (InvalidOperation, ArithmeticError):
        return token


def _source_numbers() -> set[str]:
    found: set[str] = set()
    for pattern in SOURCES:
        for path in ROOT.glob(pattern):
            text = path.read_text(encoding="utf-8")
            tokens = re.findall(r"\d[\d_]*(?:\.\d+)?(?:e[-+]?\d+)?", text)
            tokens += re.findall(r"\d{1,3}(?:,\d{3})+(?:\.\d+)?", text)  # 65,536 in a table
            for token in tokens:
                found.add(_norm(token))
                try:  # 1e-3 in a source, 0.001 in the prose
                    found.add(_norm(repr(float(token.replace("_", "")))))
                except ValueError:
                    pass
    return found


def prose_numbers(readme: str) -> list[tuple[str, str]]:
    """(section, number) for every number in the README's prose: outside code, tables, links,
    comments and the checked blocks."""
    for name, _ in BLOCK.findall(readme):
        assert name in CHECKED_BLOCKS, f"README block {name!r} is checked by no test"
    readme = BLOCK.sub("", readme)
    readme = re.sub(r"```.*?```", "", readme, flags=re.S)
    out: list[tuple[str, str]] = []
    section = ""
    for para in re.split(r"\n\s*\n", readme):
        lines = []
        for line in para.splitlines():
            if line.startswith("#"):
                section = line.lstrip("# ").strip()
            elif not line.startswith("|"):
                lines.append(line)
        text = " ".join(lines)
        text = re.sub(r"`[^`]*`", "", text)
        text = re.sub(r"\]\([^)]*\)", "]", text)
        text = re.sub(r"<!--.*?-->", "", text)
        out += [(section, m) for m in _NUMBER.findall(text)]
    return out


def test_readme_prose_numbers_come_from_generated_or_defined_values() -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    known = _source_numbers()
    numbers = prose_numbers(readme)
    assert len(numbers) > 200  # the screen sees the prose
    unknown = [(s, n) for s, n in numbers if _norm(n) not in known]
    assert not unknown, f"numbers in the README that no generated or defining file holds: {unknown}"


def test_the_screen_catches_a_hand_typed_figure_and_skips_what_is_checked_elsewhere() -> None:
    text = (
        "# Speed\n\nThe step took 7391.25 ns (`9999.5` in code).\n\n| 8888.5 | table |\n\n"
        "<!-- memory: x -->\n6666.5 bytes\n<!-- /memory -->\n"
    )
    assert prose_numbers(text) == [("Speed", "7391.25")]
    try:
        prose_numbers("<!-- unknown -->1<!-- /unknown -->")
    except AssertionError as exc:
        assert "checked by no test" in str(exc)
    else:
        raise AssertionError("an unregistered block must be refused")
