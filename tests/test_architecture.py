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
    if head in ("__init__", "__main__"):
        return None  # the public façade sits above everything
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


# -- ltlmon_rl ---------------------------------------------------------------------------------
RL_PACKAGE = PACKAGE.parent / "ltlmon_rl"
# lowest first: a module may import from its own layer and the ones before it
RL_LAYERS = ["envs", "wrappers", "algos", "registry", "runs", "sweep", "experiments", "cli"]
#: imports that stay inside a function, each for a reason given in a comment where it is
RL_INNER_ALLOWED = {
    ("__init__", "wrappers.vec_wrapper"),    # VecLTLCostWrapper needs stable-baselines3; `import ltlmon_rl` not
    ("envs/driving", "highway_env"),         # highway-env (pygame) only when a driving env is built
    ("experiments/plots", "matplotlib"),     # slow, and Agg must be chosen before pyplot is imported
    ("experiments/plots", "matplotlib.pyplot"),
}
#: optional extras: imported where used (ltlmon_rl needs none of them to train and evaluate)
RL_OPTIONAL = {"ray", "tensorboard"}


def _rl_modules():
    for path in sorted(RL_PACKAGE.rglob("*.py")):
        yield path, path.relative_to(RL_PACKAGE).with_suffix("").parts


def _rl_layer(parts):
    head = parts[0]
    if head in ("__init__", "__main__"):
        return None   # the public façade sits above everything
    return RL_LAYERS.index(head)


def test_ltlmon_rl_imports_point_down_its_layers():
    upward = []
    for path, parts in _rl_modules():
        own = _rl_layer(parts)
        if own is None:
            continue
        for target, node in _targets(path, parts, ast.parse(path.read_text())):
            if target and target[0] in RL_LAYERS and RL_LAYERS.index(target[0]) > own:
                upward.append(f"ltlmon_rl/{'/'.join(parts)}.py:{node.lineno} imports {'.'.join(target)}")
    assert not upward, "\n".join(upward)


def test_ltlmon_rl_uses_only_the_top_level_names_of_ltlmon():
    inner = []
    for path, parts in _rl_modules():
        for node in ast.walk(ast.parse(path.read_text())):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module] if isinstance(node, ast.ImportFrom) and not node.level else [])
            inner += [f"ltlmon_rl/{'/'.join(parts)}.py:{node.lineno} imports {name}"
                      for name in names if name and name.startswith("ltlmon.")]
    assert not inner, "\n".join(inner)


def test_ltlmon_rl_has_no_import_inside_a_function_but_the_allowed_ones():
    inner = []
    for path, parts in _rl_modules():
        tree = ast.parse(path.read_text())
        where = "/".join(parts)
        for func in ast.walk(tree):
            if not isinstance(func, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(func):
                if isinstance(node, ast.Import):
                    names = [a.name for a in node.names]
                elif isinstance(node, ast.ImportFrom):
                    names = [("." * node.level) + (node.module or "")] if node.level else [node.module or ""]
                else:
                    continue
                for name in names:
                    plain = name.lstrip(".")
                    if (where, plain) in RL_INNER_ALLOWED or plain.split(".")[0] in RL_OPTIONAL:
                        continue
                    inner.append(f"ltlmon_rl/{where}.py:{node.lineno} imports {name}")
    assert not inner, "\n".join(inner)


def test_ltlmon_rl_has_no_import_cycle_between_modules():
    graph = {}
    for path, parts in _rl_modules():
        deps = set()
        for target, node in _targets(path, parts, ast.parse(path.read_text())):
            for alias in node.names:  # "from .x import y" may import the submodule y
                is_module = RL_PACKAGE.joinpath(*target, alias.name + ".py").exists()
                deps.add(".".join(target + [alias.name]) if is_module else ".".join(target))
        graph[".".join(parts)] = {d for d in deps if d}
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
