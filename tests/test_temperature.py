"""The operating temperature: the fluid's viscosity follows an Arrhenius law from its value at
the reference temperature (docs/resins.md section 7), on the spec (``fluid.temperature_c``),
the commands (``--temperature``) and the sweep (``--vary temperature_c=...``)."""

from __future__ import annotations

import json
import math

import pytest

from conftest import cli_in
from pcprint import api, resins
from pcprint.calibrate import params
from pcprint.design import ACTIVATION_ENERGY_J_MOL, Fluid
from pcprint.errors import SpecError

R = 8.314462618


def mu_at(mu_ref, t_c, t_ref_c=22.0, ea=ACTIVATION_ENERGY_J_MOL):
    return mu_ref * math.exp(ea / R * (1.0 / (t_c + 273.15) - 1.0 / (t_ref_c + 273.15)))


def test_the_arrhenius_law_against_its_closed_form():
    f = Fluid(viscosity_pa_s=4.5, density_kg_m3=1100.0, temperature_c=33.0)
    assert f.operating_viscosity_pa_s == pytest.approx(mu_at(4.5, 33.0), rel=1e-12)
    assert f.operating_viscosity_pa_s == pytest.approx(2.114, rel=1e-3)
    # without a temperature, or at the reference, the value is exactly the one given
    assert Fluid(4.5, 1100.0).operating_viscosity_pa_s == 4.5
    assert Fluid(4.5, 1100.0, temperature_c=22.0).operating_viscosity_pa_s == 4.5
    # the generic activation energy: a printable acrylate loses ~80 % of its viscosity from 25 to 50 degC
    hot = Fluid(1.0, 1100.0, temperature_c=50.0, reference_temperature_c=25.0).operating_viscosity_pa_s
    assert hot == pytest.approx(0.2, rel=5e-3)
    # hotter is thinner, colder is thicker, and a higher Ea moves it further
    assert Fluid(1.0, 1.0, temperature_c=15.0).operating_viscosity_pa_s > 1.0
    assert (Fluid(1.0, 1.0, temperature_c=33.0, activation_energy_j_mol=80e3).operating_viscosity_pa_s
            < Fluid(1.0, 1.0, temperature_c=33.0).operating_viscosity_pa_s)


def test_the_corner_at_skin_temperature_is_the_corner_of_the_thinner_fluid():
    at22 = api.respond(api.load("3layer", mesh=False)).corner_hz
    d33 = api.load("3layer", ["fluid.temperature_c=33"], mesh=False)
    same = api.load("3layer", [f"fluid.viscosity_pa_s={mu_at(4.5, 33.0)!r}"], mesh=False)
    assert at22 == pytest.approx(1631.2, rel=1e-3)  # the default gap_mid
    assert api.respond(d33).corner_hz == pytest.approx(api.respond(same).corner_hz, rel=1e-9)
    assert api.respond(d33).corner_hz == pytest.approx(1895.1, rel=1e-3)


def test_response_temperature_option_reports_what_it_used(tmp_path):
    r = cli_in(tmp_path, "response", "3layer", "--temperature", "33", "--json")
    assert r.exit_code == 0, r.output
    (rep,) = json.loads(r.stdout)
    t = rep["temperature"]
    assert (t["temperature_c"], t["given"], t["reference_temperature_c"]) == (33.0, True, 22.0)
    assert t["viscosity_reference_pa_s"] == 4.5
    assert t["viscosity_pa_s"] == pytest.approx(mu_at(4.5, 33.0), rel=1e-12)
    assert (t["activation_energy_j_mol"], t["activation_energy_source"]) == (51600.0, "default")
    assert rep["response"]["corner_hz"] == pytest.approx(1895.1, rel=1e-3)  # the default gap_mid
    assert rep["overrides"] == ["fluid.temperature_c=33.0"]  # the same as --set, given last
    line = [ln for ln in r.stderr.splitlines() if ln.startswith("fluid at 33 degC")]
    assert line == ["fluid at 33 degC: viscosity 2.114 Pa s used (4.5 Pa s at 22 degC; Arrhenius, Ea 51.6 kJ/mol "
                    "from the generic acrylate value, confidence U; moduli not temperature-dependent)"]
    # without --temperature the report says the viscosity was taken as given, and no line
    r = cli_in(tmp_path, "response", "3layer", "--json")
    (rep,) = json.loads(r.stdout)
    assert rep["temperature"]["given"] is False and rep["temperature"]["viscosity_pa_s"] == 4.5
    assert "fluid at" not in r.stderr


