"""``pcprint compare`` and ``api.compare`` (docs/measurements.md sections 5-7): data made by the
model itself deviates by nothing and has the model's -3 dB point inside its interval; the
gate's exit codes; the JSON keys; the plot; the shipped example and the README section."""

from __future__ import annotations

import importlib.util
import json
import math
import re
import shlex
import shutil
from pathlib import Path

import numpy as np
import pytest

from conftest import cli_in
from pcprint import api
from pcprint.io.measurements import read_measurements

ROOT = Path(__file__).resolve().parent.parent
FREQ = np.unique(np.rint(np.geomspace(20.0, 3000.0, 120)))


@pytest.fixture(scope="module")
def design():
    return api.load("3layer", mesh=False)


@pytest.fixture(scope="module")
def model_db(design):
    return 20 * np.log10(np.abs(api.respond(design, freq_hz=FREQ).transmittance))


def _write_db(path: Path, db_by_specimen: dict[str, np.ndarray]) -> Path:
    lines = ["freq_hz,transmittance_db,specimen"]
    for s, db in db_by_specimen.items():
        lines += [f"{float(f)!r},{float(d)!r},{s}" for f, d in zip(FREQ, db)]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_data_made_by_the_model_deviates_by_nothing(tmp_path, design, model_db):
    p = _write_db(tmp_path / "m.csv", {s: model_db for s in "ABC"})
    res = api.compare(design, read_measurements(p))
    assert res.rms_db < 1e-9 and res.max_db < 1e-9 and abs(res.mean_db) < 1e-9
    assert [s["specimen"] for s in res.per_specimen] == ["A", "B", "C"]
    assert all(s["rms_db"] < 1e-9 and s["points"] == FREQ.size for s in res.per_specimen)
    # the crossing interpolated between measured points: within the local grid step of the model's
    mc = res.measured_corner
    step = float(np.max(np.diff(np.log(FREQ))))
    assert abs(math.log(mc["value"] / res.response.corner_hz)) < step / 10
    assert mc["ci95"] == [pytest.approx(mc["value"])] * 2  # identical specimens: no spread


@pytest.mark.parametrize("over", ["specimens", "points"])
def test_noisy_model_data_has_the_model_corner_inside_its_interval(tmp_path, design, model_db, over):
    rng = np.random.default_rng(12)
    p = _write_db(tmp_path / "n.csv", {s: model_db + rng.normal(0, 0.3, FREQ.size) for s in "ABCDE"})
    res = api.compare(design, read_measurements(p), seed=3, resamples=400, bootstrap_over=over)
    lo, hi = res.measured_corner["ci95"]
    assert lo < res.response.corner_hz < hi
    assert hi / lo < 1.3  # an interval that says something
    assert res.rms_db == pytest.approx(0.3, rel=0.15)


def test_raw_channels_made_by_the_model_deviate_by_nothing(tmp_path, design, model_db):
    t = 10 ** (model_db / 20)
    w = 2 * np.pi * FREQ
    lines = ["freq_hz,input_accel_m_s2,output_v,specimen"]
    for s, sens in (("A", 2e-4), ("B", 1e-4)):  # two cables, two sensitivities (C/m)
        accel = 1e-5 * w**2
        volts = sens * t * 1e-5 * 1e9
        lines += [f"{float(f)!r},{float(a)!r},{float(v)!r},{s}" for f, a, v in zip(FREQ, accel, volts)]
    p = tmp_path / "raw.csv"
    p.write_text("\n".join(lines) + "\n")
    m = api.load_measurements(p, design, amp_gain_v_per_c=1e9, normalise=f"model:{FREQ[np.argmin(abs(FREQ - 1000))]:g}")
    res = api.compare(design, m)
    assert res.rms_db < 1e-9
    assert [round(r["scale_db"], 6) for r in m.normalisation["per_specimen"]] == [
        round(-20 * math.log10(2e-4), 6), round(-20 * math.log10(1e-4), 6)]
    # pcprint compare's default, model: the least-squares offset over every point, exact for data made by the model
    m_ls = api.load_measurements(p, design, amp_gain_v_per_c=1e9, default_normalise="model")
    assert m_ls.normalisation["method"] == "model_fit"
    assert api.compare(design, m_ls).rms_db < 1e-9
    assert [round(r["scale_db"], 6) for r in m_ls.normalisation["per_specimen"]] == [
        round(-20 * math.log10(2e-4), 6), round(-20 * math.log10(1e-4), 6)]
    # highest: the same data, now off by the model's level at 3 kHz (what the summary reports)
    res_h = api.compare(design, api.load_measurements(p, design, amp_gain_v_per_c=1e9, normalise="highest"))
    there = res_h.per_specimen[0]["model_db_there"]
    assert res_h.per_specimen[0]["normalised_at_hz"] == 3000.0 and there < 0
    assert res_h.mean_db == pytest.approx(-there, abs=1e-9) and res_h.rms_db == pytest.approx(-there, abs=1e-9)


