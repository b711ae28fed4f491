"""pcprint slice: the exposure model against hand calculations, the slice rules (with the
fixtures the registry meta-test uses), and the command's outputs.

``SLICE_FIXTURES[rule_id] = (break, pass)``; each returns ``(design, part)``: ``part`` has
``design`` and ``manifold`` (a built part or a hand-made solid)."""

from __future__ import annotations

import io
import json
import math
import types
import zipfile

import numpy as np
from scipy.integrate import trapezoid  # (numpy.trapezoid is numpy >= 2 only)
import pytest
from manifold3d import Manifold

from conftest import cli_in, make_design, paper_spec
from pcprint import api, resins
from pcprint.checks import RULES, run_checks
from pcprint.design import PrintSettings
from pcprint.printers import load_profile
from pcprint.slicing import ExposureModel, slice_part

PIXEL = 0.01
FORM2 = load_profile("form2")


def small(**kw):
    """One layer around a 2 mm core, 3 mm long, 0.5 mm caps, no ties: quick to slice finely."""
    base = dict(n_layers=1, gap_mm=1.0, wall_mm=1.0, core_radius_mm=2.0, bore_diameter_mm=1.0, length_mm=3.0,
                end_cap_mm=0.5, ties=None, chord_tolerance_mm=0.0005,
                print=PrintSettings(layer_height_mm=0.05, resin="FLFL8001"))
    base.update(kw)
    return make_design(**base)


def model_for(design, *, pixel_mm=PIXEL, **kw) -> ExposureModel:
    return api.exposure(design, pixel_mm=pixel_mm, **kw)


def sliced(design, part=None, profile=FORM2, **kw):
    part = part if part is not None else api.build(design)
    return slice_part(part, model_for(design, **kw), z_overcure_allowance_mm=profile.value("z_overcure_allowance"))


def slice_findings(design, part=None, profile=FORM2):
    part = part if part is not None else api.build(design)
    cut = slice_part(part, model_for(design), z_overcure_allowance_mm=profile.value("z_overcure_allowance"))
    r = run_checks(design, part=None, printer=profile, sliced=cut)
    return r, [f for f in r.findings if f.rule_id.startswith("slice.")]


def pinned():
    """The small design with a 0.4 mm pin hanging from its cavity's ceiling, 1 mm long: its
    lowest layer prints onto nothing."""
    d = small()
    part = api.build(d)
    r_mid = d.layers[0].gap_mid_radius_mm
    z1 = d.cavity_z_mm[1]
    pin = Manifold.cylinder(1.0 + 0.1, 0.2, 0.2, 32).translate((r_mid, 0.0, z1 - 1.0))
    return d, types.SimpleNamespace(design=d, manifold=part.manifold + pin)


SLICE_FIXTURES = {
    "slice.cavity_open": (lambda: (small(gap_mm=0.1), None), lambda: (small(), None)),
    "slice.dose_margin": (lambda: (small(), "thin-allowance"), lambda: (small(), None)),
    "slice.bore_open": (lambda: (small(bore_diameter_mm=0.3), None), lambda: (small(), None)),
    "slice.wall_cured": (lambda: (small(wall_mm=0.03), None), lambda: (small(wall_mm=0.4), None)),
    "slice.islands": (pinned, lambda: (small(), None)),
}


def _run_fixture(fixture):
    design, part = fixture()
    profile = FORM2
    if part == "thin-allowance":  # the table allows the ceiling less growth than the model gives it
        profile, part = FORM2.with_limits(z_overcure_allowance=0.05), None
    return slice_findings(design, part, profile)


@pytest.mark.parametrize("rule_id", sorted(SLICE_FIXTURES))
def test_break_fixture_fires_its_rule(rule_id):
    r, found = _run_fixture(SLICE_FIXTURES[rule_id][0])
    assert rule_id in {f.rule_id for f in found}
    f = next(f for f in found if f.rule_id == rule_id)
    assert f.z_mm is not None and f.measured is not None  # the layer and the number
    assert RULES[rule_id].kind == "slice"


@pytest.mark.parametrize("rule_id", sorted(SLICE_FIXTURES))
def test_pass_fixture_passes_every_slice_rule(rule_id):
    r, found = _run_fixture(SLICE_FIXTURES[rule_id][1])
    assert found == []


