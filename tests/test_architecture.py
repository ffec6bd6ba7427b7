"""The package's structure keeps its rules: no loop, few and explained lazy imports, public names.

The layers themselves are import-linter contracts in ``pyproject.toml``
(``lint-imports``, run by ``.ci/run``); these tests check what the contracts
do not say: that no two modules import each other through any chain (with
imports inside functions counted), that a ``morf_drake`` import inside a
function is rare and says why, and that no module imports another module's
private name.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import grimp
import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "morf_drake"
#: At most this many ``morf_drake`` imports inside functions in the package.
MAX_LOCAL_IMPORTS = 25


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _sources(*folders: str):
    for folder in folders:
        for path in sorted((ROOT / folder).rglob("*.py")):
            yield path, ast.parse(path.read_text(encoding="utf-8"), filename=str(path))


def _import_cycles(graph) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in graph.find_modules_directly_imported_by(v):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                cycles.append(sorted(component))

    for module in sorted(graph.modules):
        if module not in index:
            visit(module)
    return cycles


def test_no_import_loop_among_the_packages_modules():
    # grimp reads every import statement, those inside functions and under
    # TYPE_CHECKING included, so a lazy import cannot hide a loop.
    graph = grimp.build_graph("morf_drake", cache_dir=None)
    assert _import_cycles(graph) == []


def test_the_loop_finder_finds_a_loop():
    class Graph:
        modules = {"a", "b", "c"}
        edges = {"a": {"b"}, "b": {"a"}, "c": {"a"}}

        def find_modules_directly_imported_by(self, m):
            return self.edges[m]

    assert _import_cycles(Graph()) == [["a", "b"]]


def _local_imports(tree: ast.AST):
    """``morf_drake`` import statements inside a function body."""
    for fn in ast.walk(tree):
        if not isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef):
            continue
        for node in ast.walk(fn):
            if isinstance(node, ast.ImportFrom) and (
                node.level > 0 or (node.module or "").split(".")[0] == "morf_drake"
            ):
                yield node
            elif isinstance(node, ast.Import) and any(
                a.name.split(".")[0] == "morf_drake" for a in node.names
            ):
                yield node


def test_imports_inside_functions_are_few_and_each_says_why():
    found = []
    for path, tree in _sources("morf_drake"):
        lines = path.read_text(encoding="utf-8").splitlines()
        for node in {id(n): n for n in _local_imports(tree)}.values():
            line = lines[node.lineno - 1]
            above = lines[node.lineno - 2].strip() if node.lineno > 1 else ""
            commented = "#" in line or above.startswith("#")
            found.append((f"{path.relative_to(ROOT)}:{node.lineno}", commented))
    assert len(found) <= MAX_LOCAL_IMPORTS, f"{len(found)} local imports: {found}"
    assert [where for where, commented in found if not commented] == []


def _private_imports(tree: ast.AST, module: str):
    for node in ast.walk(tree):
        if not isinstance(node, ast.ImportFrom):
            continue
        if node.level:
            base = module.rsplit(".", node.level)[0]
            source = f"{base}.{node.module}" if node.module else base
        else:
            source = node.module or ""
        if source.split(".")[0] != "morf_drake" or source == module:
            continue
        for alias in node.names:
            name = alias.name
            if name.startswith("_") and not (name.startswith("__") and name.endswith("__")):
                yield f"{source}.{name}"


@pytest.mark.parametrize("folder", ["morf_drake", "tests", "benchmarks", "examples", "studies"])
def test_no_private_name_is_imported_from_another_module(folder):
    found = []
    for path, tree in _sources(folder):
        module = _module_name(path)
        found += [f"{path.relative_to(ROOT)}: {n}" for n in _private_imports(tree, module)]
    assert found == []


def test_the_private_import_finder_finds_one():
    tree = ast.parse("from morf_drake.run import _derive_columns\nfrom morf_drake import x\n")
    assert list(_private_imports(tree, "tests.test_x")) == ["morf_drake.run._derive_columns"]


def test_a_plain_cpg_rbf_scenario_run_does_not_enter_learning_or_studies(tmp_path):
    """Loading, building and running a policy scenario (the run application) enters no learning."""
    script = (
        "import sys, warnings\n"
        "warnings.simplefilter('ignore')\n"
        "from morf_drake.scenario import load_scenario\n"
        "from morf_drake.run import run_scenario\n"
        "sc = load_scenario('morf_reference_policy', ['duration=0.3'])\n"
        f"run_scenario(sc, {str(tmp_path)!r})\n"
        "entered = sorted(m for m in sys.modules if m.startswith(('morf_drake.learning',"
        " 'morf_drake.study')))\n"
        "print(entered)\n"
    )
    argv = [sys.executable, "-c", script]
    out = subprocess.run(argv, capture_output=True, text=True, check=True)
    assert out.stdout.strip().splitlines()[-1] == "[]", out.stdout + out.stderr
    assert (tmp_path / "timeseries.csv").is_file()


def _lint_imports(root: Path) -> subprocess.CompletedProcess:
    linter = Path(sys.executable).with_name("lint-imports")
    env = {"PYTHONPATH": str(root), "PATH": str(linter.parent), "HOME": str(root)}
    return subprocess.run(
        [str(linter), "--no-cache"], cwd=root, env=env, capture_output=True, text=True
    )


#: Imports the one-way-house change removed, each put back in a copy of the package.
PLANTED = {
    "build enters learning": ("morf_drake/build.py", "import morf_drake.learning.train"),
    "registry reads the schema": ("morf_drake/robots/registry.py", "import morf_drake.scenario"),
    "run knows the interactive session": (
        "morf_drake/run.py",
        "import morf_drake.interactive.session",
    ),
    "a mechanism knows a body": ("morf_drake/systems/so2.py", "import morf_drake.robots.servo"),
    "learning borrows from studies": (
        "morf_drake/learning/rollout.py",
        "import morf_drake.study.worker",
    ),
}


@pytest.fixture(scope="module")
def package_copy(tmp_path_factory):
    import shutil

    root = tmp_path_factory.mktemp("house")
    shutil.copytree(PACKAGE, root / "morf_drake", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", root / "pyproject.toml")
    return root


def test_lint_imports_keeps_the_contracts_of_the_package_as_it_is(package_copy):
    out = _lint_imports(package_copy)
    assert out.returncode == 0, out.stdout + out.stderr


@pytest.mark.parametrize("mend", sorted(PLANTED))
def test_lint_imports_fails_when_a_removed_import_is_put_back(package_copy, mend):
    rel, line = PLANTED[mend]
    path = package_copy / rel
    original = path.read_text(encoding="utf-8")
    try:
        path.write_text(original + f"\n{line}  # planted\n", encoding="utf-8")
        out = _lint_imports(package_copy)
    finally:
        path.write_text(original, encoding="utf-8")
    assert out.returncode != 0, out.stdout
    assert "BROKEN" in out.stdout
