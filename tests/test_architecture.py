"""The layout shows the architecture: the library at the package's top imports no application,
simulator or ROS code, and no module imports itself back through a chain of others.

The import graph is read from the source (every ``import`` statement, also those inside
functions), so an import deferred into a function to dodge a cycle still counts.
"""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "f2f_track"
#: Around the library; the library imports none of them.
OUTER = ("f2f_track.app", "f2f_track.sim", "f2f_track.ros")
#: Third-party modules only the application may import.
APP_ONLY = ("matplotlib", "rosbags", "dask", "distributed", "tqdm")


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path, modules: set[str]) -> set[str]:
    """The modules (of ``modules``, or third-party top-level names) that ``path`` imports."""
    me = _module_name(path)
    package = me if path.name == "__init__.py" else me.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1] + ([base] if base else []))
            for a in node.names:  # `from pkg import submodule` imports the submodule
                out.add(f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base)
    return out


@pytest.fixture(scope="module")
def graph() -> dict[str, set[str]]:
    files = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    return {name: _imports(path, set(files)) for name, path in files.items()}


def _outer(name: str) -> bool:
    return any(name == o or name.startswith(o + ".") for o in OUTER)


def test_the_library_imports_no_application_simulator_or_ros_code(graph):
    wrong = {m: sorted(i for i in imported if _outer(i) or i.split(".")[0] in APP_ONLY)
             for m, imported in graph.items() if not _outer(m)}  # fmt: skip
    assert {m: i for m, i in wrong.items() if i} == {}


def test_the_application_modules_live_in_app():
    top = {p.stem for p in PACKAGE.glob("*.py")}
    assert not top & {"cli", "bench", "replay", "evaluation", "table1", "demo", "plots", "render_eval",
                      "image_replay", "detector_eval"}  # fmt: skip


def test_no_import_cycles(graph):
    internal = {m: {i for i in imported if i in graph and i != m} for m, imported in graph.items()}
    # The root package re-exports the library; a module importing `f2f_track` itself is an
    # application's convenience, not a cycle through the library's own modules.
    internal = {m: i - {"f2f_track"} for m, i in internal.items()}
    state: dict[str, int] = {}
    cycles = []

    def visit(m: str, stack: list[str]) -> None:
        state[m] = 1
        for n in sorted(internal[m]):
            if state.get(n) == 1:
                cycles.append(stack[stack.index(n):] + [n])
            elif n not in state:
                visit(n, stack + [n])
        state[m] = 2

    for m in sorted(internal):
        if m not in state:
            visit(m, [m])
    assert cycles == []


def test_the_graph_reader_sees_deferred_imports(tmp_path):
    """The checks above would pass vacuously if the reader missed imports inside functions."""
    f = PACKAGE / "app" / "cli" / "bench_tracker.py"
    imported = _imports(f, {"f2f_track.app.bench"})
    assert "f2f_track.app.bench" in imported  # imported inside the bench command only
