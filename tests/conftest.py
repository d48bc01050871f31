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
