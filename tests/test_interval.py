"""The corner's 95 % interval means what it says: its draws follow --samples and --seed
wherever it appears, its default draw count holds the ends' Monte Carlo error within 1 %,
the total is never narrower than a part, the printed part's interval is centred on the
printed part and carries the exposure constants, and a design that cannot be printed gets
no printer or resin spread it does not have (docs/resins.md section 6)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from conftest import cli_in
from pcprint import api
from pcprint.calibrate import uncertainty as U
from pcprint.errors import SpecError


@pytest.fixture(scope="module")
def d3():
    return api.load("3layer", mesh=False)


def test_response_and_build_draws_follow_samples_and_seed(tmp_path):
    r = cli_in(tmp_path, "response", "3layer", "--samples", "300", "--seed", "7", "--json")
    assert r.exit_code == 0, r.output
    ci = json.loads(r.stdout)[0]["response"]["corner_interval"]
    assert (ci["samples"], ci["seed"], ci["used"]) == (300, 7, 300)
    assert "300 draws, seed 7, ends' Monte Carlo error" in r.stderr
    again = json.loads(cli_in(tmp_path, "response", "3layer", "--samples", "300", "--seed", "8", "--json").stdout)
    assert again[0]["response"]["corner_interval"]["corner_hz_ci95"] != ci["corner_hz_ci95"]  # the seed matters
    r = cli_in(tmp_path, "build", "3layer", "--samples", "300", "--seed", "7", "-o", "p.stl", "--report", "p.json")
    assert r.exit_code == 0, r.output
    built = json.loads((tmp_path / "p.json").read_text(encoding="utf-8"))["response"]["corner_interval"]
    assert built["corner_hz_ci95"] == ci["corner_hz_ci95"]  # the same draws as response's
    assert any(ln.startswith("-3 dB point 95 % interval (resin flexible80a") for ln in r.stderr.splitlines())


def test_the_studio_interval_follows_its_samples_and_seed(tmp_path, d3):
    pytest.importorskip("starlette")  # the studio extra
    from pcprint.studio.server import Studio

    st = Studio(designs_dir=tmp_path)
    body = {"source": {"preset": "3layer"}, "overrides": [], "samples": 300, "seed": 7}
    ci = st.interval(body)["corner_interval"]
    assert (ci["samples"], ci["seed"]) == (300, 7)
    assert ci["corner_hz_ci95"] == U.corner_interval(d3, samples=300, seed=7)["corner_hz_ci95"]
    # refused in the command's own words (--samples, --seed)
    with pytest.raises(SpecError) as exc:
        st.interval({**body, "samples": 5})
    assert exc.value.one_line() == "--samples: 5 is not in the range 10<=x<=100000 (an integer from 10 to 100000)"
    with pytest.raises(SpecError) as exc:
        st.interval({**body, "seed": -1})
    assert exc.value.one_line() == "--seed: -1 is not in the range 0<=x<=4294967295 (an integer from 0 to 4294967295)"


def test_the_default_draws_hold_the_ends_monte_carlo_error_within_1_percent(d3):
    ci = U.corner_interval(d3)
    assert ci["samples"] == U.INTERVAL_SAMPLES == 4000
    assert all(e <= 1.0 for e in ci["ends_mc_error_pct"])
    # 400 draws, the old default, do not
    assert max(U.corner_interval(d3, samples=400)["ends_mc_error_pct"]) > 1.5


def test_the_ends_error_estimate_is_the_order_statistics_closed_form():
    # standard normal draws: the 2.5th percentile's standard error is
    # sqrt(p (1 - p) / n) / phi(z_p) = 0.0697 at n = 4000; relative to |z_p| = 1.96, 3.6 %
    se = math.sqrt(0.025 * 0.975 / 4000) / (math.exp(-1.96**2 / 2) / math.sqrt(2 * math.pi))
    est = np.array([U.ends_mc_error_pct(np.exp(0.2 * np.random.default_rng(s).standard_normal(4000)))
                    for s in range(20)])  # a lognormal corner: the ends' relative error is 0.2 x that
    assert est.mean(axis=0) == pytest.approx([100 * 0.2 * se] * 2, rel=0.1)
    assert (est.std(axis=0) < 0.2 * 100 * 0.2 * se).all()  # a steady estimate, not a noisy one


@pytest.mark.slow
def test_the_ends_move_by_under_1_percent_between_seeds(d3):
    ends = np.array([U.corner_interval(d3, seed=s)["corner_hz_ci95"] for s in range(6)])
    sd = 100 * ends.std(axis=0, ddof=1) / ends.mean(axis=0)
    assert (sd < 1.0).all(), sd


@pytest.mark.parametrize("preset, overrides", [("3layer", []), ("3layer", ["fluid.temperature_c=33"]),
                                               ("5layer", []), ("3layer", ["resin=elastic50a"])])
def test_the_total_is_never_narrower_than_a_part(preset, overrides):
    d = api.load(preset, overrides, mesh=False)
    for seed in range(4):
        ci = U.corner_interval(d, samples=400, seed=seed)
        lo, hi = ci["corner_hz_ci95"]
        for name, part in ci["parts"].items():
            if part["corner_hz_ci95"] is not None:
                plo, phi = part["corner_hz_ci95"]
                assert lo <= plo and phi <= hi, (preset, seed, name)
                assert ci["spread_pct"] >= part["spread_pct"]


def test_the_parts_reuse_the_totals_draws(d3):
    """Common random numbers: the resin part alone is the whole interval's resin columns."""
    ci = U.corner_interval(d3, samples=400, seed=3)
    spreads, about = U.robust_spreads(d3)
    z = np.random.default_rng(3).standard_normal((400, len(spreads)))
    u = U.monte_carlo(d3, spreads[:about["n_resin"]], np.array([1.0, 10.0]), samples=400, seed=3,
                      nominal_corner_hz=ci["corner_hz_nominal"], z=z[:, :about["n_resin"]])
    assert ci["parts"]["resin"]["corner_hz_ci95"] == pytest.approx(u.corner_hz_ci95, rel=1e-12)


