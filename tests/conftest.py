import pytest

from morf_drake.paths import reference_dir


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


def pytest_collection_modifyitems(config, items):
    """Keep each module's module-scoped fixtures on one pytest-xdist worker.

    A module fixture that builds a Diagram or runs a simulation for several
    tests is computed once per worker that runs one of them: with
    ``--dist loadgroup`` (pyproject's addopts) the tests of such a module form
    one group (``xdist_group``), so the fixture runs once. The groups are
    handed out first, before the single tests, so that the short single tests
    fill the end of the run rather than one long group.
    """
    grouped, single = [], []
    for item in items:
        if _module_fixtures(item):
            item.add_marker(pytest.mark.xdist_group(item.nodeid.split("::")[0]))
            grouped.append(item)
        else:
            single.append(item)
    items[:] = grouped + single
