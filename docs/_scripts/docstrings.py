"""The package's docstrings for autodoc: Markdown-flavoured text made valid reStructuredText.

The docstrings are written to read well in ``help()``: Markdown headings, tables and fenced code,
``|x|`` for absolute values, beside reST roles (``:class:``, double-backquoted literals). autodoc
parses them as reST, where a table row is a line block and ``|N|`` a substitution. This hook
(``autodoc-process-docstring``) rewrites only those constructs: headings become rubrics, tables
list-tables, fenced code a code-block, and a ``|`` outside a literal is escaped.
"""

from __future__ import annotations

import re
from typing import Any

_FENCE = re.compile(r"^(\s*)```(\w*)\s*$")
_HEADING = re.compile(r"^(\s*)#{1,6} (.+)$")
# Literals and interpreted text, left as they are: ``code``, `code`, :role:`target`.
_LITERAL = re.compile(r"(``.+?``|(?::[\w:]+:)?`[^`]+`)")


def _escape_bars(text: str) -> str:
    parts = _LITERAL.split(text)
    return "".join(p if i % 2 else p.replace("|", "\\|") for i, p in enumerate(parts))


def _cells(row: str) -> list[str]:
    parts = _LITERAL.split(row.strip().strip("|"))
    cells, current = [], ""
    for i, part in enumerate(parts):
        if i % 2:
            current += part
            continue
        pieces = re.split(r"(?<!\\)\|", part)
        current += pieces[0]
        for piece in pieces[1:]:
            cells.append(current.strip())
            current = piece
    cells.append(current.strip())
    return cells


def _table(rows: list[str], indent: str) -> list[str]:
    body = [r for r in rows if not re.fullmatch(r"\s*\|[\s|:-]+\|\s*", r)]
    out = [f"{indent}.. list-table::", f"{indent}   :header-rows: 1", ""]
    for row in body:
        cells = _cells(row)
        for j, cell in enumerate(cells):
            lead = "* -" if j == 0 else "  -"
            out.append(f"{indent}   {lead} {_escape_bars(cell) or '..'}")
    out.append("")
    return out


def to_rst(lines: list[str]) -> list[str]:
    """The docstring's lines, with its Markdown constructs in reST."""
    out: list[str] = []
    i = 0
    while i < len(lines):
        line = lines[i]
        fence = _FENCE.match(line)
        if fence:
            indent, lang = fence.groups()
            out += [f"{indent}.. code-block:: {lang or 'text'}", ""]
            i += 1
            while i < len(lines) and not _FENCE.match(lines[i]):
                out.append(f"{indent}   {lines[i][len(indent) :]}" if lines[i].strip() else "")
                i += 1
            out.append("")
            i += 1
            continue
        if line.lstrip().startswith("|") and line.rstrip().endswith("|"):
            indent = line[: len(line) - len(line.lstrip())]
            rows = []
            while i < len(lines) and lines[i].lstrip().startswith("|"):
                rows.append(lines[i])
                i += 1
            if out and out[-1].strip():
                out.append("")
            out += _table(rows, indent)
            continue
        heading = _HEADING.match(line)
        if heading:
            out += [f"{heading.group(1)}.. rubric:: {heading.group(2)}", ""]
            i += 1
            continue
        out.append(_escape_bars(line))
        i += 1
    return out


def process_docstring(
    app: Any, what: str, name: str, obj: Any, options: Any, lines: list[str]
) -> None:
    """``autodoc-process-docstring``: rewrite ``lines`` in place."""
    lines[:] = to_rst(lines)
