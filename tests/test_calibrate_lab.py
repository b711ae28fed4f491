"""pcprint calibrate and the lab data folder (docs/coupons.md): filled sheets made from a known
truth give that truth back within each fit's interval; the lab folder is found before the
shipped library, narrows the corner's interval, is named with its hash in reports, and is
read like a spec (a hostile file is a located exit 2)."""

from __future__ import annotations

import csv
import dataclasses
import functools
import io
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pcprint import api, datapath, printers, resins, slicing
from pcprint.calibrate import coupons as k
from pcprint.calibrate import lab
from pcprint.calibrate import params
from pcprint.calibrate import uncertainty
from pcprint.errors import SpecError
from pcprint.geometry import analytic
from pcprint import spec as pcprint_spec

DATE = "2026-12-25"
#: the truth the synthetic lab measures
TRUTH = {"delta_mm": 0.06, "closed_below_mm": 0.15, "wall_min_mm": 0.3, "tie_min_mm": 0.25, "scale_xy": 1.004,
         "scale_z": 0.997, "bore_offset_mm": -0.08, "viscosity_pa_s": 2.2, "modulus_pa": 7.0e6}


def blank_sheet(specimens: int = 5, resin: str = "flexible80a") -> str:
    setup = k.check_setup("form2", resin, 0.05, specimens)
    done = []
    for c in k.coupons(setup):
        nominal = dict(c.nominal)
        if c.family == "gap":
            d = pcprint_spec.parse_design(c.spec_text, f"{c.name}.yaml", mesh=False)
            nominal["fluid_mass_g"] = analytic.fluid_summary(d, None)["total_ml"] * d.fluid.density_kg_m3 / 1000
        done.append(k.Coupon(c.name, c.family, c.spec_text, c.probes, c.quantities, nominal))
    return k.sheet_text(setup, done, 1100.0, DATE)


def _mass(design, gap):
    d = params.substitute(design, {"layers.0.gap_mm": gap})
    return analytic.fluid_summary(d, None)["total_ml"] * design.fluid.density_kg_m3 / 1000


def filled_sheet(tmp_path: Path, *, seed: int = 1, specimens: int = 5, noise: float = 1.0, name="sheet.csv",
                 resin="flexible80a") -> Path:
    """The blank sheet with every `measured` cell filled from TRUTH plus measurement noise."""
    p = tmp_path / name
    p.write_text(_filled_text(seed, specimens, noise, resin), encoding="utf-8")
    return p


@functools.lru_cache(maxsize=None)  # a pure function of its arguments: made once per process
def _filled_text(seed: int, specimens: int, noise: float, resin: str) -> str:
    rng = np.random.default_rng(seed)
    lines = blank_sheet(specimens, resin).splitlines()
    head = [ln for ln in lines if ln.startswith("#")]
    rows = list(csv.reader(io.StringIO("\n".join(ln for ln in lines if not ln.startswith("#")))))
    coupons = {c.name: c for c in k.coupons(k.check_setup("form2", resin, 0.05, specimens))}
    designs = {}
    for row in rows[1:]:
        c = coupons[row[1]]
        q = row[3]
        if c.name not in designs:
            designs[c.name] = pcprint_spec.parse_design(c.spec_text, f"{c.name}.yaml", mesh=False)
        d = designs[c.name]
        if q == "fluid_mass_g":
            g = d.layers[0].gap_mm
            m = 0.0 if g <= TRUTH["closed_below_mm"] else _mass(d, g - TRUTH["delta_mm"])
            v = max(0.0, m + noise * rng.normal(0, 0.0005))  # a 0.5 mg balance
        elif q == "whole":
            v = 1 if d.layers[0].wall_mm >= TRUTH["wall_min_mm"] - 1e-9 else int(rng.random() < 0.3)
        elif q == "ties_whole":
            v = 8 if d.ties.diameter_mm >= TRUTH["tie_min_mm"] - 1e-9 else int(rng.integers(0, 8))
        elif q == "outer_diameter_mm":
            v = TRUTH["scale_xy"] * float(row[4]) + noise * rng.normal(0, 0.01)
        elif q == "length_mm":
            v = TRUTH["scale_z"] * float(row[4]) + noise * rng.normal(0, 0.01)
        elif q == "bore_diameter_mm":
            v = float(row[4]) + TRUTH["bore_offset_mm"] + noise * rng.normal(0, 0.01)
        else:
            v = TRUTH[q] * math.exp(noise * rng.normal(0, 0.03))
        row[7] = f"{v:.6g}"
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows(rows)
    return "\n".join(head) + "\n" + buf.getvalue()