def test_gap_at_spot_size_is_found_closed_and_its_layers_named():
    d = small(gap_mm=0.1)  # below the Form 2's 140 um spot
    cut = sliced(d)
    (c,) = cut.cavities
    span = [z for z in cut.z_mm if d.cavity_z_mm[0] < z < d.cavity_z_mm[1]]
    assert c.cured_shut and c.closed_z_mm == span  # every layer of the span, by its z
    _, found = slice_findings(d)
    (f,) = [f for f in found if f.rule_id == "slice.cavity_open"]
    assert f.message.startswith("cavity 1 (0.1 mm gap) cures shut in every layer of its span")
    assert "the table rule gap.sealed_min (1 mm) refuses it too" in f.message
    assert f.z_mm == pytest.approx(span[0])
    # a 1 mm gap stays open, narrowed by about the spot on each side
    (open_,) = sliced(small()).cavities
    assert not open_.closed_z_mm and 0.7 < open_.min_open_width_mm < 0.95


def _cap_dose_ec(model, n_below: int, cap_layers: int) -> float:
    """Hand calculation: dose / Ec at the middle of a layer n_below layers under the cap of a
    wide cavity (the walls' spot tails do not reach its mid-surface): the cap's layers give
    E0 t^n, E0 t^(n+1), ... up to the part's top, times t^(1/2) to mid-layer."""
    t = model.layer_transmission
    e = sum(model.surface_exposure_mj_cm2 * t ** (n_below + k) for k in range(cap_layers))
    return e * math.sqrt(t) / model.critical_exposure_mj_cm2


def test_closing_cap_dose_above_ec_is_flagged_with_the_hand_calculated_dose():
    d = small(gap_mm=2.0)
    profile = FORM2.with_limits(z_overcure_allowance=0.05)
    part = api.build(d)
    cut = slice_part(part, model_for(d), z_overcure_allowance_mm=0.05)
    (c,) = cut.cavities
    m = cut.model
    # the highest kept layer is the first one more than 0.05 mm under the ceiling: 2 layers under the cap
    n = 2
    cap_layers = round(d.end_cap_mm / m.layer_height_mm)
    assert c.max_dose_z_mm == pytest.approx(d.cavity_z_mm[1] - (n - 0.5) * m.layer_height_mm)
    assert c.max_dose_ec == pytest.approx(_cap_dose_ec(m, n, cap_layers), rel=1e-3)
    assert c.max_dose_ec > 1.0  # above Ec: that resin cures
    r = run_checks(d, printer=profile, sliced=cut)
    (f,) = [f for f in r.findings if f.rule_id == "slice.dose_margin"]
    assert f.severity == "warning" and f.unit == "Ec" and f.measured == pytest.approx(c.max_dose_ec)
    assert "the cap's light reaches 0.239 mm down into it, past the table's ceiling allowance z_overcure_allowance 0.05 mm" in f.message
    assert "the exposure model and the table disagree" in f.message
    # with the profile's own allowance (0.25 mm) the kept layers are deeper, the dose lower
    assert sliced(d).cavities[0].max_dose_ec < c.max_dose_ec


def _hand_annulus_volume(design, model) -> float:
    """As-printed liquid of an annulus without ties, by a 1-D radial integral: each span layer
    is exposed E0 (Phi((r_i - r)/s) + Phi((r - r_o)/s)) (the two walls' edges, the outer
    surface 1 mm away adds nothing), each cap layer E0; the dose at the top of layer j sums
    every later layer's, times t per layer; the layer's cured depth is Dp ln(D/Ec), at most h."""
    from scipy.special import ndtr

    layer = design.layers[0]
    ri, ro = layer.gap_inner_radius_mm, layer.gap_outer_radius_mm
    s, h, dp = model.sigma_mm, model.layer_height_mm, model.penetration_depth_mm
    e0, ec, t = model.surface_exposure_mj_cm2, model.critical_exposure_mj_cm2, model.layer_transmission
    r = np.linspace(ri, ro, 20001)
    e_span = e0 * (ndtr((ri - r) / s) + ndtr((r - ro) / s))
    n_span = round(design.cavity_span_mm / h)
    n_cap = round(design.end_cap_mm / h)
    exposures = [e_span] * n_span + [np.full_like(r, e0)] * n_cap
    total = 0.0
    dose = np.zeros_like(r)
    for j in range(len(exposures) - 1, -1, -1):
        dose = dose * t + exposures[j]
        if j < n_span:
            cured = np.clip(dp * np.log(np.maximum(dose, 1e-300) / ec), 0.0, h)
            total += trapezoid((h - cured) * 2.0 * np.pi * r, r)
    return total


