"""The lumped model's trust region (pcprint.physics.trust, docs/model-notes.md) and the
corner's 95 % interval under the resin's and the printer's uncertainty."""

from __future__ import annotations

import json

import pytest

from conftest import cli_in, paper_spec
from pcprint import api
from pcprint.calibrate.uncertainty import corner_interval, corner_interval_hz, robust_spreads
from pcprint.inverse import reach, rule_text
from pcprint.physics import trust

# the short single-layer part a bare corner search returned for 600 Hz, under the paper's
# radius convention (lamella_mid), where its numbers below were measured (at the default
# gap_mid its film's sealed-ends factor, read at the gap's mid radius, 1.586, passes 1.62)
SHORT = ["layers={count: 1, gap_mm: 1.5, wall_mm: 0.4}", "core.radius_mm=2.12", "length_mm=5.1",
         "ties.diameter_mm=0.39", "model.radius=lamella_mid"]


def _d(ref="3layer", *sets):
    return api.load(ref, list(sets), mesh=False)


def test_the_papers_one_and_two_layer_designs_and_the_biological_one_are_inside():
    """(The 3- to 5-layer presets are outside on whole_part_corner: their whole part has no
    oval -3 dB point; tests/test_trust_whole_part.py.)"""
    for ref in ("1layer", "2layer", "biological"):
        got = trust.assess(_d(ref))
        assert got["verdict"] == "inside", (ref, got["failed"])


def test_a_short_single_layer_part_is_outside_with_each_number():
    got = trust.assess(_d("3layer", *SHORT))
    assert got["verdict"] == "outside"
    assert got["failed"] == ["thin_film", "long_cylinder", "sealed_ends"]
    c = got["checks"]
    # H / R_gap = 1.5 / (2.12 + 0.75)
    assert c["thin_film"]["numbers"][0]["value"] == pytest.approx(1.5 / 2.87, rel=1e-12)
    # T / R_lamella = 0.4 / (2.12 + 1.5 + 0.2)
    assert c["membrane"]["numbers"][0]["value"] == pytest.approx(0.4 / 3.82, rel=1e-12)
    # cavity span 3.1 mm against the gap's mid radius and against the gap
    assert [n["value"] for n in c["long_cylinder"]["numbers"]] == pytest.approx([3.1 / 2.87, 3.1 / 1.5], rel=1e-12)
    assert c["sealed_ends"]["numbers"][0]["value"] == pytest.approx(2.121, abs=2e-3)
    # the effect of each alternative on the corner, measured
    assert c["sealed_ends"]["corner_shift"] == pytest.approx(-0.507, abs=2e-3)
    assert c["long_cylinder"]["corner_shift"] == pytest.approx(2.59, abs=0.01)
    assert c["fe_elasticity"]["passed"] is None  # not evaluated without fe=True


def test_minimal_is_outside_on_length():
    """Its one gap's B sealed / open, 1.50 at the default gap_mid (1.89 under lamella_mid),
    is within the limit every gap is held to (1.62 at the gap's mid radius, 1.932 at the
    lamella's)."""
    got = trust.assess(_d("minimal"))
    assert got["failed"] == ["long_cylinder"]
    assert got["checks"]["sealed_ends"]["numbers"][0]["value"] == pytest.approx(1.504, abs=1e-3)
    paper = trust.assess(_d("minimal", "model.radius=lamella_mid"))
    assert paper["failed"] == ["long_cylinder"]
    assert paper["checks"]["sealed_ends"]["numbers"][0]["value"] == pytest.approx(1.890, abs=1e-3)


def test_the_sealed_ends_number_is_the_models_own_b_ratio():
    from pcprint.physics.elements import network_elements

    d = _d("minimal", "model.squeeze_film=sealed-ends")
    b = network_elements(d).layers()[0]["B_sealed_over_open"]
    assert trust.ratios(_d("minimal"))["sealed_ends"] == pytest.approx(b, rel=1e-12)


def test_violations_are_the_cheap_failures():
    assert trust.violations(_d("1layer")) == []
    assert trust.violations(_d("3layer")) == ["whole_part_corner", "whole_part_layers"]
    assert trust.violations(_d("3layer", *SHORT)) == ["thin_film", "long_cylinder_radius", "long_cylinder_gap",
                                                      "sealed_ends"]


def test_fe_check_when_the_extra_is_installed():
    pytest.importorskip("skfem")
    import pcprint.continuum  # noqa: F401  hands the finite-element solver down to the model

    got = trust.assess(_d("3layer", *SHORT), fe=True)
    fe = got["checks"]["fe_elasticity"]
    assert fe["passed"] is False and fe["numbers"][0]["value"] > 2.0
    assert "fe_elasticity" in got["failed"]
    assert trust.assess(_d("3layer"), fe=True)["checks"]["fe_elasticity"]["passed"] is True


