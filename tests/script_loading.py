"""Loading a script of the repository (``benchmarks/``, ``scripts/``) as a module, for tests of
its functions: the scripts are files to run, not modules of a package."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType


def load_script(path: Path, name: str) -> ModuleType:
    """The script at ``path``, executed as a fresh module called ``name``, with its folder on
    ``sys.path`` as when it runs (a script imports its sibling modules by name)."""
    folder = str(path.resolve().parent)
    if folder not in sys.path:
        sys.path.insert(0, folder)
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