def test_as_printed_volume_of_an_annulus_matches_the_hand_calculation():
    d = small(gap_mm=1.0, bore_diameter_mm=0.0)
    cut = sliced(d)
    (c,) = cut.cavities
    layer = d.layers[0]
    designed = math.pi * (layer.gap_outer_radius_mm ** 2 - layer.gap_inner_radius_mm ** 2) * d.cavity_span_mm
    assert c.designed_volume_mm3 == pytest.approx(designed, rel=2e-3)
    assert cut.model.sigma_mm == pytest.approx(0.14 / 2.354820, rel=1e-6)  # the Form 2's 140 um FWHM spot
    hand = _hand_annulus_volume(d, cut.model)
    assert c.as_printed_volume_mm3 == pytest.approx(hand, rel=5e-3)
    assert hand < 0.9 * designed  # the model takes a tenth off: the check is not of the designed volume


def test_island_is_found_at_the_pins_lowest_layer():
    d, part = pinned()
    cut = sliced(d, part=part)
    z_low = d.cavity_z_mm[1] - 1.0
    (isl,) = cut.islands
    assert isl["z_mm"] == pytest.approx(z_low + 0.025)  # the first layer whose middle is inside the pin
    assert isl["area_mm2"] == pytest.approx(math.pi * 0.2 ** 2, rel=0.02)
    assert math.hypot(isl["x_mm"], isl["y_mm"]) == pytest.approx(d.layers[0].gap_mid_radius_mm, abs=0.01)
    _, found = slice_findings(d, part)
    (f,) = [f for f in found if f.rule_id == "slice.islands"]
    assert f.message.startswith(f"1 layer region(s) print onto nothing, the first at z = {isl['z_mm']:.4g} mm")


def test_thin_wall_does_not_cure_through():
    d = small(wall_mm=0.03)
    (core, lamella) = sliced(d).walls
    assert lamella.uncured_z_mm and lamella.min_dose_ec < 1.0
    assert core.min_dose_ec > 1.0 and not core.uncured_z_mm


def test_slice_command_writes_a_zip_of_pngs_named_by_z_and_a_json(tmp_path):
    from PIL import Image

    res = cli_in(tmp_path, "slice", "1layer", "-o", "l.zip", "--json", "--layer-height", "0.1", "--pixel-mm", "0.05",
                 "--set", "print.layer_height_mm=0.1")
    assert res.exit_code == 0, res.stderr
    report = json.loads(res.stdout)
    assert report["layers"] == 200 and report["model"]["pixel_mm"] == 0.05
    (c,) = report["cavities"]
    assert set(c) >= {"min_open_width_mm", "closes_at_z_mm", "max_dose_over_ec", "as_printed_volume_mm3",
                      "designed_volume_mm3"}
    with zipfile.ZipFile(tmp_path / "l.zip") as z:
        names = z.namelist()
        assert names[:2] == ["config.ini", "slice.json"] and names[-1] == "README.txt"
        pngs = names[2:-1]
        readme = z.read("README.txt").decode()
        assert "for inspection and cross-checking" in readme and "not a print job: no printer takes" in readme
        assert "no printer takes this archive" in z.read("config.ini").decode()
        assert len(pngs) == 200 and pngs[0] == "00000_z0.0500.png" and pngs[-1] == "00199_z19.9500.png"
        img = np.asarray(Image.open(io.BytesIO(z.read("00030_z3.0500.png"))))
    assert img.dtype == np.uint8 and set(np.unique(img)) == {0, 255}
    g = report["grid"]
    assert img.shape == (g["height_px"], g["width_px"])
    # exposed area at mid-height (a tie-free layer) = the section's area within a pixel row around each edge
    d = api.load("1layer")
    layer = d.layers[0]
    rings = [(d.bore_radius_mm, layer.gap_inner_radius_mm), (layer.gap_outer_radius_mm, layer.wall_outer_radius_mm)]
    exact = sum(math.pi * (b * b - a * a) for a, b in rings)
    perimeter = sum(2 * math.pi * (a + b) for a, b in rings)
    area = (img == 255).sum() * 0.05 ** 2
    assert abs(area - exact) < 0.05 * perimeter
    # each sourced number's confidence tag, the resin library's for Dp and Ec, shown beside them
    entry = resins.get("flexible80a")
    tags = {k: entry.values[k].confidence for k in ("penetration_depth_mm", "critical_exposure_mj_cm2")}
    assert {k: report["model"]["confidence"][k] for k in tags} == tags
    assert (f"(flexible80a: Dp {entry.penetration_depth_mm:g} mm [{tags['penetration_depth_mm']}], "
            f"Ec {entry.critical_exposure_mj_cm2:g} mJ/cm^2 [{tags['critical_exposure_mj_cm2']}])") in res.stderr
    assert set(report["model"]["confidence"]) == set(report["model"]["sources"])


