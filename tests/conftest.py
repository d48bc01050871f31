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
    """Every expensive fixture computed once a session, whatever the number of processes: a test
    that uses module-scoped fixtures of its own module runs in the xdist group of the one among
    them that the others do not build on (with ``--dist loadgroup``), unless it names a group
    itself (of two it uses that are independent, the first by name); so the tests of one
    expensive fixture share a process, and different fixtures of a module spread over the
    processes. The module-scoped fixtures of the test modules are the expensive references
    (FE solves, studies, built wheels)."""
    for item in items:
        if item.get_closest_marker("xdist_group") is not None:
            continue
        info = getattr(item, "_fixtureinfo", None)
        if info is None:
            continue
        module = item.nodeid.split("::")[0]
        own = {}
        for name in info.names_closure:
            defs = [d for d in info.name2fixturedefs.get(name, ()) if d.scope == "module" and d.baseid == module]
            if defs:
                own[name] = defs[-1]
        if not own:
            continue
        below = {a for d in own.values() for a in d.argnames}
        top = sorted(n for n in own if n not in below) or sorted(own)
        item.add_marker(pytest.mark.xdist_group(f"{module}::{top[0]}"))
