"""The resin library (pcprint/resins): data with sources, the spec's ``resin:`` key, the
printer-acceptance rules, ``pcprint resins``."""

from __future__ import annotations

import json

import pytest

from pcprint import resins
from pcprint.errors import SpecError
from pcprint.printers import list_profiles, load_profile

EXPECTED = ["clear", "clear-v5", "durable", "elastic50a", "elastic50a-v2", "flexible80a", "flexible80a-v1-1", "grey",
            "tough1500"]
#: the Form 2's: the Form 4's later versions do not run on it
FORM2 = ["clear", "durable", "elastic50a", "flexible80a", "grey", "tough1500"]


def test_library_loads_every_entry():
    assert resins.names() == EXPECTED
    for name in EXPECTED:
        r = resins.get(name)
        assert r.name == name and r.code.startswith("FL") and r.printers
        assert r.lamella_material() == {"modulus_pa": r.modulus_pa, "density_kg_m3": r.lamella_density_kg_m3,
                                        "poisson_ratio": r.poisson_ratio}
        # the viscosity's temperature law goes with it (docs/resins.md section 7)
        assert r.fluid() == {"viscosity_pa_s": r.viscosity_pa_s, "density_kg_m3": r.fluid_density_kg_m3,
                             "reference_temperature_c": r.values["viscosity_reference_temperature_c"].value,
                             "activation_energy_j_mol": r.values["viscosity_activation_energy_j_mol"].value}
        assert r.e_over_mu == r.modulus_pa / r.viscosity_pa_s


def test_every_value_has_unit_source_confidence_and_estimates_say_why():
    units = {"modulus_pa": "Pa", "viscosity_pa_s": "Pa*s", "lamella_density_kg_m3": "kg/m^3",
             "fluid_density_kg_m3": "kg/m^3", "poisson_ratio": "1",
             "penetration_depth_mm": "mm", "critical_exposure_mj_cm2": "mJ/cm^2"}  # the working curve
    for r in resins.all_resins():
        # optional: the viscosity's temperature law, other cure states, the glass transition
        optional = {k: u for k, (u, _) in resins.OPTIONAL.items()}
        assert set(units) <= set(r.values) <= set(units) | set(optional), r.name
        for key, v in r.values.items():
            assert v.unit == (units | optional)[key], (r.name, key)
            assert v.source and all(s in r.sources for s in v.source), (r.name, key)
            assert v.confidence in ("P", "S", "I", "U"), (r.name, key)
            if v.confidence in ("I", "U"):
                assert v.note, (r.name, key)  # an estimate says how it was made
            if v.confidence == "U":
                assert "placeholder" in v.note, (r.name, key)  # a placeholder says it is one
            for s in v.source:
                assert {"kind", "title", "where"} <= set(r.sources[s]), (r.name, s)
        assert r.printers_source and all(s in r.sources for s in r.printers_source)


def test_printer_tables_equal_the_printer_profiles():
    """One fact, two files: a resin's printers and layer heights are exactly the printer
    profiles' rows for its Formlabs code (so the rules and accepted_by agree)."""
    for r in resins.all_resins():
        for p in list_profiles():
            row = load_profile(p).resins.get(r.code)
            assert r.printers.get(p) == (tuple(sorted(row.layer_heights_mm)) if row else None), (r.name, p)


def test_flexible_entry_is_the_papers_materials():
    """presets/3layer.yaml's explicit materials are the flexible80a entry's values."""
    r = resins.get("flexible80a")
    assert (r.code, r.modulus_pa, r.viscosity_pa_s) == ("FLFL8001", 5.5e6, 4.5)
    assert (r.lamella_density_kg_m3, r.poisson_ratio, r.fluid_density_kg_m3) == (1150, 0.45, 1100)


def test_accepted_by():
    assert resins.accepted_by("form2") == FORM2
    assert resins.accepted_by("form2", 0.1) == FORM2
    assert resins.accepted_by("form2", 0.05) == ["clear", "durable", "flexible80a", "grey", "tough1500"]
    assert resins.accepted_by("form2", 0.16) == ["grey"]
    assert resins.accepted_by("form2", 0.05 + 1e-15) == resins.accepted_by("form2", 0.05)  # float noise
    assert resins.accepted_by("form2", 0.2) == []
    assert resins.accepted_by("form3") == ["clear", "elastic50a", "elastic50a-v2", "flexible80a", "grey", "tough1500"]
    # the Form 4 runs the later versions only, each at Formlabs' published layer heights
    assert resins.accepted_by("form4") == ["clear-v5", "elastic50a-v2", "flexible80a-v1-1"]
    assert resins.accepted_by("form4", 0.05) == ["clear-v5"]
    assert resins.accepted_by("form9") == []
    assert resins.by_code("FLELCL01").name == "elastic50a" and resins.by_code("FLXXXX01") is None


