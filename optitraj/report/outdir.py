"""Output folders that never lose a user's files: ownership manifest, checks, atomic commits.

Rules (also in the README, "Output folders"):

- optitraj writes ``DIR/.optitraj-manifest.json`` listing every file it wrote there (with the
  kind of run, spec, cases, run id, time and version). A later run replaces or removes only
  files listed in that manifest; any other file in ``DIR`` is never touched.
- A non-empty ``DIR`` without a manifest of the same kind is refused (:class:`OutputError`,
  exit 2) unless ``overwrite=True``: then optitraj's files are written into it, files of the
  SAME names are replaced, and no other file is touched or removed.
- ``DIR`` is checked before any work (:func:`check_output_dir`): an existing file, a path under
  a file, a folder that cannot be written all give a one-line :class:`OutputError`.
- New files are written into a staging folder ``DIR/.optitraj-tmp-<id>/`` and only then moved
  into place one by one (``os.replace``), the manifest last. A run killed while writing leaves
  the previous files untouched; a run killed while moving leaves a commit journal, and the
  next run into ``DIR`` completes that commit (roll forward) before its own. Stale staging
  folders of dead runs are removed by the next run.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import socket
import time
import uuid
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from .. import __version__
from ..errors import UserError

MANIFEST = ".optitraj-manifest.json"
TMP_PREFIX = ".optitraj-tmp-"
_STAGE_MARK = ".stage.json"     # inside a staging folder: whose it is
_JOURNAL = ".commit.json"       # inside a staging folder: the commit is ready to be applied
_TMP_NAME = re.compile(r"^\.optitraj-tmp-(\d+)-[0-9a-f]{12}(\.part)?$")


class OutputError(UserError):
    """The output folder cannot be used (one-line message naming the folder and the fix)."""


def new_run_id() -> str:
    """A short unique id for one run (recorded in manifests and summaries)."""
    return uuid.uuid4().hex[:12]


def utc_now() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())


def read_manifest(out: str | Path) -> dict[str, Any] | None:
    """The manifest of ``out`` or None (missing or unreadable)."""
    try:
        doc = json.loads((Path(out) / MANIFEST).read_text())
    except (OSError, ValueError):
        return None
    return doc if isinstance(doc, dict) and isinstance(doc.get("files"), list) else None


def replaced_files(out: str | Path) -> list[str]:
    """Files the last run in ``out`` wrote over that optitraj had not written (--overwrite)."""
    return list((read_manifest(out) or {}).get("replaced_foreign") or [])


def _nearest_existing(p: Path) -> Path:
    for a in (p, *p.parents):
        if os.path.lexists(a):
            return a
    return Path("/")  # pragma: no cover - the root always exists


def _foreign_entries(out: Path) -> list[str]:
    """Entries of an existing ``out`` other than the manifest, optitraj's temp files and
    optitraj output folders (which have their own manifest, e.g. ``results/bench``)."""
    return sorted(e.name for e in out.iterdir() if e.name != MANIFEST and not _TMP_NAME.match(e.name)
                  and not (e.is_dir() and (e / MANIFEST).is_file()))


def check_output_dir(out: str | Path, kind: str, overwrite: bool = False,
                     planned: Iterable[str] = (), option: str = "-o") -> dict[str, Any] | None:
    """Check BEFORE any work that ``out`` can receive a run of ``kind``; return its manifest.

    Parameters
    ----------
    out : path
        The output folder (need not exist).
    kind : str
        ``"solve"``, ``"solve-folder"``, ``"bench"`` or ``"batch"``.
    overwrite : bool
        Allow a non-empty folder that optitraj did not write (see module docstring).
    planned : iterable of str
        File names the run will write, when known: a FOREIGN file of such a name (one the
        manifest does not list) is refused unless ``overwrite``.

    Raises
    ------
    OutputError
        One line: the folder is a file, under a file, not writable, or not optitraj's.
    """
    p = Path(out)
    label = f"{option} {out}"
    if os.path.lexists(p) and not p.is_dir():
        raise OutputError(f"{label}: exists and is not a folder; give a folder path")
    anc = _nearest_existing(p.absolute())
    if not anc.is_dir():
        raise OutputError(f"{label}: cannot create a folder inside {anc}, which is not a folder")
    if not os.access(anc, os.W_OK | os.X_OK):
        raise OutputError(f"{label}: no permission to write in {anc}")
    try:  # Why: access() says yes to root even where writing fails (/proc, /sys, read-only mounts)
        probe = anc / f"{TMP_PREFIX}{os.getpid()}-{uuid.uuid4().hex[:12]}"
        probe.mkdir()
        probe.rmdir()
    except OSError as exc:
        raise OutputError(f"{label}: cannot write in {anc} ({exc.strerror or exc})") from None
    if anc != p.absolute():
        return None  # a new folder: nothing to protect
    man = read_manifest(p)
    ours = man is not None and man.get("kind") == kind
    if not ours and not overwrite:
        foreign = _foreign_entries(p)
        if foreign:
            what = (f"holds optitraj {man.get('kind')} output" if man is not None
                    else f"is not empty ({len(foreign)} entries, e.g. {foreign[0]!r}) and has no {MANIFEST}")
            raise OutputError(f"{label}: {what}; nothing was run. Use a new folder, or --overwrite "
                              "to write optitraj's files into it (same-named files are replaced, "
                              "no other file is touched)")
    if ours and not overwrite:
        listed = set(man["files"])
        clash = [f for f in planned if f not in listed and os.path.lexists(p / f)]
        if clash:
            raise OutputError(f"{label}: {clash[0]!r} exists and was not written by optitraj; "
                              "nothing was run. Move it, or pass --overwrite to replace it")
    return man if ours else None


def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _write_json_atomic(path: Path, doc: Any) -> None:
    tmp = path.with_name(f"{TMP_PREFIX}{os.getpid()}-{uuid.uuid4().hex[:12]}.part")
    tmp.write_text(json.dumps(doc, indent=2, allow_nan=False))
    os.replace(tmp, path)


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write one file by temp file + rename (the temp name is one :func:`recover` removes)."""
    path = Path(path)
    tmp = path.with_name(f"{TMP_PREFIX}{os.getpid()}-{uuid.uuid4().hex[:12]}.part")
    tmp.write_text(text)
    os.replace(tmp, path)


