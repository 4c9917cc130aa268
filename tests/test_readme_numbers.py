"""No number is typed by hand into the README's or the documentation's prose.

A number a reader sees comes from code or from a results file: inside a generated block of the
README (``<!-- generated: COMMAND -->`` ... ``<!-- end generated -->``, compared word for word
with its command's output by ``tests/test_docs.py``), in code, in an include of a results file,
or in a substitution (``{{ name }}``) that ``docs/conf.py`` reads from the package at build time.
What is left is prose, tables typed by hand included: there the only numbers allowed are the
paper's equation, figure and table numbers ("eq. 20", "Fig. 3", "Table 1"), the links' names
("link 2") and the markers of a numbered list. A figure typed by hand fails here, whatever its
digits.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from readme_blocks import ROOT, product_pages

# Markdown that holds no hand-typed numbers, removed before the prose is read.
_FENCED = re.compile(r"^(\s*)(`{3,}|~{3,}).*?^\1\2\s*$", re.S | re.M)  # code, MyST directives
_GENERATED = re.compile(r"<!-- generated: .+? -->.*?<!-- end generated -->", re.S)
_COMMENT = re.compile(r"<!--.*?-->", re.S)
_TAG = re.compile(r"<[a-zA-Z/][^>]*>")  # an HTML tag's attributes (an image's width)
_INLINE_CODE = re.compile(r"(`+).+?\1", re.S)
_SUBSTITUTION = re.compile(r"\{\{.*?\}\}")
_LINK_TARGET = re.compile(r"\]\([^)]*\)")
# The paper's numbering, and the links named by their number ("link 2", "links 2 and 3").
_PAPER_REFERENCE = re.compile(r"\b(?:eqs?|Figs?|Tables?|links?)\.? ?\d+(?:\s*(?:,|and|–|-)\s*\d+)*")
_LIST_MARKER = re.compile(r"^\s*\d+[.)]\s", re.M)
#: A number: digits not inside a word or a name (q1, I_C3, v0 and SB3 are names).
_NUMBER = re.compile(r"(?<![\w.\-])\d+(?:[.,]\d+)*(?![\w])")


def prose_numbers(text: str) -> list[str]:
    """The numbers of ``text``'s prose, in order."""
    for pattern in (_GENERATED, _FENCED, _COMMENT, _TAG, _INLINE_CODE, _SUBSTITUTION):
        text = pattern.sub(" ", text)
    for pattern in (_LINK_TARGET, _PAPER_REFERENCE, _LIST_MARKER):
        text = pattern.sub(" ", text)
    return _NUMBER.findall(text)


@pytest.mark.parametrize("path", product_pages(), ids=lambda p: str(p.relative_to(ROOT)))
def test_no_hand_typed_number_in_prose(path: Path) -> None:
    numbers = prose_numbers(path.read_text(encoding="utf-8"))
    assert not numbers, f"{path.relative_to(ROOT)}: numbers typed into prose: {numbers}"


def test_a_planted_number_fails_the_check() -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert prose_numbers(readme) == []
    # A figure typed into a paragraph, a table and a list item: each is found.
    for planted in ("It settles in 0.99 s.", "| speed | 1.80 |", "- about 42 of them"):
        text = readme.replace("## Quick start", f"{planted}\n\n## Quick start", 1)
        assert prose_numbers(text) == [re.search(r"\d[\d.]*\d|\d", planted).group()], planted
    # What is generated, code, a substitution or a paper reference is not prose.
    exempt = (
        "<!-- generated: cmd -->\n0.99\n<!-- end generated -->\n`0.99` {{ dt }} eq. 20, Fig. 3, "
        "Table 1 and eqs. 14–17\n\n```python\nx = 0.99\n```\n\n```{include} ../a.md\n```\n"
    )
    assert prose_numbers(exempt) == []