def write_lab(tmp_path: Path, sheets, name="lab") -> Path:
    files, _ = api.calibrate([str(s) for s in sheets], date=DATE)
    out = tmp_path / name
    for rel, raw in files:
        (out / rel).parent.mkdir(parents=True, exist_ok=True)
        (out / rel).write_bytes(raw)
    return out


def within(fit, truth):
    lo, hi = fit["ci95"]
    return lo <= truth <= hi


# ---- the fits return the truth within their intervals ----------------------------------------
def test_the_fits_return_the_truth_within_their_intervals(tmp_path):
    fits = lab.fit_sheets(lab.read_sheets([str(filled_sheet(tmp_path))]))
    assert within(fits["gap_overcure_mm"], TRUTH["delta_mm"])
    assert fits["gap_overcure_mm"]["ci95"][1] - fits["gap_overcure_mm"]["ci95"][0] < 0.02
    # liquid = at least half the designed liquid: 0.15 mm is closed, 0.2 mm keeps (0.2 - 0.06) / 0.2 = 70 %
    assert fits["sealed_gap_min"]["value"] == 0.2 and fits["sealed_gap_min"]["ci95"] == [0.15, 0.2]
    assert fits["wall_supported_min"]["value"] == TRUTH["wall_min_mm"]
    assert fits["wall_supported_min"]["ci95"] == [0.25, 0.3]
    assert fits["tie_min_diameter_mm"]["value"] == TRUTH["tie_min_mm"]
    assert within(fits["scale_xy"], TRUTH["scale_xy"]) and within(fits["scale_z"], TRUTH["scale_z"])
    assert not within(fits["scale_xy"], 1.0)  # 0.4 % over 15 measurements of 0.01 mm: resolved
    assert within(fits["viscosity_pa_s"], TRUTH["viscosity_pa_s"])
    assert within(fits["modulus_pa"], TRUTH["modulus_pa"])
    assert fits["modulus_pa"]["specimens"] == 5
    # 7 rungs stay liquid, 5 prints of each: 35 points, 5 specimens (prints), not 35
    assert (fits["gap_overcure_mm"]["points"], fits["gap_overcure_mm"]["specimens"]) == (35, 5)
    assert (fits["scale_xy"]["points"], fits["scale_xy"]["specimens"]) == (15, 5)
    # spread: the between-specimen sd of ln (3 % drawn) times sqrt(1 + 1/5)
    assert 1.0 < fits["modulus_pa"]["spread_pct"] < 6.0
    # the floor: 1.96 x RMS of the bore deviations (0.08 mm bias, 0.01 mm noise) ~ 0.158 mm
    assert within(fits["dimensional_tolerance_floor"], 1.96 * math.hypot(0.08, 0.01))


def test_the_quantiles_are_student_t_and_chi_square():
    assert lab._t(4) == pytest.approx(2.776445105, rel=1e-9)  # tables: t(0.975, 4) = 2.776
    assert lab._chi2(0.975, 15) == pytest.approx(27.48839286, rel=1e-9)  # chi2(0.975, 15) = 27.49
    assert lab._chi2(0.025, 15) == pytest.approx(6.262137795, rel=1e-9)