def test_a_resin_entry_brings_its_activation_energy(tmp_path):
    d = api.load("3layer", ["resin=flexible80a", "fluid.temperature_c=33"], mesh=False)
    e = resins.get("flexible80a")
    assert d.fluid.activation_energy_j_mol == e.values["viscosity_activation_energy_j_mol"].value
    assert d.fluid.reference_temperature_c == e.values["viscosity_reference_temperature_c"].value
    rep = api.report(d, response=api.respond(d))
    assert rep["temperature"]["activation_energy_source"] == "resin flexible80a"
    # the spec's own value wins over the entry's
    d = api.load("3layer", ["resin=flexible80a", "fluid.activation_energy_j_mol=30000", "fluid.temperature_c=33"],
                 mesh=False)
    assert d.fluid.activation_energy_j_mol == 30000.0
    assert api.report(d)["temperature"]["activation_energy_source"] == "spec"


@pytest.mark.parametrize("args, line", [
    (("--temperature", "300"), "Error: pcprint response: Invalid value for '--temperature': 300.0 is not in the range "
                               "0.0<=x<=100.0. (see 'pcprint response --help')"),
    (("--temperature", "warm"), "Error: pcprint response: Invalid value for '--temperature': 'warm' is not a valid "
                                "float range. (see 'pcprint response --help')"),
    (("--set", "fluid.temperature_c=-5"), "Error: --set fluid.temperature_c=-5: fluid.temperature_c: -5 is not >= 0 "
                                          "(a number in degC, >= 0 and <= 100)"),
])
def test_a_bad_temperature_is_one_line_exit_2(tmp_path, args, line):
    r = cli_in(tmp_path, "response", "3layer", *args)
    assert r.exit_code == 2
    assert r.stderr.strip().splitlines() == [line]
    assert r.stdout == ""


def test_a_bad_temperature_in_a_spec_names_its_line(tmp_path):
    from spec_helpers import MINI, spec_error

    text = MINI.replace("fluid: {viscosity_pa_s: 4.5, density_kg_m3: 1100}",
                        "fluid: {viscosity_pa_s: 4.5, density_kg_m3: 1100, temperature_c: 150}")
    assert spec_error(text) == "t.yaml:10:66: fluid.temperature_c: 150 is not <= 100 (a number in degC, >= 0 and <= 100)"


def test_sweep_varies_the_temperature(tmp_path):
    r = cli_in(tmp_path, "sweep", "3layer", "--vary", "temperature_c=15,22,33,40", "--json")
    assert r.exit_code == 0, r.output
    rows = json.loads(r.stdout)["rows"]
    assert [row["value"] for row in rows] == [15, 22, 33, 40]
    corners = [row["corner_hz"] for row in rows]
    assert corners == sorted(corners)  # warmer, thinner, a higher corner
    assert corners[1] == pytest.approx(1631.2, rel=1e-3) and corners[2] == pytest.approx(1895.1, rel=1e-3)
    want = [api.respond(api.load("3layer", [f"fluid.viscosity_pa_s={mu_at(4.5, t)!r}"], mesh=False)).corner_hz
            for t in (15, 40)]
    assert [corners[0], corners[3]] == pytest.approx(want, rel=1e-9)


def test_the_temperature_law_enters_the_model_paths_only_with_a_temperature():
    d = api.load("3layer", mesh=False)
    assert not set(params.TEMPERATURE_FIELDS) & set(params.model_paths(d))
    d = api.load("3layer", ["fluid.temperature_c=33"], mesh=False)
    assert set(params.TEMPERATURE_FIELDS) <= set(params.model_paths(d))
    moved = params.substitute(d, {"fluid.temperature_c": 40.0})
    assert moved == api.load("3layer", ["fluid.temperature_c=40.0"], mesh=False)


