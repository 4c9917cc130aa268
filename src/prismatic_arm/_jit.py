"""One numba decorator for all the compiled code of the package, with a cache that cannot go
stale, cannot lock anyone out and cannot fail.

Stale: numba keys its on-disk cache by the source file of each function alone, and the kernel
calls functions across files (the task's step calls the integrator, which calls the dynamics), so
an edit to ``dynamics.py`` would leave the compiled task of ``task.py`` running the old equations.
Here the cache folder is named after a hash of all the package's compiled sources, and that hash
is every entry's source stamp: any edit to any of them starts a fresh cache.

Locked out: the cache goes to the first writable folder of ``$NUMBA_CACHE_DIR``, the package's
``__pycache__``, ``~/.cache/numba`` and a folder of this user's own in the temporary directory
(created private, used only while it is this user's and writable by nobody else). A cache in the
package that this user cannot write (a system-wide install) is still read. With no writable
folder at all the code is compiled in memory, with a warning.

Fail: an entry that cannot be read (truncated, corrupted, of another build) is compiled again
with a :class:`CacheWarning`, and rewritten; a cache that cannot be written warns the same way.
Entries are written to a temporary file and renamed into place (numba's own writer), data before
index, each under a name derived from its key, so that processes that start cold at once
(``SubprocVecEnv`` or Ray workers) never read a half-written entry nor one another's.

Compiling on first use is not silent: the first compilation in a process says on stderr what is
compiled, why, about how long it takes, and where it is cached.

Ahead of time: the functions that Python calls (the *entry points*, declared with their types by
:func:`entries` at the foot of each compiled module) are also compiled at install, by
``setup.py`` with ``numba.pycc``, from this same source, into the extension module
``prismatic_arm._kernel``. Where that module is present and was built from exactly these sources
(it carries their hash), the entry points are its functions and nothing is compiled on first use;
where it is missing (built without a C compiler), stale (a compiled source edited since the
install) or refused (``PRISMATIC_ARM_KERNEL=jit``), they are the numba dispatchers above, and the
announcement says why. The install also leaves numba's compilation of the same functions in the
package's cache (``setup.py``: on the way to the module, or in its place where no C compiler can
build it), so that they load from there rather than compile, until a source changes or
``$NUMBA_CACHE_DIR`` points elsewhere. The threaded vector step is among them: its threads are
Python's, each running a compiled chunk that releases the GIL (``numba.pycc`` cannot compile
numba's ``parallel=True``).
"""

from __future__ import annotations

import hashlib
import importlib
import os
import stat
import sys
import tempfile
import warnings
from collections.abc import Callable
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numba
from numba.core import caching
from numba.core.dispatcher import Dispatcher

_PACKAGE = Path(__file__).resolve().parent
#: The modules holding compiled code; their text names the cache.
_COMPILED_SOURCES = (
    "_jit.py",
    "_sincos.py",
    "_log1p.py",
    "params.py",
    "dynamics.py",
    "integrate.py",
    "metrics.py",
    "task.py",
    "engine.py",
)
#: About how long the first use compiles, measured on the 2-core machine of results/cold_start.md
#: (``benchmarks/compile_time.py``): the single env's step, then the vector env's step.
COMPILE_SECONDS = {"kernel": 9, "vector": 24}


class CacheWarning(RuntimeWarning):
    """The compiled-code cache could not be read or written: the code was compiled again."""


def _source_hash() -> str:
    h = hashlib.sha256()
    for name in _COMPILED_SOURCES:
        path = _PACKAGE / name
        if path.exists():
            h.update(name.encode())
            h.update(path.read_bytes())
    return h.hexdigest()[:16]


SOURCE_HASH = _source_hash()
_NAME = f"prismatic_arm-{SOURCE_HASH}"
#: The hash as the integer that the ahead-of-time module returns from its ``source_hash()``.
SOURCE_HASH_INT = int(SOURCE_HASH[:15], 16)

#: The extension module that ``setup.py`` compiles the entry points into.
AOT_MODULE = "prismatic_arm._kernel"
#: The environment variable that refuses the ahead-of-time module (``jit``).
KERNEL_ENV = "PRISMATIC_ARM_KERNEL"


def _load_aot() -> tuple[Any, str]:
    """(the ahead-of-time module or None, why: "loaded", or the reason it is not used)."""
    choice = os.environ.get(KERNEL_ENV, "aot")
    if choice not in ("aot", "jit"):
        raise ValueError(f"{KERNEL_ENV} must be 'aot' or 'jit', got {choice!r}")
    if choice == "jit":
        return None, f"refused by {KERNEL_ENV}=jit"
    if numba.config.DISABLE_JIT:  # type: ignore[attr-defined]
        return None, "refused by NUMBA_DISABLE_JIT=1 (the kernel runs as Python)"
    try:
        module = importlib.import_module(AOT_MODULE)
    except ImportError as exc:
        return None, f"not built at install ({exc}); building it needs a C compiler"
    if module.source_hash() != SOURCE_HASH_INT:
        return None, (
            "stale: a compiled source changed since it was built; "
            "`pip install -e .` builds it again"
        )
    return module, "loaded"


