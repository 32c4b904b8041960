"""The layout keeps its promises: the Python modules import each other without a circle (not
even from inside a function), no source file outgrows 800 lines, experiments does not import
the viewer, only the core reads the URDF, no preset's name steers the C++ core, and the core's
layers include only the layers below them."""
import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PACKAGE = REPO / "python" / "spidar"


def _imports(path):
    """The spidar modules a module imports, anywhere in it."""
    tree = ast.parse(path.read_text())
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level == 1 and node.module:             # from .x import y
                out.add(node.module.split(".")[0])
            elif node.level == 1:                             # from . import x, y
                out.update(a.name for a in node.names)
            elif node.module and node.module.startswith("spidar."):
                out.add(node.module.split(".")[1])
            elif node.module == "spidar":
                out.update(a.name for a in node.names)
        elif isinstance(node, ast.Import):
            out.update(a.name.split(".")[1] for a in node.names if a.name.startswith("spidar."))
    modules = {p.stem for p in PACKAGE.glob("*.py")}
    return {m for m in out if m in modules} - {path.stem}


def test_no_import_circle():
    graph = {p.stem: _imports(p) for p in PACKAGE.glob("*.py") if p.stem != "__init__"}
    state, stack = {}, []

    def visit(node):
        state[node] = "open"
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if nxt == "__init__":
                continue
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


def _sources():
    for pattern in ("cpp/**/*.hpp", "cpp/**/*.cpp", "python/**/*.py", "python/bindings/*.cpp",
                    "python/bindings/*.hpp", "tests/**/*.py", "tests/**/*.cpp", "bench/*", "scripts/*.py"):
        yield from REPO.glob(pattern)


def test_no_source_file_over_800_lines():
    long = {str(p.relative_to(REPO)): n for p in _sources() if p.is_file() and p.suffix != ".pyi"
            for n in [len(p.read_text().splitlines())] if n > 800}
    assert not long, f"files over 800 lines: {long}"


def test_experiments_does_not_import_the_viewer():
    code = "import sys, spidar.experiments; print('spidar.viewer' in sys.modules, 'matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "False"]


def test_the_urdf_is_read_by_the_core_alone():
    """One reader of the robot description: no Python module parses XML (the viewer, the
    envs, the exporters and the MuJoCo model take the core's description)."""
    for path in sorted(PACKAGE.glob("*.py")):
        tree = ast.parse(path.read_text())
        names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        names |= {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
        assert not any(m.startswith(("xml", "lxml")) for m in names), f"{path.name} imports an XML parser"


def test_no_preset_name_in_the_core():
    names = ("hover", "aerial_transformation", "leg_lift", "walk", "seamless")
    for path in list((REPO / "cpp").rglob("*.?pp")) + list((REPO / "python" / "bindings").glob("*.?pp")):
        for n, line in enumerate(path.read_text().splitlines(), 1):
            for name in names:
                assert f'"{name}"' not in line, f"{path.relative_to(REPO)}:{n}: the preset name {name!r} in the core"


# The core's layers and the ones each may include (the tick's data flows downward).
LAYERS = {
    "common": {"common", "model"},
    "model": {"model", "common"},
    "allocation": {"allocation", "model", "common"},
    "control": {"control", "model", "common"},
    "terrain": {"terrain", "common", "model"},
    "gait": {"gait", "terrain", "model", "common"},
    "sim": {"sim", "terrain", "model", "common"},
    "mission": {"mission", "control", "gait", "terrain", "model", "sim", "common"},
    "loop": {"loop", "mission", "control", "allocation", "gait", "terrain", "model", "sim", "common"},
}


def test_layers_include_only_the_layers_below():
    pattern = re.compile(r'#include "spidar/([a-z_]+)/')
    for path in (REPO / "cpp").rglob("*.?pp"):
        rel = path.relative_to(REPO / "cpp")
        layer = rel.parts[2] if rel.parts[0] == "include" else rel.parts[1]
        for n, line in enumerate(path.read_text().splitlines(), 1):
            found = pattern.search(line)
            if found:
                assert found.group(1) in LAYERS[layer], \
                    f"cpp/{rel}:{n}: the {layer} layer includes {found.group(1)}/ (allowed: {sorted(LAYERS[layer])})"
