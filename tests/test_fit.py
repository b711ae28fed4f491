"""pcprint fit: recovery of known values from synthetic data, standard errors that mean
what they say, the identifiability verdict, the calibrated spec, and the CLI's messages."""

from __future__ import annotations

import dataclasses
import json
import math

from pathlib import Path

import numpy as np
import pytest

from conftest import cli_in
from pcprint import api
from pcprint.calibrate import fit as F
from pcprint.calibrate.params import model_paths, get_value, substitute

FREQ = np.geomspace(20.0, 3000.0, 60)
NOISE_DB = 0.5


@pytest.fixture(scope="module")
def d3():
    return api.load("3layer", mesh=False)


def test_substitute_equals_the_spec_loader(d3):
    """The fast substitution makes the very design --set makes, for every model field."""
    for p in model_paths(d3):
        v = get_value(d3, p)
        if v is None or v == 0:
            continue
        new = 0.44 if p == "lamella_material.poisson_ratio" else v * 1.01
        assert substitute(d3, {p: new}) == api.load("3layer", [f"{p}={new!r}"], mesh=False), p


def _synthetic(design, truth, seed):
    clean = F.model_db([substitute(design, truth)], FREQ)[0]
    return clean + np.random.default_rng(seed).normal(0.0, NOISE_DB, FREQ.size)


@pytest.mark.parametrize("free", [("fluid.viscosity_pa_s",), ("fluid.viscosity_pa_s", "ties.diameter_mm")])
def test_fit_recovers_known_values_within_two_sigma(d3, free):
    """20 seeds of 0.5 dB noise on the model's own curve, the start 30 % off: every free
    value lands within 2 reported standard errors of the truth in at least 90 % of them, and
    the reported standard error is the scatter of the estimates over the seeds; so are the
    -3 dB point's (propagated through the elasticities)."""
    truth = {"fluid.viscosity_pa_s": 6.0, "ties.diameter_mm": 0.7}
    truth = {p: truth[p] for p in free}
    inside = {p: 0 for p in free}
    est, se = {p: [] for p in free}, {p: [] for p in free}
    corner, corner_se = [], []
    true_corner = api.respond(substitute(d3, truth)).corner_hz
    for seed in range(20):
        res = api.fit(d3, list(free), FREQ, _synthetic(d3, truth, seed))
        assert res.identifiable, res.reason
        assert res.rms_db == pytest.approx(NOISE_DB, rel=0.35)
        for p in free:
            inside[p] += abs(res.values[p] - truth[p]) <= 2.0 * res.stderr[p]
            est[p].append(res.values[p])
            se[p].append(res.stderr[p])
        c = res.to_dict()["corner_hz"]
        corner.append(c["fitted"])
        corner_se.append(c["stderr"])
    assert all(n >= 18 for n in inside.values()), inside
    for p in free:
        assert np.std(est[p], ddof=1) == pytest.approx(np.mean(se[p]), rel=0.4), p
    assert np.std(corner, ddof=1) == pytest.approx(np.mean(corner_se), rel=0.4)
    assert sum(abs(c - true_corner) <= 2 * s for c, s in zip(corner, corner_se)) >= 18


def test_modulus_and_viscosity_together_are_not_identifiable(d3):
    """With the masses in, E and mu separate only a little: the correlation is reported
    (0.98-0.995 on 20-3000 Hz) and the fit says it is not identifiable, naming what to fix."""
    # the paper's model (lamella_mid), where this range was measured; under the default
    # gap_mid the pair correlates a little less (+0.977), still past 0.95
    d3 = dataclasses.replace(d3, model=dataclasses.replace(d3.model, radius="lamella_mid"))
    data = _synthetic(d3, {"fluid.viscosity_pa_s": 6.0}, 0)
    res = api.fit(d3, ["fluid.viscosity_pa_s", "lamella_material.modulus_pa"], FREQ, data)
    r = res.correlation[0][1]
    assert 0.98 < r < 0.999
    assert not res.identifiable
    assert res.reason == (
        f"fluid.viscosity_pa_s and lamella_material.modulus_pa correlate at {r:+.4f} (|r| > 0.95): the data fix "
        "only their ratio; fix one of them (drop --free lamella_material.modulus_pa, or set it with --set "
        "lamella_material.modulus_pa=VALUE)")
    out = res.to_dict()
    assert [p["value"] for p in out["parameters"]] == [None, None]
    assert out["identifiable"] is False