AOT, AOT_STATUS = _load_aot()

#: Array types for the signatures given to :func:`entries` (numba's notation): contiguous
#: vectors, C-ordered matrices, and matrices with any strides.
F8 = "float64[::1]"
F8_2 = "float64[:, ::1]"
#: A 2-D array with any strides: the vector env's outputs, column-major views of a block whose rows
#: are padded (``engine.output_block``), so not F-contiguous.
F8_2A = "float64[:, :]"
F4_2 = "float32[:, ::1]"
I8 = "int64[::1]"
B1 = "boolean[::1]"

#: Every entry point, by its name in the ahead-of-time module: (numba dispatcher, signature).
ENTRY_POINTS: dict[str, tuple[Any, str]] = {}


def entries(namespace: dict[str, Any], **signatures: str) -> SimpleNamespace:
    """The functions of a compiled module that Python calls, each with its one signature.

    ``namespace`` is the module's ``globals()``; each keyword names one of its compiled
    functions and gives its numba signature (the types Python passes: layouts included). Returns
    a namespace of callables: the ahead-of-time compiled function where ``AOT`` is loaded, else
    the dispatcher (compiled on first use). Compiled code keeps calling the dispatchers.
    """
    module = namespace["__name__"].rsplit(".", 1)[-1]
    found: dict[str, Any] = {}
    for name, signature in signatures.items():
        dispatcher = namespace[name]
        export = f"{module}__{name.lstrip('_')}"
        ENTRY_POINTS[export] = (dispatcher, signature)
        found[name] = getattr(AOT, export, dispatcher)  # AOT None: the dispatcher
    return SimpleNamespace(**found)


def _writable(path: Path) -> bool:
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass
        return True
    except OSError:
        return False


def _private_temp_dir() -> Path | None:
    """This user's folder in the temporary directory: created with mode 0700; refused (None) if
    it belongs to another user or others may write to it (its entries would be loaded as code)."""
    uid = os.getuid() if hasattr(os, "getuid") else None
    root = Path(tempfile.gettempdir()) / f"prismatic_arm-numba-{uid if uid is not None else 'user'}"
    try:
        root.mkdir(mode=0o700, exist_ok=True)
        st = root.lstat()
    except OSError:
        return None
    if not stat.S_ISDIR(st.st_mode):
        return None
    if uid is not None and (st.st_uid != uid or st.st_mode & (stat.S_IWGRP | stat.S_IWOTH)):
        return None
    return root


def cache_dirs() -> tuple[Path | None, tuple[Path, ...]]:
    """(the folder the cache is written to, or None; folders only read from, in order)."""
    user = os.environ.get("NUMBA_CACHE_DIR")
    package = _PACKAGE / "__pycache__" / _NAME
    candidates = [Path(user) / _NAME] if user else []
    candidates.append(package)
    try:
        candidates.append(Path.home() / ".cache" / "numba" / _NAME)
    except RuntimeError:  # no home directory
        pass
    chosen = next((path for path in candidates if _writable(path)), None)
    if chosen is None:
        temp = _private_temp_dir()
        if temp is not None and _writable(temp / _NAME):
            chosen = temp / _NAME
    # A package cache that this user cannot write (a system-wide install) is read, not ignored.
    shared = chosen != package and package.is_dir() and not os.access(package, os.W_OK)
    return chosen, (package,) if shared else ()


CACHE_DIR, READONLY_CACHE_DIRS = cache_dirs()

#: Labels whose compilation has been announced on stderr in this process.
_ANNOUNCED: set[str] = set()
_WARNED: set[str] = set()


def _warn(key: str, message: str) -> None:
    if key not in _WARNED:
        _WARNED.add(key)
        warnings.warn(message, CacheWarning, stacklevel=4)


def _announce(label: str, qualname: str) -> None:
    if label in _ANNOUNCED:
        return
    _ANNOUNCED.add(label)
    what = "the vector env's step" if label == "vector" else "the physics kernel and the task"
    where = (
        f"cached in {CACHE_DIR}, so later processes load it in well under a second"
        if CACHE_DIR is not None
        else "not cached: no writable cache folder (set NUMBA_CACHE_DIR)"
    )
    why = (
        "it is not among the functions compiled at install"
        if AOT is not None
        else f"the kernel compiled at install is not used: {AOT_STATUS}"
    )
    print(
        f"prismatic_arm: numba is compiling {what} ({qualname}) on its first use with this "
        f"source ({why}): about {COMPILE_SECONDS[label]} s on a 2-core machine; {where}.",
        file=sys.stderr,
        flush=True,
    )