def test_the_lognormal_fit_in_closed_form():
    """Three specimens: the geometric mean, the Student-t interval of the mean of ln and the
    spread of the next print, 100 sd(ln) sqrt(1 + 1/n) (not the sd alone: that is the spread
    of the specimens already measured, about 13 % narrower than the next print's at n = 3)."""
    x = np.array([4.0, 5.0, 6.5])
    ln = np.log(x)
    m, sd = ln.mean(), ln.std(ddof=1)
    half = 4.302652730 * sd / math.sqrt(3)  # tables: t(0.975, 2) = 4.303
    fit = lab._lognormal(x, "Pa")
    assert fit["value"] == pytest.approx(math.exp(m), rel=1e-12)
    assert fit["ci95"] == pytest.approx([math.exp(m - half), math.exp(m + half)], rel=1e-9)
    assert fit["spread_pct"] == pytest.approx(100.0 * sd * math.sqrt(4.0 / 3.0), rel=1e-12)
    assert fit["sd_ln"] == pytest.approx(sd, rel=1e-12) and fit["specimens"] == 3


def test_the_rms_bound_in_closed_form():
    """15 deviations: 1.96 x their RMS, its 95 % interval from the chi-square table's 2.5 % and
    97.5 % points at 15 degrees of freedom (6.262 and 27.49), the wider side above."""
    dev = np.linspace(-0.1, 0.12, 15)
    rms = math.sqrt(float(np.mean(dev ** 2)))
    got = lab._rms_bound(dev, 2.0, "mm", "deviation")
    assert got["value"] == pytest.approx(1.96 * rms * 2.0, rel=1e-12)
    assert got["ci95"] == pytest.approx([1.96 * rms * 2.0 * math.sqrt(15 / 27.48839286),
                                         1.96 * rms * 2.0 * math.sqrt(15 / 6.262137795)], rel=1e-8)
    assert lab._rms_bound(dev[:1], 1.0, "mm", "deviation") is None  # one deviation fixes no spread


def test_the_ceiling_allowance_is_the_largest_over_the_ladders_layer_heights():
    """Two ladders at 0.05 and 0.1 mm: the ceiling's steady growth Dp ln(E0 t / ((1 - t) Ec))
    = ratio h + Dp ln(t / (1 - t)) (t = exp(-h / Dp)) is larger at 0.05 mm for Dp 0.15 mm and
    ratio 2 (0.239 against 0.208 mm): the allowance is that larger one, its interval the range
    over the two constants' intervals."""
    d = pcprint_spec.load_design("3layer")
    m = slicing.exposure_model(d, printers.load_profile(d.printer))
    models = [dataclasses.replace(m, layer_height_mm=h) for h in (0.05, 0.1)]

    def closed(h, dp, ratio):
        t = math.exp(-h / dp)
        return ratio * h + dp * math.log(t / (1.0 - t))

    fits = {"penetration_depth_mm": {"value": 0.15, "ci95": [0.12, 0.19], "specimens": 5, "exposure_fit": {}},
            "cure_depth_ratio": {"value": 2.0, "ci95": [1.8, 2.2]}}
    got = lab._ceiling_allowance(fits, models)
    assert closed(0.05, 0.15, 2.0) > closed(0.1, 0.15, 2.0)
    assert got["value"] == pytest.approx(closed(0.05, 0.15, 2.0), rel=1e-9)
    corners = [max(closed(h, dp, r) for h in (0.05, 0.1)) for dp in (0.12, 0.19) for r in (1.8, 2.2)]
    lo, hi = got["ci95"]
    assert lo <= min(corners) + 1e-12 and hi == pytest.approx(max(corners), rel=1e-9)
    assert lo < got["value"] < hi and got["unit"] == "mm" and got["specimens"] == 5


def test_the_lognormal_interval_covers_the_truth_95_percent_of_the_time():
    """The interval's coverage over 400 synthetic labs of 4 specimens (binomial sd 1.1 %)."""
    rng = np.random.default_rng(7)
    hits = sum(within(lab._lognormal(5.0 * np.exp(rng.normal(0, 0.1, 4)), "Pa"), 5.0) for _ in range(400))
    assert 0.92 <= hits / 400 <= 0.98


def test_the_scale_interval_covers_the_truth_95_percent_of_the_time():
    rng = np.random.default_rng(3)
    d = np.array([8.0, 14.0, 23.0] * 2)
    hits = sum(within(lab._through_origin(d, 1.003 * d + rng.normal(0, 0.02, d.size)), 1.003) for _ in range(400))
    assert 0.92 <= hits / 400 <= 0.98