def test_unknown_name_is_one_line_listing_the_names():
    with pytest.raises(SpecError) as e:
        resins.get("Flexible80A")  # exact match: names are lowercase
    assert str(e.value) == ("<spec>: resin: unknown resin 'Flexible80A' (did you mean 'flexible80a' or 'flexible80a-v1-1'? one of: "
                            + ", ".join(EXPECTED) + ")")


def test_entries_from_the_shipped_data_equal_the_yaml():
    """Loaded through the shipped parsed data (pcprint.datacache), each entry is what ruamel reads."""
    for n in EXPECTED:
        path = str(resins.RESIN_DIR / f"{n}.yaml")
        text = (resins.RESIN_DIR / f"{n}.yaml").read_text(encoding="utf-8")
        assert resins._read(path, n) == resins._parse_yaml(text, n)
        assert resins._parse(path) == resins._build(resins._parse_yaml(text, n), n, n)


def test_a_broken_entry_is_one_line(tmp_path):
    src = (resins.RESIN_DIR / "durable.yaml").read_text(encoding="utf-8")
    bad = tmp_path / "durable.yaml"
    bad.write_text(src.replace("source: [FL-DURABLE]", "source: [NOPE]"), encoding="utf-8")
    with pytest.raises(SpecError) as e:
        resins.load_file(str(bad))
    assert str(e.value) == f"{bad}: values.modulus_pa.source: unknown source 'NOPE' (a key of `sources`)"
    bad.write_text(src.replace("    confidence: U\n", "    confidence: X\n"), encoding="utf-8")
    with pytest.raises(SpecError) as e:
        resins.load_file(str(bad))
    assert str(e.value) == f"{bad}: values.viscosity_pa_s.confidence: bad confidence 'X' (one of P, S, I, U, M)"


# ---- the spec key ---------------------------------------------------------------------

NAMES = ", ".join(EXPECTED)
RESIN_SPEC = """\
pcprint: 1
resin: elastic50a
length_mm: 20
end_cap_mm: 1
core: {radius_mm: 4, bore_diameter_mm: 3}
layers: {count: 2, gap_mm: 2, wall_mm: 1}
ties: {per_ring: 8, rings: 3, diameter_mm: 0.8}
print: {layer_height_mm: 0.1}
"""


def _load(text, overrides=(), name="r.yaml"):
    from pcprint.spec import parse_design

    return parse_design(text, name, overrides)


def test_resin_sets_both_materials_and_the_print_code():
    d = _load(RESIN_SPEC)
    r = resins.get("elastic50a")
    assert (d.lamella.modulus_pa, d.lamella.density_kg_m3, d.lamella.poisson_ratio) == (1.6e6, 1020, 0.45)
    assert (d.fluid.viscosity_pa_s, d.fluid.density_kg_m3) == (r.viscosity_pa_s, r.fluid_density_kg_m3) == (4.5, 1000)
    assert d.print.resin == "FLELCL01" and d.print.layer_height_mm == 0.1
    assert d.resin_fields == ("lamella_material.modulus_pa", "lamella_material.density_kg_m3",
                              "lamella_material.poisson_ratio", "fluid.viscosity_pa_s", "fluid.density_kg_m3",
                              "fluid.reference_temperature_c", "fluid.activation_energy_j_mol", "print.resin")
    assert d.spec["resin"] == "elastic50a"
    assert d.location("fluid.viscosity_pa_s") == (2, 8)  # a filled value points at the resin: line
    # the normalised spec carries every value: it re-loads to the same design, with nothing filled
    from pcprint.io.jsonio import dumps

    again = _load(dumps(d.spec))
    assert again == d and again.resin_fields == ()


def test_explicit_fields_win_one_by_one():
    text = RESIN_SPEC + "lamella_material: {modulus_pa: 2.0e6}\nfluid: {density_kg_m3: 1050}\n"
    text = text.replace("print: {layer_height_mm: 0.1}", "print: {layer_height_mm: 0.1, resin: FLFL8001}")
    d = _load(text)
    assert (d.lamella.modulus_pa, d.lamella.density_kg_m3, d.lamella.poisson_ratio) == (2.0e6, 1020, 0.45)
    assert (d.fluid.viscosity_pa_s, d.fluid.density_kg_m3) == (4.5, 1050)
    assert d.print.resin == "FLFL8001"
    assert d.resin_fields == ("lamella_material.density_kg_m3", "lamella_material.poisson_ratio",
                              "fluid.viscosity_pa_s", "fluid.reference_temperature_c", "fluid.activation_energy_j_mol")


