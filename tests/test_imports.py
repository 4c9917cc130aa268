"""The package's modules import one another without a cycle: arrows point one way.

The graph is read from the source with ``ast``, imports inside functions and under
``TYPE_CHECKING`` included (a function-level import that dodges a cycle at import time is still a
cycle in the design), so the test does not depend on what happens to be imported when it runs.
The same reading checks that no function takes more than a dozen parameters.
"""

from __future__ import annotations

import ast
from pathlib import Path

import prismatic_arm

PACKAGE = Path(prismatic_arm.__file__).resolve().parent
NAME = "prismatic_arm"


def _module_name(path: Path) -> str:
    return NAME if path.name == "__init__.py" else f"{NAME}.{path.stem}"


def import_graph(package: Path = PACKAGE) -> dict[str, set[str]]:
    """module -> the package's modules it imports anywhere in its source."""
    modules = {_module_name(p) for p in package.glob("*.py")}
    graph: dict[str, set[str]] = {}
    for path in sorted(package.glob("*.py")):
        me = _module_name(path)
        deps: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:  # relative: resolve against the package
                    base = NAME if node.level == 1 else ""
                    mod = f"{base}.{node.module}" if node.module else base
                else:
                    mod = node.module or ""
                # `from prismatic_arm import task` imports the module prismatic_arm.task.
                targets = [mod, *(f"{mod}.{alias.name}" for alias in node.names)]
            else:
                continue
            for t in targets:
                # `import prismatic_arm.x.y` and `from prismatic_arm.x import y` depend on x.
                parts = t.split(".")
                for k in range(len(parts), 0, -1):
                    name = ".".join(parts[:k])
                    if name in modules:
                        deps.add(name)
                        break
        # Every submodule's import runs the package's __init__ first: that edge is implicit, not
        # a design choice, so the package itself is left out of a submodule's dependencies.
        graph[me] = deps - {me, NAME} if me != NAME else deps - {me}
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` as a path [a, b, ..., a], or None."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return path[path.index(nxt) :] + [nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        path.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state:
            found = visit(node)
            if found:
                return found
    return None


def test_the_package_has_no_import_cycle() -> None:
    graph = import_graph()
    assert len(graph) > 10 and f"{NAME}.env" in graph[f"{NAME}.vector"]  # the graph is read
    cycle = find_cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])


def test_the_cycle_check_finds_cycles(tmp_path: Path) -> None:
    # A function-level import and a type-only one close cycles too.
    pkg = tmp_path / NAME
    pkg.mkdir()
    (pkg / "__init__.py").write_text("from prismatic_arm.a import f\n")
    (pkg / "a.py").write_text("def f():\n    from prismatic_arm import b\n    return b\n")
    (pkg / "b.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from prismatic_arm.a import f\n"
    )
    (pkg / "c.py").write_text("import prismatic_arm.b\n")
    graph = import_graph(pkg)
    assert graph[NAME] == {f"{NAME}.a"} and graph[f"{NAME}.c"] == {f"{NAME}.b"}
    assert find_cycle(graph) == [f"{NAME}.a", f"{NAME}.b", f"{NAME}.a"]
    (pkg / "b.py").write_text("X = 1\n")
    assert find_cycle(import_graph(pkg)) is None


MAX_PARAMETERS = 12


def _parameters(fn: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    a = fn.args
    return len(a.posonlyargs) + len(a.args) + len(a.kwonlyargs) + (a.vararg is not None)


def test_no_function_takes_more_than_a_dozen_parameters() -> None:
    """Twelve or fewer named parameters per function (``**kwargs`` not counted): state, settings
    and outputs travel as named bundles, so that two swapped arrays cannot run silently."""
    over = []
    for path in sorted(PACKAGE.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                if _parameters(node) > MAX_PARAMETERS:
                    over.append(f"{path.name}:{node.lineno} {node.name} ({_parameters(node)})")
    assert not over, over
    # The count is right: a made-up function of 13 parameters is caught.
    code = "def f(a, b, c, d, e, f, g, h, i, j, k, l, *m): pass"
    fn = ast.parse(code).body[0]
    assert isinstance(fn, ast.FunctionDef) and _parameters(fn) == 13
