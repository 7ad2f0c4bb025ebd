"""Load YAML specs into frozen pydantic models, reporting EVERY problem at once.

Each ``kind`` of case has its own model, registered with :func:`register_case`; a spec's
``cases`` are validated one by one against the model named by their ``kind`` so that all the
problems of all the cases come back together, each with its field path (``cases[2].limits.
velocity``) and, where it can be located, its YAML line.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ..errors import SpecError, SpecIssue
from .common import FieldProblems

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


_TOP_KEYS = {"name", "description", "cases"}


# ---------------------------------------------------------------------------- YAML lines
class _LineMap:
    """Field path (tuple) -> 1-based YAML line, from the composed node graph."""

    def __init__(self, text: str):
        self.lines: dict[tuple, int] = {}
        self.duplicates: list[tuple[tuple, int]] = []
        try:
            root = yaml.compose(text, Loader=yaml.SafeLoader)
        except yaml.YAMLError:
            root = None
        if root is not None:
            self._walk(root, ())

    def _walk(self, node, path: tuple) -> None:
        self.lines.setdefault(path, node.start_mark.line + 1)
        if isinstance(node, yaml.MappingNode):
            seen = set()
            for k, v in node.value:
                key = k.value
                if key in seen:
                    self.duplicates.append((path + (key,), k.start_mark.line + 1))
                seen.add(key)
                self.lines[path + (key,)] = k.start_mark.line + 1
                self._walk(v, path + (key,))
        elif isinstance(node, yaml.SequenceNode):
            for i, v in enumerate(node.value):
                self._walk(v, path + (i,))

    def line(self, path: tuple) -> int | None:
        while path:
            if path in self.lines:
                return self.lines[path]
            path = path[:-1]
        return self.lines.get(())


def format_loc(path: tuple) -> str:
    out = ""
    for p in path:
        if isinstance(p, int):
            out += f"[{p}]"
        else:
            out += ("." if out else "") + str(p)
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


def _issues_from_pydantic(err: dict, prefix: tuple,
                          model: type[BaseModel] | None) -> list[tuple[tuple, str]]:
    loc = tuple(x for x in err["loc"] if not (isinstance(x, str) and x.startswith(("function-", "tagged-union"))))
    # Drop pydantic's union-member labels such as 'list[float]' / 'float' from the path.
    loc = tuple(x for x in loc if not (isinstance(x, str) and ("[" in x or x in {"float", "int", "str", "bool"})))
    typ = err["type"]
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
        allowed = ", ".join(model.model_fields) if len(loc) == 1 else ""
        msg = "unknown field" + (f" (allowed: {allowed})" if allowed else "")
    else:
        msg = _MESSAGES.get(typ, err["msg"])
    return [(prefix + loc, msg)]


def _reject_nonfinite(obj: Any, path: tuple, issues: list[tuple[tuple, str]]) -> None:
    if isinstance(obj, float) and not math.isfinite(obj):
        issues.append((path, "must be a finite number (no NaN/inf)"))
    elif isinstance(obj, dict):
        for k, v in obj.items():
            _reject_nonfinite(v, path + (k,), issues)
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            _reject_nonfinite(v, path + (i,), issues)


def parse_spec(data: Any, source: str = "<spec>", text: str | None = None) -> Spec:
    """Validate already-parsed YAML/JSON data; raise :class:`SpecError` with all issues."""
    _ensure_registered()
    lm = _LineMap(text) if text is not None else None
    raw: list[tuple[tuple, str]] = []
    if lm is not None:
        for path, _line in lm.duplicates:
            raw.append((path, "duplicate key (YAML keeps only the last one)"))
    cases: list[Any] = []
    if not isinstance(data, dict):
        raw.append(((), "a spec must be a mapping with 'name' and 'cases'"))
        data = {}
    _reject_nonfinite(data, (), raw)
    for key in data:
        if key not in _TOP_KEYS:
            raw.append(((key,), f"unknown field (allowed: {', '.join(sorted(_TOP_KEYS))})"))
    name = data.get("name")
    if not isinstance(name, str) or not name.strip():
        raw.append((("name",), "required: a non-empty string naming the spec"))
    desc = data.get("description", "")
    if not isinstance(desc, str):
        raw.append((("description",), "must be a string"))
    items = data.get("cases")
    if not isinstance(items, list) or not items:
        raw.append((("cases",), "required: a non-empty list of cases"))
        items = []
    seen: dict[str, int] = {}
    for i, item in enumerate(items):
        prefix = ("cases", i)
        if not isinstance(item, dict):
            raw.append((prefix, "each case must be a mapping with 'name' and 'kind'"))
            continue
        kind = item.get("kind")
        model = CASE_MODELS.get(kind) if isinstance(kind, str) else None
        if model is None:
            known = ", ".join(sorted(CASE_MODELS))
            raw.append((prefix + ("kind",), f"unknown kind {kind!r} (known: {known})"
                        if kind is not None else f"required field is missing (known: {known})"))
            continue
        cname = item.get("name")
        if isinstance(cname, str):
            if cname in seen:
                raw.append((prefix + ("name",), f"duplicate case name {cname!r} "
                            f"(also cases[{seen[cname]}])"))
            seen.setdefault(cname, i)
        try:
            cases.append(model.model_validate(item))
        except ValidationError as exc:
            for err in exc.errors():
                if err["type"] == "finite_number":
                    continue  # already reported by the non-finite scan, once
                raw.extend(_issues_from_pydantic(err, prefix, model))
    if raw:
        issues, seen_issue = [], set()
        for path, msg in raw:
            key = (path, msg)
            if key in seen_issue:
                continue
            seen_issue.add(key)
            issues.append(SpecIssue(format_loc(path), msg, lm.line(path) if lm else None))
        raise SpecError(source, issues)
    return Spec(name=name, description=desc, source=source, cases=tuple(cases))


def load_spec(path: str | Path) -> Spec:
    """Read and validate a YAML spec file.

    Raises
    ------
    SpecError
        With one :class:`~optitraj.errors.SpecIssue` per problem (field path, message, line).
    """
    p = Path(path)
    try:
        text = p.read_text()
    except FileNotFoundError:
        raise SpecError(str(path), [SpecIssue("<file>", "file not found")]) from None
    except OSError as exc:
        raise SpecError(str(path), [SpecIssue("<file>", f"cannot read: {exc.strerror}")]) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(exc, "problem", None) or str(exc)
        raise SpecError(str(path), [SpecIssue("<yaml>", f"not valid YAML: {problem}", line)]) from None
    return parse_spec(data, str(path), text)


def load_model(path: str | Path, model: type[BaseModel]):
    """Read a YAML file and validate it against one pydantic model (all issues at once)."""
    p = Path(path)
    try:
        text = p.read_text()
        data = yaml.safe_load(text)
    except FileNotFoundError:
        raise SpecError(str(path), [SpecIssue("<file>", "file not found")]) from None
    except OSError as exc:
        raise SpecError(str(path), [SpecIssue("<file>", f"cannot read: {exc.strerror}")]) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        raise SpecError(str(path), [SpecIssue("<yaml>", "not valid YAML: "
                        f"{getattr(exc, 'problem', None) or exc}",
                        mark.line + 1 if mark is not None else None)]) from None
    lm = _LineMap(text)
    raw: list[tuple[tuple, str]] = []
    _reject_nonfinite(data, (), raw)
    try:
        obj = model.model_validate(data if data is not None else {})
    except ValidationError as exc:
        for err in exc.errors():
            if err["type"] != "finite_number":
                raw.extend(_issues_from_pydantic(err, (), model))
        obj = None
    if raw:
        raise SpecError(str(path), [SpecIssue(format_loc(q), m, lm.line(q)) for q, m in raw])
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
            "cases": {"type": "array", "minItems": 1, "items": {"oneOf": branches}},
        },
        "$defs": defs,
    }
