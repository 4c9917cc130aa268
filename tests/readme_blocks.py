"""The README's generated blocks: ``<!-- name[: where it comes from] -->`` ... ``<!-- /name -->``.

Each block is a copy of text that code writes (a results file's paragraph, a generated summary);
the test of that code compares the copy word for word (:func:`same_words`), and
``tests/test_readme_numbers.py`` leaves the blocks' numbers to those tests.
"""

from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"
#: One block: its name (group 1) and its text (group 2).
BLOCK = re.compile(r"<!-- ([\w-]+)(?::[^>]*)? -->(.*?)<!-- /\1 -->", re.S)


def readme_block(name: str, text: str | None = None) -> str:
    """The text of the README's block ``name`` (``text``: another README's)."""
    if text is None:
        text = README.read_text(encoding="utf-8")
    found = [body for block, body in BLOCK.findall(text) if block == name]
    assert len(found) == 1, f"the README holds {len(found)} blocks named {name!r}"
    return found[0]


def same_words(a: str, b: str) -> bool:
    """Equal up to whitespace (the README wraps what code writes on one line)."""
    return a.split() == b.split()