@pytest.mark.parametrize("dp, ratio, line", [
    ("U", "I", "  Dp is a placeholder [U]: the widths, doses and volumes below move with it (docs/printing.md "
               "section 4); pcprint coupons and pcprint calibrate measure it (docs/coupons.md)"),
    ("U", "U", "  Dp and the cure-depth ratio are placeholders [U]: the widths, doses and volumes below move with "
               "them (docs/printing.md section 4); pcprint coupons and pcprint calibrate measure them "
               "(docs/coupons.md)"),
    ("M", "M", None),  # a lab's measured constants: no such line
])
def test_the_slice_summary_says_when_dp_is_a_placeholder(dp, ratio, line):
    """Ec is only the unit of the doses (a U on it says nothing about a verdict); Dp and the
    cure-depth ratio move every width and dose: a placeholder of either has its own line."""
    from pcprint.io import summaries

    run = {"name": "x", "layers": 2, "cavities": [],
           "model": {"layer_height_mm": 0.05, "printer": "form2", "resin": "r", "penetration_depth_mm": 0.15,
                     "critical_exposure_mj_cm2": 10.0,
                     "confidence": {"penetration_depth_mm": dp, "critical_exposure_mj_cm2": "U",
                                    "cure_depth_ratio": ratio}},
           "grid": {"width_px": 4, "height_px": 4, "pixel_mm": 0.035},
           "design_rules": {"passed": True, "counts": {"error": 0, "warning": 0}}}
    lines = summaries.slice_lines(run)
    assert lines[0] == f"x: 2 layers of 0.05 mm on form2 (r: Dp 0.15 mm [{dp}], Ec 10 mJ/cm^2 [U]), 4 x 4 pixels of 0.035 mm"
    assert lines[1:-1] == ([line] if line else [])


def test_slice_command_bad_input_is_one_line_exit_2(tmp_path):
    res = cli_in(tmp_path, "slice", "1layer", "-o", "layers.txt")
    assert res.exit_code == 2 and res.stderr.strip() == "Error: layers.txt: -o: not a .zip file name (a file name ending in .zip)"
    res = cli_in(tmp_path, "slice", "1layer", "--pixel-mm", "0.00001")
    assert res.exit_code == 2 and res.stderr.startswith("Error: --pixel-mm: a 1e-05 mm pixel makes a layer image")
    res = cli_in(tmp_path, "slice", "1layer", "--resin", "flexible80")
    assert res.exit_code == 2
    assert res.stderr.startswith("Error: --resin: unknown resin 'flexible80' (did you mean 'flexible80a' or 'flexible80a-v1-1'?")
    assert not any(tmp_path.iterdir())