def test_without_masses_the_jacobian_is_singular():
    """No lamella or core mass: T depends on E/mu only, J is singular, said so."""
    d = api.load("3layer", ["model.lamella_mass=none", "model.core.mass_kg=0"], mesh=False)
    res = api.fit(d, ["fluid.viscosity_pa_s", "lamella_material.modulus_pa"], FREQ,
                  _synthetic(d, {"fluid.viscosity_pa_s": 6.0}, 1))
    assert not res.identifiable
    assert res.correlation is None
    assert res.reason.startswith("the data do not fix the free values: the Jacobian is singular")


def test_a_value_the_band_cannot_see(d3):
    res = api.fit(d3, ["fluid.density_kg_m3"], FREQ, _synthetic(d3, {}, 2))
    assert not res.identifiable
    assert res.reason == "fluid.density_kg_m3 does not change the model at these frequencies (zero sensitivity)"


def test_bounds_are_kept(d3):
    res = api.fit(d3, ["fluid.viscosity_pa_s=1..5"], FREQ, _synthetic(d3, {"fluid.viscosity_pa_s": 8.0}, 3))
    assert res.values["fluid.viscosity_pa_s"] == pytest.approx(5.0)
    assert res.to_dict()["parameters"][0]["at_bound"] is True


def _csv(path, design, truth, seed=0):
    db = F.model_db([substitute(design, truth)], FREQ)[0] + np.random.default_rng(seed).normal(0, 0.3, FREQ.size)
    path.write_text("freq_hz,transmittance_db\n" + "".join(f"{float(f)!r},{float(x)!r}\n" for f, x in zip(FREQ, db)))
    return path


def test_cli_fit_writes_a_calibrated_spec_that_loads_back(tmp_path, d3):
    data = _csv(tmp_path / "shaker.csv", d3, {"fluid.viscosity_pa_s": 6.0})
    res = cli_in(tmp_path, "fit", "3layer", "shaker.csv", "--free", "fluid.viscosity_pa_s", "-o", "fitted.yaml",
                 "--json")
    assert res.exit_code == 0, res.stderr
    out = json.loads(res.stdout)["fit"]
    (par,) = out["parameters"]
    assert set(par) >= {"path", "value", "stderr", "initial"}
    assert par["initial"] == 4.5 and abs(par["value"] - 6.0) < 3 * par["stderr"]
    assert out["identifiable"] is True and out["correlation"] == [[1.0]] and out["rms_db"] < 0.4
    text = (tmp_path / "fitted.yaml").read_text()
    assert f"from {data.name}" in text and "fitted: " in text and "± " in text
    assert "# Table 1: length 2 cm" in text  # the input's comments are kept
    back = api.load(str(tmp_path / "fitted.yaml"), mesh=False)
    assert back == dataclasses.replace(substitute(d3, {"fluid.viscosity_pa_s": par["value"]}), name="fitted")
    # named after the file, so `pcprint build fitted.yaml` does not overwrite out/3layer.*;
    # the preset's expect: (computed for the uncalibrated design) is dropped, and said so
    assert "\nname: fitted\n" in text and "\nexpect:" not in text and back.expect == {}
    assert ("# Named fitted after this file (the spec was 3layer).\n# The spec's expect: block was dropped: its "
            "numbers were computed for the uncalibrated design.\n") in text
    # the fitted design's trust verdict (pcprint response's), in the JSON and as the summary's last line
    from pcprint.physics import trust

    want = trust.assess(back, effects=False)
    assert out["trust"] == {"verdict": want["verdict"], "failed": want["failed"],
                            "reference": "docs/model-notes.md, The trust region"}
    last = [ln for ln in res.stderr.splitlines() if ln.startswith("  model trust region of the fitted design: ")]
    assert last == ["  model trust region of the fitted design: inside (docs/model-notes.md, The trust region)"
                    if want["verdict"] == "inside" else
                    f"  model trust region of the fitted design: OUTSIDE ({', '.join(want['failed'])}): each ± is the "
                    "points' scatter about the model, not the model's own error (docs/model-notes.md, The trust region)"]
    (tmp_path / "fitted.yaml").unlink()
    again = cli_in(tmp_path, "fit", "3layer", "shaker.csv", "--free", "fluid.viscosity_pa_s", "-o", "fitted.yaml")
    assert again.exit_code == 0 and (tmp_path / "fitted.yaml").read_text() == text  # deterministic