def test_override_chooses_the_resin_and_its_values_name_the_override():
    d = _load(RESIN_SPEC, ["resin=flexible80a"])
    assert (d.lamella.modulus_pa, d.fluid.viscosity_pa_s, d.print.resin) == (5.5e6, 4.5, "FLFL8001")
    assert d.overridden["lamella_material.modulus_pa"] == "--set resin=flexible80a"
    # a resin's overrides() set every field, so they reach a spec with explicit materials too
    from pcprint.spec import load_design

    p = load_design("3layer", resins.get("elastic50a").overrides())
    assert (p.lamella.modulus_pa, p.fluid.density_kg_m3, p.print.resin) == (1.6e6, 1000, "FLELCL01")


def test_without_a_resin_the_materials_are_required():
    from spec_helpers import MINI, spec_error

    text = MINI.replace("fluid: {viscosity_pa_s: 4.5, density_kg_m3: 1100}\n", "")
    assert spec_error(text) == ("t.yaml:1:1: fluid: missing required field (fluid: a mapping with fields "
                                "viscosity_pa_s, density_kg_m3, temperature_c, reference_temperature_c, "
                                f"activation_energy_j_mol; or name a library resin: resin: {NAMES})")
    text = MINI.replace("{viscosity_pa_s: 4.5, density_kg_m3: 1100}", "{viscosity_pa_s: 4.5}")
    assert spec_error(text).startswith("t.yaml:10:8: fluid.density_kg_m3: missing required field (")


@pytest.mark.parametrize("value, shown", [
    ("flexible", "unknown resin 'flexible' (did you mean 'flexible80a' or 'flexible80a-v1-1'?"),
    ("Elastic50A", "unknown resin 'Elastic50A' (did you mean 'elastic50a' or 'elastic50a-v2'?"),
    ("nothing", "unknown resin 'nothing' ("), ("3", "got 3 ("), ("[a]", "got a list (")])
def test_bad_resin_is_one_line_exit_2(tmp_path, monkeypatch, value, shown):
    from click.testing import CliRunner

    from pcprint.cli import main

    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.yaml").write_text(RESIN_SPEC.replace("resin: elastic50a", f"resin: {value}"), encoding="utf-8")
    r = CliRunner().invoke(main, ["check", "s.yaml", "--no-mesh"])
    assert r.exit_code == 2
    assert r.stderr.splitlines()[0] == f"Error: s.yaml:2:8: resin: {shown}{' ' if shown[-1] == '?' else ''}one of: {NAMES})"
    assert r.stdout == ""
    r = CliRunner().invoke(main, ["response", "s.yaml", "--set", "resin=nope"])
    assert r.exit_code == 2
    assert r.stderr == f"Error: --set resin=nope: resin: unknown resin 'nope' (one of: {NAMES})\n"


def test_flexible_entry_gives_the_3layer_corner():
    """presets/3layer.yaml with `resin: flexible80a` in place of its explicit materials and
    print.resin: the same design, the same corner (the library holds the paper's values)."""
    import re

    from pcprint import api
    from pcprint.spec.presets import find_preset

    text = find_preset("3layer", ()).read_text(encoding="utf-8")
    stripped = re.sub(r"(?ms)^lamella_material:.*?(?=^print:)", "", text)
    stripped = re.sub(r"(?m)^  resin: FLFL8001.*\n(?:^ {20,}#.*\n)*", "", stripped)
    stripped = stripped.replace("pcprint: 1\n", "pcprint: 1\nresin: flexible80a\n")
    explicit = api.load("3layer")
    lib = _load(stripped, name="3layer.yaml")
    # every material field came from the library, the viscosity's temperature law too
    assert lib == explicit and len(lib.resin_fields) == 8
    assert api.respond(lib).corner_hz == api.respond(explicit).corner_hz
    assert 1468 <= api.respond(lib).corner_hz <= 1794  # the preset's expected range (presets/3layer.yaml)


# ---- the rules ----------------------------------------------------------------------------


def _check(text, overrides=()):
    from pcprint import api

    return api.check(_load(text, overrides))