def test_a_single_specimen_fixes_no_spread(tmp_path):
    fits = lab.fit_sheets(lab.read_sheets([str(filled_sheet(tmp_path, specimens=1))]))
    assert "modulus_pa" not in fits and "viscosity_pa_s" not in fits  # no spread from one specimen
    assert fits["wall_supported_min"]["specimens"] == 1


def test_two_sheets_pool_their_specimens(tmp_path):
    a = filled_sheet(tmp_path, seed=1, specimens=3, name="a.csv")
    b = filled_sheet(tmp_path, seed=2, specimens=3, name="b.csv")
    fits = lab.fit_sheets(lab.read_sheets([str(a), str(b)]))
    assert fits["modulus_pa"]["specimens"] == 6


# ---- the round trip: sheet -> calibrate -> lab folder -> a narrower interval ------------------
SPEC = """pcprint: 1
name: labpart
printer: form2
resin: flexible80a
length_mm: 20
end_cap_mm: 1
core: {radius_mm: 4, bore_diameter_mm: 3}
layers: {count: 3, gap_mm: 2, wall_mm: 1}
ties: {per_ring: 8, rings: 3, diameter_mm: 0.8, stagger_deg: 0}
print: {orientation: axis-vertical, layer_height_mm: 0.05}
"""


def test_round_trip_gives_a_narrower_interval(tmp_path):
    folder = write_lab(tmp_path, [filled_sheet(tmp_path)])
    # under the paper's radius (lamella_mid), where the halving was measured (under the
    # default gap_mid the resin part's width goes 70.7 -> 35.7 %, just over half)
    paper = ["model.radius=lamella_mid"]
    shipped = api.parse(SPEC, "labpart.yaml", paper, mesh=False)
    before = uncertainty.corner_interval(shipped, samples=300)
    with datapath.using(api.open_lab([str(folder)])):
        entry = resins.get("flexible80a")
        assert entry.file == str(folder / "resins" / "flexible80a.yaml")
        assert entry.values["modulus_pa"].confidence == "M" and entry.values["viscosity_pa_s"].confidence == "M"
        assert math.isclose(entry.modulus_pa, lab.fit_sheets(lab.read_sheets([str(tmp_path / "sheet.csv")]))
                            ["modulus_pa"]["value"])
        prof = printers.load_profile("form2")
        assert prof.limit("dimensional_tolerance_pct").confidence == "M"
        assert prof.value("wall_supported_min") == TRUTH["wall_min_mm"]
        measured = api.parse(SPEC, "labpart.yaml", paper, mesh=False)
        after = uncertainty.corner_interval(measured, samples=300)
    assert math.isclose(params.get_value(measured, "lamella_material.modulus_pa"), entry.modulus_pa)
    rows = {r["path"]: r for r in after["sources"]["resin_values"]}
    assert rows["lamella_material.modulus_pa"]["confidence"] == "M"
    assert rows["lamella_material.modulus_pa"]["percent"] < 6.0  # the measured spread, not a tag's 5-50 %
    # U viscosity (50 %) and I modulus (20 %) before; a few percent measured after
    assert after["parts"]["resin"]["spread_pct"] < 0.5 * before["parts"]["resin"]["spread_pct"]
    assert after["spread_pct"] < before["spread_pct"]
    # outside the block: the shipped entry again
    assert resins.get("flexible80a").file == "flexible80a.yaml"


