"""The paper notebooks: paired text/ipynb files that have not drifted, and each executes.

Each notebook is a pair: ``notebooks/NNN_*.py`` (jupytext percent format, the source) and
``notebooks/NNN_*.ipynb`` (outputs stripped, what Jupyter opens). ``jupytext --sync
notebooks/*.py`` regenerates the ``.ipynb`` from the ``.py`` and keeps unchanged cells' ids.
"""

from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
jupytext = pytest.importorskip("jupytext")

ROOT = Path(__file__).parent.parent
NB_DIR = ROOT / "notebooks"
SOURCES = sorted(NB_DIR.glob("[0-9]*.py"))


def _cells(nb) -> list[tuple[str, str, dict]]:
    return [(c.cell_type, c.source, dict(c.metadata)) for c in nb.cells]


def test_there_is_a_notebook_per_landed_paper():
    assert len(SOURCES) >= 5
    assert {p.stem for p in SOURCES} == {p.stem for p in NB_DIR.glob("*.ipynb")}, \
        "every notebooks/NNN_*.py has its .ipynb and vice versa (jupytext --sync notebooks/*.py)"


@pytest.mark.parametrize("path", SOURCES, ids=[p.stem for p in SOURCES])
def test_pair_has_not_drifted(path):
    text = path.read_text(encoding="utf-8")
    from_text = jupytext.reads(text, fmt="py:percent")
    committed = nbformat.read(path.with_suffix(".ipynb"), as_version=4)
    assert _cells(from_text) == _cells(committed), \
        f"{path.name} and its .ipynb differ: run jupytext --sync notebooks/*.py"
    assert committed.metadata.get("kernelspec", {}).get("name") == "python3"
    assert all(not c.get("outputs") and c.get("execution_count") is None
               for c in committed.cells if c.cell_type == "code"), "strip outputs"
    ids = [c.get("id") for c in committed.cells]
    assert all(ids) and len(set(ids)) == len(ids), "cell ids present and unique"
    # the text is in jupytext's canonical form, so a sync does not rewrite it
    assert jupytext.writes(from_text, fmt="py:percent") == text


@pytest.mark.parametrize("path", SOURCES, ids=[p.stem for p in SOURCES])
def test_notebook_executes(path):
    nb = jupytext.read(path)
    client = nbclient.NotebookClient(nb, timeout=120, kernel_name="python3",
                                     resources={"metadata": {"path": str(ROOT)}})
    client.execute()