def _offset_file(tmp_path, model_db, offset_db):
    return _write_db(tmp_path / "o.csv", {"A": model_db + offset_db, "B": model_db - offset_db})


@pytest.mark.parametrize("limit, code", [("0.99", 1), ("1.01", 0), ("5", 0), ("0", 1)])
def test_the_gate_exits_1_outside_and_0_inside(tmp_path, model_db, limit, code):
    _offset_file(tmp_path, model_db, 1.0)  # every point 1 dB off: rms 1 dB
    res = cli_in(tmp_path, "compare", "3layer", "o.csv", "--max-rms-db", limit, "--json", "--resamples", "50")
    assert res.exit_code == code, res.output
    out = json.loads(res.stdout)
    assert out["rms_db"] == pytest.approx(1.0, abs=1e-9)
    assert out["gate"] == {"max_rms_db": float(limit), "passed": code == 0}
    assert ("FAIL" if code else "pass") in res.stderr.splitlines()[-1]


def test_without_a_gate_the_exit_code_is_0_and_a_negative_limit_is_bad_input(tmp_path, model_db):
    _offset_file(tmp_path, model_db, 10.0)
    res = cli_in(tmp_path, "compare", "3layer", "o.csv", "--resamples", "50")
    assert res.exit_code == 0
    res = cli_in(tmp_path, "compare", "3layer", "o.csv", "--max-rms-db", "-1")
    assert (res.exit_code, res.stderr) == (2, "Error: --max-rms-db: -1 dB is negative (expected a level in dB >= 0)\n")


def test_json_keys(tmp_path, model_db):
    _offset_file(tmp_path, model_db, 0.5)
    res = cli_in(tmp_path, "compare", "3layer", "o.csv", "--json", "--seed", "5", "--resamples", "100")
    out = json.loads(res.stdout)
    assert {"measured_corner_hz", "rms_db", "max_db", "per_specimen", "model_corner_hz", "gate", "data",
            "mean_db", "max_at_hz", "points", "reference", "dbdrop", "name", "model", "deviation", "outliers",
            "tool", "mains_spikes"} == set(out)
    mc = out["measured_corner_hz"]
    assert {"value", "ci95", "level_db", "bootstrap"} <= set(mc) and len(mc["ci95"]) == 2
    assert mc["bootstrap"] == {"over": "points", "resamples": 100, "seed": 5, "no_crossing": 0, "method": "percentile",
                               "points_near": mc["bootstrap"]["points_near"]}
    assert mc["bootstrap"]["points_near"] >= 10
    assert [p["specimen"] for p in out["per_specimen"]] == ["A", "B"]
    assert {"specimen", "points", "rms_db", "max_db", "mean_db", "measured_corner_hz"} <= set(out["per_specimen"][0])
    assert out["data"]["kind"] == "transmittance_db" and out["data"]["normalisation"] == {}
    # the same seed gives the same report
    again = cli_in(tmp_path, "compare", "3layer", "o.csv", "--json", "--seed", "5", "--resamples", "100")
    assert again.stdout == res.stdout


