"""The workbook as a package: its data ship in the wheel and are found without ``__file__``,
``gallopkit run`` works from an installed wheel in any folder, the repository's
``notebooks/`` and ``params/`` lead to the packaged files, and the imports run one way."""
from __future__ import annotations

import ast
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "gallopkit"
#: The modules that must find their data through importlib.resources.
DATA_USERS = sorted((PACKAGE / "workbook").rglob("*.py")) + [PACKAGE / "cli.py"]
#: How long building a wheel and making a venv may take here [s] (about 10 s in all).
BUILD_TIMEOUT = 120


def _packaged(folder: Path, pattern: str) -> list[str]:
    return sorted(p.name for p in folder.glob(pattern))


def _workbook():
    """gallopkit.workbook's folders and its pipeline, imported by the tests (matplotlib and
    papermill: not at collection)."""
    from gallopkit.workbook import NOTEBOOKS_DIR, PARAMS_DIR, pipeline

    return NOTEBOOKS_DIR, PARAMS_DIR, pipeline


# ---------------------------------------------------------------------------------------
# The repository's layout
def test_top_level_notebooks_are_links_to_the_packaged_ones():
    NOTEBOOKS_DIR, _, _ = _workbook()
    top = ROOT / "notebooks"
    assert sorted(p.name for p in top.iterdir()) == _packaged(NOTEBOOKS_DIR, "*.ipynb")
    for p in top.iterdir():
        assert p.is_symlink(), f"{p} is a copy: notebooks/ holds links to gallopkit/workbook/notebooks/"
        assert p.resolve() == (NOTEBOOKS_DIR / p.name).resolve()


def test_top_level_params_is_the_packaged_folder():
    _, PARAMS_DIR, _ = _workbook()
    assert (ROOT / "params").resolve() == PARAMS_DIR.resolve()
    assert (ROOT / "params" / "paper.yaml").is_file()


def test_every_packaged_notebook_is_a_study_of_the_pipeline():
    NOTEBOOKS_DIR, _, pipeline = _workbook()
    assert _packaged(NOTEBOOKS_DIR, "*.ipynb") == sorted(f"{n}.ipynb" for n in pipeline.NOTEBOOKS)


