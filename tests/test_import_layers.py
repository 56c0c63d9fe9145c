"""The package's import layers: no module imports one of a higher layer, and no circles.

sim < perception < nav / enhance / rewards < eval / policy < viz < chains
< evaluation / training / recipe_config / recipe_errors / human / study, over the base
modules (keys, categories, ...) that everything may import. Imports inside functions count as well.
"""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "torchnav"
LAYERS = (
    {"__init__", "keys", "categories", "reset_mask", "colors", "map_channels", "stateful",
     "env_layers", "byte_kernels", "row_reset_env"},
    {"sim"},
    {"perception"},
    {"nav", "enhance", "rewards"},
    {"eval", "policy"},
    {"viz"},
    {"chains"},
    {"evaluation", "training", "recipe_config", "recipe_errors", "human", "study"},
)


def layer_of(module: str) -> int:
    """Return the layer of ``torchnav.<module>`` (a dotted name below the package)."""
    top = module.split(".")[0]
    found = [i for i, names in enumerate(LAYERS) if top in names]
    if not found:
        raise KeyError(f"torchnav.{module} belongs to no layer: add it to LAYERS")
    return found[0]


def package_imports(root: Path = PACKAGE) -> dict[str, set[str]]:
    """Return, for every module below ``root``, the torchnav modules it imports."""
    graph = {}
    for path in sorted(root.rglob("*.py")):
        name = ".".join(path.relative_to(root).with_suffix("").parts)
        found = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                if node.module.startswith("torchnav."):
                    found.add(node.module.removeprefix("torchnav."))
                elif node.module == "torchnav":
                    found.update(a.name for a in node.names)
            elif isinstance(node, ast.Import):
                found.update(a.name.removeprefix("torchnav.") for a in node.names
                             if a.name.startswith("torchnav."))
        graph[name] = found
    return graph


def upward_imports(graph: dict[str, set[str]]) -> list[str]:
    """Return ``"a -> b"`` for every import of a higher layer's module."""
    return sorted(f"{a} -> {b}" for a, targets in graph.items() for b in targets
                  if layer_of(b) > layer_of(a))


def import_circle(graph: dict[str, set[str]]) -> list[str]:
    """Return one circle of module imports (``[a, b, ..., a]``), or [] if there is none."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(node: str) -> list[str]:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        state[node] = 2
        path.pop()
        return []

    for start in sorted(graph):
        if start not in state and (found := visit(start)):
            return found
    return []


def test_no_module_imports_a_higher_layer():
    assert upward_imports(package_imports()) == []


def test_no_import_circles():
    assert import_circle(package_imports()) == []


def test_every_module_has_a_layer():
    for module in package_imports():
        layer_of(module)


def test_the_checks_catch_an_upward_import_and_a_circle():
    graph = {"nav.planner": {"viz.video"}, "viz.video": {"nav.planner"}, "keys": set()}
    assert upward_imports(graph) == ["nav.planner -> viz.video"]
    assert import_circle(graph) == ["nav.planner", "viz.video", "nav.planner"]
    with pytest.raises(KeyError, match="LAYERS"):
        layer_of("unknown")
