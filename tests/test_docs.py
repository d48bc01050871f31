"""The documentation site builds with warnings as errors (``make docs``: Sphinx, myst-nb, the API
reference from the docstrings, the executed notebooks of results/ rendered, the gallery and the
bibliography). A test of the suite, so that the build runs beside the other tests."""
import subprocess
import sys

from conftest import ROOT

#: A bound on the build on a busy 2-core machine [s] (about 25 s on a quiet one).
BUILD_TIMEOUT = 600


def test_the_documentation_site_builds_without_a_warning(tmp_path):
    r = subprocess.run([sys.executable, "-m", "sphinx", "-b", "html", "-W", "--keep-going", "-q",
                        str(ROOT / "docs"), str(tmp_path / "html")],
                       capture_output=True, text=True, timeout=BUILD_TIMEOUT, cwd=ROOT)
    assert r.returncode == 0, r.stderr[-5000:]
    assert (tmp_path / "html" / "index.html").is_file() and (tmp_path / "html" / "theory.html").is_file()