@pytest.mark.parametrize("path", DATA_USERS, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_data_found_through_file(path):
    tree = ast.parse(path.read_text(), str(path))
    uses = [n.lineno for n in ast.walk(tree) if isinstance(n, ast.Name) and n.id == "__file__"]
    assert not uses, f"{path.name} uses __file__ (lines {uses}); find data with gallopkit.workbook.files"


# ---------------------------------------------------------------------------------------
# Imports run one way
def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path, modules: set[str]) -> set[str]:
    """The gallopkit modules `path` imports, at the top or inside functions."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = package
            for _ in range(node.level - 1):
                base = base.rpartition(".")[0]
            base = f"{base}.{node.module}" if node.level and node.module else (node.module if not node.level else base)
            for a in node.names:
                found.add(f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base)
    return {m for m in found if m in modules and m != name}


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    return out


#: The layers of the package, bottom first: a module imports only from its own layer and the
#: layers below it (docs/architecture.md). A module belongs to the layer of its longest prefix.
LAYERS = (
    ("support", ("gallopkit._version", "gallopkit._blas", "gallopkit._memo", "gallopkit.references", "gallopkit.vocabulary")),
    ("cable", ("gallopkit.cable",)),
    ("parameters", ("gallopkit.parameters",)),
    ("files", ("gallopkit.files",)),
    ("aerodynamics", ("gallopkit.aerodynamics",)),
    ("structure", ("gallopkit.structure",)),
    ("galloping", ("gallopkit.galloping",)),
    ("fe", ("gallopkit.fe",)),
    ("postcritical", ("gallopkit.postcritical",)),
    ("scaleout", ("gallopkit.scaleout",)),
    ("front", ("gallopkit.cli", "gallopkit.__main__", "gallopkit.workbook", "gallopkit")),
)


def _graph() -> dict[str, set[str]]:
    paths = sorted(PACKAGE.rglob("*.py"))
    modules = {_module_name(p) for p in paths}
    return {_module_name(p): _imports(p, modules) for p in paths}


def _layer(module: str) -> int:
    """The index in LAYERS of the layer `module` belongs to (its longest prefix)."""
    best, found = -1, None
    for i, (_, prefixes) in enumerate(LAYERS):
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > best:
                best, found = len(prefix), i
    assert found is not None, f"{module} belongs to no layer of LAYERS"
    return found


def test_the_package_imports_form_no_circle():
    graph = _graph()
    assert "gallopkit.workbook.studies.eigenvalues" in graph["gallopkit.workbook.plotting"]  # the parser sees imports
    circles = _cycles(graph)
    assert not circles, f"import circles: {circles}"
    inward = sorted(m for m, deps in graph.items() if "gallopkit.workbook" in deps and m != "gallopkit.workbook")
    assert not inward, f"modules importing the workbook's facade: {inward}"


def test_the_imports_run_down_the_layers():
    graph = _graph()
    up = sorted(f"{m} ({LAYERS[_layer(m)][0]}) -> {d} ({LAYERS[_layer(d)][0]})"
                for m, deps in graph.items() for d in deps if _layer(d) > _layer(m))
    assert not up, "imports running up the layers:\n" + "\n".join(up)


# ---------------------------------------------------------------------------------------
# The wheel, installed (module fixtures: conftest puts their tests in one xdist group, so
# the wheel and the venv are built once)
@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """A wheel built from a copy of the sources (setuptools leaves build/ beside them)."""
    tmp = tmp_path_factory.mktemp("wheel")
    src = tmp / "src"
    shutil.copytree(PACKAGE, src / "gallopkit", ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, src / name)
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", str(src), "-w", str(tmp)],
                       capture_output=True, text=True, timeout=BUILD_TIMEOUT)
    assert r.returncode == 0, r.stderr
    (found,) = tmp.glob("gallopkit-*.whl")
    return found


def test_the_wheel_holds_the_notebooks_and_parameter_files(wheel):
    NOTEBOOKS_DIR, PARAMS_DIR, _ = _workbook()
    names = set(zipfile.ZipFile(wheel).namelist())
    for nb in _packaged(NOTEBOOKS_DIR, "*.ipynb"):
        assert f"gallopkit/workbook/notebooks/{nb}" in names
    for yaml in _packaged(PARAMS_DIR, "*.yaml"):
        assert f"gallopkit/workbook/params/{yaml}" in names
    for yaml in _packaged(PARAMS_DIR / "bridges", "*.yaml"):
        assert f"gallopkit/workbook/params/bridges/{yaml}" in names
    assert "gallopkit/workbook/studies/fig5_complex_modes.py" in names


@pytest.fixture(scope="module")
def installed(wheel, tmp_path_factory) -> Path:
    """A fresh venv with the wheel installed (its dependencies borrowed from this environment)
    and the ``gallopkit`` kernel of its own; returns its python."""
    _, _, pipeline = _workbook()
    venv = tmp_path_factory.mktemp("venv") / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=BUILD_TIMEOUT)
    py = venv / "bin" / "python"
    site = Path(subprocess.run([py, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                               capture_output=True, text=True, check=True).stdout.strip())
    here = subprocess.run([sys.executable, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                          capture_output=True, text=True, check=True).stdout.strip()
    (site / "borrowed_dependencies.pth").write_text(here + "\n")  # a path line only: no editable finder
    r = subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "--quiet", "--target", str(site),
                        str(wheel)], capture_output=True, text=True, timeout=BUILD_TIMEOUT)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([py, "-m", "ipykernel", "install", "--sys-prefix", "--name", pipeline.KERNEL],
                       capture_output=True, text=True, timeout=BUILD_TIMEOUT)
    assert r.returncode == 0, r.stderr
    return py


def _run(py: Path, cwd: Path, *args: str) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "JUPYTER_PATH")}
    return subprocess.run([str(py), *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=300)


#: One process of the installed package for the quick questions: where it was imported from,
#: where its notebooks are, its parameter file; `gallopkit run --help` and an unknown study
#: through the installed CLI's main (the ``-m gallopkit`` entry runs below, for a study).
PROBE = """
import contextlib, io, json
import gallopkit, gallopkit.workbook as wb
from gallopkit.cli import main
out = {"module": gallopkit.__file__, "notebooks": str(wb.NOTEBOOKS_DIR),
       "name": gallopkit.load_params(wb.PAPER_PARAMS).name}
for key, argv in (("help", ["run", "--help"]), ("unknown", ["run", "--only", "no_such_study"])):
    o, e = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(o), contextlib.redirect_stderr(e):
        try:
            status = main(argv)
        except SystemExit as exc:
            status = exc.code
    out[key] = {"status": status, "stdout": o.getvalue(), "stderr": e.getvalue()}
print(json.dumps(out))
"""


@pytest.fixture(scope="module")
def probe(installed, tmp_path_factory) -> dict:
    import json

    r = _run(installed, tmp_path_factory.mktemp("probe"), "-c", PROBE)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.splitlines()[-1])


def test_the_installed_package_finds_its_data(installed, probe):
    venv = installed.parents[1]
    assert Path(probe["module"]).is_relative_to(venv) and Path(probe["notebooks"]).is_relative_to(venv), \
        "imported from the wheel"
    assert probe["name"] == "paper-gjelstrup2012a"


def test_gallopkit_run_from_an_installed_wheel_in_another_folder(installed, probe, tmp_path):
    assert probe["help"]["status"] == 0 and "--only NAME" in probe["help"]["stdout"], probe["help"]["stderr"]
    assert probe["unknown"]["status"] == 2 and "fig2_mode_shapes" in probe["unknown"]["stderr"], \
        "the notebooks are listed from the wheel"
    r = _run(installed, tmp_path, "-m", "gallopkit", "run", "--only", "fig2_mode_shapes", "--quick")
    assert r.returncode == 0, r.stdout + r.stderr
    out = tmp_path / "results"
    assert "[1/1] fig2_mode_shapes ... ok" in r.stdout
    assert (out / "fig2_mode_shapes" / "fig2_mode_shapes.png").stat().st_size > 0, "results/ of the current folder"
    assert "gallopkit/workbook/params/paper.yaml" in (out / "README.md").read_text(), "the packaged parameters"
