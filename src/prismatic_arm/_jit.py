"""One numba decorator for all the compiled code of the package, with a cache that cannot go stale.

numba keys its on-disk cache by the source file of each function alone. The kernel inlines
functions across files (the task's step inlines the integrator, which inlines the dynamics), so an
edit to ``dynamics.py`` would leave the compiled task of ``task.py`` silently running the old
equations. Here the cache directory is named after a hash of all the package's compiled sources:
any edit to any of them starts a fresh cache.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numba
from numba.core import config as _config

_PACKAGE = Path(__file__).resolve().parent
#: The modules holding compiled code; their text names the cache.
_COMPILED_SOURCES = (
    "_jit.py",
    "_sincos.py",
    "params.py",
    "dynamics.py",
    "integrate.py",
    "metrics.py",
    "task.py",
    "vector.py",
)


def _source_hash() -> str:
    h = hashlib.sha256()
    for name in _COMPILED_SOURCES:
        path = _PACKAGE / name
        if path.exists():
            h.update(name.encode())
            h.update(path.read_bytes())
    return h.hexdigest()[:16]


def _writable(path: Path) -> bool:
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass
        return True
    except OSError:
        return False


def _cache_dir() -> str:
    name = f"prismatic_arm-{_source_hash()}"
    user = os.environ.get("NUMBA_CACHE_DIR")
    candidates = [Path(user) / name] if user else []
    candidates += [_PACKAGE / "__pycache__" / name, Path.home() / ".cache" / "numba" / name]
    for path in candidates:
        if _writable(path):
            return str(path)
    return str(Path(tempfile.gettempdir()) / name)


CACHE_DIR = _cache_dir()

#: (module, qualified name) of every function compiled through :func:`jit`, with its options.
_COMPILED: dict[tuple[str, str], str] = {}


def jit(**options: Any) -> Callable[[Callable[..., Any]], Any]:
    """``numba.njit(cache=True, error_model="numpy", **options)`` caching into ``CACHE_DIR``.

    A Python function may go through it with one set of options only: numba keys its cache
    entries by the Python function and the signature, not by the options, so the same function
    compiled with and without ``parallel=True`` shares one entry and one of the two silently
    runs the other's code.
    """

    def decorate(fn: Callable[..., Any]) -> Any:
        key = (fn.__module__, fn.__qualname__)
        opts = repr(sorted(options.items()))
        if _COMPILED.setdefault(key, opts) != opts:
            # The same options again (a module reloaded) share the entry harmlessly.
            raise RuntimeError(
                f"{fn.__module__}.{fn.__qualname__} is already compiled with other options: "
                "numba's cache would share one entry between its two compiled versions; write "
                "a second function"
            )
        # numba picks a function's cache location when it is decorated, from config.CACHE_DIR.
        config: Any = _config  # numba's config module sets its attributes at run time
        previous = config.CACHE_DIR
        config.CACHE_DIR = CACHE_DIR
        try:
            return numba.njit(cache=True, error_model="numpy", **options)(fn)
        finally:
            config.CACHE_DIR = previous

    return decorate