def _apply_commit(out: Path, stage: Path) -> None:
    """Move the staged files of a ready commit into place, remove stale ones, manifest last."""
    journal = json.loads((stage / _JOURNAL).read_text())
    for rel in journal["moves"]:
        src, dst = stage / rel, out / rel
        if src.exists():  # already moved by an interrupted attempt otherwise
            dst.parent.mkdir(parents=True, exist_ok=True)
            os.replace(src, dst)
    for rel in journal["delete"]:
        try:
            (out / rel).unlink()
        except (FileNotFoundError, IsADirectoryError):
            pass
    _write_json_atomic(out / MANIFEST, journal["manifest"])
    shutil.rmtree(stage, ignore_errors=True)


def recover(out: str | Path) -> None:
    """Finish or remove what dead optitraj runs left in ``out`` (never anything else).

    A staging folder with a commit journal is rolled forward; one without (killed while
    writing) is removed; temp files of dead processes are removed. Entries of runs still alive
    are left alone.
    """
    out = Path(out)
    if not out.is_dir():
        return
    for e in out.iterdir():
        m = _TMP_NAME.match(e.name)
        if not m or _pid_alive(int(m.group(1))):
            continue
        if e.is_dir() and not e.is_symlink():
            if (e / _JOURNAL).exists():
                _apply_commit(out, e)
            elif (e / _STAGE_MARK).exists() or not any(e.iterdir()):
                shutil.rmtree(e, ignore_errors=True)
        elif m.group(2):
            e.unlink(missing_ok=True)


