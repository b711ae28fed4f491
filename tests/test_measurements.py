"""The measured-data loader (docs/measurements.md sections 2-4): bad data is one line and exit 2,
mains masking removes exactly the harmonic bins, raw channels become the hand-computed
normalised compression."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from conftest import cli_in
from pcprint.calibrate.compare import bootstrap_corner, measured_corner
from pcprint.errors import DataError
from pcprint.io.measurements import (
    mains_mask,
    normalise_ratio,
    parse_normalise,
    read_measurements,
)

EXPECT_COLUMNS = (
    "expected a header row with freq_hz and one of: transmittance, transmittance_db, or raw channels "
    "input_accel_m_s2 or input_disp_m with output_charge_c or output_v (docs/measurements.md)"
)

# (file text, extra CLI options, the exact error line)
BAD = {
    "missing value column": ("freq_hz,x\n1,2\n", (),
                             f"d.csv:1: transmittance_db: missing column (found: freq_hz, x) ({EXPECT_COLUMNS})"),
    "missing freq_hz": ("# a comment\nf,transmittance_db\n1,2\n", (),
                        f"d.csv:2: freq_hz: missing column (found: f, transmittance_db) ({EXPECT_COLUMNS})"),
    "text in a number": ("freq_hz,transmittance_db\n10,-3\n20,abc\n", (),
                         "d.csv:3: transmittance_db: 'abc' is not a number (expected a level in dB, a finite number)"),
    "non-positive frequency": ("freq_hz,transmittance\n10,0.5\n0,0.5\n", (),
                               "d.csv:3: freq_hz: 0 is not > 0 (expected a frequency in Hz > 0)"),
    "negative frequency": ("freq_hz,transmittance\n-5,0.5\n", (),
                           "d.csv:2: freq_hz: -5 is not > 0 (expected a frequency in Hz > 0)"),
    "NaN": ("freq_hz,transmittance\n10,nan\n", (),
            "d.csv:2: transmittance: 'nan' is not a finite number (expected a ratio |X0/XN| > 0)"),
    "infinity": ("freq_hz,transmittance_db\ninf,1\n", (),
                 "d.csv:2: freq_hz: 'inf' is not a finite number (expected a frequency in Hz > 0)"),
    "frequency out of range": ("freq_hz,transmittance\n2e12,0.5\n", (),
                               "d.csv:2: freq_hz: 2e12 Hz is out of range (expected a frequency from 1e-06 Hz to "
                               "1e+09 Hz, where the model is trusted)"),
    "non-positive ratio": ("freq_hz,transmittance\n10,-0.5\n", (),
                           "d.csv:2: transmittance: -0.5 is not > 0 (expected a ratio |X0/XN| > 0)"),
    "no rows": ("freq_hz,transmittance_db\n\n# only a comment\n", (),
                "d.csv:1: no data rows after the header (expected at least one row of measured points)"),
    "empty file": ("", (), f"d.csv:1: no header row ({EXPECT_COLUMNS})"),
    "empty cell": ("freq_hz,transmittance_db\n10,\n", (),
                   "d.csv:2: transmittance_db: empty cell (expected a level in dB, a finite number)"),
    "field count": ("freq_hz,transmittance_db\n10,1,2\n", (),
                    "d.csv:2: 3 fields, the header has 2 (expected one value per header column)"),
    "column twice": ("freq_hz,freq_hz,transmittance_db\n", (),
                     "d.csv:1: freq_hz: column given twice (expected each column once)"),
    "two ratio columns": ("freq_hz,transmittance,transmittance_db\n10,1,0\n", (),
                          "d.csv:1: transmittance_db: both transmittance and transmittance_db given "
                          "(expected one transmittance column)"),
    "ratio and raw": ("freq_hz,transmittance,input_disp_m\n10,1,1\n", (),
                      "d.csv:1: input_disp_m: transmittance and raw channel input_disp_m both given "
                      "(expected either a transmittance column or raw channels, not both)"),
    "raw without output": ("freq_hz,input_disp_m\n10,1\n", (),
                           "d.csv:1: output_charge_c: missing column (found: freq_hz, input_disp_m) (expected an "
                           "output column (output_charge_c, or output_v with --amp-gain) with input_disp_m)"),
    "output_v without gain": ("freq_hz,input_disp_m,output_v\n10,1,1\n", (),
                              "d.csv:1: output_v: needs the charge amplifier's gain (expected --amp-gain V_PER_C "
                              "(the paper's amplifier: 1e9), or an output_charge_c column)"),
    "negative amplitude": ("freq_hz,input_accel_m_s2,output_charge_c\n10,1,-1e-9\n", (),
                           "d.csv:2: output_charge_c: -1e-9 is not > 0 (expected a charge amplitude in C > 0)"),
    "empty specimen": ("freq_hz,transmittance_db,specimen\n10,1,\n", (),
                       "d.csv:2: specimen: empty cell (expected a specimen label)"),
    "everything masked": ("freq_hz,transmittance_db\n60,1\n121,1\n", ("--mains", "60"),
                          "d.csv:2: freq_hz: every row is within 2 Hz of a multiple of 60 Hz "
                          "(expected some points away from the mains harmonics)"),
    "bad normalise": ("freq_hz,input_disp_m,output_charge_c\n10,1,1\n", ("--normalise", "model:abc"),
                      "--normalise: 'model:abc' is not a normalisation (expected model (the least-squares offset from the "
                      "model over every point), highest, model:HZ (the model's "
                      "|T| at HZ, a frequency inside every specimen's band) or factor:K (K > 0 in C/m))"),
    "normalise outside the band": ("freq_hz,input_disp_m,output_charge_c,specimen\n10,1,1,A\n20,1,1,A\n",
                                   ("--normalise", "model:5"),
                                   "--normalise: 5 Hz is outside the measured band of specimen 'A' (10-20 Hz) "
                                   "(expected model:HZ with HZ inside every specimen's measured band)"),
    "normalise for a ratio file": ("freq_hz,transmittance_db\n10,1\n", ("--normalise", "highest"),
                                   "--normalise: --normalise highest given for a transmittance_db column (expected "
                                   "no --normalise: a transmittance column is |X0/XN| already (raw channels only))"),
    "mains width": ("freq_hz,transmittance_db\n10,1\n", ("--mains", "50", "--mains-width-hz", "25"),
                    "--mains-width-hz: 25.0 Hz is out of range (expected a width in Hz, >= 0 and < 25 "
                    "(half the mains frequency))"),
}


@pytest.mark.parametrize("case", list(BAD), ids=list(BAD))
def test_bad_data_is_one_line_and_exit_2(tmp_path, case):
    text, options, line = BAD[case]
    (tmp_path / "d.csv").write_text(text, encoding="utf-8")
    res = cli_in(tmp_path, "compare", "minimal", "d.csv", *options)
    assert res.exit_code == 2, res.output
    assert res.stderr == f"Error: {line}\n"
    assert res.stdout == ""


def test_a_missing_file_and_text_that_is_not_utf8(tmp_path):
    res = cli_in(tmp_path, "compare", "minimal", "none.csv")
    assert (res.exit_code, res.stderr) == (
        2, "Error: none.csv: no such file (expected a CSV file of measured points)\n")
    (tmp_path / "b.csv").write_bytes(b"freq_hz,transmittance_db\n10,1\n20,\xff\n")
    res = cli_in(tmp_path, "compare", "minimal", "b.csv")
    assert (res.exit_code, res.stderr) == (2, "Error: b.csv:3: not UTF-8 text (expected a UTF-8 CSV file)\n")


def test_the_loader_raises_data_error_a_spec_error(tmp_path):
    p = tmp_path / "d.csv"
    p.write_text("freq_hz,transmittance\n10,x\n")
    with pytest.raises(DataError) as info:
        read_measurements(p)
    assert (info.value.file, info.value.line, info.value.path, info.value.exit_code) == (str(p), 2, "transmittance", 2)


# ---- mains masking ---------------------------------------------------------------------------
@pytest.mark.parametrize("mains, width", [(60.0, 2.0), (50.0, 2.0), (60.0, 0.0), (50.0, 0.5)])
def test_mains_masking_removes_exactly_the_harmonic_bins(tmp_path, mains, width):
    f = np.arange(20.0, 3000.25, 0.25)  # every quarter hertz: bins on, next to and between the harmonics
    p = tmp_path / "d.csv"
    p.write_text("freq_hz,transmittance_db\n" + "".join(f"{x:g},-3\n" for x in f))
    m = read_measurements(p, mains_hz=mains, mains_width_hz=width)
    # independently: the distance to the nearest multiple, by the remainder (no k at all)
    rem = np.mod(f, mains)
    dist = np.minimum(rem, mains - rem)
    expect_masked = dist <= width
    lines = np.arange(f.size) + 2
    assert m.masked_rows == tuple(int(x) for x in lines[expect_masked])
    np.testing.assert_array_equal(m.freq_hz, f[~expect_masked])
    np.testing.assert_array_equal(m.row, lines[~expect_masked])
    # the counts: 2*width/0.25 + 1 bins per harmonic inside the band
    per = int(round(2 * width / 0.25)) + 1
    harmonics = [k * mains for k in range(1, int(3000 // mains) + 1)
                 if k * mains - width >= 20 and k * mains + width <= 3000]
    assert len(m.masked_rows) >= per * len(harmonics)
    assert m.masked_points.freq_hz.size == len(m.masked_rows)


def test_mains_mask_boundary_is_inclusive_with_decimal_frequencies():
    f = np.array([59.9, 60.0, 60.1, 60.1000001, 119.9, 120.1, 179.89])
    np.testing.assert_array_equal(mains_mask(f, 60.0, 0.1), [True, True, True, False, True, True, False])


def test_without_mains_nothing_is_masked(tmp_path):
    p = tmp_path / "d.csv"
    p.write_text("freq_hz,transmittance_db\n60,1\n120,2\n")
    m = read_measurements(p)
    assert m.masked_rows == () and m.masked_points is None and m.freq_hz.tolist() == [60.0, 120.0]


# ---- raw channels: the hand-computed case of docs/measurements.md section 3 -----------------
def test_raw_channels_reproduce_the_hand_computed_case(tmp_path):
    p = tmp_path / "raw.csv"
    # 100 Hz: 3.94784176 m/s^2 = 1e-5 m; 0.02 V / 1e9 V/C = 2e-11 C; r = 2e-6 C/m
    p.write_text("freq_hz,input_accel_m_s2,output_v\n100,3.94784176,0.02\n")
    m = read_measurements(p, amp_gain_v_per_c=1e9, normalise="factor:2e-5")
    assert m.kind == "raw" and m.ratio_unit == "C/m"
    assert m.ratio[0] == pytest.approx(2e-6, rel=1e-8)
    assert m.transmittance_db[0] == pytest.approx(-20.0, abs=1e-7)  # 2e-6 / 2e-5 = 0.1
    assert m.normalisation["method"] == "factor" and m.normalisation["factor"] == 2e-5
    assert m.normalisation["displacement"] == "input_accel_m_s2 / (2 pi freq_hz)^2"
    assert m.normalisation["charge"] == "output_v / amp_gain_v_per_c"
    # the same point as a displacement and a charge
    q = tmp_path / "raw2.csv"
    q.write_text("freq_hz,input_disp_m,output_charge_c\n100,1e-5,2e-11\n")
    m2 = read_measurements(q, normalise="factor:2e-5")
    assert m2.ratio[0] == pytest.approx(2e-6, rel=1e-12) and m2.transmittance_db[0] == pytest.approx(-20.0, abs=1e-9)


def test_highest_and_model_normalisation_per_specimen(tmp_path):
    p = tmp_path / "raw.csv"
    # specimen A: ratio 1, 2, 4 uC/m at 10, 100, 1000 Hz; B: 3 at 10 and 1000 Hz (twice at 1000: 3 and 12)
    p.write_text("freq_hz,input_disp_m,output_charge_c,specimen\n"
                 "10,1,1e-6,A\n100,1,2e-6,A\n1000,1,4e-6,A\n10,1,3e-6,B\n1000,1,3e-6,B\n1000,1,12e-6,B\n")
    m = read_measurements(p)  # default: highest
    def db(x):
        return 20 * np.log10(x)

    np.testing.assert_allclose(m.transmittance_db, [db(1 / 4), db(2 / 4), 0.0, db(3 / 6), db(3 / 6), db(12 / 6)],
                               atol=1e-12)  # B's reference: the dB mean of 3 and 12 = 6
    assert [r["frequency_hz"] for r in m.normalisation["per_specimen"]] == [1000.0, 1000.0]
    # model:HZ with a model |T| = 0.5 everywhere; HZ = 100 Hz (B interpolated between 10 and 1000 Hz in log f)
    mm = read_measurements(p, normalise="model:100", model=lambda f: np.full(np.shape(f), 0.5))
    a = mm.specimen == "A"
    np.testing.assert_allclose(mm.transmittance_db[a], [db(0.25), db(0.5), db(1.0)], atol=1e-12)
    b_at_100 = (db(3e-6) + db(6e-6)) / 2  # halfway in log f between 10 Hz (3) and 1000 Hz (mean of 3 and 12)
    np.testing.assert_allclose(mm.transmittance_db[~a], db(np.array([3e-6, 3e-6, 12e-6])) - b_at_100 + db(0.5),
                               atol=1e-12)


def test_normalise_ratio_needs_the_model_for_model_normalisation():
    with pytest.raises(ValueError, match="model="):
        normalise_ratio([10.0, 20.0], [1.0, 2.0], ["", ""], "model:15")
    assert parse_normalise("highest") == {"method": "highest"}
    assert parse_normalise("factor:3") == {"method": "factor", "factor": 3.0}


def test_ratio_files_are_taken_as_they_are(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("\ufeff# exported\nfreq_hz,transmittance,phase_deg,note\n10,0.5,12,first\n20,0.25,30,x\n")
    m = read_measurements(p)
    assert m.kind == "transmittance" and m.normalisation == {}
    np.testing.assert_allclose(m.transmittance_db, 20 * np.log10([0.5, 0.25]))
    assert m.phase_deg.tolist() == [12.0, 30.0] and m.row.tolist() == [3, 4] and m.specimen.tolist() == ["", ""]


# ---- the measured -3 dB point ------------------------------------------------------------------
def test_measured_corner_interpolates_in_log_frequency():
    f = np.array([10.0, 100.0, 1000.0, 10000.0])
    db = np.array([-20.0, -10.0, 0.0, -5.0])
    level = 20 * math.log10(1 / math.sqrt(2))
    # between 100 Hz (-10 dB) and 1000 Hz (0 dB): log10 f = 2 + (level + 10) / 10
    assert measured_corner(f, db, level) == pytest.approx(10 ** (2 + (level + 10) / 10), rel=1e-12)
    assert measured_corner(f, db + 20, level) is None  # starts above: below the band
    assert measured_corner(f, db - 10, level) is None  # never reaches it
    # data that start exactly at the level start at it: the crossing is below the band
    assert measured_corner([10.0, 100.0], [-5.0, 0.0], -5.0) is None
    assert measured_corner([10.0, 100.0, 1000.0], [-8.0, -5.0, 0.0], -5.0) == pytest.approx(100.0, rel=1e-12)
    # repeated frequencies are averaged in dB first
    assert measured_corner([10, 10, 100], [-10, -4, 0], -5.0) == pytest.approx(10 ** (1 + 2 / 7))  # -7 dB at 10 Hz


def test_bootstrap_is_deterministic_per_seed(tmp_path):
    rng = np.random.default_rng(1)
    f = np.tile(np.geomspace(100, 10000, 30), 3)
    db = 10 * np.log10(1 / (1 + (1000 / f) ** 2)) + rng.normal(0, 0.3, f.size)
    p = tmp_path / "d.csv"
    p.write_text("freq_hz,transmittance_db,specimen\n"
                 + "".join(f"{float(a)!r},{float(b)!r},{'ABC'[i // 30]}\n" for i, (a, b) in enumerate(zip(f, db))))
    m = read_measurements(p)
    one, two, other = (bootstrap_corner(m, -3.0103, seed=s, resamples=200) for s in (7, 7, 8))
    assert one == two and one["ci95"] != other["ci95"]
    assert one["bootstrap"]["over"] == "specimens"
    lo, hi = one["ci95"]
    assert lo <= one["value"] <= hi
    pts = bootstrap_corner(m, -3.0103, seed=7, resamples=200, over="points")
    assert pts["bootstrap"]["over"] == "points" and pts["ci95"] != one["ci95"]


# ---- every bad cell in one run (docs/measurements.md section 2) --------------------------------
def test_every_bad_cell_of_every_row_is_reported_in_one_run(tmp_path):
    (tmp_path / "c.csv").write_text("freq_hz,transmittance_db,specimen\n10,abc,A\n-1,nan,A\n20,1\n30,,\n"
                                    "5e12,1,B\n40,1,B\n")
    res = cli_in(tmp_path, "compare", "minimal", "c.csv")
    assert res.exit_code == 2 and res.stdout == ""
    assert res.stderr.splitlines() == [
        "Error: c.csv:2: transmittance_db: 'abc' is not a number (expected a level in dB, a finite number)",
        "Error: c.csv:3: freq_hz: -1 is not > 0 (expected a frequency in Hz > 0)",
        "Error: c.csv:3: transmittance_db: 'nan' is not a finite number (expected a level in dB, a finite number)",
        "Error: c.csv:4: 2 fields, the header has 3 (expected one value per header column)",
        "Error: c.csv:5: transmittance_db: empty cell (expected a level in dB, a finite number)",
        "Error: c.csv:5: specimen: empty cell (expected a specimen label)",
        "Error: c.csv:6: freq_hz: 5e12 Hz is out of range (expected a frequency from 1e-06 Hz to 1e+09 Hz, "
        "where the model is trusted)",
    ]


def test_more_than_20_problems_end_with_how_many_more(tmp_path):
    from pcprint.errors import DataErrors
    from pcprint.io.measurements import MAX_REPORTED

    p = tmp_path / "d.csv"
    p.write_text("freq_hz,transmittance_db\n" + "".join(f"{i},x\n" for i in range(1, 30)))  # 29 bad rows
    res = cli_in(tmp_path, "compare", "minimal", "d.csv")
    lines = res.stderr.splitlines()
    assert res.exit_code == 2 and MAX_REPORTED == 20 and len(lines) == 21
    assert lines[0] == "Error: d.csv:2: transmittance_db: 'x' is not a number (expected a level in dB, a finite number)"
    assert lines[19].startswith("Error: d.csv:21: ")
    assert lines[-1] == "Error: ... and 9 more problems"
    with pytest.raises(DataError) as info:  # still a DataError, reading as the first problem
        read_measurements(p)
    assert isinstance(info.value, DataErrors) and (info.value.line, info.value.path) == (2, "transmittance_db")
    assert info.value.one_line().endswith("(and 28 more)")


def test_bad_ratios_of_raw_channels_are_all_reported(tmp_path):
    p = tmp_path / "r.csv"  # 1e-320 / 1e300: the ratio underflows to 0 on lines 2 and 4
    p.write_text("freq_hz,input_disp_m,output_charge_c\n10,1e300,1e-320\n20,1,1\n30,1e300,1e-320\n")
    with pytest.raises(DataError) as info:
        read_measurements(p, normalise="factor:1")
    assert [line.split(": ")[0] for line in info.value.lines()] == [f"{p}:2", f"{p}:4"]


@pytest.mark.parametrize("header, hint", [
    ("Freq_Hz,transmittance_db", "; did you mean 'freq_hz' for 'Freq_Hz'? column names are exact, lower case"),
    ("freq hz,transmittance_db", "; did you mean 'freq_hz' for 'freq hz'? column names are exact, lower case"),
    ("freq_hz;transmittance_db", "; the header is one field: the file looks semicolon-separated (';'), "
                                 "pcprint reads comma-separated CSV"),
    ("freq_hz\ttransmittance_db", "; the header is one field: the file looks tab-separated ('\\t'), "
                                  "pcprint reads comma-separated CSV"),
])
def test_a_missing_freq_hz_says_what_the_header_probably_meant(tmp_path, header, hint):
    (tmp_path / "d.csv").write_text(f"{header}\n10,1\n")
    res = cli_in(tmp_path, "compare", "minimal", "d.csv")
    found = " ".join(", ".join(header.split(",")).split())  # one line: a tab prints as a space
    assert (res.exit_code, res.stderr) == (
        2, f"Error: d.csv:1: freq_hz: missing column (found: {found}{hint}) ({EXPECT_COLUMNS})\n")


def test_a_value_column_in_another_case_is_hinted_too(tmp_path):
    (tmp_path / "d.csv").write_text("freq_hz,Transmittance_dB\n10,1\n")
    res = cli_in(tmp_path, "compare", "minimal", "d.csv")
    assert res.stderr == ("Error: d.csv:1: transmittance_db: missing column (found: freq_hz, Transmittance_dB; did "
                          "you mean 'transmittance_db' for 'Transmittance_dB'? column names are exact, lower case) "
                          f"({EXPECT_COLUMNS})\n")


# ---- --normalise model: the least-squares offset (docs/measurements.md section 3) --------------
def test_model_normalisation_is_the_least_squares_offset_per_specimen():
    rng = np.random.default_rng(4)
    f = np.tile(np.geomspace(20, 3000, 40), 2)
    spec = np.repeat(["A", "B"], 40)

    def model(x):
        return 1 / np.sqrt(1 + (1000 / np.asarray(x)) ** 2)

    ratio = model(f) * np.where(spec == "A", 2e-4, 5e-5) * 10 ** (rng.normal(0, 0.5, f.size) / 20)
    db, rec = normalise_ratio(f, ratio, spec, "model", model=model)
    assert rec["method"] == "model_fit" and parse_normalise("model") == {"method": "model_fit"}
    model_db = 20 * np.log10(model(f))
    for r in rec["per_specimen"]:
        sel = spec == r["specimen"]
        # independently: the one-column least-squares problem ones * c = model_db - raw_db
        c = np.linalg.lstsq(np.ones((40, 1)), model_db[sel] - 20 * np.log10(ratio[sel]), rcond=None)[0][0]
        assert r["scale_db"] == pytest.approx(c, abs=1e-9) and r["frequency_hz"] is None and r["points"] == 40
        np.testing.assert_allclose(db[sel], 20 * np.log10(ratio[sel]) + c, atol=1e-9)
        rms = lambda shift: np.sqrt(np.mean((db[sel] + shift - model_db[sel]) ** 2))  # noqa: E731
        assert rms(0) < min(rms(0.01), rms(-0.01))  # the minimum
    # the cable sensitivities are recovered to the noise over the root of the point count
    assert [round(-r["scale_db"] / 20, 1) for r in rec["per_specimen"]] == [
        round(math.log10(2e-4), 1), round(math.log10(5e-5), 1)]


def test_the_loader_defaults_to_highest_and_compare_to_model(tmp_path):
    p = tmp_path / "raw.csv"
    p.write_text("freq_hz,input_disp_m,output_charge_c\n10,1,1e-6\n100,1,2e-6\n1000,1,4e-6\n")
    half = lambda x: np.full(np.shape(x), 0.5)  # noqa: E731
    assert read_measurements(p, model=half).normalisation["method"] == "highest"  # what pcprint fit reads with
    m = read_measurements(p, model=half, default_normalise="model")
    assert m.normalisation["method"] == "model_fit"
    np.testing.assert_allclose(m.transmittance_db.mean(), 20 * math.log10(0.5), atol=1e-12)
    assert read_measurements(p, model=half, default_normalise="model", normalise="highest").normalisation == \
        read_measurements(p).normalisation  # an explicit --normalise wins
    res = cli_in(tmp_path, "compare", "minimal", "raw.csv", "--json", "--resamples", "10")
    assert res.exit_code == 0, res.stderr
    assert json.loads(res.stdout)["data"]["normalisation"]["method"] == "model_fit"
    assert res.stderr.splitlines()[1].startswith("normalised (model): ")


# ---- the interval rule (docs/measurements.md section 5) ----------------------------------------
def _bootstrap_file(tmp_path, f, db, spec):
    p = tmp_path / "b.csv"
    p.write_text("freq_hz,transmittance_db,specimen\n"
                 + "".join(f"{float(a)!r},{float(b)!r},{s}\n" for a, b, s in zip(f, db, spec)))
    return read_measurements(p)


def test_three_points_of_one_specimen_give_no_interval(tmp_path):
    m = _bootstrap_file(tmp_path, [900, 1000, 1100], [-6.0, -3.5, -1.0], "AAA")
    out = bootstrap_corner(m, -3.0103, seed=0, resamples=200)
    assert out["value"] == pytest.approx(1000 * (1.1 ** ((-3.0103 + 3.5) / 2.5)), rel=1e-9)
    assert out["ci95"] is None and out["bootstrap"]["points_near"] == 3
    assert out["note"] == ("no interval: 1 specimen and 3 points within a factor 1.5 of the crossing (a bootstrap "
                           "needs at least 3 specimens or 10 points there)")


def test_enough_points_or_specimens_give_an_interval(tmp_path):
    f = np.geomspace(100, 10000, 40)
    db = 10 * np.log10(1 / (1 + (1000 / f) ** 2))
    two = _bootstrap_file(tmp_path, np.tile(f, 2), np.tile(db, 2), ["A"] * 40 + ["B"] * 40)
    out = bootstrap_corner(two, -3.0103, resamples=100)
    assert out["ci95"] is not None and out["note"] is None and out["bootstrap"]["points_near"] >= 10
    few = np.array([500.0, 1000.0, 2000.0])  # 3 specimens of 3 points: the batch's spread is an interval
    three = _bootstrap_file(tmp_path, np.tile(few, 3), np.concatenate([[-7, -3.5, -1], [-7, -2.5, -1], [-7, -3, -1]]),
                            list("AAABBBCCC"))
    assert bootstrap_corner(three, -3.0103, resamples=100)["ci95"] is not None
