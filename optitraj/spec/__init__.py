"""Problem specs: pydantic models per case kind, a YAML loader with located errors, schema."""

from .common import CaseBase, LimitsSpec, StrictModel
from .loader import CASE_MODELS, Spec, json_schema, load_spec, parse_spec, register_case

__all__ = ["CASE_MODELS", "CaseBase", "LimitsSpec", "Spec", "StrictModel", "json_schema",
           "load_spec", "parse_spec", "register_case"]