@pytest.mark.parametrize("state, modulus", [(None, 4.5e8), ("green", 4.5e8), ("post-cured", 1.26e9)])
def test_a_spec_says_which_cure_state_its_modulus_means(state, modulus):
    sets = ["resin=durable", "print.layer_height_mm=0.1"] + ([f"lamella_material.state={state}"] if state else [])
    assert api.load("3layer", sets, mesh=False).lamella.modulus_pa == modulus


def test_a_state_the_entry_has_no_value_for_is_refused():
    with pytest.raises(SpecError) as exc:
        api.load("3layer", ["resin=clear", "lamella_material.state=green"], mesh=False)
    assert str(exc.value) == (
        "--set lamella_material.state=green: lamella_material.state: resin clear states no green modulus "
        "(a state the entry has (post-cured), or give lamella_material.modulus_pa yourself; resins with a green "
        "modulus: durable)")


@pytest.mark.slow
def test_design_and_build_at_skin_temperature(tmp_path):
    r = cli_in(tmp_path, "design", "--corner-hz", "1000", "--temperature", "33", "-o", "d33.yaml", "--json")
    assert r.exit_code == 0, r.output
    achieved = json.loads(r.stdout)["achieved"]
    written = api.load(str(tmp_path / "d33.yaml"), mesh=False)
    assert written.fluid.temperature_c == 33.0
    # on target as printed at 33 degC (the default geometry), its CAD the written spec's at 33 degC
    assert achieved["corner_hz"] == pytest.approx(1000.0, rel=0.011)
    cad = api.respond(written).corner_hz
    assert cad == pytest.approx(achieved["cad_corner_hz"], rel=1e-9)
    # the same part at room temperature is another corner: the temperature matters
    room = api.load(str(tmp_path / "d33.yaml"), ["fluid.temperature_c=22"], mesh=False)
    assert api.respond(room).corner_hz < 0.7 * cad
    r = cli_in(tmp_path, "build", "3layer", "--temperature", "33", "-o", "p.stl", "--report", "p.json")
    assert r.exit_code == 0, r.output
    rep = json.loads((tmp_path / "p.json").read_text(encoding="utf-8"))
    assert rep["temperature"]["temperature_c"] == 33.0
    assert rep["response"]["corner_hz"] == pytest.approx(1895.1, rel=1e-3)  # the default gap_mid


def test_resins_show_clear_gives_the_published_working_curve(tmp_path):
    r = cli_in(tmp_path, "resins", "show", "clear", "--json")
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    dp, ec = d["values"]["penetration_depth_mm"], d["values"]["critical_exposure_mj_cm2"]
    assert (dp["value"], dp["confidence"], dp["source"][0]) == (0.192, "S", "BENNETT2017")
    assert (ec["value"], ec["confidence"], ec["source"][0]) == (12.6, "S", "BENNETT2017")
    assert "PMC5828039" in d["sources"]["BENNETT2017"]["where"]
    assert "resin version is not stated" in d["sources"]["BENNETT2017"]["title"]
    # the dose the Form 1+ settings imply, as the note states it: 62 mW / (1550 mm/s x 0.09 mm)
    dose = 62e-3 / (1550e-3 * 0.09e-3) / 10.0  # W/m^2 s = J/m^2 -> mJ/cm^2 is / 10
    assert dose == pytest.approx(44.4, abs=0.05)
    assert dp["value"] * math.log(dose / ec["value"]) == pytest.approx(0.24, abs=0.005)
    assert "44.4 mJ/cm^2" in ec["note"] and "0.24 mm" in ec["note"]


def test_a_temperature_law_that_leaves_every_viscosity_is_refused_at_its_line(tmp_path):
    r = cli_in(tmp_path, "response", "3layer", "--set", "fluid.activation_energy_j_mol=1e6",
               "--set", "fluid.reference_temperature_c=100", "--temperature", "0")
    assert r.exit_code == 2
    assert r.stderr.strip().splitlines() == [
        "Error: --set fluid.temperature_c=0.0: fluid.temperature_c: the viscosity at 0 degC would be 7.94e+51 Pa*s "
        "(Arrhenius from 4.5 Pa*s at 100 degC, Ea 1e+06 J/mol) (a temperature and activation energy that keep it "
        "within 1e-12 to 1e+15 Pa*s)"]
