"""Read a user's text file (spec, limits, CSV) as UTF-8, with a clear error otherwise.

Spreadsheet programs and Windows editors write a UTF-8 byte-order mark, which is accepted;
UTF-16/32, other 8-bit encodings and binary files are refused with a message that says what
the file is and what to do.
"""

from __future__ import annotations

from pathlib import Path

from .errors import UserError


class TextFileError(UserError):
    """The file cannot be read as UTF-8 text; the message does not repeat the path."""


def read_user_text(path: str | Path, what: str, max_bytes: int | None = None) -> str:
    """The text of ``path``; :class:`TextFileError` if it is missing, too big or not UTF-8.

    Parameters
    ----------
    what : str
        What the file should be, for messages ("YAML", "CSV").
    max_bytes : int, optional
        Refuse larger files (read stops there, so the memory used is bounded too).
    """
    p = Path(path)
    try:
        if p.is_dir():
            raise TextFileError("is a folder, not a file")
        with p.open("rb") as fh:
            raw = fh.read(-1 if max_bytes is None else max_bytes + 1)
    except FileNotFoundError:
        raise TextFileError("file not found") from None
    except OSError as exc:
        raise TextFileError(f"cannot read: {exc.strerror or exc}") from None
    if max_bytes is not None and len(raw) > max_bytes:
        raise TextFileError(f"larger than {max_bytes / 1e6:g} MB (the limit for this file)")
    head = raw[:64]
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")) or (head.count(b"\x00") >= 2 and b"\x00\x00" not in head):
        raise TextFileError("encoded as UTF-16 (or UTF-32); save it as UTF-8")
    if b"\x00" in raw:
        raise TextFileError(f"binary data (NUL bytes), not a {what} text file")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise TextFileError(f"not UTF-8 text: byte 0x{raw[exc.start]:02x} on line {line} cannot "
                            "be decoded (save the file as UTF-8)") from None
