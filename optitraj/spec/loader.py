"""Load YAML specs into frozen pydantic models, reporting EVERY problem at once.

Each ``kind`` of case has its own model, registered with :func:`register_case`; a spec's
``cases`` are validated one by one against the model named by their ``kind`` so that all the
problems of all the cases come back together, each with its field path (``cases[2].limits.
velocity``) and, where it can be located, its YAML line.
"""

from __future__ import annotations

import difflib
import json
import math
import re
import typing
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ..errors import SpecError, SpecIssue
from .checks import warn_implausible
from .common import RELAXED, FieldProblems
from .numeric import contract_issues
from .reading import check_tree, line_of, load_yaml, read_text, short, too_large

MAX_ISSUES = 100
_PLAIN_KEY = re.compile(r"[A-Za-z0-9_-]+")

CASE_MODELS: dict[str, type[BaseModel]] = {}


def register_case(model: type[BaseModel]) -> type[BaseModel]:
    """Class decorator: register a case model under its ``kind`` literal."""
    kind = model.model_fields["kind"].default
    if not isinstance(kind, str):
        raise TypeError(f"{model.__name__}.kind needs a string default")
    if kind in CASE_MODELS and CASE_MODELS[kind].__qualname__ != model.__qualname__:
        raise TypeError(f"case kind {kind!r} registered twice ({CASE_MODELS[kind].__name__} "
                        f"and {model.__name__})")
    CASE_MODELS[kind] = model
    return model


def _ensure_registered() -> None:
    # Why: the method modules register their case models when imported; done lazily (and by
    # discovery, see optitraj.planners.load_planners) so that ``import optitraj.spec`` stays
    # cheap and the core never imports the layers above it.
    from ..planners import load_planners

    load_planners()


class Spec(BaseModel):
    """A problem file: metadata plus named cases (already validated per kind)."""

    model_config = ConfigDict(extra="forbid", frozen=True, arbitrary_types_allowed=True)

    name: str
    description: str = ""
    #: where the differences from the paper are explained (a docs page), linked from summary.md
    reproduction: str = ""
    source: str = ""
    cases: tuple[Any, ...] = Field(default=())

    def case(self, name: str):
        for c in self.cases:
            if c.name == name:
                return c
        raise KeyError(f"no case named {name!r}; cases: {[c.name for c in self.cases]}")

    @property
    def case_names(self) -> list[str]:
        return [c.name for c in self.cases]


_TOP_KEYS = {"name", "description", "reproduction", "cases"}


def format_loc(path: tuple) -> str:
    """``('cases', 2, 'limits')`` -> ``cases[2].limits``; odd keys are quoted (``"v[0]"``)."""
    out = ""
    for p in path:
        if isinstance(p, int) and not isinstance(p, bool):
            out += f"[{p}]"
        else:
            key = p if isinstance(p, str) and _PLAIN_KEY.fullmatch(p) else json.dumps(str(p))
            out += ("." if out else "") + (key if len(key) <= 60 else key[:57] + "...")
    return out or "<root>"


_MESSAGES = {
    "missing": "required field is missing",
    "extra_forbidden": "unknown field",
    "float_type": "must be a number",
    "float_parsing": "must be a number",
    "int_type": "must be an integer",
    "int_parsing": "must be an integer",
    "int_from_float": "must be an integer",
    "string_type": "must be a string",
    "list_type": "must be a list",
    "tuple_type": "must be a list",
    "dict_type": "must be a mapping",
    "model_type": "must be a mapping",
    "finite_number": "must be a finite number (no NaN/inf)",
    "bool_type": "must be true or false",
    "bool_parsing": "must be true or false",
    "string_pattern_mismatch": "use only letters, digits, '_', '-' and '.'",
    "string_too_long": "too long",
    "string_too_short": "must not be empty",
}


def _first_model(tp: Any) -> type[BaseModel] | None:
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return tp
    for arg in typing.get_args(tp):
        m = _first_model(arg)
        if m is not None:
            return m
    return None


def _model_at(model: type[BaseModel] | None, loc: tuple) -> type[BaseModel] | None:
    """The pydantic model that validates the mapping at ``loc`` inside ``model``."""
    for part in loc:
        if isinstance(part, int):
            continue
        field = model.model_fields.get(part) if model is not None else None
        if field is None:
            return None
        model = _first_model(field.annotation)
    return model