class Staging:
    """Write a run's files into ``self.path`` (inside ``out``), then :meth:`commit` them.

    Use as a context manager: on an exception the staging folder is removed (and ``out`` too
    when this run created it and it is still empty), so nothing is half-written.
    """

    def __init__(self, out: str | Path, kind: str, overwrite: bool = False,
                 protect: Iterable[str | Path] = ()):
        self.out = Path(out).absolute()
        self.kind = kind
        self.overwrite = overwrite
        self.protect = {Path(p).resolve() for p in protect}
        self.run_id = new_run_id()
        self.previous: dict[str, Any] | None = None
        self._created = False

    def __enter__(self) -> "Staging":
        recover(self.out)  # first: a rolled-forward commit changes the manifest
        self.previous = check_output_dir(self.out, self.kind, self.overwrite)
        self._created = not self.out.exists()
        self.out.mkdir(parents=True, exist_ok=True)
        self.path = self.out / f"{TMP_PREFIX}{os.getpid()}-{self.run_id}"
        self.path.mkdir()
        (self.path / _STAGE_MARK).write_text(json.dumps(
            {"pid": os.getpid(), "host": socket.gethostname(), "run_id": self.run_id}))
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is not None:
            if (self.path / _JOURNAL).exists():
                return  # failed while moving files in: the next run into out completes it
            shutil.rmtree(self.path, ignore_errors=True)
            if self._created:
                try:
                    self.out.rmdir()
                except OSError:
                    pass

    def staged_files(self) -> list[str]:
        return sorted(f.name for f in self.path.iterdir()
                      if f.is_file() and f.name not in (_STAGE_MARK, _JOURNAL))

    def commit(self, meta: dict[str, Any], keep: Iterable[str] = ()) -> Path:
        """Move every staged file into ``out``; files of the previous manifest that this run
        neither wrote nor ``keep``s are removed; the new manifest (``meta`` + files) goes last.

        Raises
        ------
        OutputError
            A staged name would replace a file optitraj did not write (without ``overwrite``),
            a folder, or a protected file (the input spec); nothing is changed then.
        """
        new = self.staged_files()
        prev = set((self.previous or {}).get("files", []))
        for rel in new:
            dst = self.out / rel
            if dst.resolve() in self.protect or dst.is_dir():
                raise OutputError(f"-o {self.out}: would replace {dst}; nothing was written")
            if os.path.lexists(dst) and rel not in prev and not self.overwrite:
                raise OutputError(f"-o {self.out}: {rel!r} exists and was not written by optitraj; "
                                  "nothing was written. Move it, or pass --overwrite to replace it")
        keep = set(keep)
        files = sorted(set(new) | keep)
        # Why recorded: --overwrite replaces the user's same-named files; the CLI lists them
        replaced = [rel for rel in new if os.path.lexists(self.out / rel) and rel not in prev]
        manifest = {"tool": "optitraj", "kind": self.kind, "optitraj_version": __version__,
                    "run_id": self.run_id, "written_at": utc_now(), **meta, "files": files,
                    "replaced_foreign": replaced}
        journal = {"moves": new, "delete": sorted(prev - set(files)), "manifest": manifest}
        _write_json_atomic(self.path / _JOURNAL, journal)
        _apply_commit(self.out, self.path)
        return self.out


def claim(out: str | Path, kind: str, overwrite: bool, files: list[str],
          meta: dict[str, Any]) -> dict[str, Any] | None:
    """Check ``out``, create it and record in its manifest that this run writes ``files``.

    For outputs streamed during a run (batch records), where no staging is possible. Returns
    the previous manifest of the same kind (or None).
    """
    recover(out)
    prev = check_output_dir(out, kind, overwrite, files)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    listed = sorted(set(files) | set((prev or {}).get("files", [])))
    _write_json_atomic(out / MANIFEST, {"tool": "optitraj", "kind": kind,
                                        "optitraj_version": __version__, "run_id": new_run_id(),
                                        "written_at": utc_now(), **meta, "files": listed})
    return prev


def update_manifest(out: str | Path, doc: dict[str, Any]) -> None:
    """Replace the manifest of ``out`` atomically (the caller keeps its ``files`` complete)."""
    _write_json_atomic(Path(out) / MANIFEST, doc)