def test_slice_refuses_a_design_the_table_refuses_unless_forced(tmp_path):
    res = cli_in(tmp_path, "slice", "1layer", "--set", "layers.0.gap_mm=0.4", "--pixel-mm", "0.05")
    assert res.exit_code == 1 and "not sliced (use --force to slice anyway)" in res.stderr
    res = cli_in(tmp_path, "slice", "1layer", "--set", "layers.0.gap_mm=0.4", "--pixel-mm", "0.05", "--force", "--json")
    assert res.exit_code == 0
    assert json.loads(res.stdout)["cavities"][0]["gap_mm"] == 0.4


def test_as_printed_design_holds_the_as_printed_liquid_and_moves_the_corner():
    from pcprint.slicing.as_printed import as_printed_design

    d = small(gap_mm=1.0, bore_diameter_mm=0.0)
    cut = sliced(d)
    printed, info = as_printed_design(d, cut)
    (c,) = cut.cavities
    p = printed.layers[0]
    annulus = math.pi * (p.gap_outer_radius_mm ** 2 - p.gap_inner_radius_mm ** 2) * printed.cavity_span_mm
    layer = d.layers[0]
    designed = math.pi * (layer.gap_outer_radius_mm ** 2 - layer.gap_inner_radius_mm ** 2) * d.cavity_span_mm
    # the model's annulus holds the as-printed share of the designed liquid
    assert annulus / designed == pytest.approx(c.as_printed_volume_mm3 / c.designed_volume_mm3, rel=1e-3)
    assert printed.outer_radius_mm == pytest.approx(d.outer_radius_mm)  # the outer surface is kept
    assert printed.cavity_span_mm == pytest.approx(d.cavity_span_mm - c.ceiling_cured_mm)
    assert info["layers"][0]["gap_mm"] == [1.0, p.gap_mm] and p.gap_mm < 1.0
    out = api.as_printed(d, sliced=cut)
    assert out["cad_corner_hz"] == pytest.approx(api.respond(d).corner_hz)
    assert out["corner_hz"] == pytest.approx(api.respond(printed).corner_hz)
    assert out["moved_pct"] == pytest.approx(100 * (out["corner_hz"] / out["cad_corner_hz"] - 1))
    assert out["corner_hz"] != pytest.approx(out["cad_corner_hz"], rel=1e-3)


def test_a_cavity_cured_shut_has_no_as_printed_corner():
    d = small(gap_mm=0.1)
    out = api.as_printed(d, sliced=sliced(d))
    assert out["corner_hz"] is None and out["moved_pct"] is None
    assert out["reason"] == "cavity 1 cures shut as printed: no liquid layer left to model"


def test_response_as_printed_states_both_corners(tmp_path):
    res = cli_in(tmp_path, "response", "1layer", "--as-printed", "--json")
    assert res.exit_code == 0, res.stderr
    (rep,) = json.loads(res.stdout)
    a = rep["as_printed"]
    assert a["cad_corner_hz"] == rep["response"]["corner_hz"]
    line = [ln for ln in res.stderr.splitlines() if "as printed" in ln][0]
    from pcprint.cli.common import format_g

    assert line.startswith(f"1layer: -3 dB point as printed {format_g(a['corner_hz'])} Hz, "
                           f"CAD {format_g(a['cad_corner_hz'])} Hz")
    assert f"(moved {a['moved_pct']:+.2f} %)" in line


def test_build_as_printed_puts_the_printed_corner_in_the_report(tmp_path):
    res = cli_in(tmp_path, "build", "1layer", "-o", "p.stl", "--report", "p.json", "--as-printed")
    assert res.exit_code == 0, res.stderr
    rep = json.loads((tmp_path / "p.json").read_text())
    a = rep["as_printed"]
    assert a["cad_corner_hz"] == rep["response"]["corner_hz"] and a["corner_hz"] < a["cad_corner_hz"]
    assert f"as printed: -3 dB point " in res.stderr and f"moved {a['moved_pct']:+.2f} %" in res.stderr


