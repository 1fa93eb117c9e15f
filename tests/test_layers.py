"""The package's layers (docs/workflow.md, "The code"): each module imports only from its own
layer and the layers below it, and no two modules import each other, directly or through others
(every import counts: at the top, inside a function or only for type checking).

The graph is read from the source (``ast``), so the test needs no import of the package and
fails on the first upward import or cycle a change brings, naming the modules.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "workflow" / "tvcaero"

#: Bottom to top. A subpackage is a layer; the root's modules are the foundation, except the
#: package's interface (its ``__init__``, lazy names for users, and the command line).
LAYERS = (
    "foundation",  # errors, files, version, logs, exchange
    "workarounds",
    "aero",
    "settings",
    "cases",
    "cfd",
    "fit",
    "model",
    "products",
    "export",
    "control",
    "design",
    "example",
    "pipeline",
    "interface",  # tvcaero/__init__.py, cli.py
)
INTERFACE = {"tvcaero", "tvcaero.cli"}


def modules() -> dict[str, Path]:
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        found[name] = path
    return found


def layer(module: str) -> str:
    if module in INTERFACE:
        return "interface"
    parts = module.split(".")
    return parts[1] if len(parts) > 2 or (PACKAGE / parts[1]).is_dir() else "foundation"


def imports(module: str, path: Path, known: dict[str, Path]) -> set[str]:
    """The package's modules that `module` imports anywhere in its source."""
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                found.add(sub if sub in known else target)
        elif isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
    return {m for m in found if m in known and m != module}


GRAPH = {m: imports(m, p, modules()) for m, p in modules().items()}


def test_every_module_is_in_a_layer():
    assert {layer(m) for m in GRAPH} <= set(LAYERS)
    for name in LAYERS[1:-1]:
        assert (PACKAGE / name / "__init__.py").is_file(), name


@pytest.mark.parametrize("module", sorted(GRAPH))
def test_no_module_imports_from_a_layer_above_its_own(module):
    rank = LAYERS.index(layer(module))
    upward = sorted(m for m in GRAPH[module] if LAYERS.index(layer(m)) > rank)
    assert not upward, f"{module} ({layer(module)}) imports {upward}"


def test_no_import_cycles():
    """Depth-first search of the module graph; a cycle is reported as its chain of modules."""
    state: dict[str, int] = {}  # 1 on the current path, 2 done

    def visit(module: str, path: list[str]) -> None:
        state[module] = 1
        for dep in sorted(GRAPH[module]):
            if state.get(dep) == 1:
                pytest.fail("import cycle: " + " -> ".join([*path[path.index(dep) :], dep]))
            if dep not in state:
                visit(dep, [*path, dep])
        state[module] = 2

    for module in sorted(GRAPH):
        if module not in state:
            visit(module, [module])


def test_the_subpackages_do_not_import_the_package_interface():
    """``tvcaero/__init__`` loads names lazily for users; inside the package a module imports the
    defining module, so that importing one layer never loads another through the interface."""
    offenders = sorted(m for m, deps in GRAPH.items() if "tvcaero" in deps and m not in INTERFACE)
    assert not offenders, offenders


def _listed(text: str, start: str, pattern: str) -> list[str]:
    section = text[text.index(start) :]
    section = section[: section.index("\n## ", 1)] if "\n## " in section[1:] else section
    return re.findall(pattern, section, re.M)


def test_the_readme_and_the_workflow_page_list_the_layers_in_order():
    """The README's code map (one line per subpackage) and the workflow page's table are the
    tree: every subpackage, in the layers' order, and nothing else."""
    root = PACKAGE.parent.parent
    subpackages = sorted(p.parent.name for p in PACKAGE.glob("*/__init__.py"))
    assert sorted(LAYERS[1:-1]) == subpackages
    readme = _listed((root / "README.md").read_text(), "## The code", r"^- `(\w+)/`:")
    page = _listed(
        (root / "docs" / "workflow.md").read_text(),
        "## How the code is laid out",
        r"^\| `(\w+)/` \|",
    )
    assert readme == page == list(LAYERS[1:-1])