class _Locator(caching._CacheLocator):
    """The folder chosen by :func:`cache_dirs` for every function, with the sources' hash as
    the source stamp (an entry is valid for exactly the sources it was compiled from)."""

    def __init__(self, py_func: Any, py_file: str) -> None:
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno

    def ensure_cache_path(self) -> None:
        if CACHE_DIR is None:
            raise OSError("no writable cache folder")
        super().ensure_cache_path()

    def get_cache_path(self) -> str:
        return str(CACHE_DIR if CACHE_DIR is not None else _PACKAGE / "__pycache__" / _NAME)

    def get_source_stamp(self) -> str:
        return SOURCE_HASH

    def get_disambiguator(self) -> str:
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func: Any, py_file: str) -> _Locator:
        return cls(py_func, py_file)


class _Impl(caching.CompileResultCacheImpl):
    _locator_classes = [_Locator]


class _CacheFile(caching.IndexDataCacheFile):
    """numba's index-and-data files, with the data file named by a hash of its key and written
    before the index, so that concurrent writers of different signatures never share a data
    file and an index never names a file not yet complete; an unreadable index is replaced."""

    def save(self, key: Any, data: Any) -> None:
        digest = hashlib.sha256(repr(key).encode()).hexdigest()[:16]
        name = f"{self._index_name[: -len('.nbi')]}.{digest}.nbc"
        self._save_data(name, data)
        try:
            overloads = self._load_index()
        except Exception:
            overloads = {}
        overloads[key] = name
        self._save_index(overloads)


class KernelCache(caching.Cache):
    """The cache of one compiled function: written to ``CACHE_DIR``, read from it and then from
    ``READONLY_CACHE_DIRS``; never raises (a miss is compiled, with a warning if the cache was
    at fault); announces the first compilation of its label in the process."""

    _impl_class: Any = _Impl

    def __init__(self, py_func: Any, label: str) -> None:
        self._name = repr(py_func)
        self._py_func = py_func
        self._label = label
        self._impl = _Impl(py_func)
        base = self._impl.filename_base
        dirs = ([CACHE_DIR] if CACHE_DIR is not None else []) + list(READONLY_CACHE_DIRS)
        self._files = [_CacheFile(str(d), base, SOURCE_HASH) for d in dirs]
        self._cache_path = self._impl.locator.get_cache_path()
        self._cache_file = self._files[0] if CACHE_DIR is not None else None
        self.enable()

    def flush(self) -> None:
        if self._cache_file is not None:
            self._cache_file.flush()

    def load_overload(self, sig: Any, target_context: Any) -> Any:
        target_context.refresh()
        if self._enabled:
            key = self._index_key(sig, target_context.codegen())
            for f in self._files:
                try:
                    data = f.load(key)
                    if data is not None:
                        return self._impl.rebuild(target_context, data)
                except Exception as exc:
                    _warn(
                        "read",
                        f"prismatic_arm: unreadable cache entry {f._index_path} "
                        f"({type(exc).__name__}: {exc}); compiling it (and any other "
                        "unreadable entry) again, and rewriting it",
                    )
        _announce(self._label, self._py_func.__qualname__)
        return None

    def save_overload(self, sig: Any, data: Any) -> None:
        if not self._enabled or self._cache_file is None:
            if CACHE_DIR is None:
                _warn("nowhere", "prismatic_arm: no writable cache folder; compiled in memory only")
            return
        try:
            self._save_overload(sig, data)
        except Exception as exc:
            _warn(
                f"write {CACHE_DIR}",
                f"prismatic_arm: could not write the cache in {CACHE_DIR} "
                f"({type(exc).__name__}: {exc}); the next process compiles again",
            )


#: (module, qualified name) of every function compiled through :func:`jit`, with its options.
_COMPILED: dict[tuple[str, str], str] = {}


def jit(**options: Any) -> Callable[[Callable[..., Any]], Any]:
    """``numba.njit(error_model="numpy", **options)`` with a :class:`KernelCache`.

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
        dispatcher: Any = numba.njit(error_model="numpy", **options)(fn)
        compiled = isinstance(dispatcher, Dispatcher)  # not with NUMBA_DISABLE_JIT=1
        if compiled:
            label = "vector" if fn.__module__.endswith(".engine") else "kernel"
            dispatcher._cache = KernelCache(fn, label)
        return dispatcher

    return decorate