def _at(data: Any, path: tuple) -> Any:
    for p in path:
        data = data[p]
    return data


def _real_loc(data: Any, loc: tuple, typ: str) -> tuple:
    """Keep the parts of a pydantic ``loc`` that are keys/indices of the input.

    Why: pydantic inserts labels of union members and validators (``'list[float]'``,
    ``'function-plain[check()]'``); a user's own key may look just like one (``'velocity[0]'``),
    so labels are told apart by walking the input, not by their spelling.
    """
    out, cur = [], data
    for i, x in enumerate(loc):
        if isinstance(cur, dict):
            try:
                hit = x in cur
            except TypeError:
                hit = False
            if hit:
                out.append(x)
                cur = cur[x]
            elif i == len(loc) - 1 and typ == "missing":
                out.append(x)
        elif isinstance(cur, (list, tuple)) and isinstance(x, int) and 0 <= x < len(cur):
            out.append(x)
            cur = cur[x]
    return tuple(out)


def _issues_from_pydantic(err: dict, prefix: tuple, model: type[BaseModel] | None,
                          data: Any = None) -> list[tuple[tuple, str]]:
    typ = err["type"]
    loc = _real_loc(data, tuple(err["loc"]), typ)
    ctx = err.get("ctx") or {}
    if typ in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        op = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<",
              "less_than_equal": "<="}[typ]
        bound = next(iter(ctx.values()), "")
        msg = f"must be {op} {bound}"
    elif typ == "literal_error":
        msg = f"must be one of {ctx.get('expected', '')}"
    elif typ in ("too_short", "too_long"):
        msg = f"must have {'at least' if typ == 'too_short' else 'at most'} " \
              f"{ctx.get('min_length', ctx.get('max_length'))} entries"
    elif typ == "value_error":
        exc = ctx.get("error")
        if isinstance(exc, FieldProblems):
            return [(prefix + loc + p, m) for p, m in exc.problems]
        msg = str(exc) if exc is not None else err["msg"]
    elif typ == "extra_forbidden" and model is not None:
        names = list(getattr(_model_at(model, loc[:-1]), "model_fields", ()))
        near = difflib.get_close_matches(str(loc[-1]) if loc else "", names, n=1)
        msg = "unknown field" + (f", did you mean `{near[0]}`?" if near else "") + \
            (f" (allowed: {', '.join(names)})" if names else "")
    else:
        msg = _MESSAGES.get(typ, err["msg"])
    return [(prefix + loc, msg)]


def _flat_list_message(model: type[BaseModel] | None, path: tuple, value: list) -> str:
    owner = _model_at(model, path[:-1]) if path else None
    field = owner.model_fields.get(path[-1]) if owner is not None and path else None
    desc = field.description.split(":")[0].split(".")[0] if field is not None and field.description else ""
    return (f"must be a list of lists, e.g. [{short(value, 60)}] for a single row; got a flat "
            f"list of {len(value)} values" + (f" ({desc})" if desc else ""))


def _validation_issues(exc: ValidationError, data: Any, prefix: tuple,
                       model: type[BaseModel] | None, skip: set) -> list[tuple[tuple, str]]:
    """Every pydantic error of ``exc`` as (path, message), in the project's words.

    A flat list given where a list of lists is expected (``start: [0.0, 0.4, 0.0]`` for one
    joint) is reported once, naming the expected shape, instead of once per element.
    """
    out: list[tuple[tuple, str]] = []
    flat_done: set[tuple] = set()
    for err in exc.errors():
        if err["type"] == "finite_number":
            continue  # already reported by the non-finite scan, once
        loc = _real_loc(data, tuple(err["loc"]), err["type"])
        if err["type"] in ("list_type", "tuple_type") and loc and isinstance(loc[-1], int):
            parent = loc[:-1]
            value = _at(data, parent)
            if isinstance(value, list) and not any(isinstance(x, (list, dict, tuple)) for x in value):
                if parent not in flat_done:
                    flat_done.add(parent)
                    out.append((prefix + parent, _flat_list_message(model, parent, value)))
                continue
        for path, msg in _issues_from_pydantic(err, prefix, model, data):
            if path not in skip:
                out.append((path, msg))
    return out