@pytest.mark.slow
def test_a_report_names_the_lab_entries_and_their_hashes(tmp_path):
    folder = write_lab(tmp_path, [filled_sheet(tmp_path)])
    spec = tmp_path / "labpart.yaml"
    spec.write_text(SPEC, encoding="utf-8")
    manifest = json.loads(json.dumps(lab.open_folder(folder)))
    r = subprocess.run([sys.executable, "-m", "pcprint", "--data-dir", str(folder), "response", str(spec), "--json"],
                       capture_output=True, text=True, env={**os.environ, "PCPRINT_DATA_DIR": ""})
    assert r.returncode == 0, r.stderr
    rep = json.loads(r.stdout)
    rep = rep[0] if isinstance(rep, list) else rep
    used = {e["library"]: e for e in rep["lab"]["entries"]}
    assert used["resins"]["sha256"] == manifest["entries"]["resins/flexible80a.yaml"]["sha256"]
    assert used["printers"]["sha256"] == manifest["entries"]["printers/form2.yaml"]["sha256"]
    assert used["resins"]["date"] == DATE and used["resins"]["specimens"] == 5
    # the same through the environment variable; without either, no lab key
    r2 = subprocess.run([sys.executable, "-m", "pcprint", "response", str(spec), "--json"], capture_output=True,
                        text=True, env={**os.environ, "PCPRINT_DATA_DIR": str(folder)})
    assert r2.returncode == 0 and "lab" in (json.loads(r2.stdout)[0] if r2.stdout.startswith("[") else json.loads(r2.stdout))
    r3 = subprocess.run([sys.executable, "-m", "pcprint", "response", str(spec), "--json"], capture_output=True,
                        text=True, env={**os.environ, "PCPRINT_DATA_DIR": ""})
    assert "lab" not in (json.loads(r3.stdout)[0] if r3.stdout.startswith("[") else json.loads(r3.stdout))


# ---- a lab folder is read like a spec --------------------------------------------------------
def _error(fn, *a, **kw) -> str:
    with pytest.raises(SpecError) as e:
        fn(*a, **kw)
    assert e.value.exit_code == 2
    return str(e.value)


def test_an_edited_entry_is_refused_with_its_key(tmp_path):
    folder = write_lab(tmp_path, [filled_sheet(tmp_path)])
    f = folder / "resins" / "flexible80a.yaml"
    f.write_text(f.read_text().replace("value: 7", "value: 9", 1), encoding="utf-8")
    assert _error(lab.open_folder, folder) == (
        f"{folder / 'lab.yaml'}: entries.resins/flexible80a.yaml.sha256: resins/flexible80a.yaml differs from the "
        "file pcprint calibrate wrote (the entry as written (calibrate again rather than edit it))")


def test_a_file_the_manifest_does_not_list_is_refused(tmp_path):
    folder = write_lab(tmp_path, [filled_sheet(tmp_path)])
    (folder / "resins" / "clear.yaml").write_text("resin: 1\n", encoding="utf-8")
    assert _error(lab.open_folder, folder) == (
        f"{folder / 'resins' / 'clear.yaml'}: not in the lab folder's manifest (only the files lab.yaml lists)")


def test_a_broken_manifest_is_located(tmp_path):
    folder = write_lab(tmp_path, [filled_sheet(tmp_path)])
    (folder / "lab.yaml").write_text("lab: 1\ndate: [\n", encoding="utf-8")
    msg = _error(lab.open_folder, folder)
    assert msg.startswith(f"{folder / 'lab.yaml'}:3:1: invalid YAML")
    (folder / "lab.yaml").write_text("lab: 2\n", encoding="utf-8")
    assert _error(lab.open_folder, folder) == f"{folder / 'lab.yaml'}: lab: unsupported lab folder format 2 (lab: 1)"


def test_a_hostile_entry_is_refused_by_the_entry_parser(tmp_path):
    """An entry whose hash the attacker also updated still goes through the resin parser."""
    import hashlib
    folder = write_lab(tmp_path, [filled_sheet(tmp_path)])
    f = folder / "resins" / "flexible80a.yaml"
    text = f.read_text().replace("confidence: M", "confidence: X", 1)
    f.write_text(text, encoding="utf-8")
    m = (folder / "lab.yaml").read_text()
    old = lab.open_folder.__globals__["yaml"].YAML(typ="safe", pure=True).load(m)["entries"]["resins/flexible80a.yaml"]["sha256"]
    (folder / "lab.yaml").write_text(m.replace(old, hashlib.sha256(text.encode()).hexdigest()), encoding="utf-8")
    msg = _error(lab.open_folder, folder)
    assert msg.startswith(f"{f}: values.") and msg.endswith("bad confidence 'X' (one of P, S, I, U, M)")


