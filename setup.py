"""Builds ``prismatic_arm._kernel``: the kernel's entry points compiled ahead of time.

Everything else about the package is in ``pyproject.toml``. This file exists for one extension
module, compiled at install (``pip install .`` or ``pip install -e .``) by ``numba.pycc`` from the
package's own numba source: the functions that Python calls, declared with their signatures by
``prismatic_arm._jit.entries`` at the foot of each compiled module, with everything they call.
The package then starts without compiling anything (see ``prismatic_arm._jit``). numba's own
compilation of the same functions, on the way, is kept in the built package's numba cache, so that
where the module is not used (``PRISMATIC_ARM_KERNEL=jit``, or a C compiler missing for its
wrapper) the kernel loads from that cache rather than compile on first use.

``numba.pycc`` needs a C compiler to build the module's wrapper. Without one, or if the build fails
for any other reason, the install goes on without the module and says so; numba then compiles the
entry points into the package's cache instead (or, if that fails too, on first use, then cached):
the same source, the same results.
``PRISMATIC_ARM_AOT=0`` skips the build; ``PRISMATIC_ARM_AOT=require`` makes a failed build fail
the install. The module is compiled for this machine's processor (``PRISMATIC_ARM_CPU``, default
``host``; ``generic`` for a wheel to be copied to other machines).
"""

from __future__ import annotations

import os
import sys
import time
import traceback
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

_SRC = Path(__file__).resolve().parent / "src"
_NAME = "prismatic_arm._kernel"


def _kernel_source(cache_dir: Path):  # type: ignore[no-untyped-def]
    """``prismatic_arm._jit`` of the source being installed, with every compiled module imported
    (their entry points in ``_jit.ENTRY_POINTS``) as numba dispatchers, whose compilations go to
    ``cache_dir``: the built package's own cache folder (``prismatic_arm._jit.cache_dirs``), so
    that numba on first use, where the kernel module is not used, finds it filled."""
    os.environ["PRISMATIC_ARM_KERNEL"] = "jit"  # never load a previous build while building
    os.environ["NUMBA_CACHE_DIR"] = str(cache_dir)
    if str(_SRC) not in sys.path:
        sys.path.insert(0, str(_SRC))
    import prismatic_arm.dynamics
    import prismatic_arm.engine  # noqa: F401  (imports the other compiled modules)
    from prismatic_arm import _jit

    return _jit


def _compiler(cache_dir: Path):  # type: ignore[no-untyped-def]
    """A ``numba.pycc.CC`` exporting every entry point, and ``source_hash()``; numba compiles
    every function on the way (the exports call the dispatchers), into ``cache_dir``
    (:func:`_kernel_source`)."""
    _jit = _kernel_source(cache_dir)
    import numba.pycc.compiler
    from numba.pycc import CC

    # pycc compiles every export with one set of flags, holding the GIL; an entry point whose
    # dispatcher runs without it (nogil=True: the threaded vector step's chunks) must too.
    compile_extra = numba.pycc.compiler.compile_extra

    def compile_releasing_gil(typingctx, targetctx, func, args, return_type, flags, *a, **k):  # type: ignore[no-untyped-def]
        if getattr(func, "release_gil", False):
            flags = flags.copy()
            flags.release_gil = True
        return compile_extra(typingctx, targetctx, func, args, return_type, flags, *a, **k)

    numba.pycc.compiler.compile_extra = compile_releasing_gil

    import prismatic_arm.dynamics

    cc = CC(_NAME.rsplit(".", 1)[1], source_module=prismatic_arm.dynamics)
    cc.target_cpu = os.environ.get("PRISMATIC_ARM_CPU", "host")
    if cc.target_cpu == "host":
        # For this machine, the processor's own feature list, as numba's compilation on first
        # use takes it: with the model's name alone the vector step ran 7 % slower.
        import llvmlite.binding as ll
        import numba.core.codegen

        features = ll.get_host_cpu_features().flatten()
        numba.core.codegen.AOTCPUCodegen._customize_tm_features = lambda self: features
    # Nothing compiled allocates (every function is compiled with _nrt=False): the wrappers then
    # unbox arrays without numba's reference-counted memory records, as the dispatchers do.
    cc.use_nrt = False
    for export, (dispatcher, signature) in _jit.ENTRY_POINTS.items():
        cc.export(export, signature)(_calling(dispatcher))
    stamp = _jit.SOURCE_HASH_INT

    def source_hash():  # type: ignore[no-untyped-def]
        return stamp

    cc.export("source_hash", "int64()")(source_hash)
    return cc, len(_jit.ENTRY_POINTS)


