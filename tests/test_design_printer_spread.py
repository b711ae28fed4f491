"""The stop band and the peak limit held across the printer's part of the interval
(pcprint.inverse.printer_worst, docs/printing.md section 9): the first-order worse end
against an independent Monte Carlo of the printer's part (the interval's own draws of the
sizes, the exposure constants drawn here, each part printed by the closed form), and
``pcprint design``'s default design against the same draws and against the full slice of
its worst point; with the check removed, the default 600 Hz design does not hold."""

from __future__ import annotations

import dataclasses
import json
import math
import re

import numpy as np
import pytest

from conftest import cli_in
from pcprint import api, checks, inverse
from pcprint.calibrate import params as cal_params
from pcprint.calibrate import uncertainty as U
from pcprint.inverse import printer_worst, solve
from pcprint.inverse.evaluate import Evaluator
from pcprint.inverse.space import Space, parse_free
from pcprint.physics import response, sweep
from pcprint.slicing import fast


def _printer_draws(design, n: int, seed: int):
    """n draws of the printer's part of ``design``'s interval, independently of the module
    under test: the sizes as the corner interval draws them (its spreads, its sampler, the
    spec-path substitution), Dp and the cure-depth ratio lognormal with the spreads the
    interval states; each draw printed by the closed form. Returns the printed designs."""
    spreads, about = U.robust_spreads(design)
    sizes = spreads[about["n_resin"]:]
    drawn, _, _ = U.sample_designs(design, sizes, n, seed)
    rows = {r["constant"]: r["percent"] / 100.0 for r in U.exposure_spreads(design)}
    model = api.exposure(design)
    z = np.random.default_rng([seed, 7]).standard_normal((len(drawn), 2))
    out = []
    for d, (z_dp, z_ratio) in zip(drawn, z):
        m = dataclasses.replace(model, penetration_depth_mm=model.penetration_depth_mm * math.exp(rows["penetration_depth_mm"] * z_dp),
                                cure_depth_ratio=model.cure_depth_ratio * math.exp(rows["cure_depth_ratio"] * z_ratio))
        printed, _ = fast.as_printed(d, m)
        assert printed is not None
        out.append(printed)
    return out


def _levels_at(designs, freq_hz: float) -> np.ndarray:
    """|T| [dB] of each design at ``freq_hz``."""
    rs = sweep.respond_many(designs, np.array([freq_hz / 2.0, freq_hz, 2.0 * freq_hz]))
    return np.array([r.db[1] for r in rs])


def _worst_of(design, corner_hz: float):
    profile = checks.resolve_profile(design)
    target = inverse.Target(kind="corner", corner_hz=corner_hz, stopbands=(inverse.Stopband(20.0, ratio=0.1),))
    ev = Evaluator(Space(design, [parse_free("gap_mm=0.5..3")]), target, "diameter",
                   printed=fast.PrintedGeometry(profile))
    model = ev.printed.model(design)
    params = printer_worst.parameters(design, model, profile, api._printer_spread())
    return printer_worst.worst(ev, design, model, params), params


def test_first_order_worse_end_agrees_with_a_monte_carlo_of_the_printer_part():
    d = api.load("3layer", mesh=False)
    printed, _ = fast.as_printed(d, api.exposure(d))
    corner = api.respond(printed).corner_hz
    w, params = _worst_of(d, corner)
    # every printed size and the two exposure constants that move the printed geometry
    names = [p.name for p in params]
    assert names[-2:] == ["penetration_depth_mm", "cure_depth_ratio"]
    assert set(names[:-2]) == {p for p, _ in U.printed_sizes(d)}
    sb = w["stopbands"][0]
    f = corner / 10.0
    assert sb["freq_hz"] == pytest.approx(f)
    nominal = -_levels_at([printed], f)[0]
    # the Monte Carlo's 2.5th percentile of the attenuation (its 97.5th of the level)
    mc = -np.percentile(_levels_at(_printer_draws(d, 400, seed=3), f), 97.5)
    spread_mc, spread_fo = nominal - mc, nominal - sb["worst_printer_db"]
    assert spread_fo > 0.3  # the spread is real: a good part of a dB at a tenth of the corner
    # first order agrees with 400 draws to within their error (about 7 % of the spread) and
    # the linearisation's, and is not the optimistic one by more than that
    assert spread_fo == pytest.approx(spread_mc, rel=0.12), (spread_fo, spread_mc)
    assert sb["spread_db"] == pytest.approx(spread_fo)
    assert sb["worst_printer_margin_db"] == pytest.approx(sb["worst_printer_db"] - 20.0)
    assert set(sb["at"]) == set(names)


def test_sizes_are_set_as_the_spec_loader_sets_them():
    d = api.load("3layer", mesh=False)
    values = {p: v * 1.01 for p, v in U.printed_sizes(d)}
    assert printer_worst.with_sizes(d, values) == cal_params.substitute(d, values)


# ---- pcprint design's default -----------------------------------------------------------------
def _design(tmp_path, hz: str, *extra):
    r = cli_in(tmp_path, "design", "--corner-hz", hz, "--samples", "100", "-o", "d.yaml", "--json", *extra)
    return r


