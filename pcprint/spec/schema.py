"""The JSON Schema of spec format version 1, generated from the field table.

``docs/spec.schema.json`` is the committed copy (``pcprint schema -o docs/spec.schema.json``
regenerates it; a test fails when it is stale)."""

from __future__ import annotations

from typing import Any

from pcprint.spec.fields import BY_RESIN, FILL, FORMAT_VERSION, OMIT, REQUIRED, SPEC, STEM, Block, iter_fields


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
    # Cross-field rules (also enforced by the loader): a matrix only without ties; without
    # a library resin, every material field is required (a resin fills in the missing ones).
    out["allOf"] = [
        {"if": {"required": ["matrix"]}, "then": {"properties": {"ties": {"const": "none"}}}},
        {"if": {"not": {"required": ["resin"]}}, "then": _by_resin_required()},
    ]
    return out


def _by_resin_required() -> dict[str, Any]:
    """The fields (``BY_RESIN``) a spec must give when it names no resin, as a schema."""
    top = [f for f in SPEC.fields if f.default is BY_RESIN]
    props = {}
    for f in top:
        assert isinstance(f.type, Block)
        props[f.name] = {"required": [g.name for g in f.type.fields if g.default is BY_RESIN]}
    return {"required": [f.name for f in top], "properties": props}


def _default_text(field) -> str:
    d = field.default
    if d is REQUIRED:
        return "required"
    if d is BY_RESIN:
        return "required unless `resin`"
    if d is OMIT:
        return "optional"
    if d is FILL:
        return "defaults below"
    if d is STEM:
        return "file stem"
    if d is None:
        return "null"
    if isinstance(d, bool):
        return "true" if d else "false"
    if isinstance(d, str):
        return f"`{d}`" if d else '`""`'
    return f"`{d:g}`" if isinstance(d, float) else f"`{d}`"


def field_rows() -> list[dict[str, str]]:
    """One row per field of the table (``layers.N.*`` for list items), for references."""
    return [
        {
            "path": path,
            "type": f.expected(),
            "unit": f.unit or "",
            "default": _default_text(f),
            "description": f.description,
        }
        for path, f in iter_fields()
    ]


def field_reference_markdown() -> str:
    """The spec format as a markdown table (for the README), generated from the field table."""

    def cell(s: str) -> str:
        return s.replace("|", "\\|").replace("\n", " ")

    lines = ["| field | type | unit | default | description |", "|---|---|---|---|---|"]
    for r in field_rows():
        lines.append(
            f"| `{r['path']}` | {cell(r['type'])} | {cell(r['unit'])} | {cell(r['default'])} | {cell(r['description'])} |"
        )
    return "\n".join(lines) + "\n"