def test_cli_fit_not_identifiable_exits_1_and_writes_nothing(tmp_path, d3):
    _csv(tmp_path / "shaker.csv", d3, {"fluid.viscosity_pa_s": 6.0})
    res = cli_in(tmp_path, "fit", "3layer", "shaker.csv", "--free", "fluid.viscosity_pa_s", "--free",
                 "lamella_material.modulus_pa", "-o", "fitted.yaml", "--json")
    assert res.exit_code == 1
    assert json.loads(res.stdout)["fit"]["identifiable"] is False
    assert json.loads(res.stdout)["fit"]["trust"] is None and "model trust region" not in res.stderr
    assert [ln for ln in res.stderr.splitlines() if ln.startswith("not identifiable: ")]
    assert not (tmp_path / "fitted.yaml").exists()


@pytest.mark.parametrize("free, message", [
    ("fluid.viscosty_pa_s", "Error: --free fluid.viscosty_pa_s: unknown field (did you mean fluid.viscosity_pa_s?)"),
    ("model.formulas", "Error: --free model.formulas: not a number the frequency model reads (a numeric field "
                       "the model reads, e.g. fluid.viscosity_pa_s (pcprint sensitivity lists them))"),
    ("model.core.mass_kg", "Error: --free model.core.mass_kg: is null (derived by the model) (a value: set one "
                           "first with --set model.core.mass_kg=VALUE)"),
    ("fluid.viscosity_pa_s=10..5", "Error: --free fluid.viscosity_pa_s=10..5: the range '10..5' has LO 10 not "
                                   "below HI 5 (LO..HI with LO < HI, e.g. 5..10)"),
    ("fluid.viscosity_pa_s=5..5", "Error: --free fluid.viscosity_pa_s=5..5: the range '5..5' has LO 5 not "
                                  "below HI 5 (LO..HI with LO < HI, e.g. 1..20)"),
    ("fluid.viscosity_pa_s=1-5", "Error: --free fluid.viscosity_pa_s=1-5: cannot parse the range '1-5' "
                                 "(LO..HI, two finite numbers with LO < HI, e.g. 1..20)"),
    ("fluid.viscosity_pa_s=6..9", "Error: --free fluid.viscosity_pa_s=6..9: the design's value 4.5 is outside "
                                  "6..9 (a range that holds the starting value (change it with --set))"),
    ("fluid.viscosity_pa_s=0..9", "Error: --free fluid.viscosity_pa_s=0..9: 0 is outside the field's range "
                                  "(fluid.viscosity_pa_s >= 1e-12 and <= 1e+15)"),
    ("layers.7.gap_mm", "Error: --free layers.7.gap_mm: no such layer (the design has 3) (a numeric field the "
                        "model reads)"),
])
def test_cli_bad_free_is_one_line_exit_2(tmp_path, d3, free, message):
    _csv(tmp_path / "shaker.csv", d3, {})
    res = cli_in(tmp_path, "fit", "3layer", "shaker.csv", "--free", free)
    assert res.exit_code == 2
    assert res.stderr.splitlines() == [message]


