"""`pcprint response` and `pcprint sweep`: outputs, JSON keys, files, errors and exit codes."""

from __future__ import annotations

import json
import re
import os
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from pcprint import api
from pcprint.cli import main


def run(*args, cwd: Path):
    old = os.getcwd()
    os.chdir(cwd)
    try:
        return CliRunner().invoke(main, list(args))
    finally:
        os.chdir(old)


def files_under(path: Path) -> list[str]:
    return sorted(str(p.relative_to(path)) for p in path.rglob("*") if p.is_file())


GRID = ("--fmin", "1", "--fmax", "1e5", "--points", "121")


def test_response_json_has_the_public_keys(tmp_path):
    res = run("response", "3layer", "--json", *GRID, cwd=tmp_path)
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert isinstance(out, list) and len(out) == 1
    rep = out[0]
    assert rep["name"] == "3layer"
    r = rep["response"]
    for key in ("corner_hz", "reference", "static_db", "peak_db", "peak_hz", "upper_corner_hz", "resonances"):
        assert key in r
    assert r["reference"] == "|T| = 1 (locked-fluid limit); -3 dB = 1/sqrt(2)"
    assert r["corner_hz"] == pytest.approx(api.respond(api.load("3layer", mesh=False)).corner_hz, rel=1e-6)
    assert r["grid"] == {"fmin_hz": 1.0, "fmax_hz": 1e5, "points": 121, "spacing": "log"}
    assert [la["layer"] for la in rep["layers"]] == [1, 2, 3]
    assert all({"K_L", "B", "K_M", "M"} <= set(la) for la in rep["layers"])
    assert {"K_pc", "B_sc", "M_c", "K_sc", "derivation"} <= set(rep["core"])
    assert rep["model"]["formulas"] == "corrected" and rep["model"]["lamella_mass"] == "series"
    assert rep["fluid"]["total_ml"] > 0
    assert files_under(tmp_path) == []  # no files unless asked
    # the human table is on stderr, not mixed into the data
    assert "-3 dB [Hz]" in res.stderr and "3layer" in res.stderr and "reference:" in res.stderr


def test_response_overlay_writes_csv_and_plot(tmp_path):
    res = run("response", "2layer", "3layer", "--csv", "out/r.csv", "--plot", "out/r.png", "--phase", *GRID, cwd=tmp_path)
    assert res.exit_code == 0, res.output
    assert files_under(tmp_path) == ["out/r.csv", "out/r.png"]
    assert (tmp_path / "out/r.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    lines = (tmp_path / "out/r.csv").read_text().splitlines()
    assert lines[0] == ("freq_hz,2layer_magnitude,2layer_db,2layer_phase_deg,"
                        "3layer_magnitude,3layer_db,3layer_phase_deg")
    assert len(lines) == 1 + 121
    table = np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]])
    assert table[0, 0] == 1.0 and table[-1, 0] == pytest.approx(1e5)
    np.testing.assert_allclose(table[:, 2], 20 * np.log10(table[:, 1]), rtol=1e-12)
    assert "wrote out/r.csv" in res.stderr and "wrote out/r.png" in res.stderr


