"""The package's shape: families in folders, imports one way, exudyn in one place.

These read the source (``ast``), so they check what a contributor sees, not what happens to be
imported at run time.
"""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "gearmbs"
FAMILIES = ("pair", "gearbox", "periodic", "geometry", "analysis", "mbs")


def _modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
        yield ".".join(parts), path, rel.name == "__init__"


def _resolve(module, is_package, node):
    """Absolute name of the module a ``from ... import`` statement reads."""
    if node.level == 0:
        return node.module or ""
    base = module.split(".")
    if not is_package:
        base = base[:-1]
    base = base[: len(base) - (node.level - 1)] if node.level > 1 else base
    return ".".join(base + ([node.module] if node.module else []))


def _imports(top_level_only):
    """(importer, imported module, names, line) for every import inside gearmbs."""
    known = {name for name, _, _ in _modules()}
    for module, path, is_package in _modules():
        tree = ast.parse(path.read_text())
        nodes = tree.body if top_level_only else ast.walk(tree)
        for node in nodes:
            if isinstance(node, ast.ImportFrom):
                target = _resolve(module, is_package, node)
                for alias in node.names:
                    sub = f"{target}.{alias.name}"
                    yield module, (sub if sub in known else target), alias.name, node.lineno
            elif isinstance(node, ast.Import):
                for alias in node.names:
                    yield module, alias.name, None, node.lineno


def test_each_family_is_a_folder():
    for family in FAMILIES:
        assert (PACKAGE / family / "__init__.py").is_file(), family
    # the flat modules the families replaced are gone (their old names are aliases)
    for old in ("sdof", "params", "lateral", "assembly", "beam", "periodic_gearbox", "mesh",
                "backlash", "excitation", "_kernel", "_lateral_kernel"):  # fmt: skip
        assert not (PACKAGE / f"{old}.py").exists(), old


def test_no_import_circles():
    graph = {}
    for importer, imported, _, _ in _imports(top_level_only=True):
        if imported.startswith("gearmbs") and imported != importer:
            graph.setdefault(importer, set()).add(imported)

    def parents(name):  # importing gearmbs.a.b runs gearmbs.a first
        parts = name.split(".")
        return {".".join(parts[:i]) for i in range(2, len(parts))}

    for node in list(graph):
        graph[node] |= {p for t in graph[node] for p in parents(t) if p != node
                        and not node.startswith(p + ".")}  # fmt: skip
    state, stack = {}, []

    def visit(node):
        state[node] = "open"
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == "open":
                cycle = stack[stack.index(nxt):] + [nxt]
                pytest.fail("import circle: " + " -> ".join(cycle))
            if nxt not in state:
                visit(nxt)
        stack.pop()
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            visit(node)


def test_no_private_name_imported_across_modules():
    offenders = []
    for importer, imported, name, line in _imports(top_level_only=False):
        if not imported.startswith("gearmbs") or name is None:
            continue
        private_module = any(p.startswith("_") and p != "__init__" for p in imported.split("."))
        if (name.startswith("_") and name != "__version__") or private_module:
            offenders.append(f"{importer}:{line} imports {name} from {imported}")
    assert not offenders, "\n".join(offenders)


def test_exudyn_is_imported_only_by_the_mbs_family():
    users = {importer for importer, imported, _, _ in _imports(top_level_only=False)
             if imported.split(".")[0] == "exudyn"}  # fmt: skip
    assert users, "no module imports exudyn: the check would pass vacuously"
    assert all(u.startswith("gearmbs.mbs") for u in users), sorted(users)


# Which way imports go (docs/architecture.md): a module imports from its own family or from
# a lower layer (the applications of the top layer call each other). Results reach the presentation services (io, plotting) lazily, inside their
# to_npz/to_csv/plot methods; that is the one permitted upward step.
LAYERS = [
    {"errors", "version", "jit", "deprecation"},
    {"results"},
    {"system"},
    {"pair"},
    {"geometry"},
    {"gearbox"},
    {"periodic"},
    {"planetary"},
    {"analysis"},
    {"mbs"},
    {"io", "plotting"},
    {"presets", "reproduce", "crosscheck", "cli", "stage_cli", "__main__", ""},
]
PRESENTATION = {"io", "plotting"}


def _family(module):
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def _layer(family):
    for i, layer in enumerate(LAYERS):
        if family in layer:
            return i
    raise AssertionError(f"family {family!r} has no layer in LAYERS (add it, and to the docs)")


def test_imports_go_down_the_layers():
    lazy = {(a, b, line) for a, b, _, line in _imports(top_level_only=False)} - {
        (a, b, line) for a, b, _, line in _imports(top_level_only=True)}  # fmt: skip
    offenders = []
    for importer, imported, _, line in _imports(top_level_only=False):
        if not imported.startswith("gearmbs"):
            continue
        src, dst = _family(importer), _family(imported)
        if src == dst or _layer(dst) < _layer(src):
            continue
        if _layer(src) == _layer(dst) == len(LAYERS) - 1:  # the applications call each other
            continue
        if dst in PRESENTATION and (importer, imported, line) in lazy:
            continue
        offenders.append(f"{importer}:{line} ({src}, layer {_layer(src)}) imports {imported} "
                         f"({dst}, layer {_layer(dst)})")  # fmt: skip
    assert not offenders, "\n".join(offenders)