@pytest.mark.parametrize("weights", ["uniform", "specimen"])
def test_the_readme_fit_command_runs_on_the_shipped_data(tmp_path, weights):
    """The README's fit example, on examples/shaker-3layer-synthetic.csv (3 specimens)."""
    from pathlib import Path

    repo = Path(__file__).resolve().parent.parent
    res = cli_in(repo, "fit", "3layer", "examples/shaker-3layer-synthetic.csv", "--amp-gain", "1e9", "--mains", "60",
                 "--free", "fluid.viscosity_pa_s", "-o", str(tmp_path / "fitted.yaml"), "--json", "--weights", weights)
    assert res.exit_code == 0, res.stderr
    out = json.loads(res.stdout)["fit"]
    assert out["weights"] == weights and out["data"]["specimens"] == ["A", "B", "C"]
    (par,) = out["parameters"]
    assert 4.0 < par["value"] < 5.5 and par["stderr"] < 0.2
    assert api.load(str(tmp_path / "fitted.yaml"), mesh=False).fluid.viscosity_pa_s == par["value"]


def test_calibrated_spec_of_a_shorthand_layer_and_an_override_loads_back():
    """A fitted layer of a {count, ...} shorthand is written as the explicit list, a --set
    override is applied and commented; the text loads back to the fitted design."""
    from pcprint.spec import parse_design

    d = api.load("3layer", ["fluid.viscosity_pa_s=5"], mesh=False)
    data = F.model_db([substitute(d, {"layers.0.gap_mm": 2.2})], FREQ)[0]
    res = api.fit(d, ["layers.0.gap_mm=1..3"], FREQ, data)
    assert res.values["layers.0.gap_mm"] == pytest.approx(2.2, rel=1e-9)
    text = api.calibrated_spec(d, res, data="g.csv")
    assert "viscosity_pa_s: 5  # --set fluid.viscosity_pa_s=5 (pcprint fit)" in text
    assert text.startswith("# Calibrated by pcprint fit from g.csv: ")
    assert parse_design(text, "fitted.yaml", mesh=False) == res.design


# ---- per-specimen offsets (data of unknown absolute scale) -------------------------------------
SPECIMENS = np.repeat(np.array(["A", "B", "C"]), FREQ.size)
FREQ3 = np.tile(FREQ, 3)


def _offset_data(design, truth, seed, noise=NOISE_DB):
    """Three specimens of the model's curve, each shifted by its own random dB level (an
    unknown cable sensitivity), with noise."""
    rng = np.random.default_rng(seed)
    clean = np.tile(F.model_db([substitute(design, truth)], FREQ)[0], 3)
    shift = rng.uniform(-6.0, 6.0, 3)
    return clean + np.repeat(shift, FREQ.size) + rng.normal(0.0, noise, clean.size), shift


def test_per_specimen_offsets_recover_the_truth_within_two_sigma(d3):
    """Random per-specimen levels: with the offsets fitted, the viscosity lands within 2
    reported standard errors in >= 90 % of 20 seeds, the offsets' differences are recovered, the rms
    is the noise; fitted as exact levels instead, the same data give a biased value."""
    truth = {"fluid.viscosity_pa_s": 6.0}
    inside = biased = 0
    for seed in range(20):
        data, shift = _offset_data(d3, truth, seed)
        res = api.fit(d3, ["fluid.viscosity_pa_s"], FREQ3, data, offsets_by=SPECIMENS)
        assert res.identifiable, res.reason
        v, se = res.values["fluid.viscosity_pa_s"], res.stderr["fluid.viscosity_pa_s"]
        inside += abs(v - 6.0) <= 2 * se
        out = res.to_dict()
        assert out["offsets"] == "per-specimen" and list(out["offsets_db"]) == ["A", "B", "C"]
        # the offsets' common part trades with the viscosity; their differences are exact
        assert np.allclose(np.diff(list(out["offsets_db"].values())), np.diff(shift), atol=0.3)
        assert res.rms_db == pytest.approx(NOISE_DB, rel=0.3)
        plain = api.fit(d3, ["fluid.viscosity_pa_s"], FREQ3, data)
        biased += abs(plain.values["fluid.viscosity_pa_s"] - 6.0) > 2 * plain.stderr["fluid.viscosity_pa_s"]
    assert inside >= 18, inside
    assert biased >= 15, biased


