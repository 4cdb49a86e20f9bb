"""The packages are layered: imports point one way, no module takes part in an import circle.

Every import of every module (also those inside functions; not those under ``if TYPE_CHECKING:``,
which are type-only) is read from the source with :mod:`ast`, resolved to the module it names and
checked against the stages of docs/architecture.md.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
from conftest import ROOT

PACKAGES = ("modelgen", "cosim")
# modelgen's stages, each importing only the ones before it (ground: errors, package)
MODELGEN_LAYERS = (
    ("modelgen.errors", "modelgen.package", "modelgen.output", "modelgen.progress"),
    ("modelgen.spec",),
    ("modelgen.derivation",),
    ("modelgen.evaluation",),
    ("modelgen.emit",),
    ("modelgen.fmu",),
    ("modelgen.generate", "modelgen.bench", "modelgen.export"),
    ("modelgen.cli", "modelgen.__main__", "modelgen"),
)
# cosim: the co-simulation core, then the analysis and reporting on top of it, then the command line
COSIM_LAYERS = (
    ("cosim.files",),
    ("cosim.system",),
    ("cosim.ssp", "cosim.master"),
    ("cosim.load", "cosim.results", "cosim"),
    ("cosim.analysis",),
    ("cosim.verify", "cosim.sweep"),
    ("cosim.cli", "cosim.sweep_cli", "cosim.__main__"),
)


def _modules() -> dict[str, Path]:
    found = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            parts = path.relative_to(ROOT).with_suffix("").parts
            name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
            found[name] = path
    return found


MODULES = _modules()


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _resolve(module: str, is_package: bool, node: ast.ImportFrom) -> list[str]:
    if node.level == 0:
        base = node.module or ""
    else:
        parts = module.split(".") if is_package else module.split(".")[:-1]
        parts = parts[: len(parts) - (node.level - 1)]
        base = ".".join(parts + ([node.module] if node.module else []))
    names = [f"{base}.{alias.name}" for alias in node.names]
    return [n if n in MODULES else base for n in names]


def imports_of(module: str) -> set[str]:
    """Project modules that ``module`` imports at run time."""
    path = MODULES[module]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found: set[str] = set()

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            found.update(_resolve(module, path.name == "__init__.py", node))
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return {name for name in found if name in MODULES and name != module}


def _layer(module: str, layers: tuple[tuple[str, ...], ...]) -> int | None:
    best = None
    for k, names in enumerate(layers):
        for name in names:
            if module == name or module.startswith(name + "."):
                if best is None or len(name) > best[1]:
                    best = (k, len(name))
    return None if best is None else best[0]


def test_every_module_has_a_layer():
    for module in MODULES:
        layers = MODELGEN_LAYERS if module.startswith("modelgen") else COSIM_LAYERS
        assert _layer(module, layers) is not None, f"{module} is in no layer of this test: add it"


@pytest.mark.parametrize("module", sorted(MODULES))
def test_imports_point_down(module):
    layers = MODELGEN_LAYERS if module.startswith("modelgen") else COSIM_LAYERS
    mine = _layer(module, layers)
    for target in imports_of(module):
        independent = f"{module} imports {target}: modelgen and cosim are independent"
        assert target.split(".")[0] == module.split(".")[0], independent
        theirs = _layer(target, layers)
        assert theirs <= mine, f"{module} (layer {mine}) imports {target} (layer {theirs}): an import that points up"


def test_no_import_circle():
    graph = {m: imports_of(m) for m in MODULES}
    state: dict[str, int] = {}

    def walk(node: str, path: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(graph[node]):
            # a package's __init__ re-exporting its own modules is not a circle with them
            if node.startswith(nxt + ".") or nxt.startswith(node + "."):
                continue
            if state.get(nxt) == 1:
                cycle = [*path[path.index(nxt) :], nxt] if nxt in path else [node, nxt]
                pytest.fail("import circle: " + " -> ".join(cycle))
            if nxt not in state:
                walk(nxt, [*path, nxt])
        state[node] = 2

    for module in sorted(graph):
        if module not in state:
            walk(module, [module])
