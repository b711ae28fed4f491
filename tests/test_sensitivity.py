"""pcprint sensitivity: elasticities against independent finite differences, exact
properties of the model, the field list, and the CLI."""

from __future__ import annotations

import json
import math

import pytest

from conftest import cli_in
from pcprint import api
from pcprint.calibrate import params
from pcprint.spec.fields import Integer, Number, Range, iter_fields


@pytest.fixture(scope="module")
def sens():
    return api.sensitivity(api.load("3layer", mesh=False))


def test_every_numeric_field_is_classified():
    """A new number in the field table must be declared read by the model or not."""
    numeric = {p for p, f in iter_fields() if isinstance(f.type, (Number, Integer, Range))}
    assert numeric - set(params.MODEL_FIELDS) - set(params.NOT_MODEL_FIELDS) == set()


@pytest.mark.parametrize("path", ["fluid.viscosity_pa_s", "lamella_material.modulus_pa", "layers.gap_mm",
                                  "core.bore_diameter_mm", "ties.diameter_mm"])
def test_elasticity_matches_independent_finite_differences(sens, path):
    """Designs loaded through the spec loader (--set), a 1 % step, respond(): the same slope."""
    row = next(r for r in sens.rows if r["path"] == path)
    v = row["value"]
    up = api.respond(api.load("3layer", [f"{path}={v * 1.01!r}"], mesh=False))
    dn = api.respond(api.load("3layer", [f"{path}={v / 1.01!r}"], mesh=False))
    h = 2.0 * math.log(1.01)
    assert row["corner_elasticity"] == pytest.approx(math.log(up.corner_hz / dn.corner_hz) / h, abs=2e-3)
    assert row["static_elasticity"] == pytest.approx(math.log(up.static_magnitude / dn.static_magnitude) / h,
                                                     abs=2e-3)


def test_without_masses_only_the_ratio_of_modulus_and_viscosity_counts():
    """No masses: T depends on E/mu only, so the two elasticities are exactly opposite; the
    static level does not depend on mu at all."""
    s = api.sensitivity(api.load("3layer", ["model.lamella_mass=none", "model.core.mass_kg=0"], mesh=False))
    e = {r["path"]: r for r in s.rows}
    assert e["lamella_material.modulus_pa"]["corner_elasticity"] == pytest.approx(
        -e["fluid.viscosity_pa_s"]["corner_elasticity"], abs=1e-6)
    assert e["fluid.viscosity_pa_s"]["static_elasticity"] == 0.0


def test_sorted_by_size_and_zero_fields_skipped(sens):
    mags = [abs(r["corner_elasticity"]) for r in sens.rows]
    assert mags == sorted(mags, reverse=True)
    assert {"path": "ties.stagger_deg", "reason": "0: no logarithmic step"} in sens.skipped
    assert {r["path"] for r in sens.rows} | {s["path"] for s in sens.skipped} == set(
        params.sensitivity_paths(api.load("3layer", mesh=False)))


def test_cli_json(tmp_path):
    res = cli_in(tmp_path, "sensitivity", "3layer", "--json")
    assert res.exit_code == 0, res.stderr
    out = json.loads(res.stdout)["sensitivity"]
    assert out["elasticities"][0]["path"] == "core.bore_diameter_mm"
    assert "d ln f_c/d ln p" in res.stderr


def test_cli_global_without_salib_or_with_it(tmp_path):
    try:
        import SALib  # noqa: F401
    except ImportError:
        res = cli_in(tmp_path, "sensitivity", "3layer", "--global", "fluid.viscosity_pa_s=3..6")
        assert res.exit_code == 2
        assert res.stderr.splitlines() == [
            'Error: --global: SALib is not installed, needed for Sobol indices (pip install "pcprint[sensitivity]")']
        return
    res = cli_in(tmp_path, "sensitivity", "3layer", "--json", "--samples", "32", "--global",
                 "fluid.viscosity_pa_s=3..6", "--global", "lamella_material.density_kg_m3=1100..1200")
    assert res.exit_code == 0, res.stderr
    idx = {r["path"]: r for r in json.loads(res.stdout)["sensitivity"]["global"]["indices"]}
    # the viscosity's range spans ln 2 at elasticity -0.56, the density's ln 1.09 at -0.22
    assert idx["fluid.viscosity_pa_s"]["ST"] > 0.9 > idx["lamella_material.density_kg_m3"]["ST"]


def test_cli_json_has_the_tool_versions_and_the_documented_elasticities(tmp_path):
    """`tool` at the top level (as build's report); the numbers README and
    docs/calibration.md quote: the corner goes about as E^0.66 mu^-0.31 for the 3-layer
    preset under the default gap_mid (E^0.78 mu^-0.56 under lamella_mid), exactly E/mu for
    the biological one (no masses)."""
    from pcprint.versions import versions

    for preset, e_mod, e_visc in (("3layer", 0.66, -0.31), ("biological", 1.00, -1.00)):
        out = json.loads(cli_in(tmp_path, "sensitivity", preset, "--json").stdout)
        assert out["tool"] == versions()
        e = {r["path"]: r["corner_elasticity"] for r in out["sensitivity"]["elasticities"]}
        assert round(e["lamella_material.modulus_pa"], 2) == e_mod
        assert round(e["fluid.viscosity_pa_s"], 2) == e_visc


def test_a_shorthand_spec_lists_the_shorthand_fields():
    """3layer gives its layers as {count: 3, gap_mm: 2, wall_mm: 1}: the table names
    layers.gap_mm and layers.wall_mm (what its user can change), each the sum of the
    per-layer elasticities; a profile (graded) names its ends; an explicit list keeps
    layers.N.*. Each shorthand substitution equals the loader's --set of it."""
    from pcprint import api
    from pcprint.calibrate import params
    from pcprint.calibrate.sensitivity import elasticities

    d = api.load("3layer", mesh=False)
    rows = {r["path"]: r for r in elasticities(d).rows}
    assert {p for p in rows if p.startswith("layers")} == {"layers.gap_mm", "layers.wall_mm"}
    per_layer = elasticities(d, paths=[f"layers.{i}.gap_mm" for i in range(3)]).rows
    assert rows["layers.gap_mm"]["corner_elasticity"] == pytest.approx(
        sum(r["corner_elasticity"] for r in per_layer), abs=2e-3)
    g = api.load("graded", mesh=False)
    assert {p for p in (r["path"] for r in elasticities(g).rows) if p.startswith("layers")} == {
        "layers.gap_mm.from", "layers.gap_mm.to", "layers.wall_mm"}
    assert params.substitute(g, {"layers.gap_mm.to": 3.3}).layers == api.load(
        "graded", ["layers.gap_mm.to=3.3"], mesh=False).layers
    assert params.substitute(d, {"layers.wall_mm": 1.2}).layers == api.load(
        "3layer", ["layers.wall_mm=1.2"], mesh=False).layers
    m = api.load("minimal", mesh=False)  # an explicit list
    assert [p for p in (r["path"] for r in elasticities(m).rows) if p.startswith("layers")] == [
        "layers.0.gap_mm", "layers.0.wall_mm"]
