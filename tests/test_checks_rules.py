"""Design rules on the spec: for every spec rule, a design that breaks it (and only it)
and one at its limit that passes. Designs are built in Python (``make_design``), so
these tests need neither the spec loader nor the geometry.

``SPEC_FIXTURES[rule_id] = (break, pass)``; each is a function returning
``(design, profile_overrides, also)``: ``also`` is the set of *other* non-info rules
expected to fire (empty for every break fixture: it must break only its rule).
"""

from __future__ import annotations

import math
import re
from dataclasses import replace

import pytest

from conftest import make_design
from pcprint.checks import RULES, REL_TOL, above, below, run_checks
from pcprint.design import TieLayout
from pcprint.errors import SpecError
from pcprint.printers import load_profile

FORM2 = load_profile("form2")
TIES = TieLayout(per_ring=8, rings=3, diameter_mm=0.8)


def d(n=3, *, print_=None, **kw):
    design = make_design(n, **kw)
    if print_:
        design = replace(design, print=replace(design.print, **print_))
    return design


def lib(design, name):
    """``design`` as loaded from a spec with ``resin: name``."""
    return replace(design, spec={**design.spec, "resin": name})


def stiffer(design):
    return replace(design, lamella=replace(design.lamella, modulus_pa=6e6))


def walls(w):
    return [1.0, w, 1.0]


def gaps(g):
    return [2.0, g, 2.0]


def fx(design, overrides=None, also=()):
    return lambda: (design, overrides or {}, set(also))


LOW_SEALED = {"sealed_gap_min": 0.3, "sealed_gap_warn_below": 0.3}
LOW_WALL = {"wall_supported_min": 0.1}

