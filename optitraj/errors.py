"""Error types: user errors (bad input) are distinct from internal errors (bugs).

The CLI turns :class:`UserError` subclasses into a message and exit code 2; anything else is a
bug and is allowed to surface.
"""

from __future__ import annotations

from dataclasses import dataclass


class OptitrajError(Exception):
    """Base class of every error raised on purpose by optitraj."""


class UserError(OptitrajError):
    """The user's input is wrong; the message says which field and why."""


@dataclass(frozen=True)
class SpecIssue:
    """One problem found in a spec file.

    Attributes
    ----------
    loc : str
        Field path such as ``cases[2].limits.velocity``.
    message : str
        What is wrong, in words a user can act on.
    line : int or None
        1-based line in the YAML file, when it could be located.
    """

    loc: str
    message: str
    line: int | None = None

    def __str__(self) -> str:
        where = f" (line {self.line})" if self.line is not None else ""
        return f"{self.loc}: {self.message}{where}"


class SpecError(UserError, ValueError):
    """A spec failed validation. Carries EVERY issue found, not just the first."""

    def __init__(self, source: str, issues: list[SpecIssue]):
        self.source = source
        self.issues = list(issues)
        n = len(self.issues)
        head = f"{source}: {n} problem{'s' if n != 1 else ''} found"
        super().__init__(head + "\n" + "\n".join(f"  - {i}" for i in self.issues))


class TrajectoryInputError(UserError):
    """An externally produced trajectory (CSV, arrays) could not be read or is malformed."""


class SpecWarning(UserWarning):
    """A valid spec with a likely mistake (e.g. radians declared as degrees); still solved."""

