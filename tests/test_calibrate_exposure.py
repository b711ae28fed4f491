"""The effective Dp and cure-depth ratio of the slicer's model from the sealed-gap ladder
(docs/coupons.md section 3): sheets whose weighed liquids are made by the slicer's closed form
from a known truth give it back within the fit's interval; a second ladder at another layer
height separates what one ladder leaves to the prior; the lab folder carries both values to the
exposure model, the as-printed corner and its interval."""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
from pathlib import Path

import numpy as np
import pytest

from conftest import cli_in
from pcprint import api, datapath, printers, resins, slicing
from pcprint.calibrate import coupons as k
from pcprint.calibrate import exposure_fit as ef
from pcprint.calibrate import lab
from pcprint.calibrate import uncertainty
from pcprint.errors import SpecError
from pcprint.geometry import analytic
from pcprint.physics import response
from pcprint.slicing import fast
from pcprint import spec as pcprint_spec

DATE = "2026-12-25"
#: the truth the synthetic lab prints with: a less penetrating resin, more exposure than the
#: library's placeholders (Dp 0.15 mm, ratio 2.0)
TRUTH_DP_MM, TRUTH_RATIO = 0.08, 3.0
#: one weighed liquid's scatter between specimens (g): six times the balance's 0.5 mg
NOISE_G = 0.003


def gap_sheet(layer_height_mm: float, *, dp=TRUTH_DP_MM, ratio=TRUTH_RATIO, seed=1, specimens=5,
              noise=NOISE_G) -> str:
    """A sheet of pcprint coupons at this layer height with the sealed-gap ladder's liquids
    filled from the slicer's closed form at (dp, ratio) plus noise; every other row empty."""
    setup = k.check_setup("form2", "flexible80a", layer_height_mm, specimens)
    profile = printers.load_profile("form2")
    rng = np.random.default_rng(seed)
    done, truth = [], {}
    for c in k.coupons(setup):
        nominal = dict(c.nominal)
        if c.family == "gap":
            d = pcprint_spec.parse_design(c.spec_text, f"{c.name}.yaml", mesh=False)
            nominal["fluid_mass_g"] = analytic.fluid_summary(d, None)["total_ml"] * d.fluid.density_kg_m3 / 1000
            model = dataclasses.replace(slicing.exposure_model(d, profile), penetration_depth_mm=dp,
                                        cure_depth_ratio=ratio)
            cav = fast.cavities(d, model)[0]
            truth[c.name] = 0.0 if cav.cured_shut else cav.as_printed_volume_mm3 * d.fluid.density_kg_m3 * 1e-6
        done.append(k.Coupon(c.name, c.family, c.spec_text, c.probes, c.quantities, nominal))
    text = k.sheet_text(setup, done, 1100.0, DATE)
    lines = text.splitlines()
    head = [ln for ln in lines if ln.startswith("#")]
    rows = list(csv.reader(io.StringIO("\n".join(ln for ln in lines if not ln.startswith("#")))))
    for row in rows[1:]:
        if row[1] in truth:
            row[7] = f"{max(0.0, truth[row[1]] + rng.normal(0, noise)):.6g}"
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows(rows)
    return "\n".join(head) + "\n" + buf.getvalue()


def write(tmp_path: Path, name: str, text: str) -> str:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return str(p)


def write_lab(tmp_path: Path, sheets: list[str], name="lab") -> Path:
    files, _ = api.calibrate(sheets, date=DATE)
    out = tmp_path / name
    for rel, raw in files:
        (out / rel).parent.mkdir(parents=True, exist_ok=True)
        (out / rel).write_bytes(raw)
    return out


def corner(design) -> float:
    return response.corners([design])[0]


def within(fit, truth):
    lo, hi = fit["ci95"]
    return lo <= truth <= hi


def width_ln(fit):
    lo, hi = fit["ci95"]
    return math.log(hi / lo)


@pytest.fixture(scope="module")
def two_ladders(tmp_path_factory):
    d = tmp_path_factory.mktemp("ladders")
    one = write(d, "sheet-005.csv", gap_sheet(0.05))
    two = write(d, "sheet-010.csv", gap_sheet(0.1, seed=2))
    return one, two


