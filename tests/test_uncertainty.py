"""--uncertainty: the Monte Carlo interval holds the nominal corner, shrinks with the
spread, matches the linear (elasticity) prediction for small spreads; CLI and JSON keys."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from conftest import cli_in
from pcprint import api

SPREADS = ("fluid.viscosity_pa_s", "lamella_material.modulus_pa")


@pytest.fixture(scope="module")
def d3():
    return api.load("3layer", mesh=False)


def test_interval_holds_the_nominal_and_shrinks_with_the_spread(d3):
    nominal = api.respond(d3).corner_hz
    widths = []
    for pct in (20, 10, 5):
        u = api.uncertainty(d3, [f"{p}={pct}%" for p in SPREADS], samples=400, seed=1)
        lo, hi = u.corner_hz_ci95
        assert lo < nominal < hi
        widths.append(math.log(hi / lo))
    assert widths[0] > widths[1] > widths[2]
    assert widths[1] / widths[2] == pytest.approx(2.0, rel=0.15)  # proportional for small spreads


def test_small_spread_matches_the_elasticities(d3):
    """With 2 % spreads, ln f_c is linear in ln p: its sd is sqrt(sum (e_i s_i)^2)."""
    e = {r["path"]: r["corner_elasticity"] for r in api.sensitivity(d3).rows}
    u = api.uncertainty(d3, [f"{p}=±2%" for p in SPREADS], samples=2000, seed=2)
    sd = float(np.std(np.log(u.corners)))
    assert sd == pytest.approx(math.hypot(e[SPREADS[0]] * 0.02, e[SPREADS[1]] * 0.02), rel=0.06)


def test_same_seed_same_numbers(d3):
    a = api.uncertainty(d3, ["fluid.viscosity_pa_s=+-20%"], samples=50, seed=7)
    b = api.uncertainty(d3, ["fluid.viscosity_pa_s=20%"], samples=50, seed=7)
    assert a.corner_hz_ci95 == b.corner_hz_ci95


def test_normal_draws_are_clipped_into_the_field(d3):
    u = api.uncertainty(d3, ["lamella_material.poisson_ratio=20%"], samples=200, seed=0)
    assert u.spreads[0].distribution == "normal" and u.clipped > 0 and u.used == 200


def test_cli_response_json_and_band_plot(tmp_path):
    res = cli_in(tmp_path, "response", "3layer", "--uncertainty", "fluid.viscosity_pa_s=20%", "--uncertainty",
                 "lamella_material.modulus_pa=15%", "--samples", "200", "--plot", "band.png", "--json")
    assert res.exit_code == 0, res.stderr
    r = json.loads(res.stdout)[0]["response"]
    lo, hi = r["corner_hz_ci95"]
    assert lo < r["corner_hz"] < hi
    assert r["uncertainty"]["samples"] == 200 and r["uncertainty"]["parameters"][0]["distribution"] == "lognormal"
    assert (tmp_path / "band.png").read_bytes()[:4] == b"\x89PNG"
    assert "-3 dB point 95 % interval" in res.stderr


def test_bode_shades_the_band(d3):
    from pcprint.io.plots import bode

    u = api.uncertainty(d3, ["fluid.viscosity_pa_s=20%"], samples=50)
    h = bode([api.respond(d3)], bands=[u])
    assert len(h["uncertainty"]) == 1


@pytest.mark.parametrize("opt, message", [
    ("fluid.viscosity_pa_s=20", "Error: --uncertainty fluid.viscosity_pa_s=20: '20' is not a percentage "
                                "(PATH=X% with 0 < X <= 100, e.g. fluid.viscosity_pa_s=20% (also ±20%))"),
    ("fluid.viscosity_pa_s=0%", "Error: --uncertainty fluid.viscosity_pa_s=0%: '0%' is not a spread "
                                "(PATH=X% with 0 < X <= 100, e.g. fluid.viscosity_pa_s=20% (also ±20%))"),
    ("fluid.viscosity=20%", "Error: --uncertainty fluid.viscosity: unknown field (did you mean "
                            "fluid.viscosity_pa_s?)"),
    ("20%", "Error: --uncertainty: cannot parse '20%' (PATH=X% with 0 < X <= 100, e.g. "
            "fluid.viscosity_pa_s=20% (also ±20%))"),
])
def test_cli_bad_uncertainty_is_one_line_exit_2(tmp_path, opt, message):
    for cmd in ("response", "build"):
        res = cli_in(tmp_path, cmd, "3layer", "--uncertainty", opt)
        assert res.exit_code == 2
        assert res.stderr.splitlines() == [message]
    assert not (tmp_path / "out").exists()  # build wrote nothing


def test_too_many_values_are_refused_in_one_line(tmp_path):
    res = cli_in(tmp_path, "response", "3layer", "--uncertainty", "fluid.viscosity_pa_s=20%", "--samples", "100000",
                 "--points", "1000")
    assert res.exit_code == 2
    assert res.stderr.splitlines() == ["Error: --samples: 100000 samples x 1000 points = 100,000,000 values (at most "
                                       "20,000,000: fewer --samples or fewer --points)"]
    res = cli_in(tmp_path, "build", "3layer", "--uncertainty", "fluid.viscosity_pa_s=20%", "--samples", "100000")
    assert res.exit_code == 2 and res.stderr.startswith("Error: --samples: 100000 samples x 421 points")
    assert not (tmp_path / "out").exists()


def test_build_report_carries_the_interval(tmp_path):
    res = cli_in(tmp_path, "build", "minimal", "--uncertainty", "fluid.viscosity_pa_s=10%", "--samples", "50",
                 "--json")
    assert res.exit_code == 0, res.stderr
    r = json.loads(res.stdout)["response"]
    assert r["corner_hz_ci95"][0] < r["corner_hz"] < r["corner_hz_ci95"][1]
    assert json.loads((tmp_path / "out" / "minimal.json").read_text())["response"]["corner_hz_ci95"] == \
        r["corner_hz_ci95"]


def test_summaries_name_the_spreads_as_one_sd_and_count_clipped_values(tmp_path):
    """X % is one standard deviation, said so (not "±20%", which reads as a bound); values
    clipped into their field's range are counted in the human summary of response and
    build, which name the varied values alike."""
    args = ["3layer", "--uncertainty", "fluid.viscosity_pa_s=20%", "--uncertainty",
            "lamella_material.poisson_ratio=20%", "--samples", "100"]
    res = cli_in(tmp_path, "response", *args, "--json")
    u = json.loads(res.stdout)[0]["response"]["uncertainty"]
    assert u["clipped"] > 0 and u["dropped"] == 0
    lo, hi = u["corner_hz_ci95"]
    tail = (f"(100 draws, seed 0; fluid.viscosity_pa_s 20 % (1 sd, lognormal), lamella_material.poisson_ratio 20 % "
            f"(1 sd, normal)); {u['clipped']} values clipped into their field's range")
    assert (f"3layer: -3 dB point 95 % interval {lo:.4g}-{hi:.4g} Hz, median {u['corner_hz_median']:.4g} Hz "
            + tail) in res.stderr.splitlines()
    res = cli_in(tmp_path, "build", *args)
    assert res.exit_code == 0, res.stderr
    assert (f"-3 dB point 95 % interval {lo:.4g}-{hi:.4g} Hz {tail.replace('draws', 'Monte Carlo draws')}"
            in res.stderr.splitlines())
    res = cli_in(tmp_path, "response", "3layer", "--uncertainty", "fluid.viscosity_pa_s=20%", "--samples", "50")
    assert res.stderr.splitlines()[-1].endswith("(50 draws, seed 0; fluid.viscosity_pa_s 20 % (1 sd, lognormal))")


def test_the_interval_is_reported_once_in_the_section_and_once_in_its_block(tmp_path):
    """response.corner_hz_ci95 is the shortcut of response.uncertainty.corner_hz_ci95 (both
    public keys, the same numbers); no JSON object has a key twice."""
    res = cli_in(tmp_path, "build", "minimal", "--uncertainty", "fluid.viscosity_pa_s=10%", "--samples", "20",
                 "--json")

    def no_dup(pairs):
        keys = [k for k, _ in pairs]
        assert len(keys) == len(set(keys)), keys
        return dict(pairs)

    r = json.loads(res.stdout, object_pairs_hook=no_dup)["response"]
    assert r["corner_hz_ci95"] == r["uncertainty"]["corner_hz_ci95"]


def test_the_printer_spreads_are_the_profile_bound_over_1_96():
    """Each printed size d draws lognormal with sd = max(tolerance_pct x d, floor) / 1.96 (the
    profile's numbers are 95 % bounds), as a percent of d; after the resin's rows."""
    from pcprint import api, printers
    from pcprint.calibrate import uncertainty as U

    d = api.load("3layer", mesh=False)
    prof = printers.load_profile("form2")
    rel, floor = prof.value("dimensional_tolerance_pct") / 100.0, prof.value("dimensional_tolerance_floor")
    spreads, about = U.robust_spreads(d)
    sizes = spreads[about["n_resin"]:]
    assert [(s.path, s.nominal) for s in sizes] == U.printed_sizes(d)
    for s in sizes:
        assert s.distribution == "lognormal"
        assert s.percent == pytest.approx(100.0 * max(rel * s.nominal, floor) / 1.96 / s.nominal, rel=1e-12), s.path
