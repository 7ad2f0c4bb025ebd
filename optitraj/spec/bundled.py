"""The problem specs bundled with optitraj (the repository's problems/, shipped in the wheel)."""

from __future__ import annotations

from pathlib import Path


def bundled_dir() -> Path:
    """Folder of the bundled specs (``optitraj/problems`` in the installed package)."""
    return Path(__file__).resolve().parents[1] / "problems"


def bundled_specs() -> list[Path]:
    """Every bundled ``*.yaml`` spec, sorted by name."""
    d = bundled_dir()
    return sorted(d.glob("*.yaml")) if d.is_dir() else []


def resolve_spec(path: str | Path) -> Path:
    """``path`` itself when it exists, else the bundled spec of that name (with or without
    ``.yaml``, with or without a leading ``problems/``), else ``path`` unchanged (the loader then
    reports that it does not exist)."""
    p = Path(path)
    if p.exists():
        return p
    name = p.name if p.suffix in (".yaml", ".yml") else p.name + ".yaml"
    cand = bundled_dir() / name
    if len(p.parts) <= 2 and (len(p.parts) == 1 or p.parts[0] == "problems") and cand.is_file():
        return cand
    return p