@pytest.mark.slow
def test_one_ladder_contains_the_truth_and_two_separate_it(two_ladders):
    one, two = two_ladders
    f1 = lab.fit_sheets(lab.read_sheets([one]), uncertainty.exposure_spreads)
    f2 = lab.fit_sheets(lab.read_sheets([one, two]), uncertainty.exposure_spreads)
    for fits in (f1, f2):
        assert within(fits["penetration_depth_mm"], TRUTH_DP_MM)
        assert within(fits["cure_depth_ratio"], TRUTH_RATIO)
        assert fits["penetration_depth_mm"]["exposure_fit"]["separated"]
        # the fit moved off the prior (0.15 mm, 2.0): the data, not the library, set it
        assert not within(fits["cure_depth_ratio"], 2.0)
    # the second ladder (0.1 mm layers) narrows the Dp interval by more than half
    assert width_ln(f2["penetration_depth_mm"]) < 0.5 * width_ln(f1["penetration_depth_mm"])
    assert f2["penetration_depth_mm"]["exposure_fit"]["layer_heights_mm"] == [0.05, 0.1]
    assert f2["penetration_depth_mm"]["exposure_fit"]["rungs"] == 18
    # the over-cure width and the sealed-gap floor stay those of the first sheet's layer height
    assert f2["sealed_gap_min"] == f1["sealed_gap_min"]
    assert (f2["gap_overcure_mm"]["points"], f1["gap_overcure_mm"]["points"]) == (f1["gap_overcure_mm"]["points"],) * 2
    # the noise is the replicates' (5 specimens per rung): near the 3 mg drawn
    assert 0.002 < f2["penetration_depth_mm"]["exposure_fit"]["sigma_g"] < 0.004
    assert 0.6 < f2["penetration_depth_mm"]["exposure_fit"]["reduced_chi2"] < 1.5


@pytest.mark.slow
def test_the_lab_folder_carries_dp_and_ratio_to_the_as_printed_corner(tmp_path, two_ladders):
    folder = write_lab(tmp_path, list(two_ladders))
    fits = lab.fit_sheets(lab.read_sheets(list(two_ladders)), uncertainty.exposure_spreads)
    design = api.load("3layer", mesh=False)
    shipped_model = slicing.exposure_model(design, printers.load_profile(design.printer))
    shipped_corner = corner(fast.as_printed(design, shipped_model)[0])
    before = uncertainty.exposure_spreads(design)
    with datapath.using(api.open_lab([str(folder)])):
        entry = resins.get("flexible80a")
        prof = printers.load_profile("form2")
        assert entry.values["penetration_depth_mm"].confidence == "M"
        assert math.isclose(entry.penetration_depth_mm, fits["penetration_depth_mm"]["value"])
        assert prof.limit("cure_depth_ratio").confidence == "M"
        assert math.isclose(prof.value("cure_depth_ratio"), fits["cure_depth_ratio"]["value"])
        # the table's ceiling allowance follows: the truth's growth at the coarser ladder (0.1 mm)
        assert prof.limit("z_overcure_allowance").confidence == "M"
        assert math.isclose(prof.value("z_overcure_allowance"), fits["z_overcure_allowance"]["value"])
        lab_design = api.load("3layer", mesh=False)
        model = slicing.exposure_model(lab_design, prof)
        assert (model.penetration_depth_mm, model.cure_depth_ratio) == (entry.penetration_depth_mm,
                                                                          prof.value("cure_depth_ratio"))
        lab_corner = corner(fast.as_printed(lab_design, model)[0])
        rows = {r["constant"]: r for r in uncertainty.exposure_spreads(lab_design)}
    truth_growth = dataclasses.replace(shipped_model, penetration_depth_mm=TRUTH_DP_MM, cure_depth_ratio=TRUTH_RATIO,
                                       layer_height_mm=0.1).steady_overcure_mm()
    assert within(fits["z_overcure_allowance"], truth_growth)
    # the same corner as the truth's own model gives, to the fit's precision
    truth_model = dataclasses.replace(shipped_model, penetration_depth_mm=TRUTH_DP_MM, cure_depth_ratio=TRUTH_RATIO)
    truth_corner = corner(fast.as_printed(design, truth_model)[0])
    assert abs(lab_corner / truth_corner - 1) < 0.005
    # and the placeholders' corner is off by four times the fit's precision and more (2.7 % under
    # the default model.radius gap_mid, 4 % under lamella_mid)
    assert abs(shipped_corner / truth_corner - 1) > 0.02
    # the interval draws the measured spreads, not the tags' 50 % (U) and 20 % (I)
    old = {r["constant"]: r for r in before}
    assert old["penetration_depth_mm"]["percent"] == 50.0 and old["cure_depth_ratio"]["percent"] == 20.0
    assert rows["penetration_depth_mm"]["confidence"] == "M" and rows["penetration_depth_mm"]["percent"] < 10.0
    assert rows["cure_depth_ratio"]["confidence"] == "M" and rows["cure_depth_ratio"]["percent"] < 10.0
    assert math.isclose(rows["penetration_depth_mm"]["percent"], fits["penetration_depth_mm"]["spread_pct"])


