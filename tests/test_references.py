"""gallopkit.references: every citation the repository makes has an entry, and every entry is whole.

The citations are found by their author-year form (``Krenk (2000)``, ``Krenk & Høgsberg 2005``,
``Gjelstrup et al. (2012)``) in the tracked code, notebooks, parameter files and documents.
"""
import subprocess
from pathlib import Path

import pytest

from gallopkit import references
from gallopkit.workbook import paper

ROOT = Path(__file__).resolve().parents[1]
SUFFIXES = {".py", ".ipynb", ".md", ".yaml", ".cff", ".toml"}


def _tracked() -> list[Path]:
    try:
        out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
        files = [ROOT / f for f in out.split()]
    except (OSError, subprocess.CalledProcessError):  # not a git checkout: the folders themselves
        files = [p for d in ("gallopkit", "docs", "tests", "params", "notebooks") for p in (ROOT / d).rglob("*")]
        files += [ROOT / "README.md", ROOT / "CHANGELOG.md"]
    return [f for f in files if f.suffix in SUFFIXES and f.is_file() and "results" not in f.parts
            and f.name not in ("CHANGELOG.md", "test_references.py")]  # this file cites on purpose


def _second_authors() -> set[tuple[str, int]]:
    """(second author, year) of two-author entries: a line break may split ``Krenk &\\nHøgsberg``."""
    out = set()
    for r in references.REFERENCES.values():
        for a in r.authors[1:]:
            family = a.split(",")[0]
            out |= {(family, r.year), (family.replace("ø", "oe"), r.year)}
    return out


def test_every_citation_in_the_repository_has_an_entry():
    known = references.cited_pairs() | _second_authors()
    missing = {}
    for f in _tracked():
        for cited in references.find_cited(f.read_text(encoding="utf-8", errors="replace")):
            if cited not in known:
                missing.setdefault(cited, []).append(str(f.relative_to(ROOT)))
    assert not missing, f"citations without an entry in gallopkit/references.py: {missing}"


def test_the_finder_finds_the_forms_the_repository_uses():
    text = "Krenk (2000); Krenk & Høgsberg 2005; Gjelstrup et al. (2012); Main and Jones 2002; Python 3.11"
    assert references.find_cited(text) == {("Krenk", 2000), ("Krenk", 2005), ("Gjelstrup", 2012), ("Main", 2002)}
    assert references.find_cited("Pacheco et al. (1993)") == {("Pacheco", 1993)}  # unknown works are found too


@pytest.mark.parametrize("key", references.keys())
def test_entries_are_whole(key):
    r = references.REFERENCES[key]
    assert r.authors and all(a.strip() for a in r.authors)
    assert 1800 < r.year < 2100
    assert r.title.strip()
    assert r.journal
    text = references.full(key)
    assert str(r.year) in text and r.title in text
    assert (f"doi:{r.doi}" in text) if r.doi else ("DOI not established" in text)
    assert references.bibtex(key).startswith(("@article{" + key, "@techreport{" + key, "@book{" + key))


def test_bibliography_has_every_entry_with_authors_year_title():
    bib = references.bibliography()
    assert len(bib) == len(references.REFERENCES)
    for key, text in zip(references.keys(), bib):
        r = references.REFERENCES[key]
        assert r.authors[0].split(",")[0] in text and str(r.year) in text and r.title in text


def test_short_forms():
    assert references.cite("krenk2000") == "Krenk (2000)"
    assert references.cite("krenk_hoegsberg2005") == "Krenk & Høgsberg (2005)"
    assert references.cite("gjelstrup2012") == "Gjelstrup et al. (2012)"
    with pytest.raises(KeyError, match="no reference"):
        references.cite("nobody1900")


def test_the_paper_and_the_artefacts_cite_from_the_module():
    from gallopkit import files as dataset

    assert paper.PAPER_CITATION == references.full(references.PAPER_KEY)
    assert paper.PAPER_TITLE == references.REFERENCES[references.PAPER_KEY].title
    assert dataset.PAPER_REFERENCE.startswith(references.full(references.PAPER_KEY))
    for text in (paper.PAPER_CITATION, dataset.PAPER_REFERENCE):
        assert "shared" + "/" not in text  # (spelled apart: tests/test_citations.py greps for it)


def test_citation_cff_is_generated_from_the_module():
    import gallopkit

    cff = ROOT / "CITATION.cff"
    assert cff.read_text(encoding="utf-8") == references.citation_cff(gallopkit.__version__), (
        "CITATION.cff is stale: python -m gallopkit.references --cff > CITATION.cff")


def test_license_file_matches_pyproject():
    import tomllib

    declared = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]["license"]
    assert declared == "BSD-3-Clause"
    assert (ROOT / "LICENSE").read_text(encoding="utf-8").startswith("BSD 3-Clause License")


def test_artefacts_carry_the_citation(paper, tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import xarray as xr
    from PIL import Image

    from gallopkit import open_dataset, workbook

    out = workbook.Artefacts(tmp_path, "test_study", paper, "A test")
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    files = out.figure(fig, "fig")
    plt.close(fig)
    out.dataset(xr.Dataset({"a": ("x", [1.0, 2.0])}), "tiny")
    with Image.open(files.png) as im:
        assert im.text["Source"] == paper_module_citation()
    with open_dataset(tmp_path / "tiny.nc") as ds:
        assert ds.attrs["reference"] == paper_module_citation()


def paper_module_citation() -> str:  # what every artefact records
    return references.full(references.PAPER_KEY)