def test_profiled_offsets_equal_fitting_them_as_free_values(d3):
    """Profiling the offsets out gives the values and standard errors of fitting the
    offsets as ordinary parameters (an independent least squares with scipy, n - P - G
    degrees of freedom), with weights."""
    from scipy.optimize import least_squares

    data, _ = _offset_data(d3, {"fluid.viscosity_pa_s": 6.0, "ties.diameter_mm": 0.7}, 7)
    w = np.random.default_rng(1).uniform(0.5, 2.0, data.size)
    free = ["fluid.viscosity_pa_s", "ties.diameter_mm"]
    res = api.fit(d3, free, FREQ3, data, w, offsets_by=SPECIMENS)
    idx = np.repeat(np.arange(3), FREQ.size)

    def resid(x):
        d = substitute(d3, {free[0]: math.exp(x[0]), free[1]: math.exp(x[1])})
        return np.sqrt(w) * (np.tile(F.model_db([d], FREQ)[0], 3) + x[2:][idx] - data)

    x0 = [math.log(4.5), math.log(d3.ties.diameter_mm), 0.0, 0.0, 0.0]
    sol = least_squares(resid, x0, xtol=1e-13, ftol=1e-13, gtol=1e-13, diff_step=1e-6)
    s2 = float(sol.fun @ sol.fun) / (data.size - 5)
    cov = s2 * np.linalg.inv(sol.jac.T @ sol.jac)
    for k, p in enumerate(free):
        assert res.values[p] == pytest.approx(math.exp(sol.x[k]), rel=1e-5)
        assert res.stderr[p] == pytest.approx(math.exp(sol.x[k]) * math.sqrt(cov[k, k]), rel=1e-3)
    assert list(res.to_dict()["offsets_db"].values()) == pytest.approx(list(sol.x[2:]), abs=1e-5)


def _raw_csv(path, design, truth, seed=0):
    """Raw channels (input_disp_m, output_charge_c) of three specimens, each with its own
    cable sensitivity: the absolute level is unknown."""
    rng = np.random.default_rng(seed)
    t = 10 ** (F.model_db([substitute(design, truth)], FREQ)[0] / 20)
    rows = []
    for s, sens in zip("ABC", rng.uniform(1e-4, 3e-4, 3)):
        noisy = t * 10 ** (rng.normal(0, 0.3, FREQ.size) / 20)
        rows += [f"{float(f)!r},1e-05,{float(sens * x * 1e-5)!r},{s}\n" for f, x in zip(FREQ, noisy)]
    path.write_text("freq_hz,input_disp_m,output_charge_c,specimen\n" + "".join(rows))
    return path


def test_cli_raw_data_fit_the_scale_per_specimen_whatever_the_normalisation(tmp_path, d3):
    """Raw channels: offsets per specimen by default, reported in the JSON and the summary;
    every --normalise gives the same fit; --offsets none is the old exact-level fit."""
    _raw_csv(tmp_path / "raw.csv", d3, {"fluid.viscosity_pa_s": 6.0})
    base = ["fit", "3layer", "raw.csv", "--free", "fluid.viscosity_pa_s", "--json"]
    runs = {n: cli_in(tmp_path, *base, "--normalise", n) for n in ("highest", "model:1000", "factor:3")}
    fits = {n: json.loads(r.stdout)["fit"] for n, r in runs.items()}
    vals = [f["parameters"][0]["value"] for f in fits.values()]
    assert vals == pytest.approx([vals[0]] * 3, rel=1e-6)
    par = fits["highest"]["parameters"][0]
    assert abs(par["value"] - 6.0) < 3 * par["stderr"]
    assert fits["highest"]["offsets"] == "per-specimen" and list(fits["highest"]["offsets_db"]) == ["A", "B", "C"]
    offs = fits["highest"]["offsets_db"]
    line = ("  scale fitted per specimen (its absolute level is unknown; the normalisation does not matter): "
            "offsets " + ", ".join(f"{k} {v:+.2f}" for k, v in offs.items()) + " dB")
    assert line in runs["highest"].stderr.splitlines()
    none = json.loads(cli_in(tmp_path, *base, "--offsets", "none").stdout)["fit"]
    assert none["offsets"] == "none" and "offsets_db" not in none