def test_a_second_sheet_at_another_layer_height_carries_only_the_gap_ladder(tmp_path):
    text = gap_sheet(0.1, noise=0.0)
    lines = text.splitlines()
    n = next(i for i, ln in enumerate(lines) if ln.startswith("wall,wall-0p2,1,whole"))
    cells = next(csv.reader([lines[n]]))
    cells[7] = "1"
    buf = io.StringIO()
    csv.writer(buf, lineterminator="").writerow(cells)
    lines[n] = buf.getvalue()
    first = write(tmp_path, "a.csv", gap_sheet(0.05, noise=0.0))
    second = write(tmp_path, "b.csv", "\n".join(lines) + "\n")
    with pytest.raises(SpecError) as e:
        lab.read_sheets([first, second])
    assert str(e.value) == (f"{second}:{n + 1}: measured: wall-0p2 measured on a sheet at 0.1 mm (only the "
                            "sealed-gap ladder at a layer height other than the first sheet's 0.05 mm (a second ladder "
                            "for the exposure fit); leave the other rows empty)")


def test_another_resin_is_still_refused(tmp_path):
    first = write(tmp_path, "a.csv", gap_sheet(0.05, noise=0.0))
    other = gap_sheet(0.05, noise=0.0).replace("# resin: flexible80a", "# resin: clear")
    with pytest.raises(SpecError, match="one calibration per printer, resin and layer"):
        lab.read_sheets([first, write(tmp_path, "b.csv", other)])


# ---- the roots: what the data cannot separate is reported, not hidden ---------------------------
class _Design:
    """A stand-in rung for the forward model below (the fit reads only the layer height)."""


def _rungs(n=6, specimens=4):
    model = type("M", (), {"layer_height_mm": 0.05})()
    return [ef.Rung(_Design(), model, 1100.0, tuple([0.0] * specimens)) for _ in range(n)]


def test_two_roots_are_both_reported_and_the_interval_covers_them(monkeypatch):
    """A forward model whose liquids depend on (ln Dp - a)(ln Dp - b) only: two exact roots
    in Dp, a = ln 0.04 and b = ln 0.5, the ratio unseen (the prior alone holds it)."""
    a, b = math.log(0.04), math.log(0.5)
    rng = np.random.default_rng(3)
    x = np.linspace(0.5, 1.5, 6)
    truth = 0.05 + 0 * x  # the liquid at either root

    def liquids(rungs, ln_dp, ln_ratio):
        return truth + 0.2 * (ln_dp - a) * (ln_dp - b) * x

    monkeypatch.setattr(ef, "liquids_g", liquids)
    rungs = [ef.Rung(r.design, r.model, r.density_kg_m3, tuple(truth[i] + rng.normal(0, 0.001, 4)))
             for i, r in enumerate(_rungs())]
    out = ef.fit(rungs, {"penetration_depth_mm": (0.15, 0.5), "cure_depth_ratio": (2.0, 0.2)})
    summary = out["penetration_depth_mm"]["exposure_fit"]
    consistent = [r for r in summary["roots"] if r["consistent"]]
    assert not summary["separated"] and len(consistent) == 2
    found = sorted(r["penetration_depth_mm"] for r in consistent)
    assert abs(found[0] / 0.04 - 1) < 0.05 and abs(found[1] / 0.5 - 1) < 0.05
    lo, hi = out["penetration_depth_mm"]["ci95"]
    assert lo < 0.04 and hi > 0.5  # both roots inside the one interval written
    # the ratio, which the data do not see, is the prior's: flagged, its interval the prior's 95 %
    r = out["cure_depth_ratio"]
    assert r["prior_bound"] and out["penetration_depth_mm"]["prior_bound"] is False
    assert 0.2 <= math.log(r["ci95"][1] / r["ci95"][0]) / (2 * 1.96) < 0.25


