"""Materials that mean what they say: ``--set resin=NAME`` over explicit material fields,
``--vary resin=A,B``, and the unit-slip plausibility warnings (docs/resins.md section 5)."""

from __future__ import annotations

import json

import pytest

from conftest import cli_in
from pcprint import api
from pcprint.errors import SpecError
from pcprint.spec.plausibility import implausible, ranges, warning_lines


def test_set_resin_on_a_preset_with_explicit_materials_changes_the_corner():
    base = api.load("3layer", mesh=False)
    soft = api.load("3layer", ["resin=elastic50a"], mesh=False)
    assert soft.lamella.modulus_pa == 1.6e6 and soft.fluid.density_kg_m3 == 1000.0
    assert soft.print.resin == "FLELCL01"
    assert api.respond(base).corner_hz == pytest.approx(1631.2, rel=1e-3)  # the default gap_mid
    assert api.respond(soft).corner_hz == pytest.approx(688.6, rel=1e-3)
    assert set(soft.resin_fields) == {"lamella_material.modulus_pa", "lamella_material.density_kg_m3",
                                      "lamella_material.poisson_ratio", "fluid.viscosity_pa_s",
                                      "fluid.density_kg_m3", "fluid.reference_temperature_c",
                                      "fluid.activation_energy_j_mol", "print.resin"}


def test_the_latest_instruction_wins():
    # a later --set of one field wins over the resin; an earlier one gives way to it
    later = api.load("3layer", ["resin=elastic50a", "fluid.viscosity_pa_s=2"], mesh=False)
    assert later.fluid.viscosity_pa_s == 2.0 and later.lamella.modulus_pa == 1.6e6
    earlier = api.load("3layer", ["fluid.viscosity_pa_s=2", "resin=elastic50a"], mesh=False)
    assert earlier.fluid.viscosity_pa_s == 4.5


def test_a_resin_that_sets_nothing_is_refused(tmp_path):
    sets = ["resin=elastic50a", "lamella_material.modulus_pa=5.5e6", "lamella_material.density_kg_m3=1150",
            "lamella_material.poisson_ratio=0.45", "fluid.viscosity_pa_s=4.5", "fluid.density_kg_m3=1100",
            "fluid.reference_temperature_c=25", "fluid.activation_energy_j_mol=40000", "print.resin=FLFL8001"]
    with pytest.raises(SpecError, match="the resin sets nothing"):
        api.load("3layer", sets, mesh=False)
    res = cli_in(tmp_path, "response", "3layer", *[x for s in sets for x in ("--set", s)])
    assert res.exit_code == 2
    assert res.stderr.strip().splitlines() == [
        "Error: --set resin=elastic50a: resin: the resin sets nothing: every material field it would set is given "
        "by a later --set (--set resin=NAME after the material --set values, or without them)"]


def test_vary_resin_gives_distinct_rows(tmp_path):
    res = cli_in(tmp_path, "sweep", "3layer", "--vary", "resin=flexible80a,elastic50a", "--json")
    assert res.exit_code == 0, res.output
    rows = json.loads(res.stdout)["rows"]
    corners = [r["corner_hz"] for r in rows]
    assert corners[0] == pytest.approx(1631.2, rel=1e-3) and corners[1] == pytest.approx(688.6, rel=1e-3)


# ---- unit slips ----------------------------------------------------------------------------
@pytest.mark.parametrize("override, line", [
    ("lamella_material.modulus_pa=5.5", "warning: lamella_material.modulus_pa: 5.5 Pa \u2014 did you mean 5.5 MPa (5.5e6)?"),
    ("fluid.viscosity_pa_s=4500", "warning: fluid.viscosity_pa_s: 4500 Pa*s \u2014 did you mean 4500 mPa*s (4.5)?"),
    ("fluid.density_kg_m3=1.1", "warning: fluid.density_kg_m3: 1.1 kg/m^3 \u2014 did you mean 1.1 g/cm^3 (1100)?"),
    # too large for any prefix to explain: the range is named instead
    ("lamella_material.modulus_pa=2.75e12", "warning: lamella_material.modulus_pa: 2.75e+12 Pa \u2014 far from every "
                                            "plausible value (100 to 2.75e+10 Pa); check its unit"),
])
def test_unit_slip_warning_text(override, line):
    assert warning_lines(api.load("3layer", [override], mesh=False)) == [line]


def test_every_preset_and_library_value_is_plausible():
    for ref in ("1layer", "2layer", "3layer", "4layer", "5layer", "graded", "minimal", "biological"):
        assert implausible(api.load(ref, mesh=False)) == []
    from pcprint import resins

    for name in resins.names():
        assert implausible(api.load("3layer", [f"resin={name}"], mesh=False)) == []
    lo, hi = ranges()["lamella_material.modulus_pa"]
    assert (lo, hi) == (100.0, pytest.approx(2.75e10))  # a decade round 1 kPa (biological) .. 2.75 GPa (clear)