def test_a_resin_the_printer_does_not_run_is_an_error():
    r = _check(RESIN_SPEC, ["resin=durable", "printer=form3"])
    (f,) = [f for f in r.findings if f.rule_id == "print.resin_known"]
    assert f.severity == "error" and f.path == "print.resin" and not r.passed and r.exit_code == 1
    assert f.message == ("unknown resin 'FLDUCL01' (library resin durable) for form3 "
                         "(library resins it runs: clear, elastic50a, elastic50a-v2, flexible80a, grey, tough1500)")
    assert _check(RESIN_SPEC, ["resin=durable"]).passed  # the Form 2 runs it


def test_a_layer_height_the_resin_does_not_allow_is_an_error():
    r = _check(RESIN_SPEC, ["print.layer_height_mm=0.05"])  # Elastic 50A: 0.1 mm only
    (f,) = [f for f in r.findings if f.rule_id == "print.layer_height"]
    assert f.message == ("layer height 0.05 mm is not allowed for resin FLELCL01 (library resin elastic50a) "
                         "on the Formlabs Form 2 (allowed: 0.1 mm; nearest 0.1 mm)")
    assert not r.passed
    assert _check(RESIN_SPEC, ["print.layer_height_mm=0.05", "resin=flexible80a"]).passed


def test_explicit_fields_that_override_the_library_are_reported():
    r = _check(RESIN_SPEC + "lamella_material: {modulus_pa: 2.0e6}\n", ["print.resin=FLFL8001"])
    by_rule = {}
    for f in r.findings:
        by_rule.setdefault(f.rule_id, []).append(f)
    (w,) = by_rule["print.resin_library"]
    assert w.severity == "error" and not r.passed and w.message == (
        "resin elastic50a is Formlabs FLELCL01, but print.resin is 'FLFL8001': the printer rules check "
        "'FLFL8001'; remove print.resin or set it to FLELCL01")
    (i,) = by_rule["resin.explicit_values"]
    assert (i.severity, i.path, i.measured, i.limit, i.unit) == ("info", "lamella_material.modulus_pa", 2e6, None, "Pa")
    assert i.data == {"resin": "elastic50a", "library_value": 1.6e6}
    assert i.message == "lamella_material.modulus_pa 2e+06 is the spec's own value; library resin elastic50a has 1.6e+06"
    assert "resin.explicit_values" not in {f.rule_id for f in _check(RESIN_SPEC).findings}


def test_report_names_the_entry_and_what_it_filled():
    from pcprint import api

    d = _load(RESIN_SPEC + "fluid: {viscosity_pa_s: 3}\n")
    rep = api.report(d)
    assert rep["spec"]["resin"] == "elastic50a"
    sec = rep["resin"]
    assert (sec["name"], sec["code"], sec["title"]) == ("elastic50a", "FLELCL01", "Formlabs Elastic 50A V1")
    assert "fluid.viscosity_pa_s" not in sec["fields"] and "fluid.density_kg_m3" in sec["fields"]
    assert sec["values"]["modulus_pa"]["source"] == ["PMC-IJB", "TDS-DIGEST", "FE-ELASTIC50A"]
    assert api.report(api.load("3layer"))["resin"] is None


# ---- pcprint resins -------------------------------------------------------------------------


def _cli(*args):
    from click.testing import CliRunner

    from pcprint.cli import main

    return CliRunner().invoke(main, list(args), catch_exceptions=False)


ROW_KEYS = {"name", "title", "code", "family", "modulus_pa", "viscosity_pa_s", "lamella_density_kg_m3",
            "fluid_density_kg_m3", "poisson_ratio", "e_over_mu_per_s", "confidence", "printers",
            "penetration_depth_mm", "critical_exposure_mj_cm2"}


def test_resins_json_rows():
    r = _cli("resins", "--json")
    assert r.exit_code == 0 and r.stderr == ""
    rows = json.loads(r.stdout)
    assert [row["name"] for row in rows] == EXPECTED
    for row in rows:
        assert ROW_KEYS | {"tool"} <= set(row)  # the versions, per entry
        assert set(row) - ROW_KEYS - {"tool"} <= set(resins.OPTIONAL)  # and the optional values it states
        e = resins.get(row["name"])
        assert (row["code"], row["modulus_pa"], row["viscosity_pa_s"]) == (e.code, e.modulus_pa, e.viscosity_pa_s)
        assert row["e_over_mu_per_s"] == e.modulus_pa / e.viscosity_pa_s
        assert row["printers"] == {p: list(h) for p, h in e.printers.items()}
        assert row["confidence"] == {k: v.confidence for k, v in e.values.items()}
    r = _cli("resins", "--printer", "form3", "--layer-height", "0.1", "--json")
    assert [row["name"] for row in json.loads(r.stdout)] == resins.accepted_by("form3", 0.1) == [
        "clear", "elastic50a", "elastic50a-v2", "flexible80a", "grey", "tough1500"]