def test_the_pooled_sd_in_closed_form():
    """Rungs of 3, 2 and 1 specimens: the within-rung sums of squares (2 and 2) over their
    degrees of freedom (2 + 1; the single specimen adds none), sqrt(4 / 3)."""
    model = type("M", (), {"layer_height_mm": 0.05})()
    rungs = [ef.Rung(_Design(), model, 1100.0, g) for g in ((1.0, 2.0, 3.0), (4.0, 6.0), (9.0,))]
    assert ef._sigma(rungs) == (pytest.approx(math.sqrt(4.0 / 3.0), rel=1e-12), 3)
    assert ef._sigma(rungs[2:]) == (None, 0)


def test_no_replicates_take_the_scatter_about_the_fit(monkeypatch):
    monkeypatch.setattr(ef, "liquids_g", lambda rungs, ln_dp, ln_ratio: np.full(len(rungs), 0.02 + 0.01 * ln_dp))
    rungs = [ef.Rung(r.design, r.model, r.density_kg_m3, (0.02 + 0.01 * math.log(0.12) + e,))
             for r, e in zip(_rungs(), (0.004, -0.004, 0.002, -0.002, 0.0, 0.001))]
    out = ef.fit(rungs, {"penetration_depth_mm": (0.15, 0.5), "cure_depth_ratio": (2.0, 0.2)})
    s = out["penetration_depth_mm"]["exposure_fit"]
    assert s["sigma_from"] == "the scatter about the fit (no rung has two specimens)"
    # the rms about the best grid point, n - 2 degrees of freedom (never below the balance)
    assert s["sigma_g"] >= ef.BALANCE_SD_G


def test_a_ladder_the_model_cannot_explain_writes_no_exposure_constant(tmp_path):
    """The shipped synthetic sheet's liquids were made by a width-loss model, not by the
    slicer's: the fit says so (chi-square far above its 99.9 % point) and the lab folder keeps
    the library's Dp and ratio rather than two numbers that would hide the misfit."""
    sheet = Path(__file__).resolve().parent.parent / "examples" / "coupons-sheet-synthetic.csv"
    files, manifest = api.calibrate([str(sheet)], date=DATE)
    ex = manifest["fits"]["penetration_depth_mm"]["exposure_fit"]
    assert not ex["model_fits"] and ex["chi2"] > 10 * ex["chi2_999"]
    text = dict(files)
    assert b"confidence: M" in text["resins/flexible80a.yaml"]  # the viscosity and modulus, measured
    assert "penetration_depth_mm" not in manifest["entries"]["resins/flexible80a.yaml"]["values"]
    assert "cure_depth_ratio" not in manifest["entries"]["printers/form2.yaml"]["limits"]


def test_the_summary_says_which_fits_the_lab_folder_holds(tmp_path):
    """Each fit's line names the entry it went into, or says it is only reported: the
    exposure constants the model cannot explain, and the ceiling allowance made from them,
    are not in the folder, and the line says so, as do the scales (lab.yaml only)."""
    sheet = Path(__file__).resolve().parent.parent / "examples" / "coupons-sheet-synthetic.csv"
    r = cli_in(tmp_path, "calibrate", str(sheet), "-o", "lab", "--date", DATE, "--json")
    assert r.exit_code == 0, r.output
    lines = {ln.split()[0]: ln for ln in r.stderr.splitlines() if ln.startswith("  ") and "95 %" in ln}
    written = {k: rel for rel, e in json.loads(r.stdout)["entries"].items()
               for k in (*e.get("values", {}), *e.get("limits", {}))}
    assert len(lines) == 14 and len(written) == 8  # clearance_min: the sealed-gap fit's second entry
    for name, line in lines.items():
        assert line.endswith(f"specimens; {written[name]})" if name in written else "specimens; reported only, not written)"), line
    for name in ("penetration_depth_mm", "cure_depth_ratio", "z_overcure_allowance", "scale_xy"):
        assert name not in written and lines[name].endswith("reported only, not written)")
    assert lines["modulus_pa"].endswith("; resins/flexible80a.yaml)")
    assert lines["sealed_gap_min"].endswith("; printers/form2.yaml)")
    assert ("Dp, the cure-depth ratio and the ceiling allowance they give (z_overcure_allowance) are not written to "
            "the lab folder") in r.stderr