def test_response_states_the_verdict_in_summary_and_json(tmp_path):
    res = cli_in(tmp_path, "response", "3layer", *[x for s in SHORT for x in ("--set", s)], "--json")
    assert res.exit_code == 0, res.output
    assert "model trust region: OUTSIDE (thin_film, long_cylinder, sealed_ends)" in res.stderr
    rep = json.loads(res.stdout)[0]
    assert rep["trust"]["verdict"] == "outside"
    ci = rep["response"]["corner_interval"]
    lo, hi = ci["corner_hz_ci95"]
    assert lo < rep["response"]["corner_hz"] < hi
    res = cli_in(tmp_path, "response", "1layer")
    assert "model trust region: inside" in res.stderr


# ---- the corner interval -------------------------------------------------------------------
def test_the_interval_spreads_come_from_the_library_and_the_profile():
    spreads, about = robust_spreads(_d("3layer"))
    by = {s.path: s for s in spreads}
    # flexible80a: modulus and viscosity are inferences (I: 20 %)
    assert by["lamella_material.modulus_pa"].percent == 20.0
    assert by["fluid.viscosity_pa_s"].percent == 20.0
    # a 2 mm gap: 0.5 % is 0.01 mm, below the 0.05 mm floor: sd = 0.05 / 1.96 / 2
    assert by["layers.0.gap_mm"].percent == pytest.approx(100 * 0.05 / 1.96 / 2.0, rel=1e-12)
    # a 20 mm length: 0.5 % = 0.1 mm, above the floor
    assert by["length_mm"].percent == pytest.approx(100 * 0.1 / 1.96 / 20.0, rel=1e-12)
    assert about["resin"] == "flexible80a" and about["printable"]
    # a value that is not the library's is unknown (U: 50 %)
    spreads, _ = robust_spreads(_d("3layer", "fluid.viscosity_pa_s=3"))
    assert {s.path: s for s in spreads}["fluid.viscosity_pa_s"].percent == 50.0


def test_the_short_part_is_far_less_robust_to_the_printer():
    inside = corner_interval(_d("3layer"))
    short = corner_interval(_d("3layer", *SHORT))
    assert inside["parts"]["printer"]["spread_pct"] < 10.0
    assert short["parts"]["printer"]["spread_pct"] > 5 * inside["parts"]["printer"]["spread_pct"]
    lo, hi = corner_interval_hz(_d("3layer"))
    assert lo < api.respond(_d("3layer")).corner_hz < hi


def test_a_design_the_printer_cannot_make_has_no_printer_part():
    ci = corner_interval(_d("biological"))
    assert ci["sources"]["printable"] is False and ci["parts"]["printer"]["spread_pct"] is None


# ---- design --trust ------------------------------------------------------------------------
@pytest.mark.slow  # (one of the longest tests of the default run; CI runs it)
def test_design_searches_inside_by_default_and_any_leaves_it(tmp_path):
    # 700 Hz: the least-diameter design of any kind is outside the region (at 600 Hz with
    # 200 samples it happens to be inside, and at 900 Hz too once the stop band is held
    # across the printer's spread: --trust any would show nothing; 1200 Hz is beyond the
    # reach inside since every gap's sealed ends are checked)
    # under lamella_mid, where these were found (under the default gap_mid the least-diameter
    # design at 700 Hz is inside the region too)
    paper = paper_spec(tmp_path, "3layer")
    res = cli_in(tmp_path, "design", "--corner-hz", "700", "-o", "a.yaml", "--json", "--trust", "any",
                 "--samples", "200", "--from", str(paper))
    assert res.exit_code == 0, res.output
    out = first = json.loads(res.stdout)
    assert out["trust_mode"] == "any" and out["trust"]["verdict"] == "outside"
    assert "model trust region: OUTSIDE" in res.stderr
    res = cli_in(tmp_path, "design", "--corner-hz", "700", "-o", "i.yaml", "--json", "--samples", "200",
                 "--from", str(paper))
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["trust_mode"] == "inside" and out["trust"]["verdict"] == "inside", out["trust"]["failed"]
    assert trust.violations(api.load(str(tmp_path / "i.yaml"), mesh=False)) == []
    lo, hi = out["corner_interval"]["corner_hz_ci95"]
    assert lo < out["achieved"]["corner_hz"] < hi
    # leaving the region should buy a smaller part (the objective); the search is a pattern
    # search from sampled starts whose stop bands are tightened by what the printer's spread
    # takes at its best start, so the wider space's run can end above the narrower one's: here
    # 22.58 mm (a 4-layer part, outside) against 21.68 mm (a 2-layer part, inside) since the held
    # ends are refined; a start inside the region added to the wider search does not recover it
    # (22.62 mm). The bound is the measured gap, not a claim that leaving never costs.
    assert json.loads(res.stdout)["objective"]["value"] >= first["objective"]["value"] * 0.95