def test_transmittance_data_keep_their_scale_unless_asked(tmp_path, d3):
    _csv(tmp_path / "shaker.csv", d3, {"fluid.viscosity_pa_s": 6.0})
    base = ["fit", "3layer", "shaker.csv", "--free", "fluid.viscosity_pa_s", "--json"]
    out = json.loads(cli_in(tmp_path, *base).stdout)
    assert out["fit"]["offsets"] == "none" and "offsets_db" not in out["fit"]
    assert set(out["tool"]) >= {"pcprint", "python"}
    asked = json.loads(cli_in(tmp_path, *base, "--offsets", "per-specimen").stdout)["fit"]
    assert list(asked["offsets_db"]) == [""] and asked["points"] == FREQ.size


def test_the_shipped_example_fits_near_the_specimens_mean():
    """examples/shaker-3layer-synthetic.csv: specimens made with 4.5, 4.1 and 5.0 Pa s
    (mean 4.53); the exact-level fit of the 'highest' normalisation gave 4.97 +- 0.05."""
    from pathlib import Path

    repo = Path(__file__).resolve().parent.parent
    res = cli_in(repo, "fit", "3layer", "examples/shaker-3layer-synthetic.csv", "--amp-gain", "1e9", "--mains", "60",
                 "--free", "fluid.viscosity_pa_s", "--json")
    (par,) = json.loads(res.stdout)["fit"]["parameters"]
    assert 4.1 < par["value"] < 5.0 and abs(par["value"] - 4.53) < 0.1


def test_a_gap_and_the_viscosity_fix_a_combination_not_a_ratio(d3):
    """The gap enters as ~mu/H^3, not a ratio: the verdict says "a combination of them"."""
    res = api.fit(d3, ["fluid.viscosity_pa_s", "layers.0.gap_mm"], FREQ, _synthetic(d3, {}, 0))
    r = res.correlation[0][1]
    assert not res.identifiable
    assert res.reason == (
        f"fluid.viscosity_pa_s and layers.0.gap_mm correlate at {r:+.4f} (|r| > 0.95): the data fix only a "
        "combination of them; fix one of them (drop --free layers.0.gap_mm, or set it with --set "
        "layers.0.gap_mm=VALUE)")


def test_cli_not_identifiable_is_one_line(tmp_path, d3):
    """The verdict is the whole of stderr: no "fitted ... rms" line as if the fit succeeded."""
    _csv(tmp_path / "shaker.csv", d3, {"fluid.viscosity_pa_s": 6.0})
    args = ["fit", "3layer", "shaker.csv", "--free", "fluid.viscosity_pa_s", "--free", "layers.0.gap_mm"]
    res = cli_in(tmp_path, *args)
    assert res.exit_code == 1
    (line,) = res.stderr.splitlines()
    assert line.startswith("not identifiable: fluid.viscosity_pa_s and layers.0.gap_mm correlate at +0.9")
    assert line.endswith("layers.0.gap_mm=VALUE)")
    res = cli_in(tmp_path, *args, "-o", "fitted.yaml")
    (line,) = res.stderr.splitlines()
    assert line.endswith("layers.0.gap_mm=VALUE); nothing written to fitted.yaml")