SPEC_FIXTURES = {
    "wall.lamella_min": (fx(d(wall_mm=walls(0.39999))), fx(d(wall_mm=walls(0.4)))),
    # 0.35 is on the 0.05 mm layer grid, so only the wall rule speaks
    "wall.end_cap_min": (fx(d(end_cap_mm=0.35)), fx(d(end_cap_mm=0.4))),
    "wall.core_min": (fx(d(bore_diameter_mm=7.3)), fx(d(bore_diameter_mm=7.2))),
    "gap.sealed_min": (fx(d(gap_mm=gaps(0.99))), fx(d(gap_mm=gaps(1.0)), also={"gap.sealed_warn"})),
    "gap.sealed_warn": (fx(d(gap_mm=gaps(1.49999))), fx(d(gap_mm=gaps(1.5)))),
    "gap.clearance_min": (fx(d(gap_mm=gaps(0.49)), LOW_SEALED), fx(d(gap_mm=gaps(0.5)), LOW_SEALED)),
    "bore.hole_min": (fx(d(bore_diameter_mm=0.79)), fx(d(bore_diameter_mm=0.8))),
    "ties.wire_min": (
        fx(d(ties=TieLayout(per_ring=8, rings=3, diameter_mm=0.29))),
        fx(d(ties=TieLayout(per_ring=8, rings=3, diameter_mm=0.3))),
    ),
    "ties.load_direction": (
        fx(d(ties=TieLayout(per_ring=4, rings=3, diameter_mm=0.8))),
        fx(d(ties=TieLayout(per_ring=3, rings=3, diameter_mm=0.8))),
    ),
    "ties.missing": (fx(d(ties=None)), fx(d(ties=TieLayout(per_ring=3, rings=1, diameter_mm=0.8)))),
    # length + 10 mm margin against the 175 mm Z size; 165.05 is on the layer grid
    "build.volume": (fx(d(length_mm=165.05)), fx(d(length_mm=165.0))),
    "print.resin_known": (fx(d(print_={"resin": "FLXX0000"})), fx(d(print_={"resin": "FLFL8001"}))),
    "print.layer_height": (
        fx(d(print_={"resin": "FLELCL01", "layer_height_mm": 0.05})),
        fx(d(print_={"resin": "FLELCL01", "layer_height_mm": 0.1})),
    ),
    "print.layer_grid": (fx(d(length_mm=20.02)), fx(d(length_mm=20.05))),
    "inplane.spot_min": (
        fx(d(wall_mm=walls(0.139)), LOW_WALL),
        fx(d(wall_mm=walls(0.14)), LOW_WALL, also={"inplane.spot_warn"}),
    ),
    "inplane.spot_warn": (fx(d(wall_mm=walls(0.27999)), LOW_WALL), fx(d(wall_mm=walls(0.28)), LOW_WALL)),
    "print.orientation": (fx(d(print_={"orientation": "axis-horizontal"})), fx(d(print_={"orientation": "axis-vertical"}))),
    # one layer, thick ties so the wire rule (1.03 mm at a 21 mm span) stays quiet
    "cavity.ceiling_bridge": (
        fx(d(1, gap_mm=21.001, ties=TieLayout(per_ring=8, rings=3, diameter_mm=1.2))),
        fx(d(1, gap_mm=21.0, ties=TieLayout(per_ring=8, rings=3, diameter_mm=1.2)), also={"cavity.ceiling_overhang"}),
    ),
    "cavity.ceiling_overhang": (fx(d(gap_mm=gaps(2.00001))), fx(d(gap_mm=gaps(2.0)))),
    # info rule: it fires for every design with sealed gaps; quiet without any
    "cavity.cups": (fx(d(3)), fx(d(0))),
    # the spec names a library resin (make_design's materials are flexible80a's values)
    "print.resin_library": (
        fx(lib(d(print_={"resin": "FLGPCL04"}), "flexible80a")),
        fx(lib(d(print_={"resin": "FLFL8001"}), "flexible80a")),
    ),
    # clear's viscosity is a placeholder (U): a warning when the library fills it in, none when the
    # spec gives its own
    "resin.placeholder_values": (
        fx(replace(lib(d(print_={"resin": "FLGPCL04"}), "clear"), resin_fields=("fluid.viscosity_pa_s",))),
        fx(replace(lib(d(print_={"resin": "FLGPCL04"}), "clear"), resin_fields=("lamella_material.modulus_pa",))),
    ),
    # a modulus typed in MPa (5.5 for 5.5e6) against the decade below the biological 1 kPa
    "material.plausible": (
        fx(replace(d(), lamella=replace(d().lamella, modulus_pa=99.999))),
        fx(replace(d(), lamella=replace(d().lamella, modulus_pa=100.0))),
    ),
    # info rule: no layers, so cavity.cups stays quiet
    "resin.explicit_values": (
        fx(lib(stiffer(d(0, print_={"resin": "FLFL8001"})), "flexible80a")),
        fx(lib(d(0, print_={"resin": "FLFL8001"}), "flexible80a")),
    ),
}


def run(fixture):
    design, overrides, also = fixture()
    profile = FORM2.with_limits(**overrides) if overrides else FORM2
    return run_checks(design, printer=profile), also


def test_base_design_is_clean():
    r = run_checks(make_design(3))
    assert r.fired() == set()
    assert r.passed and r.exit_code == 0
    assert [f.rule_id for f in r.findings] == ["cavity.cups"]


@pytest.mark.parametrize("rule_id", sorted(SPEC_FIXTURES))
def test_break_fixture_breaks_only_its_rule(rule_id):
    result, also = run(SPEC_FIXTURES[rule_id][0])
    assert also == set()
    info = RULES[rule_id].severity == "info"
    assert result.fired(include_info=info) - ({"cavity.cups"} if not info else set()) == {rule_id}
    for f in result.findings:
        if f.rule_id == rule_id:
            assert f.severity == RULES[rule_id].severity
            assert f.message
    assert result.exit_code == (1 if RULES[rule_id].severity == "error" else 0)


@pytest.mark.parametrize("rule_id", sorted(SPEC_FIXTURES))
def test_pass_fixture_at_limit_passes(rule_id):
    result, also = run(SPEC_FIXTURES[rule_id][1])
    info = RULES[rule_id].severity == "info"
    assert rule_id not in result.fired(include_info=True)
    assert result.fired() - ({rule_id} if info else set()) == also


