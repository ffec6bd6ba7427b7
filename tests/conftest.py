import os
import sys

# Write bytecode caches during the test session even when the environment
# says not to (PYTHONDONTWRITEBYTECODE=1): without them every child Python
# process the tests start (example scripts, CLI runs, sweep and learning
# workers, xdist workers) recompiles the project's sources, and pytest
# rewrites the test modules' asserts again in each worker. Set before the
# project is imported below; children inherit the changed environment.
sys.dont_write_bytecode = False
os.environ.pop("PYTHONDONTWRITEBYTECODE", None)

import pytest  # noqa: E402

from morf_drake.paths import reference_dir  # noqa: E402


@pytest.fixture(scope="session")
def reference():
    """Path of the reference material; skips the test when it is absent."""
    ref = reference_dir()
    if ref is None:
        pytest.skip(
            "reference material (../shared/reference beside the checkout, or "
            "MORF_DRAKE_REFERENCE) is absent"
        )
    return ref


class ProcessTable:
    """The worker processes of a command the signal tests started, read from /proc (Linux)."""

    @staticmethod
    def children(pid: int) -> list[int]:
        """The worker processes of ``pid``: its children that are spawned interpreters."""
        found = []
        for entry in filter(str.isdigit, os.listdir("/proc")):
            try:
                with open(f"/proc/{entry}/stat") as f:
                    ppid = int(f.read().rsplit(")", 1)[1].split()[1])
                with open(f"/proc/{entry}/cmdline", "rb") as f:
                    spawned = b"spawn_main" in f.read()
            except (OSError, ValueError, IndexError):
                continue
            if ppid == pid and spawned:
                found.append(int(entry))
        return found

    @staticmethod
    def alive(pid: int) -> bool:
        """Whether ``pid`` runs (a zombie has ended)."""
        try:
            with open(f"/proc/{pid}/stat") as f:
                return f.read().rsplit(")", 1)[1].split()[0] != "Z"
        except OSError:
            return False


@pytest.fixture
def processes():
    """:class:`ProcessTable`: the worker processes of a started command."""
    return ProcessTable


#: Environment variable naming the system tools the test run must have
#: (comma-separated: ``graphviz``, ``chromium``). ``.ci/run`` sets it to the
#: tools it installed or found, so that a test needing one of them fails
#: there instead of skipping; elsewhere a missing tool is a skip with a reason.
REQUIRED_TOOLS_VARIABLE = "MORF_DRAKE_REQUIRE_TOOLS"


def required_tools() -> set[str]:
    """The tools :data:`REQUIRED_TOOLS_VARIABLE` names (lower case)."""
    text = os.environ.get(REQUIRED_TOOLS_VARIABLE, "")
    return {t.strip().lower() for t in text.split(",") if t.strip()}


@pytest.fixture(scope="session")
def missing_tool():
    """``missing_tool(tool, reason)``: fail when the run requires ``tool``, else skip."""

    def report(tool: str, reason: str):
        if tool.lower() in required_tools():
            pytest.fail(f"{reason}, but {REQUIRED_TOOLS_VARIABLE} requires {tool}")
        pytest.skip(reason)

    return report


def _module_fixtures(item) -> bool:
    """Whether ``item`` uses a fixture of module scope defined in its own test module."""
    info = getattr(item, "_fixtureinfo", None)
    if info is None:
        return False
    for name in info.names_closure:
        for fixturedef in info.name2fixturedefs.get(name, ()):
            if fixturedef.scope == "module":
                return True
    return False


#: Test files whose single tests take several seconds each (whole studies,
#: example scripts, builds in a subprocess): handed out right after the groups.
LONG_SINGLE_TESTS = (
    "tests/studies/",
    "tests/examples/",
    "tests/test_packaging.py",
    "tests/docs/test_docs_build.py",
)


def pytest_collection_modifyitems(config, items):
    """Keep each module's module-scoped fixtures on one pytest-xdist worker.

    A module fixture that builds a Diagram or runs a simulation for several
    tests is computed once per worker that runs one of them: with
    ``--dist loadgroup`` (pyproject's addopts) the tests of such a module form
    one group (``xdist_group``), so the fixture runs once. The groups are
    handed out first, then the long single tests (:data:`LONG_SINGLE_TESTS`),
    then the rest, so that short single tests fill the end of the run and
    the workers finish close together.
    """
    grouped, long_single, single = [], [], []
    for item in items:
        if _module_fixtures(item):
            item.add_marker(pytest.mark.xdist_group(item.nodeid.split("::")[0]))
            grouped.append(item)
        elif item.nodeid.startswith(LONG_SINGLE_TESTS):
            long_single.append(item)
        else:
            single.append(item)
    items[:] = grouped + long_single + single


#: Lines the tests recorded for the end of the run (``record_property("summary_line", text)``):
#: the property-based input test's counts, shown also when xdist runs it in a worker.
_SUMMARY_LINES: list[str] = []


def pytest_runtest_logreport(report):
    if report.when == "call":
        _SUMMARY_LINES.extend(v for k, v in report.user_properties if k == "summary_line")


def pytest_terminal_summary(terminalreporter):
    if _SUMMARY_LINES:
        terminalreporter.write_sep("-", "recorded by the tests")
        for line in _SUMMARY_LINES:
            terminalreporter.write_line(line)
