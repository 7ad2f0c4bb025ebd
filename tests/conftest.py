import os

import matplotlib
import pytest

matplotlib.use("Agg")
os.environ.setdefault("COLUMNS", "160")

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture
def root():
    from pathlib import Path

    return Path(ROOT)
