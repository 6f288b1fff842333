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


def _imports_of(graph, prefix: str) -> set[str]:
    return {i for m, imported in graph.items() if m == prefix or m.startswith(prefix + ".") for i in imported}


def _within(name: str, prefix: str) -> bool:
    return name == prefix or name.startswith(prefix + ".")


#: Who may not import whom inside the library: the stages below the tracker know nothing of it,
#: the product knows nothing of its baselines, the detectors nothing of geometry's consumers.
FORBIDDEN = {
    "f2f_track.geometry": ("f2f_track.tracker", "f2f_track.detect", "f2f_track.baselines", "f2f_track.io",
                           "f2f_track.ibvs", "f2f_track.graph"),
    "f2f_track.detect": ("f2f_track.tracker", "f2f_track.baselines", "f2f_track.graph", "f2f_track.ibvs"),
    "f2f_track.graph": ("f2f_track.tracker", "f2f_track.detect", "f2f_track.baselines", "f2f_track.io"),
    "f2f_track.ibvs": ("f2f_track.tracker", "f2f_track.detect", "f2f_track.baselines", "f2f_track.io"),
    "f2f_track.tracker": ("f2f_track.detect", "f2f_track.baselines", "f2f_track.io"),
    "f2f_track.io": ("f2f_track.tracker", "f2f_track.baselines"),  # a log carries setpoints and IBVS steps
}  # fmt: skip


@pytest.mark.parametrize("layer", list(FORBIDDEN))
def test_each_stage_imports_only_the_stages_below_it(graph, layer):
    wrong = sorted(i for i in _imports_of(graph, layer) if any(_within(i, f) for f in FORBIDDEN[layer]))
    assert wrong == []


def test_a_calibration_format_reads_through_the_common_module_never_the_dispatcher(graph):
    readers = [m for m in graph if m.startswith("f2f_track.io.calib.") and m.rsplit(".", 1)[1] not in ("load",)]
    assert readers and not [m for m in readers if "f2f_track.io.calib.load" in graph[m] or "f2f_track.io.calib" in
                            graph[m]]  # fmt: skip


def test_the_package_top_holds_few_modules_and_no_application_module_is_long():
    top = [p for p in PACKAGE.iterdir() if (p.suffix == ".py" and p.name != "__init__.py")
           or (p.is_dir() and (p / "__init__.py").exists())]  # fmt: skip
    assert len(top) <= 19, sorted(p.name for p in top)
    long = {str(p.relative_to(PACKAGE)): n for p in (PACKAGE / "app").rglob("*.py")
            if (n := len(p.read_text().splitlines())) > 500}  # fmt: skip
    assert long == {}


def test_the_class_a_user_holds_is_small():
    tree = ast.parse((PACKAGE / "tracker" / "core.py").read_text())
    tracker = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Tracker")
    methods = [n.name for n in tracker.body if isinstance(n, ast.FunctionDef)]
    assert len(methods) <= 12, methods


#: Modules without logic of their own: constants or a protocol (exercised where they are used).
NO_LOGIC = {"app/demo.py", "detect/base.py"}


def test_every_module_with_logic_has_its_tests_at_the_mirrored_path():
    tests = PACKAGE.parent / "tests"
    missing = sorted(str(rel) for p in PACKAGE.rglob("*.py") if p.name not in ("__init__.py", "__main__.py")
                     and str(rel := p.relative_to(PACKAGE)) not in NO_LOGIC
                     and not (tests / rel.parent / f"test_{p.name}").is_file())  # fmt: skip
    assert missing == []


def test_no_issue_numbers_in_the_source_tests_or_docs():
    import re

    root = PACKAGE.parent
    files = [*PACKAGE.rglob("*.py"), *(root / "tests").rglob("*.py"), *(root / "docs").glob("*.md"), root / "README.md",
             *(root / "scripts").glob("*.py"), *(root / "models").glob("*.md"), *(root / "ros2").rglob("*.py")]
    pattern = re.compile(r"\b(issue|stop)s? \d+\b", re.IGNORECASE)
    found = {str(f.relative_to(root)): m.group(0) for f in files if (m := pattern.search(f.read_text()))}
    assert found == {}
