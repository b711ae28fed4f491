"""The JSON Schema: generated from the one field table, committed copy current, presets valid."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from pcprint.io.jsonio import dumps
from pcprint.spec import json_schema, load_design
from pcprint.spec.fields import SPEC, iter_fields
from spec_helpers import DATA, EXAMPLE, MINI

jsonschema = pytest.importorskip("jsonschema")

REPO = Path(__file__).resolve().parent.parent
COMMITTED = REPO / "docs" / "spec.schema.json"
PRESETS = sorted((REPO / "presets").glob("*.yaml"))


def _validator():
    schema = json_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def _yaml(text: str):
    from ruamel.yaml import YAML

    return YAML(typ="safe", pure=True).load(text)


def test_committed_schema_is_current():
    current = dumps(json_schema())
    committed = COMMITTED.read_text(encoding="utf-8") if COMMITTED.exists() else ""
    assert committed == current, (
        "docs/spec.schema.json is stale: regenerate it with `pcprint schema -o docs/spec.schema.json`"
    )


def test_every_field_has_a_description_and_appears_in_the_schema():
    schema = json_schema()
    seen = 0
    for path, field in iter_fields():
        assert field.description.strip(), f"{path} has no description"
        assert field.description.rstrip().endswith((".", ")")), f"{path}: description should be a sentence"
        node = _schema_node(schema, path)
        assert node.get("description") == field.description, path
        if field.unit:
            assert node.get("x-unit") == field.unit, path
        seen += 1
    assert seen > 50


def _schema_node(schema: dict, path: str) -> dict:
    node = schema
    for part in path.split("."):
        node = _descend(node, part, path)
    return node


def _descend(node: dict, part: str, path: str) -> dict:
    for alt in [node] + node.get("oneOf", []) + node.get("anyOf", []):
        if part == "N" and alt.get("type") == "array":
            return alt["items"]
        props = alt.get("properties", {})
        if part in props:
            return props[part]
    raise AssertionError(f"{path}: '{part}' not in the schema")


def test_units_are_in_the_names():
    for path, field in iter_fields():
        name = path.rsplit(".", 1)[-1]
        if name in ("from", "to", "step"):  # a profile's ends and step carry the unit of the profiled field
            name = path.rsplit(".", 2)[-2]
        if field.unit == "mm":
            assert name.endswith("_mm"), path
        if field.unit == "Pa":
            assert name.endswith("_pa"), path


def test_schema_accepts_the_example_and_rejects_what_the_loader_rejects():
    v = _validator()
    assert list(v.iter_errors(_yaml(EXAMPLE))) == []
    assert list(v.iter_errors(_yaml(MINI))) == []
    for bad in [
        MINI.replace("length_mm: 20", "lenght_mm: 20"),
        MINI.replace("pcprint: 1", "pcprint: 2"),
        MINI.replace("per_ring: 8", "per_ring: 8.5"),
        MINI.replace("length_mm: 20", "length_mm: -1"),
        MINI + "matrix: {modulus_pa: 1}\n",
        MINI + "print: {orientation: sideways}\n",
    ]:
        assert list(v.iter_errors(_yaml(bad))), bad


def test_example_spec_also_loads():
    load_design(str(DATA / "3layer.yaml"))


@pytest.mark.parametrize("path", PRESETS, ids=[p.stem for p in PRESETS])
def test_every_preset_matches_the_schema_and_loads(path):
    data = _yaml(path.read_text(encoding="utf-8"))
    errors = [f"{'.'.join(map(str, e.absolute_path))}: {e.message}" for e in _validator().iter_errors(data)]
    assert errors == []
    d = load_design(str(path))
    assert d.name


def test_schema_command_prints_sorted_json_and_writes_atomically(tmp_path):
    from pcprint.cli import main

    runner = CliRunner()
    res = runner.invoke(main, ["schema"])
    assert res.exit_code == 0
    assert res.stdout == dumps(json_schema())
    parsed = json.loads(res.stdout)
    assert list(parsed) == sorted(parsed)
    assert parsed["required"] == [f.name for f in SPEC.fields if f.required]
    out = tmp_path / "s.json"
    res = runner.invoke(main, ["schema", "-o", str(out)])
    assert res.exit_code == 0 and out.read_text() == dumps(json_schema())
    assert res.stderr == f"wrote {out}\n"


def test_markdown_field_reference_lists_every_field():
    from pcprint.cli import main
    from pcprint.spec.schema import field_reference_markdown

    md = field_reference_markdown()
    rows = [ln for ln in md.splitlines()[2:]]
    paths = [p for p, _ in iter_fields()]
    assert [r.split("|")[1].strip().strip("`") for r in rows] == paths
    assert "| `layers.gap_mm.from` | a number in mm, > 0 and <= 1000000 | mm | required |" in md
    assert "| `mesh.chord_tolerance_mm` | a number in mm, >= 1e-06 and <= 1000 | mm | `0.005` |" in md
    assert "| `model.core.series_stiffness_n_per_m` | a number in N/m, >= 1e-12 and <= 1e+15 or null | N/m | null |" in md
    res = CliRunner().invoke(main, ["schema", "--format", "markdown"])
    assert res.exit_code == 0 and res.stdout == md


def test_schema_defaults_are_what_the_loader_fills_in():
    from pcprint.spec import parse_design
    from pcprint.spec.fields import _Marker

    spec = parse_design(MINI, "t.yaml").spec
    checked = 0
    for path, field in iter_fields():
        if isinstance(field.default, _Marker) or ".N." in path or path.startswith(("layers.", "meta.", "expect.")):
            continue
        node = spec
        for part in path.split("."):
            node = node[part]
        assert node == field.default and type(node) is type(field.default), path
        assert _schema_node(json_schema(), path)["default"] == field.default
        checked += 1
    assert checked >= 20