def _calling(dispatcher):  # type: ignore[no-untyped-def]
    """A function of the dispatcher's arity that calls it: the export is compiled by pycc, and
    what it calls by the dispatcher, with the package's own numba options (``error_model``,
    ``_nrt``, inlining), as on first use."""
    n = dispatcher.py_func.__code__.co_argcount
    args = ", ".join(f"a{i}" for i in range(n))
    namespace = {"target": dispatcher}
    exec(f"def call({args}):\n    return target({args})\n", namespace)
    call = namespace["call"]
    call.release_gil = bool(dispatcher.targetoptions.get("nogil", False))
    return call


class BuildKernel(build_ext):
    """build_ext that compiles the kernel module with numba.pycc, and never fails the install
    over it unless asked to (``PRISMATIC_ARM_AOT=require``)."""

    def run(self) -> None:
        # An editable install builds in a temporary folder and copies the module into the source
        # (build_ext's run clears `inplace` while it builds): the package is imported from there.
        self._into_source = bool(self.inplace)
        super().run()

    def _package_dir(self, ext: Extension) -> Path:
        """The folder the installed package is imported from: the source folder for an
        editable install, else the build's copy of the package (what goes into the wheel)."""
        if getattr(self, "_into_source", False):
            build_py = self.get_finalized_command("build_py")
            return Path(build_py.get_package_dir(ext.name.rsplit(".", 1)[0])).resolve()
        return Path(self.get_ext_fullpath(ext.name)).parent.resolve()

    def build_extension(self, ext: Extension) -> None:
        if ext.name != _NAME:
            super().build_extension(ext)
            return
        choice = os.environ.get("PRISMATIC_ARM_AOT", "1")
        if choice == "0":
            print("prismatic_arm: PRISMATIC_ARM_AOT=0: kernel not compiled at install")
            return
        target = Path(self.get_ext_fullpath(ext.name))
        try:
            start = time.perf_counter()
            target.parent.mkdir(parents=True, exist_ok=True)
            cc, n = _compiler(self._package_dir(ext) / "__pycache__")
            cc.output_dir = str(target.parent)
            cc.output_file = target.name
            cc.compile()
            print(
                f"prismatic_arm: compiled the kernel's {n} entry points ahead of time into "
                f"{target} in {time.perf_counter() - start:.0f} s"
            )
        except Exception:
            if choice == "require":
                raise
            failure = traceback.format_exc()
            filled = _fill_cache(self._package_dir(ext) / "__pycache__")
            print(
                "prismatic_arm: WARNING: could not compile the kernel ahead of time; numba "
                + (
                    "compiled it into the package's cache instead, where processes load it"
                    if filled
                    else "will compile it on first use instead (a few seconds, then cached)"
                )
                + ":\n"
                + failure
            )


def _fill_cache(cache_dir: Path) -> bool:
    """Where the kernel module cannot be built (no C compiler for its wrapper), compile every
    entry point with numba into the package's cache (what its first use would compile); True if
    that worked. Never fails the install."""
    try:
        _jit = _kernel_source(cache_dir)
        for dispatcher, signature in _jit.ENTRY_POINTS.values():
            dispatcher.compile(signature)
        return True
    except Exception:
        print("prismatic_arm: numba could not fill the cache either:\n" + traceback.format_exc())
        return False


setup(
    ext_modules=[Extension(_NAME, sources=[], optional=True)],
    cmdclass={"build_ext": BuildKernel},
)