@pytest.fixture(scope="module")
def held_600(tmp_path_factory):
    folder = tmp_path_factory.mktemp("held")
    r = _design(folder, "600")
    assert r.exit_code == 0, r.output
    return folder / "d.yaml", json.loads(r.stdout), r.stderr


def _check_holds(path, out, *, expect: bool):
    """The written design's printed part across the printer's spread, measured independently:
    the 2.5th percentile of its attenuation at a tenth of the target over 400 draws."""
    d = api.load(str(path), mesh=False)
    f = 60.0
    att = -np.percentile(_levels_at(_printer_draws(d, 400, seed=11), f), 97.5)
    if expect:
        assert att >= 20.0 - 0.05, att  # 0.05 dB: the 400 draws' error at the 2.5th percentile
    else:
        assert att < 20.0 - 0.05, att
    return att


@pytest.mark.slow
def test_default_design_holds_the_stop_band_across_the_printer_spread(held_600):
    path, out, err = held_600
    sb = out["curve"]["stopbands"][0]
    assert sb["freq_hz"] == pytest.approx(60.0)
    assert sb["worst_printer_db"] >= 20.0 and sb["worst_printer_margin_db"] >= 0.0
    assert sb["attenuation_db"] - sb["worst_printer_db"] > 0.3
    assert out["curve"]["worst_printer_peak_db"] <= 1.0
    spread = out["curve"]["printer_spread"]
    assert spread["holds"] and spread["beta"] == pytest.approx(1.959964, abs=1e-6)
    line = next(ln for ln in err.splitlines() if ln.startswith("across the printer's spread"))
    assert f"{sb['worst_printer_db']:.1f} dB at 60 Hz" in line
    head = [ln[2:] for ln in path.read_text().splitlines() if ln.startswith("# ")]
    line = next(ln for ln in head if ln.startswith("across the printer's spread (its tolerance and exposure "))
    assert f"attenuation {sb['worst_printer_db']:.2f} dB at 60 Hz (margin {sb['worst_printer_margin_db']:+.2f} dB)" in line
    _check_holds(path, out, expect=True)


@pytest.mark.slow
def test_the_worst_point_holds_by_the_full_slice(held_600):
    """The design point of the stop band (every size and exposure constant where the JSON
    says), built and sliced in full: its printed curve keeps the stop band."""
    path, out, _ = held_600
    at = out["curve"]["printer_spread"]["stopbands"][0]["at"]
    d = api.load(str(path))
    moved = cal_params.substitute(d, {k: v for k, v in at.items() if k not in printer_worst.EXPOSURE})
    model = dataclasses.replace(api.exposure(d), **{k: at[k] for k in printer_worst.EXPOSURE})
    sliced = api.slice_part(api.build(moved), model, checks.resolve_profile(d))
    a, resp = api.as_printed_response(moved, sliced=sliced, freq_hz=np.array([30.0, 60.0, 120.0]))
    # the closed form's worst against the full slice's: within the closed form's agreement
    # on the corner (1 %, tests/test_design_printed.py), about 0.1 dB here
    assert -resp.db[1] >= 20.0 - 0.15, resp.db[1]
    assert -resp.db[1] == pytest.approx(out["curve"]["stopbands"][0]["worst_printer_db"], abs=0.15)


@pytest.mark.slow
def test_without_the_check_the_default_design_breaks_across_the_spread(tmp_path, monkeypatch):
    """The check removed (the spread handed down without the exposure constants: the search
    holds the constraints at the nominal printed part only), the 600 Hz winner keeps its
    20 dB as printed but not across the printer's spread."""
    spread = api._printer_spread()
    monkeypatch.setattr(api, "_printer_spread", lambda: dataclasses.replace(spread, exposure_spreads=None))
    r = _design(tmp_path, "600")
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    assert "printer_spread" not in out["curve"]
    assert out["curve"]["stopbands"][0]["attenuation_db"] >= 20.0
    _check_holds(tmp_path / "d.yaml", out, expect=False)


@pytest.mark.slow
def test_margin_zero_holds_the_nominal_only_and_an_unheld_target_names_the_flag(tmp_path):
    r0 = _design(tmp_path, "600", "--margin-pct", "0", "-q")
    assert r0.exit_code == 0, r0.output
    assert "printer_spread" not in json.loads(r0.stdout)["curve"]
    # 300 Hz is below the reach held across the spread (the lowest target whose design holds the
    # stop band at the worse end of the printer's spread is above it)
    r = cli_in(tmp_path, "design", "--corner-hz", "300", "--samples", "100", "-o", "low.yaml")
    assert r.exit_code == 1 and not (tmp_path / "low.yaml").exists()
    lines = r.stderr.strip().splitlines()
    m = re.fullmatch(r"Error: 300 Hz is out of reach \(below the lowest reachable target, ([0-9.]+) Hz\)", lines[0])
    assert m and float(m.group(1)) > 300, lines[0]
    text = " ".join(" ".join(lines).split())
    assert f"reachable: {m.group(1)} Hz to " in text and "held across the printer's spread" in text
    assert "--margin-pct 0 (the constraints held on the nominal printed part only)" in text, text