def test_a_target_beyond_the_trust_region_names_the_way_out(tmp_path):
    # under lamella_mid (under the default gap_mid the 1-layer family's top end, 1244 Hz, is
    # bound by the stop band), the constraints on the nominal printed part (--margin-pct 0:
    # held across the printer's spread the top end is bound by the stop band there too)
    paper = paper_spec(tmp_path, "1layer")
    res = cli_in(tmp_path, "design", "--corner-hz", "1500", "-o", "x.yaml", "--from", str(paper), "--samples", "100",
                 "--free", "length_mm=5..40", "--free", "ties.diameter_mm=0.2..1.5", "--margin-pct", "0")
    assert res.exit_code == 1
    text = " ".join(res.stderr.split())
    assert "bound by the model's trust region (trust:long_cylinder, span/R)" in text, text
    assert "to widen it: --trust any (designs outside the lumped model's trust region)" in text, text


def test_an_fe_design_draws_with_the_closed_forms_scaled_to_its_fe_corner():
    pytest.importorskip("skfem")
    fe = _d("3layer", "model.elasticity=fe")
    lumped = _d("3layer")
    got = corner_interval(fe, samples=50)
    ref = corner_interval(lumped, samples=50)
    scale = got["sources"]["fe_scale"]
    assert scale == pytest.approx(api.respond(fe).corner_hz / api.respond(lumped).corner_hz, rel=1e-9)
    assert got["corner_hz_ci95"] == pytest.approx([x * scale for x in ref["corner_hz_ci95"]], rel=1e-12)


def test_inside_a_winner_the_fe_check_finds_outside_gives_way_to_the_next(tmp_path, monkeypatch):
    """The search filters on the cheap checks; the finite-element one runs on the winner
    only. Under --trust inside a winner it finds outside is set aside (listed) and the next
    candidate is made; under --trust any it wins, with its verdict."""
    real = trust.assess
    calls = []

    def fe_says_outside_first(design, **kw):
        got = real(design, **kw)
        if not kw.get("fe"):  # the report's own verdict (make), not the design's
            return got
        calls.append(design)
        if len(calls) == 1:
            got = dict(got, verdict="outside", failed=["fe_elasticity"])
        return got

    monkeypatch.setattr(trust, "assess", fe_says_outside_first)
    # the CAD search at the rules' edge: what this test was written for; two layers, since a
    # 3-layer part this long has no core radius inside both long_cylinder and whole_part_corner
    # (the 2-layer family reaches 1097-1179 Hz inside on its core radius alone)
    # (under lamella_mid; the default gap_mid's reach is 1436-1576 Hz)
    paper = paper_spec(tmp_path, "2layer")
    kw = dict(corner_hz=1150, stopband=["none"], free=["core.radius_mm=1.6..8"], samples=50, top=2, geometry="cad",
              margin_pct=0, from_spec=str(paper))
    res = api.design(output=str(tmp_path / "a.yaml"), **kw)
    out = res.to_dict()
    assert len(calls) == 2 and out["trust"]["verdict"] == "inside"
    assert [r["rules"] for r in out["rejected_by_trust"]] == [["trust:fe_elasticity"]]
    first = out["rejected_by_trust"][0]["values"]
    assert first != out["values"]
    calls.clear()
    res = api.design(output=str(tmp_path / "b.yaml"), trust="any", **kw)
    out = res.to_dict()
    assert len(calls) == 1 and out["trust"]["verdict"] == "outside" and out["rejected_by_trust"] == []
    assert out["values"] == first


def test_a_check_that_cannot_be_judged_says_why_on_the_summary_line(monkeypatch):
    # without the finite-element extra the fe check has no number: the line gives the reason
    # the JSON's note holds, not a bare "?"
    real = trust.importlib.util.find_spec
    monkeypatch.setattr(trust.importlib.util, "find_spec", lambda name, *a: None if name == "skfem" else real(name, *a))
    out = trust.assess(_d("2layer"), fe=True, effects=False)
    assert out["checks"]["fe_elasticity"]["passed"] is None
    line = trust.summary_line(out)
    assert ('fe_elasticity - <= 1.25 not judged: needs the finite-element extra (pip install "pcprint[fe]")'
            in line), line
    assert " ?" not in line


def test_a_reach_end_names_its_trust_checks_as_the_trust_line_does():
    # the search's finer ids (the JSON's) are named in text by the trust line's checks
    assert rule_text("trust:whole_part_layers") == "trust:whole_part_corner (layer count)"
    assert rule_text("trust:long_cylinder_gap", inner=True) == "trust:long_cylinder, span/gap"
    assert rule_text("trust:thin_film") == "trust:thin_film"
    assert rule_text("geometry:ties.diameter_mm") == "ties.diameter_mm (a part that cannot be built)"
    assert rule_text("ties.wire_min") == "ties.wire_min"
    end = reach.ReachEnd(row=(0,), corner_hz=1000.0, values={"length_mm": 20.0}, estimate=False, curve={},
                         bound_by=["wall.lamella_min", "trust:whole_part_layers", "trust:long_cylinder_radius"],
                         target_hz=1000.0)
    assert reach._end_lines("highest", end, "1")[1] == (
        "  bound by wall.lamella_min and the model's trust region (trust:whole_part_corner, layer count; "
        "trust:long_cylinder, span/R)")
