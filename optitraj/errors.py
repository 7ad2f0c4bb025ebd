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



#: Messages of the core's own consistency checks (a Trajectory's constructor, sampled data) in
#: words about the user's input: (start of the internal message, what to tell the user).
#: Why: the numeric contract (optitraj.spec.numeric) keeps valid specs away from these; a
#: planner that still builds such a motion must not pass a variable of the code to the user.
_INTERNAL = (
    ("breaks must be", "the planned motion's time pieces are not strictly increasing: times, "
     "waypoints or durations of the case are too close together for double precision"),
    ("coeffs must be finite", "the planned motion is not finite (overflow): the case's "
     "durations, positions or limits are beyond what double precision can plan"),
    ("t must be a finite, strictly increasing", "the sampled motion's times are not strictly "
     "increasing: the case's durations are too short or too long for double precision"),
    ("order must be", "a derivative order below 0 was requested"),
)
CONTRACT_HINT = "see the numeric contract in the README's spec section"


def user_message(text: str) -> str:
    """``text``, or its user-level wording when it is an internal consistency message.

    Parameters
    ----------
    text : str
        A message raised inside optitraj (e.g. a ``ValueError`` of ``Trajectory``).

    Returns
    -------
    str
        The message naming the user's quantities, with a pointer to the numeric contract.
    """
    for start, said in _INTERNAL:
        if start in text:
            return f"{said} ({CONTRACT_HINT})"
    if text.endswith("contains NaN or inf"):
        what = text[: -len("contains NaN or inf")].strip() or "the motion"
        return f"the planned {what} is not finite (NaN or inf) ({CONTRACT_HINT})"
    return text


def warning_note(caught: list) -> str:
    """One sentence listing the numerical warnings recorded while planning ('' if none).

    Parameters
    ----------
    caught : list of warnings.WarningMessage
        As recorded by ``warnings.catch_warnings(record=True)``.

    Returns
    -------
    str
        E.g. ``numerical warnings while planning (the result is checked independently):
        overflow encountered in power (x2)``.
    """
    counts: dict[str, int] = {}
    for w in caught:
        text = str(w.message).splitlines()[0][:120] if str(w.message) else w.category.__name__
        counts[text] = counts.get(text, 0) + 1
    if not counts:
        return ""
    items = [t + (f" (x{c})" if c > 1 else "") for t, c in list(counts.items())[:3]]
    more = f"; {len(counts) - 3} more" if len(counts) > 3 else ""
    return ("numerical warnings while planning (the result is checked independently): "
            + "; ".join(items) + more)