def test_a_folder_without_a_manifest_is_not_a_lab(tmp_path):
    assert _error(lab.open_folder, tmp_path) == (
        f"{tmp_path}: not a lab data folder: no lab.yaml (a folder written by pcprint calibrate)")
    assert _error(lab.open_folder, tmp_path / "nope") == (
        f"--data-dir: no such folder: {tmp_path / 'nope'} (a lab data folder written by pcprint calibrate)")


def _cli(*args, env_dir: str = "") -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "pcprint", *args], capture_output=True, text=True,
                          env={**os.environ, "PCPRINT_DATA_DIR": env_dir})


@pytest.mark.slow
def test_the_command_line_refuses_a_bad_data_dir_in_one_line(tmp_path):
    r = _cli("--data-dir", str(tmp_path / "nope"), "resins")
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr == f"Error: --data-dir: no such folder: {tmp_path / 'nope'} (a lab data folder written by pcprint calibrate)\n"
    r = _cli("resins", env_dir=str(tmp_path))
    assert r.returncode == 2
    assert r.stderr == f"Error: {tmp_path}: not a lab data folder: no lab.yaml (a folder written by pcprint calibrate)\n"


# ---- sheets are read like a spec --------------------------------------------------------------
def _edit(tmp_path, old, new, count=1) -> Path:
    p = filled_sheet(tmp_path)
    text = p.read_text()
    assert old in text
    p.write_text(text.replace(old, new, count), encoding="utf-8")
    return p


def _line_of(p: Path, needle: str) -> int:
    return next(i for i, ln in enumerate(p.read_text().splitlines(), 1) if needle in ln)


def test_sheet_errors_name_file_line_and_column(tmp_path):
    p = filled_sheet(tmp_path)
    rows = p.read_text().splitlines()
    n = _line_of(p, "reference,1,modulus_pa")
    rows[n - 1] = rows[n - 1].rsplit(",", 2)[0] + ",7e6 Pa,"
    p.write_text("\n".join(rows) + "\n")
    assert _error(lab.read_sheets, [str(p)]) == (
        f"{p}:{n}: measured: '7e6 Pa' is not a number (the measured modulus_pa in Pa)")


def test_a_changed_nominal_is_refused(tmp_path):
    p = _edit(tmp_path, "dim-small,1,outer_diameter_mm,8,", "dim-small,1,outer_diameter_mm,8.5,")
    n = _line_of(p, "dim-small,1,outer_diameter_mm")
    assert _error(lambda: lab.fit_sheets(lab.read_sheets([str(p)]))) == (
        f"{p}:{n}: nominal: nominal 8.5 mm, but dim-small is 8 mm (the sheet's nominal as pcprint coupons wrote it)")


def test_a_repeated_row_and_an_unknown_part_are_refused(tmp_path):
    p = filled_sheet(tmp_path)
    lines = p.read_text().splitlines()
    n = _line_of(p, "wall-0p2,1,whole")
    lines.append(lines[n - 1])
    p.write_text("\n".join(lines) + "\n")
    assert _error(lab.read_sheets, [str(p)]) == (
        f"{p}:{len(lines)}: specimen: wall-0p2 specimen 1 whole is given twice (line {n}) "
        "(one row per part, specimen and quantity)")
    q = _edit(tmp_path, "wall,wall-0p2,", "wall,wall-0p21,")
    assert _error(lab.read_sheets, [str(q)]).startswith(f"{q}:{_line_of(q, 'wall-0p21')}: part: no coupon 'wall-0p21'")


def test_a_whole_must_be_0_or_1_and_the_first_line_is_the_format(tmp_path):
    p = filled_sheet(tmp_path)
    text = p.read_text().replace("# pcprint coupons sheet 1\n", "")
    p.write_text(text)
    assert _error(lab.read_sheets, [str(p)]) == (
        f"{p}:1: not a pcprint coupons sheet (a first line '# pcprint coupons sheet 1' (the sheet pcprint coupons "
        "writes))")


