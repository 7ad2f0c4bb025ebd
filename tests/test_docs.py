"""The documentation site builds in strict mode (broken links, missing pages, bad API
references and docstring problems are errors), as a user or CI would build it."""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_docs_build_strict(tmp_path):
    out = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-q",
                          "-d", str(tmp_path / "site")], cwd=ROOT, capture_output=True, text=True,
                         env={**os.environ, "NO_MKDOCS_2_WARNING": "1"}, timeout=600)
    assert out.returncode == 0, out.stdout + out.stderr
    page = (tmp_path / "site" / "api" / "index.html").read_text()
    assert "load_spec" in page and "Trajectory" in page  # the API reference was generated
    for nb in sorted((ROOT / "notebooks").glob("*.ipynb")):  # every paired notebook is a page
        assert (tmp_path / "site" / "notebooks" / nb.stem / "index.html").is_file(), nb.name
    # a field reference page per case kind, generated from the models (scripts/field_reference.py)
    sys.path.insert(0, str(ROOT / "scripts"))
    from field_reference import case_models

    index = (tmp_path / "site" / "reference" / "index.html").read_text()
    for kind in case_models():
        page = (tmp_path / "site" / "reference" / kind / "index.html").read_text()
        assert "Fields" in page and f'href="{kind}/"' in index, kind
    wp = (tmp_path / "site" / "reference" / "waypoints" / "index.html").read_text()
    assert "<code>joints</code>" in wp and "units" in wp and "deg/s^2" in wp and "Example" in wp
    assert "path_timing/" in (tmp_path / "site" / "index.html").read_text()  # in the nav