# ---- the limit comparison ------------------------------------------------------------


def test_exactly_at_limit_passes_just_below_fails():
    assert not below(0.4, 0.4)
    assert not below(4.0 - 3.6, 0.4)  # 0.39999999999999991: a rounding artefact, not thinner
    assert below(0.39999, 0.4)
    assert not above(21.0, 21.0)
    assert above(21.00001, 21.0)
    assert REL_TOL < 1e-6


# ---- findings carry numbers, units and places ----------------------------------------


def test_finding_fields_for_a_thin_lamella():
    design = make_design(3, wall_mm=[1.0, 1.0, 0.3])
    design = replace(design, source="x.yaml", locations={"layers.2.wall_mm": (12, 7), "layers": (10, 1)})
    r = run_checks(design)
    (f,) = r.errors
    assert (f.rule_id, f.path, f.file, f.line, f.col) == ("wall.lamella_min", "layers.2.wall_mm", "x.yaml", 12, 7)
    assert (f.measured, f.limit, f.unit) == (0.3, 0.4, "mm")
    assert f.message == "lamella of layer 3 is 0.3 mm thick, thinner than the minimum supported wall 0.4 mm"
    d = r.to_dict()
    assert d["counts"] == {"error": 1, "warning": 0, "info": 1}
    assert d["passed"] is False and d["printer"] == "form2" and d["mesh_checked"] is False
    assert d["findings"][0]["where"] == {"path": "layers.2.wall_mm", "file": "x.yaml", "line": 12, "col": 7}


def test_location_falls_back_to_enclosing_path():
    # a shorthand `layers: {count: 3, ...}` has no per-layer lines: the finding points at `layers`
    design = replace(make_design(3, wall_mm=0.3), source="s.yaml", locations={"layers": (8, 1)})
    r = run_checks(design)
    assert [(f.path, f.line) for f in r.errors] == [(f"layers.{i}.wall_mm", 8) for i in range(3)]


def test_every_thin_layer_is_reported_once_in_order():
    r = run_checks(make_design(4, wall_mm=[0.3, 1.0, 0.2, 1.0]))
    assert [f.path for f in r.findings if f.rule_id == "wall.lamella_min"] == ["layers.0.wall_mm", "layers.2.wall_mm"]


# ---- individual rules: exact values ---------------------------------------------------


def test_cups_areas_are_the_annuli():
    r = run_checks(make_design(3))
    (f,) = r.infos
    assert f.data["cups"] == 3
    # gaps 4-6, 7-9, 10-12 mm: pi (ro^2 - ri^2)
    expect = [math.pi * (36 - 16), math.pi * (81 - 49), math.pi * (144 - 100)]
    assert f.data["areas_mm2"] == pytest.approx(expect, rel=1e-12)
    assert f.data["total_mm2"] == pytest.approx(sum(expect), rel=1e-12)
    assert f.measured == pytest.approx(sum(expect), rel=1e-12)
    assert "PreForm will report 3 cup(s)" in f.message


def test_wire_rule_interpolates_between_points():
    curve = FORM2.limit("wire_vertical_min_diameter")
    assert curve.interpolate(2.0) == 0.3  # clamped below the first point
    assert curve.interpolate(7.0) == 0.3
    assert curve.interpolate(18.5) == pytest.approx(0.9, rel=1e-12)  # half way
    assert curve.interpolate(30.0) == 1.5
    assert curve.interpolate(40.0) == 1.5  # clamped above the last point
    # a 0.8 mm tie across an 18.5 mm gap fails (needs 0.9 mm); 0.9 mm passes
    bad = run_checks(make_design(1, gap_mm=18.5, ties=TieLayout(8, 3, 0.8)))
    (f,) = [f for f in bad.findings if f.rule_id == "ties.wire_min"]
    assert (f.measured, f.limit, f.path) == (0.8, pytest.approx(0.9), "ties.diameter_mm")
    ok = run_checks(make_design(1, gap_mm=18.5, ties=TieLayout(8, 3, 0.9)))
    assert "ties.wire_min" not in ok.fired()