def test_response_shows_the_warning_and_check_fails_unless_intended(tmp_path):
    res = cli_in(tmp_path, "response", "3layer", "--set", "lamella_material.modulus_pa=5.5")
    assert res.exit_code == 0
    assert "warning: lamella_material.modulus_pa: 5.5 Pa \u2014 did you mean 5.5 MPa (5.5e6)?" in res.stderr
    res = cli_in(tmp_path, "check", "3layer", "--set", "lamella_material.modulus_pa=5.5")
    assert res.exit_code == 1
    assert "error material.plausible: lamella_material.modulus_pa: 5.5 Pa \u2014 did you mean 5.5 MPa (5.5e6)?" in res.output
    res = cli_in(tmp_path, "check", "3layer", "--set", "lamella_material.modulus_pa=5.5",
                 "--set", "intended=[lamella_material.modulus_pa]")
    assert res.exit_code == 0, res.output
    res = cli_in(tmp_path, "response", "3layer", "--set", "lamella_material.modulus_pa=5.5",
                 "--set", "intended=[lamella_material.modulus_pa]", "--json")
    assert "did you mean" not in res.stderr
    assert json.loads(res.stdout)[0]["implausible"][0]["intended"] is True


def test_build_lists_its_warnings(tmp_path):
    res = cli_in(tmp_path, "build", "3layer", "--set", "layers.gap_mm=1.2", "-o", "p.stl", "--report", "p.json")
    assert res.exit_code == 0, res.output
    assert "3 warning(s)" in res.stderr
    listed = [ln for ln in res.stderr.splitlines() if "warning gap.sealed_warn" in ln]
    assert len(listed) == 3 and "fluid gap of layer 1 is 1.2 mm" in listed[0]


def test_build_refuses_an_implausible_value(tmp_path):
    res = cli_in(tmp_path, "build", "3layer", "--set", "fluid.viscosity_pa_s=4500", "-o", "p.stl")
    assert res.exit_code == 1
    assert "did you mean 4500 mPa*s (4.5)?" in res.stderr
    assert not (tmp_path / "p.stl").exists()


def test_design_with_set_resin_writes_the_resins_values(tmp_path):
    # 300 Hz: at 400 Hz these 200 samples find designs inside the trust region on both sides
    # but none within 1 % (every gap's sealed ends checked; the reach inside is 67-483 Hz)
    res = cli_in(tmp_path, "design", "--geometry", "cad", "--corner-hz", "300", "--set", "resin=elastic50a", "--set",
                 "print.layer_height_mm=0.1", "-o", "e.yaml", "--samples", "200", "--json")
    assert res.exit_code == 0, res.output
    d = api.load(str(tmp_path / "e.yaml"), mesh=False)
    assert (d.lamella.modulus_pa, d.fluid.density_kg_m3, d.print.resin) == (1.6e6, 1000.0, "FLELCL01")
    assert abs(api.respond(d).corner_hz / 300 - 1) <= 0.01


@pytest.mark.parametrize("cmd", [["response", "3layer"], ["response", "3layer", "--json"]])
def test_the_unit_slip_warning_shows_under_quiet(tmp_path, cmd):
    # -q silences the summary, not the warnings: the one line a unit slip gets is never hidden
    res = cli_in(tmp_path, *cmd, "-q", "--set", "lamella_material.modulus_pa=5.5")
    assert res.exit_code == 0
    assert res.stderr.splitlines() == ["warning: lamella_material.modulus_pa: 5.5 Pa \u2014 did you mean 5.5 MPa (5.5e6)?"]



def test_design_names_a_unit_slip_at_its_field_before_searching(tmp_path):
    # every candidate would fail material.plausible: no --free range could help, so it is exit 2 at the field
    res = cli_in(tmp_path, "design", "--corner-hz", "1200", "-o", "d.yaml", "--set", "fluid.viscosity_pa_s=4500")
    assert res.exit_code == 2
    assert res.stderr.splitlines() == [
        "Error: --set fluid.viscosity_pa_s=4500: fluid.viscosity_pa_s: 4500 Pa*s \u2014 did you mean 4500 mPa*s (4.5)? "
        "(a plausible value, or its path under intended: if it is meant; docs/resins.md section 5)"]
    assert not (tmp_path / "d.yaml").exists()
    # marked as meant, the value is searched with (and the search's own verdict decides)
    spec = tmp_path / "v.yaml"
    from pcprint.spec.presets import find_preset

    spec.write_text(find_preset("3layer").read_text() + "intended: [fluid.viscosity_pa_s]\n")
    res = cli_in(tmp_path, "design", "--corner-hz", "1", "-o", "d.yaml", "--from", str(spec), "--samples", "30",
                 "--set", "fluid.viscosity_pa_s=4500", "--free", "length_mm=5..40", "--trust", "any")
    assert res.exit_code in (0, 1) and "did you mean" not in res.stderr, res.stderr
