"""The package's layers: every import inside ``ltlmon`` points down the stack,
never up or in a cycle, and sits at the top of its module (optional
dependencies excepted)."""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "ltlmon"
# lowest first; a module may import from its own layer and the ones before it
LAYERS = ["errors", "logic", "automata", "algorithms", "io", "runtime", "cli"]
OPTIONAL = {"numpy", "graphviz", "torch", "jax"}  # imported where used: ltlmon needs only lark, networkx, dd


def _modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE).with_suffix("").parts
        yield path, parts


def _layer(parts):
    head = parts[0]
    if head in ("__init__", "__main__", "_moved"):
        return None  # the public façade (and its aliases of the old names) sits above everything
    return LAYERS.index(head)


def _typing_only(tree):
    """Imports under ``if TYPE_CHECKING:`` (annotations only, never run)."""
    return {id(n) for block in ast.walk(tree)
            if isinstance(block, ast.If) and getattr(block.test, "id", None) == "TYPE_CHECKING"
            for n in ast.walk(block)}


def _targets(path, parts, tree):
    """(imported ltlmon module parts, node) for every relative import that runs."""
    package = parts[:-1]
    skip = _typing_only(tree)
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level and id(node) not in skip:
            base = list(package[: len(package) - (node.level - 1)])
            if node.module:
                base += node.module.split(".")
            yield base, node


def test_imports_point_down_the_layers():
    upward = []
    for path, parts in _modules():
        own = _layer(parts)
        if own is None:
            continue
        for target, node in _targets(path, parts, ast.parse(path.read_text())):
            if not target:
                continue  # "from . import __version__"
            layer = LAYERS.index(target[0]) if target[0] in LAYERS else None
            if layer is not None and layer > own:
                upward.append(f"{'/'.join(parts)}.py:{node.lineno} imports {'.'.join(target)}")
    assert not upward, "\n".join(upward)


def test_no_import_inside_a_function():
    inner = []
    for path, parts in _modules():
        tree = ast.parse(path.read_text())
        for func in ast.walk(tree):
            if not isinstance(func, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(func):
                if isinstance(node, ast.Import):
                    names = {a.name.split(".")[0] for a in node.names}
                elif isinstance(node, ast.ImportFrom):
                    names = {(node.module or "").split(".")[0]} if not node.level else {"ltlmon"}
                else:
                    continue
                if not names <= OPTIONAL:
                    inner.append(f"{'/'.join(parts)}.py:{node.lineno}")
    assert not inner, "\n".join(inner)


def test_no_import_cycle_between_modules():
    graph = {}
    for path, parts in _modules():
        name = ".".join(parts)
        deps = set()
        for target, node in _targets(path, parts, ast.parse(path.read_text())):
            for alias in node.names:  # "from .x import y" may import the submodule y
                candidate = ".".join(target + [alias.name])
                is_module = PACKAGE.joinpath(*target, alias.name + ".py").exists()
                deps.add(candidate if is_module else ".".join(target))
        graph[name] = {d for d in deps if d}
    state = {}

    def visit(node, stack):
        state[node] = "open"
        for dep in graph.get(node, ()):
            if dep not in graph and dep + ".__init__" in graph:
                dep = dep + ".__init__"
            if state.get(dep) == "open":
                raise AssertionError("import cycle: " + " -> ".join(stack + [node, dep]))
            if dep in graph and dep not in state:
                visit(dep, stack + [node])
        state[node] = "done"

    for node in graph:
        if node not in state:
            visit(node, [])
