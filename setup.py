"""Builds ``prismatic_arm._kernel``: the kernel's entry points compiled ahead of time.

Everything else about the package is in ``pyproject.toml``. This file exists for one extension
module, compiled at install (``pip install .`` or ``pip install -e .``) by ``numba.pycc`` from the
package's own numba source: the functions that Python calls, declared with their signatures by
``prismatic_arm._jit.entries`` at the foot of each compiled module, with everything they call.
The package then starts without compiling anything (see ``prismatic_arm._jit``).

``numba.pycc`` needs a C compiler to build the module's wrapper. Without one, or if the build fails
for any other reason, the install goes on without the module, says so, and the kernel is compiled
by numba on first use instead (a few seconds, then cached): the same source, the same results.
``PRISMATIC_ARM_AOT=0`` skips the build; ``PRISMATIC_ARM_AOT=require`` makes a failed build fail
the install. The module is compiled for this machine's processor (``PRISMATIC_ARM_CPU``, default
``host``; ``generic`` for a wheel to be copied to other machines).
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
import traceback
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

_SRC = Path(__file__).resolve().parent / "src"
_NAME = "prismatic_arm._kernel"


def _compiler(build_temp: str):  # type: ignore[no-untyped-def]
    """A ``numba.pycc.CC`` exporting every entry point, and ``source_hash()``."""
    os.environ["PRISMATIC_ARM_KERNEL"] = "jit"  # never load a previous build while building
    # numba compiles the callees on the way: keep its cache out of the source tree.
    os.environ["NUMBA_CACHE_DIR"] = str(Path(build_temp) / "numba-cache")
    sys.path.insert(0, str(_SRC))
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
    import prismatic_arm.vector  # noqa: F401  (imports the other compiled modules)
    from prismatic_arm import _jit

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
            with tempfile.TemporaryDirectory() as temp:
                cc, n = _compiler(temp)
                target.parent.mkdir(parents=True, exist_ok=True)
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
            print(
                "prismatic_arm: WARNING: could not compile the kernel ahead of time; it will be "
                "compiled by numba on first use instead (a few seconds, then cached):\n"
                + traceback.format_exc()
            )


setup(
    ext_modules=[Extension(_NAME, sources=[], optional=True)],
    cmdclass={"build_ext": BuildKernel},
)