def test_sheets_of_two_setups_are_refused(tmp_path):
    a = filled_sheet(tmp_path, name="a.csv")
    b = filled_sheet(tmp_path, name="b.csv", resin="clear")
    msg = _error(lab.read_sheets, [str(a), str(b)])
    assert msg.startswith(f"{b}:2: a sheet of form2/clear/0.05 mm (the setup of {a}: form2/flexible80a/0.05 mm")


def test_the_work_is_counted_before_it_starts(tmp_path, monkeypatch):
    p = filled_sheet(tmp_path)
    monkeypatch.setattr(lab, "MAX_ROWS", 100)
    assert _error(lab.read_sheets, [str(p)]) == f"{p}: more than 100 rows over the sheets (at most 100)"
    monkeypatch.setattr(lab, "MAX_SHEETS", 2)
    assert _error(lab.read_sheets, [str(p)] * 3) == "SHEET.csv: 3 sheets (at most 2)"


def test_a_sheet_must_be_a_regular_file(tmp_path):
    assert _error(lab.read_sheets, ["/dev/zero"]) == "/dev/zero: not a regular file (a filled sheet (a CSV file))"
    assert _error(lab.read_sheets, [str(tmp_path / "none.csv")]).startswith(
        f"{tmp_path / 'none.csv'}: cannot read the sheet: No such file or directory")


@pytest.mark.slow
def test_calibrate_cli_writes_the_folder_or_nothing(tmp_path):
    p = filled_sheet(tmp_path)
    out = tmp_path / "lab"
    r = _cli("calibrate", str(p), "-o", str(out), "--date", DATE, "--json")
    assert r.returncode == 0, r.stderr
    manifest = json.loads(r.stdout)
    assert sorted(manifest["entries"]) == ["printers/form2.yaml", "resins/flexible80a.yaml"]
    assert sorted(str(f.relative_to(out)) for f in out.rglob("*") if f.is_file()) == [
        "lab.yaml", "printers/form2.yaml", "resins/flexible80a.yaml"]
    assert "modulus_pa" in r.stderr and "95 %" in r.stderr
    quiet = _cli("calibrate", str(p), "-o", str(tmp_path / "lab-q"), "-q")
    assert quiet.returncode == 0 and quiet.stderr == "" and (tmp_path / "lab-q" / "lab.yaml").is_file()
    # again into the same folder: refused, nothing changed
    before = (out / "lab.yaml").read_bytes()
    r = _cli("calibrate", str(p), "-o", str(out))
    assert r.returncode == 2 and r.stderr == f"Error: {out}: exists and is not an empty folder (a new or empty folder for -o)\n"
    assert (out / "lab.yaml").read_bytes() == before
    # a bad sheet: exit 2, no folder
    bad = _edit(tmp_path, "reference,1,modulus_pa,", "reference,1,modulus,")
    r = _cli("calibrate", str(bad), "-o", str(tmp_path / "lab2"))
    assert r.returncode == 2 and r.stderr.startswith(f"Error: {bad}:") and not (tmp_path / "lab2").exists()


def test_the_shipped_synthetic_sheet_is_the_one_this_test_makes(tmp_path):
    shipped = Path(__file__).resolve().parent.parent / "examples" / "coupons-sheet-synthetic.csv"
    assert shipped.read_text(encoding="utf-8") == filled_sheet(tmp_path).read_text(encoding="utf-8")


def test_resins_show_names_the_lab_entry(tmp_path):
    from click.testing import CliRunner

    from pcprint.cli import main
    folder = write_lab(tmp_path, [filled_sheet(tmp_path)])
    try:
        r = CliRunner().invoke(main, ["--data-dir", str(folder), "resins", "show", "flexible80a", "--json"],
                               env={"PCPRINT_DATA_DIR": ""})
    finally:
        datapath.set_dirs(())  # the command set the process's folders
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["values"]["modulus_pa"]["confidence"] == "M" and d["values"]["modulus_pa"]["state"] == "green"
    assert d["sources"]["LAB"]["date"] == DATE and d["sources"]["LAB"]["specimens"] == 5
    assert d["lab"]["sha256"] == lab.open_folder(folder)["entries"]["resins/flexible80a.yaml"]["sha256"]
    assert "lab" not in api.resin("flexible80a")  # the process's folders are reset: the shipped entry