@pytest.mark.parametrize("n,fires", [(1, True), (2, True), (3, False), (4, True), (5, False), (6, False), (8, False)])
def test_load_direction_warning_for_1_2_4_ties(n, fires):
    r = run_checks(make_design(3, ties=TieLayout(per_ring=n, rings=3, diameter_mm=0.8)))
    assert ("ties.load_direction" in r.fired()) is fires


def test_ties_missing_message_depends_on_matrix():
    (f,) = run_checks(make_design(3, ties=None)).warnings
    assert f.path == "ties" and "no ties and no matrix" in f.message
    (g,) = run_checks(make_design(3, ties=None, matrix_modulus_pa=1.0)).warnings
    assert g.path == "matrix" and "cannot make" in g.message


def test_layer_height_unknown_resin_uses_union_and_names_nearest():
    ok = run_checks(d(print_={"resin": None, "layer_height_mm": 0.16}, length_mm=20.8, end_cap_mm=0.96))
    assert "print.layer_height" not in ok.fired()
    bad = run_checks(d(print_={"resin": None, "layer_height_mm": 0.07}, length_mm=21.0, end_cap_mm=1.05))
    (f,) = [f for f in bad.findings if f.rule_id == "print.layer_height"]
    assert f.limit == 0.05 and f.data["allowed_mm"] == [0.025, 0.05, 0.1, 0.16, 0.2]
    assert "nearest 0.05 mm" in f.message


def test_layer_grid_names_nearest_legal_value():
    r = run_checks(d(length_mm=20.02, end_cap_mm=1.07))
    found = {f.path: f for f in r.findings if f.rule_id == "print.layer_grid"}
    assert found["length_mm"].limit == 20.0
    assert found["end_cap_mm"].limit == 1.05
    assert "nearest legal value 20 mm" in found["length_mm"].message
    # a size below half a layer rounds to no layer: the nearest legal value is one layer, never 0
    thin = run_checks(d(end_cap_mm=0.02))
    (f,) = [f for f in thin.findings if f.rule_id == "print.layer_grid"]
    assert f.limit == 0.05 and f.message == ("end_cap_mm = 0.02 mm is not a multiple of the 0.05 mm layer height "
                                             "(nearest legal value 0.05 mm)")


def test_build_volume_diameter_and_orientation():
    # 20 layers of 2 + 1 mm around a 4 mm core: 2 * 64 = 128 mm wide, + 10 margin > 145? no: 138 fits
    assert "build.volume" not in run_checks(make_design(20)).fired()
    r = run_checks(make_design(22))  # 2 * 70 + 10 = 150 > 145
    found = [f for f in r.findings if f.rule_id == "build.volume"]
    assert [(f.data["axis"], f.path) for f in found] == [("X", "layers.21.wall_mm"), ("Y", "layers.21.wall_mm")]
    # laid horizontal, the 150 mm length runs along X (145) instead of Z (175)
    long = d(length_mm=150.0)
    assert "build.volume" not in run_checks(long).fired()
    lying = run_checks(d(length_mm=150.0, print_={"orientation": "axis-horizontal"}))
    assert [f.data["axis"] for f in lying.findings if f.rule_id == "build.volume"] == ["X"]


def test_unknown_printer_is_bad_input_with_known_names():
    design = replace(make_design(3), printer="form9", source="p.yaml", locations={"printer": (4, 10)})
    with pytest.raises(SpecError) as e:
        run_checks(design)
    assert e.value.exit_code == 2
    assert str(e.value) == "p.yaml:4:10: printer: unknown printer 'form9' (one of: form2, form3, form4)"


