"""The product's Markdown pages (the README, ``envs/README.md``, ``agents/README.md`` and the
documentation's own pages) and their generated blocks.

A generated block is ``<!-- generated: COMMAND -->`` ... ``<!-- end generated -->``: the text
COMMAND prints (``docs/_scripts/generate.py``); ``tests/test_docs.py`` runs each command and
compares the block word for word (:func:`same_words`).
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = ROOT / "docs"
#: One generated block: its command (group 1) and its text (group 2).
GENERATED = re.compile(r"<!-- generated: (.+?) -->\n(.*?)<!-- end generated -->", re.S)
#: Pages that ``docs/conf.py`` generates at every build (not written by hand, not committed).
BUILT_PAGES = ("api.md", "environments", "_generated", "_build")


def product_pages() -> list[Path]:
    """Every hand-written Markdown page a reader sees."""
    pages = [README, ROOT / "envs" / "README.md", ROOT / "agents" / "README.md"]
    for path in sorted(DOCS.rglob("*.md")):
        rel = path.relative_to(DOCS)
        if not any(rel.parts[0] == built or str(rel) == built for built in BUILT_PAGES):
            pages.append(path)
    return pages


def generated_blocks(text: str) -> list[tuple[str, str]]:
    """(command, text) of every generated block of ``text``."""
    return GENERATED.findall(text)


def same_words(a: str, b: str) -> bool:
    """Equal up to whitespace."""
    return a.split() == b.split()