def test_summary_rounds_the_value_to_its_error():
    from pcprint.cli.common import format_pm

    assert format_pm(666.9, 99.6, "Hz") == "667 ± 100 Hz"
    assert format_pm(666.9, 101.0, "Hz") == "670 ± 100 Hz"
    assert format_pm(4.4642, 0.0506, "Pa*s") == "4.464 ± 0.051 Pa*s"
    assert format_pm(1275.9, 8.1, "Hz") == "1275.9 ± 8.1 Hz"
    assert format_pm(123456.0, 2345.0) == "123500 ± 2300"
    assert format_pm(2.95e9, 1.2e8, "Pa") == "(2.95 ± 0.12)e9 Pa"
    assert format_pm(12.5, None, "Hz") == "12.5 Hz"
    from pcprint.cli.common import format_g

    assert [format_g(x) for x in (12345.0, 1270.4, 4.5, 0.0123456, 2e6, None)] == [
        "12340", "1270", "4.5", "0.01235", "2e+06", "none"]


def test_calibrated_spec_of_a_resin_spec_puts_the_fluid_after_the_resin(tmp_path):
    """A spec that takes its materials from `resin:` gets the fitted fluid block right
    after `resin:` (which it overrides), not appended at the end; it loads back."""
    spec = tmp_path / "my part.yaml"
    src = (Path(__file__).resolve().parent.parent / "presets" / "3layer.yaml").read_text()
    start, end = src.index("\nlamella_material:") + 1, src.index("\nprint:") + 1
    spec.write_text(src[:start] + "resin: flexible80a\n" + src[end:])
    d = api.load(str(spec), mesh=False)
    data = F.model_db([substitute(d, {"fluid.viscosity_pa_s": 2.0 * d.fluid.viscosity_pa_s})], FREQ)[0]
    res = api.fit(d, ["fluid.viscosity_pa_s"], FREQ, data)
    out = api.calibrated_spec(d, res, data="g.csv", output=str(tmp_path / "cal v2.yaml"))
    keys = [ln.split(":")[0] for ln in out.splitlines() if ln[:1].isalpha()]
    assert keys[keys.index("resin") + 1] == "fluid" and "expect" not in keys
    assert "\nname: cal_v2\n" in out
    from pcprint.spec import parse_design

    back = parse_design(out, "cal v2.yaml", mesh=False)
    assert back.fluid.viscosity_pa_s == pytest.approx(2.0 * d.fluid.viscosity_pa_s, rel=1e-9)
    assert back == dataclasses.replace(res.design, name="cal_v2")


def test_a_value_the_offsets_absorb_is_said_so(d3):
    res = api.fit(d3, ["fluid.density_kg_m3"], FREQ3, np.tile(F.model_db([d3], FREQ)[0], 3), offsets_by=SPECIMENS)
    assert not res.identifiable
    assert res.reason == ("fluid.density_kg_m3 does not change the model's shape at these frequencies (zero "
                          "sensitivity beyond the level the per-specimen offsets absorb)")


def test_the_verdict_names_the_first_given_value_first(tmp_path, d3):
    """Whatever the order of --free, the pair is named in that order and the second is the
    one to fix; on the shipped raw example with its level taken as exact (--offsets none)
    E and mu correlate > 0.95 (+0.98; with the offsets fitted, under the default gap_mid,
    +0.895: identifiable)."""
    from pathlib import Path

    repo = Path(__file__).resolve().parent.parent
    for a, b in (("fluid.viscosity_pa_s", "lamella_material.modulus_pa"),
                 ("lamella_material.modulus_pa", "fluid.viscosity_pa_s")):
        res = cli_in(repo, "fit", "3layer", "examples/shaker-3layer-synthetic.csv", "--amp-gain", "1e9", "--mains",
                     "60", "--free", a, "--free", b, "--offsets", "none")
        assert res.exit_code == 1
        (line,) = res.stderr.splitlines()
        assert line.startswith(f"not identifiable: {a} and {b} correlate at +0.98")
        assert line.endswith(f"only their ratio; fix one of them (drop --free {b}, or set it with --set {b}=VALUE)")