def test_form3_profile_is_data_only():
    r = run_checks(make_design(3, wall_mm=0.3), printer="form3")
    assert r.printer == "form3" and r.fired() == set()  # Form 3 walls go down to 0.2 mm
    assert run_checks(make_design(3, wall_mm=0.3)).fired() == {"wall.lamella_min"}


# ---- property: the findings agree with the numbers, for any design ----------------------

from hypothesis import given, settings, strategies as st  # noqa: E402


@settings(max_examples=60, deadline=None)
@given(
    layers=st.lists(
        st.tuples(st.floats(0.05, 25.0), st.floats(0.05, 3.0)), min_size=1, max_size=8
    ),
    tie_d=st.one_of(st.none(), st.floats(0.1, 2.0)),
    per_ring=st.integers(1, 9),
    bore=st.floats(0.0, 7.5),
    cap=st.floats(0.1, 3.0),
)
def test_findings_agree_with_limits(layers, tie_d, per_ring, bore, cap):
    from pcprint.io.jsonio import dumps

    design = make_design(
        len(layers),
        gap_mm=[g for g, _ in layers],
        wall_mm=[w for _, w in layers],
        bore_diameter_mm=bore,
        end_cap_mm=cap,
        ties=None if tie_d is None else TieLayout(per_ring=per_ring, rings=3, diameter_mm=tie_d),
    )
    r = run_checks(design)
    fired = r.fired()
    by_rule = {}
    for f in r.findings:
        by_rule.setdefault(f.rule_id, []).append(f)
    thin = [i for i, (_, w) in enumerate(layers) if below(w, 0.4)]
    assert [f.path for f in by_rule.get("wall.lamella_min", [])] == [f"layers.{i}.wall_mm" for i in thin]
    narrow = [i for i, (g, _) in enumerate(layers) if below(g, 1.0)]
    assert [f.path for f in by_rule.get("gap.sealed_min", [])] == [f"layers.{i}.gap_mm" for i in narrow]
    band = [i for i, (g, _) in enumerate(layers) if not below(g, 1.0) and below(g, 1.5)]
    assert [f.path for f in by_rule.get("gap.sealed_warn", [])] == [f"layers.{i}.gap_mm" for i in band]
    assert ("wall.end_cap_min" in fired) == below(cap, 0.4)
    assert ("bore.hole_min" in fired) == (bore > 0 and below(bore, 0.8))
    assert ("ties.missing" in fired) == (tie_d is None)
    assert ("ties.load_direction" in fired) == (tie_d is not None and per_ring in (1, 2, 4))
    assert ("cavity.ceiling_bridge" in fired) == any(above(g, 21.0) for g, _ in layers)
    for f in r.findings:
        assert f.severity == RULES[f.rule_id].severity and f.message
        if f.measured is not None and f.limit is not None and f.severity == "error" and f.rule_id != "build.volume":
            # errors for minimum rules sit below their limit, maximum rules above it
            assert f.measured != f.limit
    assert r.exit_code == (1 if r.errors else 0)
    dumps(r.to_dict())  # always serialisable (no NaN, no objects)


def test_cups_message_stays_short_for_many_layers():
    r = run_checks(make_design(60, gap_mm=1.0, wall_mm=0.5, ties=None))
    (f,) = [x for x in r.infos if x.rule_id == "cavity.cups"]
    assert len(f.data["areas_mm2"]) == 60  # every area is still in the data
    assert "layer 4: " in f.message and "layer 5: " not in f.message
    assert "... 55 more, layer 60: " in f.message and len(f.message) < 300


@pytest.mark.parametrize("n, listed", [(6, [1, 2, 3, 4, 5, 6]), (7, [1, 2, 3, 4, 7])])
def test_cups_message_lists_six_layers_and_shortens_seven(n, listed):
    """Up to six areas are listed; from seven on the first four, how many more, the last."""
    (f,) = [x for x in run_checks(make_design(n, ties=None)).infos if x.rule_id == "cavity.cups"]
    named = [int(w) for w in re.findall(r"layer (\d+): ", f.message)]
    assert named == listed and (("... 2 more, " in f.message) == (n == 7))
