"""Every command's --help, rendered at 80 and 120 columns, is its golden file (issue 33 item 4).

Plain text a user can read: no emoji made of ``:a:``, no ``{spec}`` in usage lines, no type on
a flag (``<bool>``), no literal reST (````--resume````), no line wider than the terminal, and
no sentence broken before the margin. Regenerate after a deliberate change with
``OPTITRAJ_UPDATE_GOLDEN=1 pytest tests/test_cli_help.py``.
"""

import functools
import os
import subprocess
import sys
from pathlib import Path

import pytest

GOLDEN = Path(__file__).parent / "golden" / "help"
COMMANDS = ["", "solve", "batch", "bench", "validate", "schema", "list", "certify"]


@functools.lru_cache(maxsize=None)
def _help(command: str, width: int) -> str:
    # Why a process, not CliRunner: click's test runner forces 80 columns whatever COLUMNS says.
    # Why cached: the golden and the plain-text test read the same text (a process ~0.8 s)
    args = [sys.executable, "-m", "optitraj.cli", *([command] if command else []), "--help"]
    r = subprocess.run(args, capture_output=True, text=True, timeout=60,
                       env={**os.environ, "COLUMNS": str(width)})
    assert r.returncode == 0, r.stderr
    return r.stdout


def _is_continuation(a: str, b: str, in_description: bool) -> bool:
    """``b`` goes on the paragraph of ``a`` (a description line, or an option's help)."""
    ind_a, ind_b = len(a) - len(a.lstrip()), len(b) - len(b.lstrip())
    if not a.strip() or not b.strip():
        return False
    if in_description:
        return ind_a == ind_b == 2
    return ind_b > 2 and not b.lstrip().startswith("-") and ind_b >= ind_a - 0


@pytest.mark.parametrize("width", [80, 120])
@pytest.mark.parametrize("command", COMMANDS)
def test_help_matches_its_golden_file(command, width):
    text = _help(command, width)
    path = GOLDEN / f"{command or 'optitraj'}_{width}.txt"
    if os.environ.get("OPTITRAJ_UPDATE_GOLDEN"):
        path.write_text(text)
    assert text == path.read_text(), f"{path.name} differs; see the module docstring"


@pytest.mark.parametrize("width", [80, 120])
@pytest.mark.parametrize("command", COMMANDS)
def test_help_renders_plainly(command, width):
    text = _help(command, width)
    for bad in ("🅰", "{spec}", "{traj}", "<bool>", "<int>", "``", "[x>="):
        assert bad not in text, (bad, command)
    assert not any(ord(ch) > 0x2000 for ch in text), "no emoji or box drawing"
    lines = text.splitlines()
    assert max(len(ln) for ln in lines) <= width
    # a paragraph's line ends only where the next word would not fit (click fills to width - 2)
    in_description = True
    for a, b in zip(lines, lines[1:]):
        if b.endswith(":") and not b.startswith(" "):
            in_description = False
        if _is_continuation(a, b, in_description):
            assert len(a) + 1 + len(b.split()[0]) > min(width - 2, 120), (command, width, a, b)


def test_certify_help_names_both_inputs_and_units():
    text = " ".join(_help("certify", 120).split())
    assert ".trajectory.json" in text and "q_a[deg]" in text and "exactly" in text