def _bad_char(text: str) -> str | None:
    for ch in text:
        if "\ud800" <= ch <= "\udfff":
            return f"U+{ord(ch):04X}"
    return None


def _scan_values(obj: Any, path: tuple, issues: list[tuple[tuple, str]], skip: set,
                 clean: set[int] | None = None) -> bool:
    """Report NaN/inf, integers beyond the float range and unprintable text, once each.

    Returns whether anything was found. A list or mapping found clean is not scanned again
    where an alias repeats it (``clean`` holds their ids), so the scan costs O(file).
    Why lone surrogates: YAML's ``"\\ud800"`` escape makes a string that cannot be written
    as UTF-8, so printing or saving it later would fail.
    """
    clean = set() if clean is None else clean
    if isinstance(obj, float) and not math.isfinite(obj):
        issues.append((path, "must be a finite number (no NaN/inf)"))
        return True
    if too_large(obj):
        issues.append((path, "number too large (beyond the float range, about 1.8e308)"))
        skip.add(path)
        return True
    if isinstance(obj, str):
        bad = _bad_char(obj)
        if bad:
            issues.append((path, f"contains {bad}, a lone surrogate that is not a character"))
            skip.add(path)
        return bad is not None
    if not isinstance(obj, (dict, list)) or id(obj) in clean or len(issues) > 10 * MAX_ISSUES:
        return False
    found = False
    if isinstance(obj, dict):
        for k, v in obj.items():
            if isinstance(k, str) and _bad_char(k):
                issues.append((path, f"a key contains {_bad_char(k)}, a lone surrogate that is "
                               "not a character"))
                found = True
                continue
            found |= _scan_values(v, path + (k,), issues, skip, clean)
    else:
        for i, v in enumerate(obj):
            found |= _scan_values(v, path + (i,), issues, skip, clean)
    if not found:
        clean.add(id(obj))
    return found


def _validate_case(model: type[BaseModel], item: dict, prefix: tuple,
                   skip: set) -> tuple[Any, list[tuple[tuple, str]]]:
    try:
        return model.model_validate(item), []
    except ValidationError as exc:
        issues = _validation_issues(exc, item, prefix, model, skip)
    # Why: pydantic runs a case's cross-field checks (joint counts ...) only when every field
    # validated; a bad nested value (a position bound in the wrong order) would hide them.
    # A second pass with the nested models' own checks relaxed lets them run.
    try:
        model.model_validate(item, context={RELAXED: True})
    except ValidationError as exc:
        issues += _validation_issues(exc, item, prefix, model, skip)
    return None, issues


def _finish(source: str, raw: list[tuple[tuple, str]], root, stopped: int | None = None) -> None:
    if not raw:
        return
    issues, seen = [], set()
    for path, msg in raw:
        key = (path, msg)
        if key in seen:
            continue
        seen.add(key)
        issues.append(SpecIssue(format_loc(path), msg, line_of(root, path)))
    if len(issues) > MAX_ISSUES:
        more = len(issues) - MAX_ISSUES
        # Why say where checking stopped: past 10 x MAX_ISSUES the rest is not validated, so
        # the count is a lower bound
        text = (f"{more} more problem(s) not shown" if stopped is None else
                f"at least {more} more problem(s) not shown (checking stopped at cases[{stopped}])")
        issues = issues[:MAX_ISSUES] + [SpecIssue("<spec>", text)]
    raise SpecError(source, issues)


def parse_spec(data: Any, source: str = "<spec>", text: str | None = None) -> Spec:
    """Validate already-parsed YAML/JSON data; raise :class:`SpecError` with all issues.

    ``text``, the YAML the data came from, adds line numbers and duplicate-key checks.
    """
    root, dupes = None, []
    if text is not None:
        try:
            _, root, dupes = load_yaml(text, source)
        except SpecError:
            pass
    return _parse(data, source, root, dupes)


