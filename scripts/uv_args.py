"""Print, one per line, the ``uv pip install`` options that give uv the package sources and
constraints pip is configured with here (``pip config list``: its config files and ``PIP_*``
variables), so that uv installs the same files pip would (``scripts/setup.sh``).

uv reads no pip configuration of its own. Mapped: ``index-url``, ``extra-index-url``,
``find-links``, ``constraint`` (each possibly a space-separated list) and ``no-index``; with
several indexes uv is told to pick the best version across all of them, as pip does
(``--index-strategy unsafe-best-match``; uv's default takes each package from the first index
that has it). Run by the venv's Python: ``python scripts/uv_args.py``.
"""

from __future__ import annotations

import re
import subprocess
import sys

#: pip's option -> uv's, for the options that take a list of values.
LISTS = {
    "index-url": "--index-url",
    "extra-index-url": "--extra-index-url",
    "find-links": "--find-links",
    "constraint": "--constraint",
}
LINE = re.compile(r"^(?P<scope>[^.]*)\.(?P<key>[a-z-]+)='(?P<value>.*)'$")


def uv_args(listing: str) -> list[str]:
    """The uv options for the output of ``pip config list``. A key set both in a file and by a
    ``PIP_*`` variable (listed as ``:env:``) takes the variable's value, as pip does."""
    values: dict[str, str] = {}
    from_env: set[str] = set()
    for line in listing.splitlines():
        m = LINE.match(line.strip())
        if m and (m["key"] not in from_env):
            values[m["key"]] = m["value"]
            if m["scope"] == ":env:":
                from_env.add(m["key"])
    args: list[str] = []
    indexes = 0
    for key, flag in LISTS.items():
        for value in values.get(key, "").split():
            args += [flag, value]
            indexes += key.endswith("index-url")
    if values.get("no-index", "").lower() in ("1", "true", "yes", "on"):
        args.append("--no-index")
    if indexes:
        args += ["--index-strategy", "unsafe-best-match"]
    return args


def main() -> None:
    listing = subprocess.run(
        [sys.executable, "-m", "pip", "config", "list"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    print("\n".join(uv_args(listing)))


if __name__ == "__main__":
    main()