def test_resins_table_and_show():
    r = _cli("resins")
    assert r.exit_code == 0
    lines = r.stdout.splitlines()
    assert lines[0].split() == ["name", "code", "E", "MPa", "mu", "Pa*s", "E/mu", "1/s", "printers:", "layer", "heights", "um"]
    (flex,) = [ln for ln in lines if ln.startswith("flexible80a ")]
    assert flex.split() == ["flexible80a", "FLFL8001", "5.5", "[I]", "4.5", "[I]", "1.22e+06", "form2", "50/100;", "form3", "50/100"]
    r = _cli("resins", "show", "durable")
    assert r.exit_code == 0
    out = r.stdout.splitlines()
    assert out[0] == "durable: Formlabs Durable V1 (FLDUCL01, rigid)"
    assert "modulus_pa" + " " * 24 + "4.5e+08 Pa  green  [P]  FL-DURABLE" in out
    assert "modulus_post_cured_pa" + " " * 13 + "1.26e+09 Pa  post-cured  [P]  FL-DURABLE" in out
    assert any(ln.startswith("    FL-DURABLE     [P] Formlabs data sheet Durable") for ln in out)
    d = json.loads(_cli("resins", "show", "durable", "--json").stdout)
    assert d.pop("tool") and d == json.loads(json.dumps(resins.get("durable").to_dict()))


@pytest.mark.parametrize("args, line", [
    (("resins", "show", "nope"), f"Error: nope: not a library resin (one of: {NAMES})"),
    (("resins", "show", "elastic50"), f"Error: elastic50: not a library resin (did you mean 'elastic50a' or 'elastic50a-v2'? one of: {NAMES})"),
    (("resins", "--printer", "form9"), "Error: --printer: unknown printer 'form9' (one of: form2, form3, form4)"),
    (("resins", "--layer-height", "0.1"), "Error: --layer-height: needs --printer (--printer NAME --layer-height MM)"),
])
def test_resins_bad_input_is_one_line_exit_2(args, line):
    r = _cli(*args)
    assert r.exit_code == 2 and r.stderr == line + "\n" and r.stdout == ""


def test_docs_list_every_value_with_its_sources():
    """docs/resins.md holds each library value, its state, confidence and sources, and
    names every source code the library uses."""
    from pathlib import Path

    doc = (Path(__file__).resolve().parent.parent / "docs" / "resins.md").read_text(encoding="utf-8")
    for r in resins.all_resins():
        for k, v in r.values.items():
            row = (f"| {r.name} | {r.code} | `{k}` | {v.value:g} {resins.shown_unit(v.unit)} | {v.state} | "
                   f"{v.confidence} | {', '.join(v.source)} |")
            assert row in doc, f"docs/resins.md lacks: {row}"
        for code in r.sources:
            assert f"\n| {code} |" in doc, f"docs/resins.md does not explain source {code}"


def test_a_placeholder_value_the_library_fills_in_is_a_warning():
    spec = RESIN_SPEC.replace("resin: elastic50a", "resin: clear")
    r = _check(spec, ["print.layer_height_mm=0.1"])
    (w,) = [f for f in r.findings if f.rule_id == "resin.placeholder_values"]
    assert (w.severity, w.path) == ("warning", "resin")
    assert w.message == ("fluid.viscosity_pa_s = 1 Pa*s is a placeholder in the resin library (clear, confidence U): "
                         "the -3 dB point is not meaningful until it is measured; give fluid.viscosity_pa_s yourself")
    # given by the spec itself, it is the spec's value: no warning
    own = _check(spec + "fluid: {viscosity_pa_s: 0.9}\n", ["print.layer_height_mm=0.1"])
    assert "resin.placeholder_values" not in {f.rule_id for f in own.findings}


def test_a_pure_number_reads_dimensionless_not_unit_1():
    from click.testing import CliRunner

    from pcprint.cli import main

    out = CliRunner().invoke(main, ["resins", "show", "flexible80a"]).stdout
    line = next(ln for ln in out.splitlines() if ln.startswith("poisson_ratio"))
    assert line.split()[:3] == ["poisson_ratio", "0.45", "(dimensionless)"]
    assert resins.shown_unit("Pa") == "Pa" and resins.shown_unit("1") == "(dimensionless)"
