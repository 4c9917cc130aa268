"""The README's "Use it from ..." code runs as written, each block in a fresh interpreter."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import require

ROOT = Path(__file__).resolve().parents[2]


def _blocks() -> list[tuple[str, str]]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("## Use it from ...", 1)[1].split("\n## ", 1)[0]
    out = []
    for part in section.split("\n### ")[1:]:
        title = part.split("\n", 1)[0].strip()
        for code in re.findall(r"```python\n(.*?)```", part, flags=re.S):
            out.append((title, code))
    return out


BLOCKS = _blocks()


def test_the_section_has_a_block_per_library() -> None:
    assert [t for t, _ in BLOCKS] == ["Gymnasium", "TorchRL", "skrl", "Tianshou"]


@pytest.mark.parametrize(("title", "code"), BLOCKS, ids=[t for t, _ in BLOCKS])
def test_readme_block_runs(title: str, code: str) -> None:
    module = {
        "Gymnasium": "gymnasium",
        "TorchRL": "torchrl",
        "skrl": "skrl",
        "Tianshou": "tianshou",
    }
    require(module[title])
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=300, cwd=ROOT
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
