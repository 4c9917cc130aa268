"""``scripts/uv_args.py``: uv is given the package sources and constraints pip is configured with,
so that ``scripts/setup.sh`` installs with uv what pip would install."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from script_loading import load_script

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "scripts" / "uv_args.py"


def _load():  # type: ignore[no-untyped-def]
    return load_script(SCRIPT, "uv_args")


def test_pips_indexes_find_links_and_constraints_become_uvs_options() -> None:
    # ``pip config list`` as this project's machines print it: the variables (``:env:``) first.
    listing = "\n".join(
        [
            ":env:.find-links='/opt/wheels'",
            ":env:.default-timeout='180'",
            "global.constraint='/etc/xdg/pip/constraints.txt'",
            "global.extra-index-url='file:///opt/pypi/simple file:///opt/pypi-more/simple'",
            "global.find-links='/elsewhere'",
            "global.cert='/etc/ssl/certs/ca-certificates.crt'",
        ]
    )
    assert _load().uv_args(listing) == [
        "--extra-index-url", "file:///opt/pypi/simple",
        "--extra-index-url", "file:///opt/pypi-more/simple",
        "--find-links", "/opt/wheels",  # the variable wins over the file, as in pip
        "--constraint", "/etc/xdg/pip/constraints.txt",
        "--index-strategy", "unsafe-best-match",
    ]  # fmt: skip


def test_no_pip_configuration_gives_no_options() -> None:
    uv_args = _load().uv_args
    assert uv_args("") == []
    assert uv_args("global.find-links='/w'\nglobal.no-index='true'") == [
        "--find-links", "/w", "--no-index",
    ]  # fmt: skip


def test_the_script_reads_this_machines_pip_configuration() -> None:
    out = subprocess.run(
        [sys.executable, str(SCRIPT)], capture_output=True, text=True, check=True
    ).stdout
    listing = subprocess.run(
        [sys.executable, "-m", "pip", "config", "list"], capture_output=True, text=True, check=True
    ).stdout
    assert [line for line in out.splitlines() if line] == _load().uv_args(listing)