def test_the_plot_is_written_and_a_bad_plot_name_writes_nothing(tmp_path, model_db):
    _offset_file(tmp_path, model_db, 0.5)
    # (a PNG: the README section test)
    res = cli_in(tmp_path, "compare", "3layer", "o.csv", "--plot", "out/fig6.svg", "--resamples", "50")
    assert res.exit_code == 0 and b"<svg" in (tmp_path / "out" / "fig6.svg").read_bytes()[:500]
    res = cli_in(tmp_path, "compare", "3layer", "o.csv", "--plot", "out/fig6.jpg", "--json")
    assert res.exit_code == 2 and res.stdout == "" and not (tmp_path / "out" / "fig6.jpg").exists()


def test_compare_plot_draws_one_colour_per_specimen_and_the_masked_points(tmp_path, design):
    from pcprint.io.measured_plots import compare_plot

    m = api.load_measurements(ROOT / "examples" / "shaker-3layer-synthetic.csv", design, amp_gain_v_per_c=1e9,
                              mains_hz=60)
    res = api.compare(design, m, resamples=50)
    h = compare_plot(res.curve, m, model_corner_hz=res.response.corner_hz, measured_corner=res.measured_corner)
    colours = [p.get_color() for p in h["points"]]
    assert len(colours) == 3 and len(set(colours)) == 3
    assert h["masked"].get_xdata().size == len(m.masked_rows)
    assert h["model_line"].get_color() == "k"