def test_an_unprintable_spec_gets_no_printer_or_resin_spread(tmp_path):
    b = api.load("biological", mesh=False)
    spreads, about = U.robust_spreads(b)
    assert spreads == [] and about["printable"] is False and about["sizes"] == []
    ci = U.corner_interval(b)
    assert ci["corner_hz_ci95"] is None and ci["parts"]["printer"]["corner_hz_ci95"] is None
    assert ci["reason"] == ("not printable on form2 and names no resin entry (resin: NAME): no stated uncertainty "
                            "(give one with --uncertainty PATH=X%)")
    r = cli_in(tmp_path, "response", "biological")
    assert r.exit_code == 0
    assert f"-3 dB point 95 % interval: none ({ci['reason']})" in r.stderr.splitlines()
    # a printable spec with values not from its resin's entry keeps them as unknown (U)
    d = api.load("3layer", ["fluid.viscosity_pa_s=3"], mesh=False)
    rows = {r["path"]: r["confidence"] for r in U.robust_spreads(d)[1]["resin_values"]}
    assert rows["fluid.viscosity_pa_s"] == "U" and rows["lamella_material.modulus_pa"] == "I"


def test_away_from_its_reference_temperature_the_activation_energy_is_drawn(d3):
    rows = U.robust_spreads(d3)[1]["resin_values"]
    assert "fluid.activation_energy_j_mol" not in [r["path"] for r in rows]
    d = api.load("3layer", ["fluid.temperature_c=33"], mesh=False)
    rows = {r["path"]: (r["confidence"], r["percent"]) for r in U.robust_spreads(d)[1]["resin_values"]}
    assert rows["fluid.activation_energy_j_mol"] == ("U", 50.0)
    assert U.corner_interval(d, samples=400)["parts"]["resin"]["spread_pct"] > 0


def _exposure_rows(e_dp=-0.064, e_ratio=-0.082):
    return [{"constant": "penetration_depth_mm", "confidence": "U", "percent": 50.0, "elasticity": e_dp},
            {"constant": "critical_exposure_mj_cm2", "confidence": "U", "percent": 50.0, "elasticity": 0.0},
            {"constant": "cure_depth_ratio", "confidence": "I", "percent": 20.0, "elasticity": e_ratio}]