def _parse(data: Any, source: str, root, dupes: list[tuple[tuple, int]]) -> Spec:
    _ensure_registered()
    check_tree(data, source)
    raw: list[tuple[tuple, str]] = [(p, "duplicate key (YAML keeps only the last one)") for p, _ in dupes]
    skip: set[tuple] = set()
    cases: list[Any] = []
    if not isinstance(data, dict):
        raw.append(((), "a spec must be a mapping with 'name' and 'cases'"))
        data = {}
    _scan_values(data, (), raw, skip)
    for key in data:
        if key not in _TOP_KEYS:
            raw.append(((key,), f"unknown field (allowed: {', '.join(sorted(_TOP_KEYS))})"))
    name = data.get("name")
    if not isinstance(name, str) or not name.strip():
        raw.append((("name",), "required: a non-empty string naming the spec"))
    for key in ("description", "reproduction"):
        if not isinstance(data.get(key, ""), str):
            raw.append(((key,), "must be a string"))
    items = data.get("cases")
    if not isinstance(items, list) or not items:
        raw.append((("cases",), "required: a non-empty list of cases"))
        items = []
    seen: dict[str, int] = {}
    stopped = None
    for i, item in enumerate(items):
        if len(raw) > 10 * MAX_ISSUES:
            stopped = i
            break
        prefix = ("cases", i)
        if not isinstance(item, dict):
            raw.append((prefix, "each case must be a mapping with 'name' and 'kind'"))
            continue
        kind = item.get("kind")
        model = CASE_MODELS.get(kind) if isinstance(kind, str) else None
        if model is None:
            known = ", ".join(sorted(CASE_MODELS))
            raw.append((prefix + ("kind",), f"unknown kind {short(kind)} (known: {known})"
                        if kind is not None else f"required field is missing (known: {known})"))
            continue
        cname = item.get("name")
        if isinstance(cname, str):
            if cname in seen:
                raw.append((prefix + ("name",), f"duplicate case name {short(cname)} "
                            f"(also cases[{seen[cname]}])"))
            seen.setdefault(cname, i)
        case, problems = _validate_case(model, item, prefix, skip)
        raw += problems
        if case is not None:  # the numeric contract (optitraj.spec.numeric), per case
            raw += [(prefix + p, m) for p, m in contract_issues(case)]
            cases.append(case)
            warn_implausible(item, f"cases[{i}] ({case.name})", source)
    _finish(source, raw, root, stopped)
    return Spec(name=name, description=data.get("description", ""),
                reproduction=data.get("reproduction", ""), source=source, cases=tuple(cases))


def load_spec(path: str | Path) -> Spec:
    """Read and validate a YAML spec file.

    The file must be UTF-8 and within the limits of :mod:`optitraj.spec.reading` (size,
    nesting depth, alias expansion).

    Raises
    ------
    SpecError
        With one :class:`~optitraj.errors.SpecIssue` per problem (field path, message, line).
    """
    text = read_text(path)
    data, root, dupes = load_yaml(text, str(path))
    return _parse(data, str(path), root, dupes)


def load_model(path: str | Path, model: type[BaseModel]):
    """Read a YAML file and validate it against one pydantic model (all issues at once)."""
    text = read_text(path)
    data, root, dupes = load_yaml(text, str(path))
    if data is None:
        raise SpecError(str(path), [SpecIssue("<root>", "the file is empty")])
    raw: list[tuple[tuple, str]] = [(p, "duplicate key (YAML keeps only the last one)") for p, _ in dupes]
    skip: set[tuple] = set()
    _scan_values(data, (), raw, skip)
    try:
        obj = model.model_validate(data)
    except ValidationError as exc:
        raw += _validation_issues(exc, data, (), model, skip)
        obj = None
    _finish(str(path), raw, root)
    return obj


def json_schema() -> dict[str, Any]:
    """JSON Schema of a spec file (for editors), one ``oneOf`` branch per case kind."""
    _ensure_registered()
    defs: dict[str, Any] = {}
    branches = []
    for _kind, model in sorted(CASE_MODELS.items()):
        sch = model.model_json_schema(ref_template="#/$defs/{model}")
        defs.update(sch.pop("$defs", {}))
        defs[model.__name__] = sch
        branches.append({"$ref": f"#/$defs/{model.__name__}"})
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "optitraj problem spec",
        "type": "object",
        "additionalProperties": False,
        "required": ["name", "cases"],
        "properties": {
            "name": {"type": "string"},
            "description": {"type": "string"},
            "reproduction": {"type": "string", "description": "Docs page explaining the differences from the paper."},
            "cases": {"type": "array", "minItems": 1, "items": {"oneOf": branches}},
        },
        "$defs": defs,
    }
