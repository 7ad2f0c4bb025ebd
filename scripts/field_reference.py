"""Field reference of every case kind, generated from its pydantic model (issue 33 item 5).

Used as a MkDocs hook (``hooks:`` in mkdocs.yml): the pages ``reference/index.md`` and
``reference/<kind>.md`` are generated at build time, so they always match the models, and the
nav entry ``reference/index.md`` becomes a section with one page per kind. Run as a script
(``python scripts/field_reference.py KIND``) to print one page.
"""

from __future__ import annotations

import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
INDEX = "reference/index.md"
UNITS_RULE = ("Positions, their derivatives and every limit are in the case's `units` (`rad`, "
              "`deg`, `m`, `mm`; derivatives per second, e.g. `deg/s^2` for an acceleration "
              "limit with `units: deg`). Results (tables, CSV, result.json) are always SI: rad "
              "or m, and s.")


def case_models() -> dict:
    """Every registered case kind and its model (planners register them on discovery)."""
    from optitraj.planners import load_planners
    from optitraj.spec.loader import CASE_MODELS

    load_planners()
    return dict(sorted(CASE_MODELS.items()))


def type_text(prop: dict, defs: dict) -> str:
    """A JSON-schema property as a short type (``number or list of number``, ``LimitsSpec``)."""
    if "$ref" in prop:
        return f"[{prop['$ref'].rsplit('/', 1)[-1]}](#{_anchor(prop['$ref'])})"
    if "const" in prop:
        return f"`{prop['const']}`"
    if "enum" in prop:
        return " | ".join(f"`{v}`" for v in prop["enum"])
    if "anyOf" in prop:
        parts = [type_text(p, defs) for p in prop["anyOf"] if p.get("type") != "null"]
        return " or ".join(dict.fromkeys(parts))
    t = prop.get("type", "any")
    if t == "array":
        inner = type_text(prop.get("items", {}), defs)
        inner = f"({inner})" if " or " in inner else inner
        n = prop.get("minItems")
        exact = n is not None and n == prop.get("maxItems")
        return f"list of {n} {inner}" if exact else f"list of {inner}"
    if t == "object" and "additionalProperties" in prop and isinstance(prop["additionalProperties"], dict):
        return f"map of {type_text(prop['additionalProperties'], defs)}"
    return {"number": "number", "integer": "integer", "string": "text",
            "boolean": "true/false", "object": "map"}.get(t, t)


def _anchor(ref: str) -> str:
    return ref.rsplit("/", 1)[-1].lower()


def _cell(text: str) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def _bounds(prop: dict) -> str:
    out = []
    for key, sym in (("exclusiveMinimum", ">"), ("minimum", ">="), ("exclusiveMaximum", "<"),
                     ("maximum", "<=")):
        if key in prop:
            out.append(f"{sym} {prop[key]}")
    for p in prop.get("anyOf", []):
        b = _bounds(p)
        if b:
            out.append(b)
    return ", ".join(out)


def fields_table(schema: dict, defs: dict) -> list[str]:
    """Markdown rows: field, type, default (or *required*), description."""
    required = set(schema.get("required", []))
    rows = ["| field | type | default | description |", "|---|---|---|---|"]
    for name, prop in schema.get("properties", {}).items():
        default = "*required*" if name in required else (
            f"`{prop['default']!r}`" if "default" in prop and prop["default"] is not None
            else "–")
        desc = prop.get("description", "")
        b = _bounds(prop)
        rows.append(f"| `{name}` | {_cell(type_text(prop, defs))} | {_cell(default)} | "
                    f"{_cell(desc + (f' ({b})' if b else ''))} |")
    return rows


def example(kind: str) -> tuple[str, str] | None:
    """(spec file, YAML) of the first case of ``kind`` in problems/."""
    for f in sorted((ROOT / "problems").glob("*.yaml")):
        try:
            doc = yaml.safe_load(f.read_text())
        except yaml.YAMLError:
            continue
        for case in (doc or {}).get("cases", []) if isinstance(doc, dict) else []:
            if isinstance(case, dict) and case.get("kind") == kind:
                text = yaml.safe_dump({"cases": [case]}, sort_keys=False, width=90,
                                      default_flow_style=None)
                return f.name, text
    return None


def kind_page(kind: str, model) -> str:
    """The reference page of one case kind."""
    schema = model.model_json_schema()
    defs = schema.get("$defs", {})
    doc = (model.__doc__ or "").strip()
    lines = [f"# `kind: {kind}`", "", doc, ""]
    if "units" in schema.get("properties", {}):
        lines += ["!!! note \"Units\"", f"    {UNITS_RULE}", ""]
    lines += ["## Fields", "", *fields_table(schema, defs), ""]
    for name, sub in defs.items():
        if sub.get("properties"):
            lines += [f"### {name}", "", _cell(sub.get("description", "")), "",
                      *fields_table(sub, defs), ""]
    ex = example(kind)
    if ex is not None:
        lines += ["## Example", "", f"From `problems/{ex[0]}`:", "", "```yaml", ex[1].rstrip(),
                  "```", ""]
    lines += ["Check a spec with `optitraj validate SPEC`; `optitraj schema` prints the JSON "
              "schema for editor completion.", ""]
    return "\n".join(lines)


def index_page(models: dict) -> str:
    """The list of kinds, one line each, linking to their pages."""
    lines = ["# Field reference", "",
             "Every case kind a spec can use, generated from its model (the fields, types, "
             "defaults and units the loader checks). Every case has `name` and `kind`; "
             "unknown fields are refused with the list of allowed ones.", "",
             "| kind | what it is |", "|---|---|"]
    for kind, model in models.items():
        first = (model.__doc__ or "").strip().splitlines()[0] if model.__doc__ else ""
        lines.append(f"| [`{kind}`]({kind}.md) | {_cell(first)} |")
    return "\n".join(lines + ["", UNITS_RULE, ""])


# ---------------------------------------------------------------- MkDocs hook
def on_config(config, **_):
    """Replace the nav entry ``reference/index.md`` with a section: index + one page per kind."""
    kinds = list(case_models())

    def walk(items):
        for i, item in enumerate(items):
            if isinstance(item, dict):
                (title, value), = item.items()
                if value == INDEX:
                    items[i] = {title: [{"Overview": INDEX},
                                        *({k: f"reference/{k}.md"} for k in kinds)]}
                elif isinstance(value, list):
                    walk(value)

    walk(config["nav"] or [])
    return config


def on_files(files, config, **_):
    """Add the generated pages to the site."""
    from mkdocs.structure.files import File

    models = case_models()
    files.append(File.generated(config, INDEX, content=index_page(models)))
    for kind, model in models.items():
        files.append(File.generated(config, f"reference/{kind}.md", content=kind_page(kind, model)))
    return files


if __name__ == "__main__":  # pragma: no cover
    models = case_models()
    print(kind_page(sys.argv[1], models[sys.argv[1]]) if len(sys.argv) > 1 else index_page(models))