@pytest.mark.slow
def test_design_refuses_a_winner_whose_cavity_cures_shut(monkeypatch, tmp_path):
    calls = []
    real = api.as_printed

    def first_shut(design, **kw):
        out = real(design, **kw)
        calls.append(out)
        if len(calls) == 1:  # as if the first winner's cavity cured shut
            return {**out, "corner_hz": None, "moved_pct": None, "reason": "cavity 1 cures shut as printed"}
        return out

    monkeypatch.setattr(api, "as_printed", first_shut)
    # the 3layer preset under the paper's radius convention (model.radius: lamella_mid), where
    # this search has a second candidate on target to give way to
    res = api.design(output=str(tmp_path / "d.yaml"), from_spec=paper_spec(tmp_path, "3layer"), corner_hz=1000.0, samples=50,
                     as_printed_check=True)
    assert len(calls) == 2
    assert res.rejected_by_mesh[0]["rules"] == ["slice.cavity_open"]
    out = res.to_dict()
    assert out["as_printed"]["corner_hz"] == calls[1]["corner_hz"]
    assert out["as_printed"]["cad_corner_hz"] == pytest.approx(res.made.response.corner_hz)


def test_check_slice_reports_the_slice_rules_by_layer(tmp_path):
    res = cli_in(tmp_path, "check", "1layer", "--slice", "--set", "layers.0.gap_mm=0.1")
    assert res.exit_code == 1
    line = next(ln for ln in res.stdout.splitlines() if "slice.cavity_open" in ln)
    assert "cavity 1 (0.1 mm gap) cures shut in every layer of its span" in line
    assert "[layers.0.gap_mm] at z 1.025 mm" in line  # the first layer of the span, named by z
    assert "(spec+mesh+slice)" in res.stderr
    plain = cli_in(tmp_path, "check", "1layer")
    assert "slice." not in plain.stdout and "(spec+mesh)" in plain.stderr


def test_axis_horizontal_is_refused_at_its_line_not_sliced_as_vertical(tmp_path):
    """The slicer measures bands of radius about a vertical build axis: a part laid
    horizontal is refused (exit 2, one line at print.orientation), forced or not, and by
    every command that slices, before anything is built or written."""
    from pcprint.errors import SpecError
    from pcprint.library import preset_path

    text = preset_path("1layer").read_text(encoding="utf-8")
    assert "orientation: axis-vertical" in text
    spec = tmp_path / "flat.yaml"
    spec.write_text(text.replace("orientation: axis-vertical", "orientation: axis-horizontal"), encoding="utf-8")
    line = next(i for i, t in enumerate(spec.read_text(encoding="utf-8").splitlines(), 1) if "orientation:" in t)
    col = spec.read_text(encoding="utf-8").splitlines()[line - 1].index("axis-horizontal") + 1
    expect = (f"Error: flat.yaml:{line}:{col}: print.orientation: axis-horizontal cannot be sliced "
              "(axis-vertical: pcprint slices a part standing on its axis)")
    for args in (["slice", "flat.yaml", "--force", "-o", "out.zip"], ["slice", "flat.yaml", "--png-dir", "png"],
                 ["response", "flat.yaml", "--as-printed"]):
        res = cli_in(tmp_path, *args)
        assert res.exit_code == 2, (args, res.output)
        assert res.stderr.strip() == expect, args
    assert sorted(p.name for p in tmp_path.iterdir()) == ["flat.yaml"]
    res = cli_in(tmp_path, "slice", "1layer", "--set", "print.orientation=axis-horizontal", "--force")
    assert res.exit_code == 2
    assert res.stderr.strip() == ("Error: --set print.orientation=axis-horizontal: print.orientation: axis-horizontal "
                                  "cannot be sliced (axis-vertical: pcprint slices a part standing on its axis)")
    from pcprint.geometry import build_part

    design = api.load("1layer", ["print.orientation=axis-horizontal"])  # the API refuses it too
    with pytest.raises(SpecError, match=r"print.orientation: axis-horizontal cannot be sliced"):
        api.slice_part(build_part(design), api.exposure(design, pixel_mm=0.1), load_profile("form2"))


