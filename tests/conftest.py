from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "params" / "paper.yaml"


@pytest.fixture(scope="session")
def paper_path():
    return PAPER


@pytest.fixture(scope="session")
def paper():
    import gallopkit

    return gallopkit.load_params(PAPER)


@pytest.hookimpl(tryfirst=True)  # before pytest-xdist's loadgroup reads the groups
def pytest_collection_modifyitems(config, items):
    """Every expensive fixture computed once a session, whatever the number of processes: the tests
    of a module that use a module-scoped fixture of that module run in one xdist group (with
    ``--dist loadgroup``), unless a test names a group itself. The module-scoped fixtures of the
    test modules are the expensive references (FE solves, studies, built wheels)."""
    for item in items:
        if item.get_closest_marker("xdist_group") is not None:
            continue
        info = getattr(item, "_fixtureinfo", None)
        if info is None:
            continue
        module = item.nodeid.split("::")[0]
        for name in info.names_closure:
            defs = info.name2fixturedefs.get(name, ())
            if any(d.scope == "module" and d.baseid == module for d in defs):
                item.add_marker(pytest.mark.xdist_group(f"{module}::module-fixtures"))
                break