def test_response_outputs_are_deterministic(tmp_path):
    for sub in ("a", "b"):
        (tmp_path / sub).mkdir()
        res = run("response", "3layer", "--csv", "r.csv", "--plot", "r.png", *GRID, cwd=tmp_path / sub)
        assert res.exit_code == 0, res.output
    for name in ("r.csv", "r.png"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()


def test_response_set_override_applies(tmp_path):
    base = json.loads(run("response", "3layer", "--json", *GRID, cwd=tmp_path).stdout)[0]
    thick = json.loads(run("response", "3layer", "--json", "--set", "fluid.viscosity_pa_s=9", *GRID, cwd=tmp_path).stdout)[0]
    assert thick["response"]["corner_hz"] < base["response"]["corner_hz"]


def test_response_bad_inputs_are_one_line_exit_2_and_write_nothing(tmp_path):
    res = run("response", "nope", "--csv", "r.csv", cwd=tmp_path)
    assert res.exit_code == 2
    assert res.stderr.startswith("Error: nope: ") and res.stderr.count("\n") == 1
    assert "Traceback" not in res.output
    # a bad plot name is refused before the CSV is written
    res = run("response", "3layer", "--csv", "r.csv", "--plot", "r.gif", *GRID, cwd=tmp_path)
    assert res.exit_code == 2
    assert res.stderr == "Error: r.gif: unsupported plot type '.gif' (a file name ending in .png, .svg or .pdf)\n"
    res = run("response", "3layer", "--fmin", "10", "--fmax", "5", cwd=tmp_path)
    assert res.exit_code == 2
    assert res.stderr == "Error: --fmax: 5 Hz is not above --fmin 10 Hz (1e-06 Hz <= fmin < fmax <= 1e+09 Hz)\n"
    res = run("response", "3layer", "--set", "fluid.viscosity_pa_s=-1", "--csv", "r.csv", cwd=tmp_path)
    assert res.exit_code == 2 and res.stderr.startswith("Error: --set fluid.viscosity_pa_s=-1: ")
    assert files_under(tmp_path) == []


@pytest.mark.parametrize(
    "grid, message",
    [
        (("--fmin", "1e-3", "--fmax", "1e200", "--points", "50"),
         "Error: --fmax: 1e+200 Hz is out of range (1e-06 Hz <= fmin < fmax <= 1e+09 Hz)\n"),
        (("--fmin", "1e-300", "--fmax", "1e300", "--points", "5"),
         "Error: --fmin: 1e-300 Hz is out of range (1e-06 Hz <= fmin < fmax <= 1e+09 Hz)\n"),
        (("--fmin", "0",), "Error: --fmin: 0 Hz is out of range (1e-06 Hz <= fmin < fmax <= 1e+09 Hz)\n"),
        (("--fmin", "nan",), "Error: --fmin: nan Hz is out of range (1e-06 Hz <= fmin < fmax <= 1e+09 Hz)\n"),
        (("--fmax", "inf",), "Error: --fmax: inf Hz is out of range (1e-06 Hz <= fmin < fmax <= 1e+09 Hz)\n"),
        (("--fmin", "2e9", "--fmax", "3e9"),
         "Error: --fmin: 2e+09 Hz is out of range (1e-06 Hz <= fmin < fmax <= 1e+09 Hz)\n"),
    ],
)
@pytest.mark.parametrize("cmd", [("response", "3layer"), ("sweep", "3layer", "--vary", "fluid.viscosity_pa_s=1,2")])
def test_grid_out_of_range_is_one_line_exit_2_naming_the_option(tmp_path, cmd, grid, message):
    res = run(*cmd, *grid, "--json", "--csv", "x.csv", cwd=tmp_path)
    assert res.exit_code == 2
    assert res.stderr == message and res.stdout == ""
    assert files_under(tmp_path) == []


def test_grid_at_the_limits_gives_finite_numbers(tmp_path):
    res = run("response", "3layer", "--fmin", "1e-6", "--fmax", "1e9", "--points", "200", "--json", cwd=tmp_path)
    assert res.exit_code == 0, res.output
    r = json.loads(res.stdout)[0]["response"]
    assert r["corner_hz"] == pytest.approx(api.respond(api.load("3layer", mesh=False)).corner_hz, rel=1e-6)
    assert r["peak_db"] < 0 and 1e3 < r["peak_hz"] < 1e4
    # as words: "resonance" holds "nan", "information" holds "inf"
    assert not re.search(r"\b(inf|nan)\b", res.stderr, re.I) and "Warning" not in res.stderr


def test_grid_limits_are_stated_in_help(tmp_path):
    for cmd in ("response", "sweep"):
        out = " ".join(run(cmd, "--help", cwd=tmp_path).output.split())
        assert "1e-06 Hz <= fmin < fmax <= 1e+09 Hz" in out


def test_sweep_table_csv_json_and_plot(tmp_path):
    res = run("sweep", "3layer", "--vary", "fluid.viscosity_pa_s=1,4.5,18", "--csv", "mu.csv", "--plot", "mu.png",
              "--json", *GRID, cwd=tmp_path)
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["path"] == "fluid.viscosity_pa_s" and out["name"] == "3layer"
    rows = out["rows"]
    assert [r["value"] for r in rows] == [1, 4.5, 18]
    corners = [r["corner_hz"] for r in rows]
    assert corners[0] > corners[1] > corners[2]
    lines = (tmp_path / "mu.csv").read_text().splitlines()
    assert lines[0] == "value,corner_hz,upper_corner_hz,static_db,peak_db,peak_hz"
    assert [ln.split(",")[0] for ln in lines[1:]] == ["1", "4.5", "18"]
    assert [float(ln.split(",")[1]) for ln in lines[1:]] == corners
    assert (tmp_path / "mu.png").read_bytes()[:4] == b"\x89PNG"
    # the sweep's 4.5 Pa s row is the plain response of the preset
    single = json.loads(run("response", "3layer", "--json", *GRID, cwd=tmp_path).stdout)[0]
    assert corners[1] == single["response"]["corner_hz"]


def test_sweep_rows_carry_the_trust_verdict_of_each_design(tmp_path):
    """Each row's trust is pcprint response's verdict of that design (the checks it fails), in
    the JSON and in the table's last column, and the line below the table counts them."""
    from pcprint.physics import trust

    res = run("sweep", "3layer", "--vary", "layers.count=1,2,3,5", "--json", *GRID, cwd=tmp_path)
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    rows = out["rows"]
    want = [trust.assess(api.load("3layer", [f"layers.count={n}"], mesh=False), effects=False) for n in (1, 2, 3, 5)]
    assert [r["trust"] for r in rows] == [{"verdict": w["verdict"], "failed": w["failed"]} for w in want]
    assert out["trust_reference"] == "docs/model-notes.md, The trust region"
    table = [ln for ln in res.stderr.splitlines() if ln.split() and ln.split()[0] in {"1", "2", "3", "5"}]
    cells = ["inside" if w["verdict"] == "inside" else "OUTSIDE (" + ", ".join(w["failed"]) + ")" for w in want]
    assert [ln.endswith("  " + c) for ln, c in zip(table, cells)] == [True] * 4
    outside = sum(w["verdict"] == "outside" for w in want)
    assert (f"model trust region (docs/model-notes.md, The trust region): {outside} of 4 designs outside; "
            "pcprint response SPEC --set PATH=VALUE gives each check's numbers") in res.stderr


def test_sweep_over_layer_count_mixes_layer_counts_in_one_batch(tmp_path):
    res = run("sweep", "3layer", "--vary", "layers.count=1,2,3,4,5", "--json", *GRID, cwd=tmp_path)
    assert res.exit_code == 0, res.output
    corners = [r["corner_hz"] for r in json.loads(res.stdout)["rows"]]
    assert all(a < b for a, b in zip(corners, corners[1:]))


def test_sweep_bad_vary_is_one_line_exit_2(tmp_path):
    res = run("sweep", "3layer", "--vary", "viscosity", cwd=tmp_path)
    assert res.exit_code == 2
    assert res.stderr == ("Error: --vary: cannot parse 'viscosity' "
                          "(PATH=V1,V2,... e.g. fluid.viscosity_pa_s=1,2.25,4.5)\n")
    res = run("sweep", "3layer", "--vary", "fluid.viscosity_pa_s=1,1", cwd=tmp_path)
    assert res.exit_code == 2 and "repeated value" in res.stderr
    res = run("sweep", "3layer", "--vary", "fluid.viscosity_pa_s=1,-2", "--csv", "x.csv", cwd=tmp_path)
    assert res.exit_code == 2
    assert res.stderr.startswith("Error: --vary fluid.viscosity_pa_s=-2: fluid.viscosity_pa_s: ")
    assert res.stderr.count("\n") == 1
    assert files_under(tmp_path) == []


def test_sweep_several_vary_is_a_full_grid(tmp_path):
    res = run("sweep", "3layer", "--vary", "fluid.viscosity_pa_s=1,2", "--vary", "lamella_material.modulus_pa=1e6,2e6,4e6",
              "--csv", "g.csv", "--plot", "g.png", "--json", *GRID, cwd=tmp_path)
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["paths"] == ["fluid.viscosity_pa_s", "lamella_material.modulus_pa"]
    assert out["path"] == "fluid.viscosity_pa_s x lamella_material.modulus_pa"
    rows = out["rows"]
    # every combination, the last --vary fastest
    assert [(r["fluid.viscosity_pa_s"], r["lamella_material.modulus_pa"]) for r in rows] == [
        (1, 1e6), (1, 2e6), (1, 4e6), (2, 1e6), (2, 2e6), (2, 4e6)]
    assert all("value" not in r for r in rows)
    lines = (tmp_path / "g.csv").read_text().splitlines()
    assert lines[0] == ("fluid.viscosity_pa_s,lamella_material.modulus_pa,"
                        "corner_hz,upper_corner_hz,static_db,peak_db,peak_hz")
    assert [ln.split(",")[:2] for ln in lines[1:]] == [
        ["1", "1000000.0"], ["1", "2000000.0"], ["1", "4000000.0"],
        ["2", "1000000.0"], ["2", "2000000.0"], ["2", "4000000.0"]]
    assert (tmp_path / "g.png").read_bytes()[:4] == b"\x89PNG"
    # each grid point is the plain response with both fields set
    for r in rows[1], rows[5]:
        single = json.loads(run("response", "3layer", "--json", *GRID,
                                "--set", f"fluid.viscosity_pa_s={r['fluid.viscosity_pa_s']}",
                                "--set", f"lamella_material.modulus_pa={r['lamella_material.modulus_pa']}",
                                cwd=tmp_path).stdout)[0]["response"]
        assert r["corner_hz"] == single["corner_hz"]
    # higher viscosity lowers, higher modulus raises the corner, at every grid point
    c = {(r["fluid.viscosity_pa_s"], r["lamella_material.modulus_pa"]): r["corner_hz"] for r in rows}
    assert all(c[(1, e)] > c[(2, e)] for e in (1e6, 2e6, 4e6))
    assert all(c[(m, 1e6)] < c[(m, 2e6)] < c[(m, 4e6)] for m in (1, 2))
    head = res.stderr.splitlines()[0].split()
    assert head[:2] == ["fluid.viscosity_pa_s", "lamella_material.modulus_pa"]


def test_sweep_grid_bad_input_is_one_line_exit_2(tmp_path):
    res = run("sweep", "3layer", "--vary", "fluid.viscosity_pa_s=1,2", "--vary", "fluid.viscosity_pa_s=4", cwd=tmp_path)
    assert res.exit_code == 2
    assert res.stderr == ("Error: --vary: fluid.viscosity_pa_s is varied twice "
                          "(one --vary per field, with all its values: PATH=V1,V2,...)\n")
    many = ",".join(str(i) for i in range(1, 102))
    res = run("sweep", "3layer", "--vary", f"fluid.viscosity_pa_s={many}", "--vary", f"lamella_material.modulus_pa={many}",
              cwd=tmp_path)
    assert res.exit_code == 2
    assert res.stderr == "Error: --vary: 101 x 101 = 10201 combinations (at most 10000 designs per sweep)\n"
    # a bad value in the second --vary names that option
    res = run("sweep", "3layer", "--vary", "fluid.viscosity_pa_s=1,2", "--vary", "lamella_material.modulus_pa=1e6,-2",
              "--csv", "x.csv", cwd=tmp_path)
    assert res.exit_code == 2
    assert res.stderr.startswith("Error: --vary lamella_material.modulus_pa=-2: lamella_material.modulus_pa: ")
    assert res.stderr.count("\n") == 1
    res = run("sweep", "3layer", "--vary", "fluid.viscosity_pa_s=1,2", "--vary", "junk", cwd=tmp_path)
    assert res.exit_code == 2 and res.stderr.startswith("Error: --vary: cannot parse 'junk' ")
    assert files_under(tmp_path) == []


def test_help_documents_options_and_exit_codes(tmp_path):
    for cmd in ("response", "sweep"):
        res = run(cmd, "--help", cwd=tmp_path)
        assert res.exit_code == 0
        for opt in ("--csv", "--plot", "--json", "--fmin", "--fmax", "--points", "--set", "--preset-dir"):
            assert opt in res.output
        assert "Exit codes" in res.output
    assert "--phase" in run("response", "--help", cwd=tmp_path).output
    assert "--vary" in run("sweep", "--help", cwd=tmp_path).output


def test_paper_formulas_are_labelled_in_the_summary_and_the_report(tmp_path):
    res = run("response", "3layer", "--set", "model.formulas=paper", "--json", *GRID, cwd=tmp_path)
    assert res.exit_code == 0, res.output
    assert "NOTE: the paper's printed formulas" in res.stderr
    model = json.loads(res.stdout)[0]["model"]
    assert model["formulas"] == "paper" and "comparison only" in model["label"]
    default = json.loads(run("response", "3layer", "--json", *GRID, cwd=tmp_path).stdout)[0]
    assert default["model"]["formulas"] == "corrected"


def test_the_upper_crossing_is_called_the_upper_3_db_point_in_tables_and_help(tmp_path):
    # the JSON/CSV key stays upper_corner_hz (public); what a user reads says what it is
    res = run("response", "3layer", *GRID, cwd=tmp_path)
    assert res.exit_code == 0, res.output
    head, row = res.stderr.splitlines()[:2]
    assert "upper -3 dB [Hz]" in head and "roll-off" not in res.output
    upper = json.loads(run("response", "3layer", "--json", *GRID, cwd=tmp_path).stdout)[0]["response"]["upper_corner_hz"]
    cells = row.split()
    assert float(cells[-2]) == pytest.approx(upper, rel=5e-4)  # the column under the heading holds it
    res = run("sweep", "3layer", "--vary", "fluid.viscosity_pa_s=1,10", *GRID, cwd=tmp_path)
    assert res.exit_code == 0, res.output
    assert res.stderr.splitlines()[0].endswith("upper -3 dB [Hz]  trust") and "roll-off" not in res.output
    assert "upper -3 dB point" in " ".join(run("response", "--help", cwd=tmp_path).output.split())