def test_layers_known_from_the_mesh_are_the_layers_a_fresh_slice_gives():
    """Every layer the slicer takes over from the one above (no vertex and no slanted facet
    between them) has the polygons of a fresh slice; a slanted surface is sliced every
    layer; and the whole result is the same as slicing every layer."""
    from pcprint.geometry import build_part
    from pcprint.slicing import slicer

    design = api.load("1layer", [])
    part = build_part(design)
    z = [(j + 0.5) * 0.1 for j in range(int(design.length_mm / 0.1))]
    same = slicer._same_as_above(part.manifold, z)
    assert sum(same) > 0.5 * len(z)  # the span between tie rings and the caps
    key = [slicer._key(part.manifold.slice(h).simplify(slicer.SIMPLIFY_MM).to_polygons()) for h in z]
    assert all(key[j] == key[j + 1] for j in range(len(z) - 1) if same[j])
    assert not any(slicer._same_as_above(Manifold.sphere(5.0, 64).translate((0, 0, 5.0)),
                                         [0.25 + 0.5 * k for k in range(20)]))
    cone = Manifold.cylinder(10.0, 5.0, 2.0, 64)  # slanted sides: a new cross-section every layer
    assert not any(slicer._same_as_above(cone, [0.05 + 0.1 * k for k in range(100)]))
    assert all(slicer._same_as_above(Manifold.cube((4.0, 4.0, 10.0)), [0.05 + 0.1 * k for k in range(100)])[:-1])

    model = api.exposure(design, pixel_mm=0.1)
    profile = load_profile("form2")
    fast = api.slice_part(part, model, profile).to_dict()
    orig = slicer._same_as_above
    try:
        slicer._same_as_above = lambda m, zs: [False] * len(zs)
        slow = api.slice_part(part, model, profile).to_dict()
    finally:
        slicer._same_as_above = orig
    assert fast == slow


def test_slices_sharing_a_parts_layers_have_the_numbers_each_has_alone(monkeypatch):
    """Inside ``shared_layers`` the slices of one part with Dp or the cure-depth ratio moved
    (the printed interval's) cut and rasterise each distinct layer once, and each gives the
    numbers it gives alone; another spot, layer height or part is not given the first one's
    layers; leaving it drops what was kept."""
    import dataclasses

    from pcprint.geometry import build_part
    from pcprint.slicing import shared_layers, slicer

    design = api.load("1layer", [])
    part, other = build_part(design), build_part(api.load("1layer", ["layers.0.gap_mm=1.2"]))
    model = api.exposure(design, pixel_mm=0.1)
    models = [model, dataclasses.replace(model, penetration_depth_mm=model.penetration_depth_mm * 1.2),
              dataclasses.replace(model, cure_depth_ratio=model.cure_depth_ratio * 1.2),
              dataclasses.replace(model, spot_fwhm_mm=model.spot_fwhm_mm * 1.1),  # the same grid, another blur
              dataclasses.replace(model, layer_height_mm=0.1)]
    profile = load_profile("form2")
    runs = [(part, m) for m in models] + [(other, model)]
    alone = [api.slice_part(p, m, profile).to_dict() for p, m in runs]
    # each run's layers or cavities differ from every other's (a layer shared wrongly would show)
    assert len({json.dumps([a["layers"], a["cavities"]], sort_keys=True) for a in alone}) == len(runs)
    assert alone[3]["grid"] == alone[0]["grid"]

    counted = {"raster": 0, "cut": 0}
    raster, key = slicer.rasterise, slicer._key

    def counting_raster(polys, grid):
        counted["raster"] += 1
        return raster(polys, grid)

    def counting_key(polys):  # once per layer cut from the mesh
        counted["cut"] += 1
        return key(polys)

    monkeypatch.setattr(slicer, "rasterise", counting_raster)
    monkeypatch.setattr(slicer, "_key", counting_key)
    api.slice_part(part, model, profile)
    once = dict(counted)
    counted.update(raster=0, cut=0)
    with shared_layers():
        with shared_layers():  # nested: the outer one holds
            shared = [api.slice_part(p, m, profile).to_dict() for p, m in runs[:3]]
        assert counted == once  # Dp and the cure-depth ratio moved: no layer cut or rasterised again
        shared += [api.slice_part(p, m, profile).to_dict() for p, m in runs[3:]]
        assert len(slicer._SHARED.get()) == 3  # the part at two layer heights, the other part
    assert shared == alone
    assert slicer._SHARED.get() is None
    assert counted["raster"] > 2 * once["raster"] and counted["cut"] > 2 * once["cut"]
