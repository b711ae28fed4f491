"""The JSON Schema of spec format version 1, generated from the field table.

``docs/spec.schema.json`` is the committed copy (``pcprint schema -o docs/spec.schema.json``
regenerates it; a test fails when it is stale)."""

from __future__ import annotations

from typing import Any

from pcprint.spec.fields import FORMAT_VERSION, SPEC


def json_schema() -> dict[str, Any]:
    s = SPEC.schema(None)
    out: dict[str, Any] = {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": f"pcprint spec, format version {FORMAT_VERSION}",
        "description": (
            "A YAML 1.2 layer spec for an artificial Pacinian corpuscle. Geometry in mm, "
            "materials in SI; field names carry their units. Layers are innermost first."
        ),
        **s,
    }
    # Cross-field rule (also enforced by the loader): a matrix only without ties.
    out["allOf"] = [{"if": {"required": ["matrix"]}, "then": {"properties": {"ties": {"const": "none"}}}}]
    return out
