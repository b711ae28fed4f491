"""The printed part is the target: the closed-form as-printed geometry of
pcprint.slicing.fast against the full slice (pcprint slice: rasterised layers, the running
dose), and ``pcprint design`` searching on it by default (--geometry cad: the CAD)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import ndtr
from click.testing import CliRunner

from pcprint import api, checks, inverse
from pcprint.cli import main
from pcprint.slicing import fast

#: the worst difference of the -3 dB point, closed form against the full slice, on the presets
#: and on the designs sampled below (measured: -0.63 % on a sampled 3-layer part with 1.28 mm
#: ties; the presets within 0.22 %); docs/printing.md section 9 states the same
WORST_CORNER_PCT = 1.0
PRESET_CORNER_PCT = 0.3


def _both(design):
    model = api.exposure(design)
    sliced = api.slice_part(api.build(design), model, checks.resolve_profile(design))
    full = api.as_printed(design, sliced=sliced)
    printed, _ = fast.as_printed(design, model)
    return sliced, full, printed, model


def _assert_agree(design, corner_pct, kept_abs=0.003, shifts=True):
    sliced, full, printed, model = _both(design)
    cav = fast.cavities(design, model)
    for c, f in zip(sliced.cavities, cav):
        assert f.cured_shut == c.cured_shut
        assert f.ceiling_cured_mm == pytest.approx(c.ceiling_cured_mm, abs=model.layer_height_mm + 1e-9)
        assert f.designed_volume_mm3 == pytest.approx(c.designed_volume_mm3, rel=0.01)
        kept_full = c.as_printed_volume_mm3 / c.designed_volume_mm3
        kept_fast = f.as_printed_volume_mm3 / f.designed_volume_mm3
        assert abs(kept_fast - kept_full) < kept_abs, (c.layer, kept_full, kept_fast)
    corner = api.respond(printed).corner_hz
    diff = 100.0 * (corner / full["corner_hz"] - 1.0)
    assert abs(diff) <= corner_pct, diff
    # and the shift itself is real: a tenth of the corner or so for the paper's parts, far
    # outside the agreement (a sampled part with thick walls and little fluid moves less)
    if shifts:
        assert full["moved_pct"] < -5.0


@pytest.mark.parametrize("preset", ["1layer", "minimal"])
def test_closed_form_agrees_with_the_full_slice_on_presets(preset):
    # under lamella_mid, where the slicer's shift of the minimal part is -5 % or more (-4.6 %
    # under the default gap_mid); the agreement holds under both
    _assert_agree(api.load(preset, ["model.radius=lamella_mid"]), PRESET_CORNER_PCT)
    _assert_agree(api.load(preset), PRESET_CORNER_PCT, shifts=False)


@pytest.mark.slow
@pytest.mark.parametrize("preset", ["2layer", "3layer", "graded"])
def test_closed_form_agrees_with_the_full_slice_on_larger_presets(preset):
    _assert_agree(api.load(preset), PRESET_CORNER_PCT)


@pytest.mark.slow
def test_closed_form_agrees_with_the_full_slice_on_sampled_designs():
    base = api.load("3layer", mesh=False)
    space = inverse.Space(base, inverse.default_free(base, set()))
    rules = inverse.Rules(space, checks.resolve_profile(base))
    rng = np.random.default_rng(1)
    done = 0
    for row in space.sample(rng, 200):
        design = space.design(row)
        if done >= 6:
            break
        if not rules.ok(row) or api.respond(design).corner_hz is None:
            continue
        _assert_agree(design, WORST_CORNER_PCT, kept_abs=0.008, shifts=False)  # thick ties: the closed form's roughest part
        done += 1
    assert done == 6


def test_closed_form_limits():
    """Closed forms of the exposure model: a wide gap's ceiling grows by the steady
    overcure Dp ln(E0 t / ((1 - t) Ec)) (docs/printing.md section 3) to the layer, and each
    of its walls cures the same depth of liquid into it whatever the gap (the kept fraction
    is 1 - 2a/g)."""
    d = api.load("1layer")
    model = api.exposure(d)
    h = model.layer_height_mm
    grown = fast.cavities(d, model)[0].ceiling_cured_mm
    assert abs(grown - model.steady_overcure_mm()) <= h
    sums = {}
    for g in (2.0, 4.0):
        col, _col_s, across, _k, shut = fast._gap(model, g, 200, 20)
        assert not shut
        sums[g] = g - across  # the width the walls' light cures, per layer
    assert sums[2.0] == pytest.approx(sums[4.0], rel=0.005)  # (the midpoint rule's grid: g / 256)
    # each wall: the depth Dp ln(E0 Phi(-s/sigma) / ((1 - t) Ec)) cured at s from it, as a
    # share of the layer, integrated out from the wall (scipy's quad, not the module's grid)
    t, dp, sig = model.layer_transmission, model.penetration_depth_mm, model.sigma_mm
    e0 = model.surface_exposure_mj_cm2 / model.critical_exposure_mj_cm2

    def share(s):
        return min(max(dp * math.log(max(e0 * ndtr(-s / sig) / (1.0 - t), 1e-300)), 0.0), h) / h

    one_wall = quad(share, 0.0, 10.0 * sig, points=[sig, 2 * sig, 3 * sig], limit=200)[0]
    assert sums[4.0] == pytest.approx(2.0 * one_wall, rel=0.01)  # (the grid: 16 um on a 4 mm gap)


@pytest.fixture(scope="module")
def printed_600(tmp_path_factory):
    path = tmp_path_factory.mktemp("printed") / "p600.yaml"
    r = CliRunner().invoke(main, ["design", "--corner-hz", "600", "--samples", "100", "-o", str(path), "--json"])
    assert r.exit_code == 0, r.output
    return path, json.loads(r.stdout), r.stderr


def test_default_design_is_on_target_as_printed(printed_600):
    path, out, err = printed_600
    assert out["geometry"] == "printed"
    ach = out["achieved"]
    # on target as the full slice prints it, while its CAD is far above the target
    assert abs(ach["corner_hz"] / 600.0 - 1.0) <= 0.01 + WORST_CORNER_PCT / 100.0
    assert ach["error_pct"] == pytest.approx(100.0 * (ach["corner_hz"] / 600.0 - 1.0))
    assert ach["cad_corner_hz"] > 1.05 * 600.0
    assert ach["cad_corner_hz"] == pytest.approx(api.respond(api.load(str(path))).corner_hz)
    a = out["as_printed"]
    assert a["corner_hz"] == ach["corner_hz"] and abs(a["fast_vs_slice_pct"]) <= WORST_CORNER_PCT
    assert a["exposure"]["resin"] == "flexible80a" and a["exposure"]["laser_spot_fwhm_mm"] == 0.14
    assert "as printed (+" in err.splitlines()[0] or "as printed (-" in err.splitlines()[0]


def test_the_written_spec_says_what_will_be_printed(printed_600):
    path, out, _ = printed_600
    head = [ln[2:] for ln in path.read_text().splitlines() if ln.startswith("# ")]
    a = out["as_printed"]
    assert any(ln.startswith("geometry: printed - the target, the stop bands and the peak limit hold for the part as "
                             "printed") for ln in head)
    line = next(ln for ln in head if ln.startswith("-3 dB point: CAD "))
    assert f"CAD {a['cad_corner_hz']:.6g} Hz, as printed {a['corner_hz']:.6g} Hz" in line
    assert f"(full slice; {a['moved_pct']:+.2f} % from the CAD)" in line
    ex = next(ln for ln in head if ln.startswith("exposure ("))
    assert ex.startswith("exposure (form2, flexible80a, 0.05 mm layers): laser spot 0.14 mm FWHM (confidence ")
    assert "Dp 0.15 mm (confidence U)" in ex and "Ec 10 mJ/cm2 (confidence U)" in ex
    assert f"achieves: -3 dB point {a['corner_hz']:.6g} Hz as printed" in head[2]


def test_stop_band_holds_on_the_printed_curve(printed_600):
    """response --as-printed --json gives the printed curve: the default stop band (20 dB at
    a tenth of the target) read on it, as the search promised."""
    path, out, _ = printed_600
    r = CliRunner().invoke(main, ["response", str(path), "--as-printed", "--json", "-q",
                                  "--fmin", "10", "--fmax", "10000", "--points", "301"])
    assert r.exit_code == 0, r.output
    curve = json.loads(r.stdout)[0]["as_printed"]["curve"]
    f, db = np.array(curve["freq_hz"]), np.array(curve["db"])
    at = float(np.interp(math.log(60.0), np.log(f), db))
    assert at <= -20.0 + 0.05, at  # the grid's interpolation: 0.05 dB
    cad = json.loads(r.stdout)[0]["response"]
    assert cad["corner_hz"] > out["achieved"]["corner_hz"]


def test_geometry_cad_keeps_the_cad_target(tmp_path):
    r = CliRunner().invoke(main, ["design", "--corner-hz", "600", "--samples", "100", "--geometry", "cad",
                                  "-o", str(tmp_path / "c.yaml"), "--json", "-q"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    assert out["geometry"] == "cad" and "as_printed" not in out and "cad_corner_hz" not in out["achieved"]
    assert abs(api.respond(api.load(str(tmp_path / "c.yaml"))).corner_hz / 600.0 - 1.0) <= 0.01


def test_printed_geometry_needs_a_resin(tmp_path):
    r = CliRunner().invoke(main, ["design", "--corner-hz", "600", "--set", "print.resin=ZZZZ0001",
                                  "-o", str(tmp_path / "b.yaml")])
    assert r.exit_code == 2 and not (tmp_path / "b.yaml").exists()
    assert r.stderr.endswith("print.resin: no resin library entry has the material code 'ZZZZ0001' (a resin of the "
                             "library (pcprint resins; --set resin=NAME), or --geometry cad to search on the CAD)\n"), r.stderr


def test_default_margin_keeps_printer_limits_clear(printed_600):
    _, out, err = printed_600
    assert out["margin_pct"] == inverse.DesignRequest.__dataclass_fields__["margin_pct"].default == 10.0
    for m in out["binding_margins"]:
        if not m["rule"].startswith("trust:"):
            assert m["margin_pct"] is None or m["margin_pct"] > 10.0, m
    edge = out["limits_at_edge"]
    assert edge["total"] == edge["rules"] + edge["range_ends"] + len(edge["curve"])
    assert edge["rules"] == len(out["binding"]) and edge["range_ends"] == len(out["at_range_end"])
    line = next(ln for ln in err.splitlines() if ln.startswith("at the edge: "))
    assert line.startswith(f"at the edge: the winner sits on {edge['total']} limit")
    assert line.endswith("margin 10 % (--margin-pct)")
    # what the margin costs: the search at --margin-pct 0 beside the winner when it sits on a
    # limit of the margin, on the search's closed form both sides
    cost = out["margin_cost"]
    assert cost["margin_pct"] == 10.0 and cost["compared"] == bool(cost["bound_by"])
    assert [ln.startswith("margin: ") for ln in err.splitlines()].count(True) == (1 if cost["bound_by"] else 0)
    if cost["compared"]:
        edge = cost["at_margin_0"]
        assert edge["diameter"] <= out["objective"]["value"] + 1e-9
        assert cost["cost"]["value"] == pytest.approx(out["objective"]["value"] - edge["diameter"])
        assert abs(edge["corner_hz"] / 600.0 - 1.0) <= 0.01


@pytest.mark.slow  # (one of the longest tests of the default run; CI runs it)
def test_margin_zero_sits_on_the_limits_and_an_unreachable_margin_names_the_flag(tmp_path):
    r = CliRunner().invoke(main, ["design", "--corner-hz", "90000", "--samples", "30", "-o", str(tmp_path / "x.yaml")])
    assert r.exit_code == 1
    assert " ".join(r.stderr.split()).endswith("every free size here keeps a 10 % margin from every rule (--margin-pct "
                                               "10); the search at --margin-pct 0 finds no design on target either"), r.stderr
    r0 = CliRunner().invoke(main, ["design", "--corner-hz", "90000", "--samples", "30", "--margin-pct", "0",
                                   "-o", str(tmp_path / "x.yaml")])
    assert r0.exit_code == 1 and "--margin-pct" not in r0.stderr


def test_free_resin_alone_adds_the_resin_to_the_default_fields():
    base = api.load("3layer", mesh=False)
    alone = inverse.DesignRequest(corner_hz=600, free=["resin"]).frees(base)
    assert [f.path for f in alone] == [f.path for f in inverse.default_free(base, set())] + ["resin"]
    pinned = inverse.DesignRequest(corner_hz=600, free=["resin"], overrides=["gap_mm=2"]).frees(base)
    assert "gap_mm" not in [f.path for f in pinned] and "resin" in [f.path for f in pinned]
    with_other = inverse.DesignRequest(corner_hz=600, free=["resin", "length_mm=20..20"]).frees(base)
    assert [f.path for f in with_other] == ["resin", "length_mm"] and with_other[1].size == 1