# ---- the shipped example ---------------------------------------------------------------------
def _generator():
    spec = importlib.util.spec_from_file_location("make_synthetic", ROOT / "examples" / "make_synthetic.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_example_dataset_is_what_its_script_makes():
    committed = (ROOT / "examples" / "shaker-3layer-synthetic.csv").read_text(encoding="utf-8")
    made = _generator().csv_text()
    assert committed.splitlines()[0].startswith("# SYNTHETIC DATA, NOT A MEASUREMENT")
    a, b = committed.splitlines(), made.splitlines()
    assert len(a) == len(b) and [x for x in a if x.startswith("#")] == [x for x in b if x.startswith("#")]
    rows = lambda lines: [x.split(",") for x in lines if not x.startswith("#")][1:]  # noqa: E731
    for ra, rb in zip(rows(a), rows(b)):
        assert ra[0] == rb[0] and ra[3] == rb[3]
        np.testing.assert_allclose([float(ra[1]), float(ra[2])], [float(rb[1]), float(rb[2])], rtol=1e-5)


def test_the_example_has_what_the_readme_says(design):
    m = api.load_measurements(ROOT / "examples" / "shaker-3layer-synthetic.csv", design, amp_gain_v_per_c=1e9,
                              mains_hz=60)
    assert m.specimens == ["A", "B", "C"] and m.kind == "raw"
    rem = m.masked_points.freq_hz % 60
    assert len(m.masked_rows) > 0 and np.all(np.minimum(rem, 60 - rem) <= 2)
    # without masking the mains points make the deviation worse
    raw = api.compare(design, api.load_measurements(ROOT / "examples" / "shaker-3layer-synthetic.csv", design,
                                                    amp_gain_v_per_c=1e9), resamples=20)
    assert raw.max_db > api.compare(design, m, resamples=20).max_db + 2


def test_the_readme_section_runs_and_prints_what_it_shows(tmp_path):
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = re.search(r"## Compare with measurements\n(.*?)\n## ", readme, re.S).group(1)
    commands = [ln[2:] for ln in re.search(r"```console\n(.*?)```", section, re.S).group(1).splitlines()
                if ln.startswith("$ ")]
    shown = re.search(r"The first prints \(stderr\):\n\n```text\n(.*?)```", section, re.S).group(1)
    assert len(commands) == 2
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    for i, cmd in enumerate(commands):
        args = shlex.split(cmd)
        assert args[:2] == ["pcprint", "compare"]
        res = cli_in(tmp_path, *args[1:])  # in-process: the same command line, without a new interpreter
        assert res.exit_code == 0, res.stderr
        if i == 0:
            assert res.stderr == shown
        else:
            assert json.loads(res.stdout)["gate"]["passed"] is True
    assert (tmp_path / "out" / "compare-3layer.png").is_file()  # not over the tracked picture in docs/
    assert (ROOT / "docs" / "compare-3layer.png").is_file()


def test_the_gate_passes_at_its_limit_exactly(tmp_path, design, model_db):
    m = read_measurements(_offset_file(tmp_path, model_db, 0.7))
    rms = api.compare(design, m, resamples=10).rms_db
    assert api.compare(design, m, max_rms_db=rms, resamples=10).passed is True
    assert api.compare(design, m, max_rms_db=float(np.nextafter(rms, 0)), resamples=10).passed is False


def test_overrides_change_the_model_compared_with(tmp_path, model_db):
    _offset_file(tmp_path, model_db, 0.0)
    base = json.loads(cli_in(tmp_path, "compare", "3layer", "o.csv", "--json", "--resamples", "10").stdout)
    res = cli_in(tmp_path, "compare", "3layer", "o.csv", "--json", "--resamples", "10",
                 "--set", "fluid.viscosity_pa_s=9")
    out = json.loads(res.stdout)
    assert base["rms_db"] < 1e-9 and out["rms_db"] > 1  # the data are the 4.5 Pa s model's
    assert out["model_corner_hz"] < base["model_corner_hz"]  # a more viscous fluid lowers the -3 dB point


# ---- the normalisation of the shipped example (docs/measurements.md section 3) ------------------
EXAMPLE = ROOT / "examples" / "shaker-3layer-synthetic.csv"


def test_model_normalisation_holds_the_model_corner_and_ignores_one_mains_spike(design):
    by = {}
    for how in ("model", "highest"):
        for mains in (60, None):
            m = api.load_measurements(EXAMPLE, design, amp_gain_v_per_c=1e9, mains_hz=mains, normalise=how)
            by[how, mains] = (m, api.compare(design, m, resamples=300))
    model_corner = by["model", 60][1].response.corner_hz
    lo, hi = by["model", 60][1].measured_corner["ci95"]
    assert lo < model_corner < hi  # specimen A is the model: the interval holds its corner
    lo_h, hi_h = by["highest", 60][1].measured_corner["ci95"]
    assert hi_h < model_corner  # highest lifts every specimen by the model's -0.52 dB at the top: too low

    def scale_a(key):
        return by[key][0].normalisation["per_specimen"][0]["scale_db"]

    # the unmasked 3 kHz mains point moves A's scale by 0.03 dB under model, 11 dB under highest
    assert abs(scale_a(("model", None)) - scale_a(("model", 60))) < 0.1
    assert abs(scale_a(("highest", None)) - scale_a(("highest", 60))) > 10
    # and model recovers A's cable (2.0e-4 C/m in the file's comments) to 0.1 dB
    assert scale_a(("model", 60)) == pytest.approx(-20 * math.log10(2.0e-4), abs=0.1)
    assert all(abs(p["mean_db"]) < 1e-9 for p in by["model", 60][1].per_specimen)


def test_an_odd_specimen_is_named_in_a_warning_and_the_json(tmp_path):
    res = cli_in(ROOT, "compare", "3layer", str(EXAMPLE.relative_to(ROOT)), "--amp-gain", "1e9", "--normalise",
                 "highest", "--json", "--resamples", "50")
    out = json.loads(res.stdout)
    assert [o["specimen"] for o in out["outliers"]] == ["A"]
    o = out["outliers"][0]
    median = float(np.median([p["mean_db"] for p in out["per_specimen"]]))
    assert (o["statistic"], o["value_db"], o["median_db"], o["limit_db"]) == (
        "mean_db", out["per_specimen"][0]["mean_db"], median, 3.0)
    assert ("warning: specimen A: mean deviation +13.68 dB, more than 3 dB from the specimens' median -1.68 dB "
            "(check its mounting, cable and data)") in res.stderr.splitlines()
    # with the mains masked nobody is odd
    res = cli_in(ROOT, "compare", "3layer", str(EXAMPLE.relative_to(ROOT)), "--amp-gain", "1e9", "--mains", "60",
                 "--normalise", "highest", "--json", "--resamples", "50")
    assert json.loads(res.stdout)["outliers"] == [] and "warning" not in res.stderr


def test_resamples_without_a_crossing_are_counted_in_the_summary(tmp_path, model_db):
    # C 4 dB low never reaches -3 dB alone: every resample of C, C, C has no crossing
    _write_db(tmp_path / "x.csv", {"A": model_db, "B": model_db, "C": model_db - 4.0})
    res = cli_in(tmp_path, "compare", "3layer", "x.csv", "--json", "--resamples", "1000")
    out = json.loads(res.stdout)
    n = out["measured_corner_hz"]["bootstrap"]["no_crossing"]
    assert 10 < n < 80  # about 1000 / 27
    assert f"  {n} of 1000 resamples gave no crossing (left out of the interval)" in res.stderr.splitlines()
    assert [o["specimen"] for o in out["outliers"]] == ["C"]


def test_too_little_data_prints_no_interval(tmp_path, design, model_db):
    corner = api.respond(design).corner_hz  # the default model's (gap_mid: 1631 Hz)
    sel = np.argsort(np.abs(FREQ - corner))[:3]
    p = tmp_path / "few.csv"
    p.write_text("freq_hz,transmittance_db\n"
                 + "".join(f"{float(FREQ[i])!r},{float(model_db[i])!r}\n" for i in sorted(sel)))
    res = cli_in(tmp_path, "compare", "3layer", "few.csv", "--json")
    mc = json.loads(res.stdout)["measured_corner_hz"]
    assert mc["ci95"] is None and mc["value"] is not None
    assert (f"-3 dB point: model {corner:.4g} Hz, measured {mc['value']:.4g} Hz (no interval: 1 specimen and 3 points within "
            "a factor 1.5 of the crossing (a bootstrap needs at least 3 specimens or 10 points there); bootstrap "
            "over points, 1000 resamples, seed 0)") in res.stderr.splitlines()


def test_the_json_has_the_tool_versions(tmp_path, model_db):
    from pcprint.versions import versions

    _offset_file(tmp_path, model_db, 0.0)
    out = json.loads(cli_in(tmp_path, "compare", "3layer", "o.csv", "--json", "--resamples", "10").stdout)
    assert out["tool"] == versions() and out["tool"]["pcprint"]


def test_the_legend_covers_no_data(design):
    from pcprint.io.measured_plots import compare_plot

    m = api.load_measurements(EXAMPLE, design, amp_gain_v_per_c=1e9, mains_hz=60)
    res = api.compare(design, m, resamples=20)
    h = compare_plot(res.curve, m, model_corner_hz=res.response.corner_hz, measured_corner=res.measured_corner)
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = h["figure"]
    FigureCanvasAgg(fig).draw()
    legend = h["legend"].get_window_extent()
    axes = h["axes"][0].get_window_extent()
    assert legend.y1 < axes.y0  # entirely below the axes: over no point and no curve
    # and on the figure (to a pixel: the frameless box's padding)
    assert legend.y0 >= fig.bbox.y0 - 1 and legend.x0 >= fig.bbox.x0 - 1 and legend.x1 <= fig.bbox.x1 + 1


def test_the_summary_gives_each_cable_sensitivity_the_fit_implies(tmp_path):
    res = cli_in(ROOT, "compare", "3layer", str(EXAMPLE.relative_to(ROOT)), "--amp-gain", "1e9", "--mains", "60",
                 "--json", "--resamples", "20")
    out = json.loads(res.stdout)
    lines = res.stderr.splitlines()
    assert lines[4].endswith("  cable [C/m]")
    for line, r in zip(lines[5:8], out["data"]["normalisation"]["per_specimen"]):
        assert line.split()[0] == r["specimen"] and line.split()[-1] == f"{10 ** (-r['scale_db'] / 20):.2e}"
    assert [line.split()[-1] for line in lines[5:8]] == ["2.01e-04", "1.55e-04", "2.64e-04"]  # made with 2.0, 1.6, 2.5


def test_under_model_normalisation_an_odd_shape_is_named_by_its_rms(tmp_path, model_db):
    # raw channels: A and B the model's shape, C 8 dB too high below 200 Hz (a loose mount, say)
    lines = ["freq_hz,input_disp_m,output_charge_c,specimen"]
    for s, bump in (("A", 0.0), ("B", 0.0), ("C", 8.0)):
        db = model_db + np.where(FREQ < 200, bump, 0.0)
        lines += [f"{float(f)!r},1e-5,{float(2e-9 * 10 ** (d / 20))!r},{s}" for f, d in zip(FREQ, db)]
    (tmp_path / "raw.csv").write_text("\n".join(lines) + "\n")
    res = cli_in(tmp_path, "compare", "3layer", "raw.csv", "--json", "--resamples", "20")
    out = json.loads(res.stdout)
    assert out["data"]["normalisation"]["method"] == "model_fit"
    assert [(o["specimen"], o["statistic"]) for o in out["outliers"]] == [("C", "rms_db")]
    rms_c = out["per_specimen"][2]["rms_db"]
    assert out["outliers"][0]["value_db"] == rms_c and out["outliers"][0]["median_db"] == pytest.approx(0, abs=1e-9)
    assert (f"warning: specimen C: rms deviation +{rms_c:.2f} dB, more than 3 dB from the specimens' median +0.00 dB "
            "(check its mounting, cable and data)") in res.stderr.splitlines()


def test_the_moved_names_stay_importable_from_their_old_homes():
    """The comparison is computed in pcprint.calibrate.compare; the names it took from the API
    and the measured-data reader are the same objects there."""
    from pcprint import api
    from pcprint.calibrate import compare as kernel
    from pcprint.io import measurements as io_meas

    for name in ("measured_corner", "bootstrap_corner", "BOOTSTRAP_RESAMPLES", "MIN_SPECIMENS_FOR_CI",
                 "MIN_POINTS_NEAR", "NEAR_FACTOR", "mains_spikes", "mains_warning", "MAINS_SIGMAS"):
        assert getattr(io_meas, name) is getattr(kernel, name), name
    for name in ("CompareResult", "COMPARE_CURVE_MARGIN", "COMPARE_CURVE_POINTS", "OUTLIER_DB"):
        assert getattr(api, name) is getattr(kernel, name), name
    assert io_meas.mains_mask is kernel.mains_mask and io_meas.DEFAULT_MAINS_WIDTH_HZ == kernel.DEFAULT_MAINS_WIDTH_HZ
    with pytest.raises(AttributeError):
        io_meas.no_such_name  # noqa: B018


def test_of_two_specimens_neither_is_the_odd_one():
    """The median of two moves with each: however far apart, no outlier; of three, the odd one."""
    from pcprint.calibrate.compare import OUTLIER_DB, _outliers

    two = [{"specimen": "A", "mean_db": 0.0}, {"specimen": "B", "mean_db": 10 * OUTLIER_DB}]
    assert _outliers(two, "mean_db") == []
    three = two + [{"specimen": "C", "mean_db": 0.5}]
    assert [o["specimen"] for o in _outliers(three, "mean_db")] == ["B"]


def test_the_mains_mask_holds_the_harmonics_not_the_lowest_frequencies():
    """k >= 1: a frequency within the width of 0 Hz is not mains; 60 Hz and 120 Hz within 2 Hz are
    (inclusive), 63 Hz and 117.5 Hz not."""
    from pcprint.calibrate.compare import mains_mask

    f = np.array([0.5, 1.0, 2.0, 58.0, 60.0, 62.0, 63.0, 117.5, 118.0, 121.9])
    assert mains_mask(f, 60.0, 2.0).tolist() == [False, False, False, True, True, True, False, False, True, True]