def test_fitted_values_carry_no_digits_far_below_their_error(tmp_path):
    """The fit reports (and the spec records) a value to three digits below its standard
    error's first one, not the optimiser's 17 digits; layer values lose last-bit noise."""
    from pcprint.calibrate.params import rounded_to_error, tidy

    assert rounded_to_error(4.4642325496537545, 0.05058) == 4.46423
    assert rounded_to_error(1275.9488124106906, 8.09) == 1275.949
    assert rounded_to_error(0.30000000000000004, None) == 0.3 == tidy(0.1 + 0.2)
    res = cli_in(tmp_path, "fit", "3layer", str(Path(__file__).resolve().parent.parent / "examples" /
                 "shaker-3layer-synthetic.csv"), "--amp-gain", "1e9", "--mains", "60",
                 "--free", "fluid.viscosity_pa_s", "-o", "fitted.yaml", "--json")
    assert res.exit_code == 0, res.stderr
    par = json.loads(res.stdout)["fit"]["parameters"][0]
    assert par["value"] == 4.4761 and repr(par["value"]) == "4.4761"  # gap_mid, the default
    assert "viscosity_pa_s: 4.4761  # fitted" in (tmp_path / "fitted.yaml").read_text()


def test_fit_plot_shows_the_fitted_model_with_its_interval(tmp_path, monkeypatch):
    """--plot: the measured points (minus each specimen's fitted offset) against the fitted
    model, whose 95 % band is the delta method's: for one free value p, 1.96 |d dB/d ln p|
    se/p, checked against a finite difference of the model at p +- se."""
    import numpy as np

    from pcprint.calibrate.fit import fitted_band, model_db
    from pcprint.calibrate.params import substitute
    from pcprint.io import plots

    seen = {}
    real = plots.figure_bytes
    monkeypatch.setattr(plots, "figure_bytes", lambda fig, path, **kw: seen.setdefault("fig", fig) and real(fig, path, **kw))
    data = Path(__file__).resolve().parent.parent / "examples" / "shaker-3layer-synthetic.csv"
    args = ["fit", "3layer", str(data), "--amp-gain", "1e9", "--mains", "60", "--free", "fluid.viscosity_pa_s"]
    res = cli_in(tmp_path, *args, "--plot", "fit.png", "--json")
    assert res.exit_code == 0, res.stderr
    assert (tmp_path / "fit.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert json.loads(res.stdout)["fit"]["plot"] == "fit.png"
    assert res.stderr.splitlines()[-1] == "wrote fit.png"
    ax = seen["fig"].axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[0] == "fitted model, 95 % interval (from the fit's standard errors)"
    assert "fitted model: fluid.viscosity_pa_s = 4.476 ± 0.051" in labels
    assert "specimen C: 57 points, shifted -1.62 dB, its fitted offset" in labels

    from pcprint import api
    d = api.load("3layer", mesh=False)
    m = api.load_measurements(data, d, amp_gain_v_per_c=1e9, mains_hz=60.0)
    r = api.fit(d, ["fluid.viscosity_pa_s"], m.freq_hz, m.transmittance_db, offsets_by=m.specimen)
    f = np.geomspace(20, 2771, 50)
    band = fitted_band(r, f)
    v, se = r.values["fluid.viscosity_pa_s"], r.stderr["fluid.viscosity_pa_s"]
    up, dn = model_db([substitute(r.design, {"fluid.viscosity_pa_s": v + se}),
                       substitute(r.design, {"fluid.viscosity_pa_s": v - se})], f)
    assert band["fitted_db"] == pytest.approx(model_db([r.design], f)[0])
    assert band["hi_db"] - band["fitted_db"] == pytest.approx(1.959964 * np.abs(up - dn) / 2, rel=0.02, abs=1e-6)

    # E and mu with the level taken as exact: not identifiable (with offsets fitted, under the
    # default gap_mid, they are: +0.895)
    bad = cli_in(tmp_path, *args, "--free", "lamella_material.modulus_pa", "--offsets", "none", "--plot", "no.png")
    assert bad.exit_code == 1 and not (tmp_path / "no.png").exists()  # not identifiable: nothing written