def test_the_printed_interval_is_centred_on_the_printed_part(d3):
    # the paper's radius (lamella_mid), whose CAD corner 1270 Hz the printed 1143.2 Hz was sliced from
    d3 = api.load("3layer", ["model.radius=lamella_mid"], mesh=False)
    cad = U.corner_interval(d3, samples=2000)
    printed = U.corner_interval(d3, samples=2000, as_printed={"corner_hz": 1143.2, "exposure_elasticities": _exposure_rows()})
    assert printed["centre"] == "as-printed" and cad["centre"] == "cad"
    assert printed["corner_hz_nominal"] == pytest.approx(1143.2, rel=1e-12)
    assert printed["cad_corner_hz"] == pytest.approx(cad["corner_hz_nominal"], rel=1e-12)
    lo, hi = printed["parts"]["printer"]["corner_hz_ci95"]
    assert lo < 1143.2 < hi  # the shift is in the centre of the printer's part, not outside it
    assert math.sqrt(lo * hi) == pytest.approx(1143.2, rel=0.02)
    # the exposure part alone: lognormal with sd sqrt(sum (e s)^2) (Ec has no effect)
    sd = math.hypot(0.064 * 0.5, 0.082 * 0.2)
    want = 100 * (math.exp(1.96 * sd) - math.exp(-1.96 * sd))
    assert printed["parts"]["exposure"]["spread_pct"] == pytest.approx(want, rel=0.06)
    # and it widens the printer's part beyond the dimensional tolerance alone
    assert printed["parts"]["printer"]["spread_pct"] > cad["parts"]["printer"]["spread_pct"] + 5
    line = __import__("pcprint.cli.response", fromlist=["x"]).interval_line(printed)
    assert "and exposure constants" in line and "centred on the as-printed 1143 Hz (CAD 1270 Hz)" in line


def test_a_constant_that_closes_a_cavity_is_named_not_drawn(d3):
    rows = _exposure_rows(e_dp=math.nan)
    ci = U.corner_interval(d3, samples=400, as_printed={"corner_hz": 1143.2, "exposure_elasticities": rows})
    assert ci["exposure_cures_shut"] == ["penetration_depth_mm"]
    assert ci["corner_hz_ci95"] is not None and all(map(math.isfinite, ci["corner_hz_ci95"]))


def test_the_exposure_spreads_follow_the_entries_confidence():
    clear = api.load("3layer", ["resin=clear", "print.layer_height_mm=0.05"], mesh=False)
    rows = {r["constant"]: (r["value"], r["confidence"], r["percent"]) for r in U.exposure_spreads(clear)}
    assert rows["penetration_depth_mm"] == (0.192, "S", 25.0)  # Bennett 2017, one lab
    assert rows["critical_exposure_mj_cm2"] == (12.6, "S", 25.0)
    assert rows["cure_depth_ratio"] == (2.0, "I", 20.0)
    flex = {r["constant"]: r["percent"] for r in U.exposure_spreads(api.load("3layer", mesh=False))}
    assert flex["penetration_depth_mm"] == 50.0  # a placeholder: the interlaboratory scatter


@pytest.mark.slow
def test_response_as_printed_reports_the_printed_interval(tmp_path):
    r = cli_in(tmp_path, "response", "3layer", "--as-printed", "--samples", "500", "--json")
    assert r.exit_code == 0, r.output
    a = json.loads(r.stdout)[0]["as_printed"]
    ci = a["corner_interval"]
    assert ci["centre"] == "as-printed" and ci["corner_hz_nominal"] == pytest.approx(a["corner_hz"], rel=1e-12)
    lo, hi = ci["parts"]["printer"]["corner_hz_ci95"]
    assert lo < a["corner_hz"] < hi < a["cad_corner_hz"]  # the printed part sits below the CAD's
    e = {row["constant"]: row["elasticity"] for row in ci["parts"]["exposure"]["constants"]}
    assert e["critical_exposure_mj_cm2"] == 0.0
    assert e["penetration_depth_mm"] < 0 and e["cure_depth_ratio"] < 0  # more over-cure, narrower gaps
    assert any(ln.startswith("3layer: as printed: -3 dB point 95 % interval") for ln in r.stderr.splitlines())


@pytest.mark.slow
def test_the_critical_exposure_does_not_move_the_printed_part(d3):
    """The exposure is set from the cure-depth ratio (E0 = Ec exp(ratio h / Dp)): every dose
    is relative to Ec, so doubling Ec slices the same part."""
    import dataclasses

    from pcprint import checks, slicing
    from pcprint.slicing import as_printed as ap

    d = api.load("3layer")
    part = api.build(d)
    model = api.exposure(d)
    prof = checks.resolve_profile(d, None)
    cut = [ap.as_printed_design(d, slicing.slice_part(part, m, z_overcure_allowance_mm=prof.value("z_overcure_allowance")))[0]
           for m in (model, dataclasses.replace(model, critical_exposure_mj_cm2=2 * model.critical_exposure_mj_cm2))]
    assert api.respond(cut[0]).corner_hz == pytest.approx(api.respond(cut[1]).corner_hz, rel=1e-9)
