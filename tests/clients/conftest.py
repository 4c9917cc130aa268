"""The client suite: each RL library's documented entry point, trained briefly on the env.

Needs the ``clients`` extra (``bash scripts/setup.sh "test,clients"``). Outside CI a missing
library skips its file; in CI (``CI`` set, as ``.ci/run`` runs) it fails, so that the suite
cannot pass by running nothing.
"""

from __future__ import annotations

import importlib
import os
from types import ModuleType

import pytest

#: Episode horizon of the client runs, steps: short, so that a few hundred steps end episodes
#: by truncation as well as by termination (random efforts push the slider out of its travel).
HORIZON = 40


def require(name: str) -> ModuleType:
    """Import a client library; skip where it is missing, except in CI."""
    if os.environ.get("CI"):
        return importlib.import_module(name)
    return pytest.importorskip(name)
