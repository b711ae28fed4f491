"""`pcprint build`: outputs, formats, the report, atomic writes and exit codes."""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path

import pytest
from click.testing import CliRunner

from pcprint.cli import main
from pcprint.geometry import build as B

PRESETS = Path(__file__).resolve().parent.parent / "presets"


def run(*args, cwd: Path):
    runner = CliRunner()
    import os

    old = os.getcwd()
    os.chdir(cwd)
    try:
        return runner.invoke(main, ["build", *args])
    finally:
        os.chdir(old)


def files_under(path: Path) -> list[str]:
    return sorted(str(p.relative_to(path)) for p in path.rglob("*") if p.is_file())


def test_default_outputs_stl_and_report(tmp_path):
    res = run("minimal", cwd=tmp_path)
    assert res.exit_code == 0, res.output
    assert files_under(tmp_path) == ["out/minimal.json", "out/minimal.stl"]
    rep = json.loads((tmp_path / "out/minimal.json").read_text())
    assert rep["name"] == "minimal"
    assert rep["geometry"]["bodies"] == 1 and rep["geometry"]["genus"] == 1 + 8
    assert [c["layer"] for c in rep["cavities"]] == [1]
    assert rep["fluid"]["basis"] == "analytic" and "measured_mm3" in rep["fluid"]
    assert res.stdout == ""  # data only with --json
    assert re.match(r"minimal: 1 body, 1 sealed cavity, fluid [0-9.]+ mL, resin [0-9.]+ mL, [0-9,]+ triangles\n"
                    r"-3 dB point [0-9.]+ Hz, (inside the model's trust region|outside the model's trust region: "
                    r"[a-z_, ]+); reference: \|T\| = 1 \(locked-fluid limit\); -3 dB = 1/sqrt\(2\); "
                    r"design rules: passed, 0 error\(s\), 0 warning\(s\)\n"
                    r"-3 dB point 95 % interval \(resin [a-z0-9]+ and form2 tolerance\): [0-9.]+-[0-9.]+ Hz, width [0-9]+ % "
                    r"of the corner \(resin alone [0-9]+ %, printer alone [0-9]+ %; 4000 draws, seed 0, ends' Monte Carlo "
                    r"error [0-9.]+ %\); model form: none, not sampled \(length_mm 10 is outside the sampled [0-9]+-[0-9]+\); "
                    r"pcprint response --model whole solves it\n"
                    r"wrote out/minimal.stl, out/minimal.json\n$", res.stderr)
    assert not re.search(r"\([^()]*\(", res.stderr), "nested parentheses in the summary"
    t = rep["trust"]
    assert (f"-3 dB point {rep['response']['corner_hz']:.4g} Hz, " + ("inside the model's trust region;" if t["verdict"]
            == "inside" else f"outside the model's trust region: {', '.join(t['failed'])};")) in res.stderr


def test_report_carries_model_and_design_rule_check(tmp_path):
    res = run("3layer", "--json", "-o", "pc.stl", cwd=tmp_path)
    assert res.exit_code == 0, res.output
    rep = json.loads(res.stdout)
    # the same numbers `pcprint response` gives: the build report embeds the model
    from pcprint import api

    assert rep["response"]["corner_hz"] == pytest.approx(api.respond(api.load("3layer", mesh=False)).corner_hz, rel=1e-9)
    assert {"corner_hz", "reference", "static_db", "peak_db", "peak_hz", "upper_corner_hz", "resonances"} <= set(rep["response"])
    assert [set(layer) >= {"K_L", "B", "K_M", "M"} for layer in rep["layers"]] == [True] * 3
    assert rep["drc"]["passed"] is True and rep["drc"]["mesh_checked"] is True


def test_rule_errors_refuse_to_write_unless_forced(tmp_path):
    # 0.3 mm walls break the Form 2 minimum supported wall (0.4 mm): exit 1, nothing written
    res = run("minimal", "--set", "layers.0.wall_mm=0.3", "-o", "pc.stl", cwd=tmp_path)
    assert res.exit_code == 1, res.output
    assert files_under(tmp_path) == []
    assert "error wall.lamella_min: lamella of layer 1 is 0.3 mm thick" in res.stderr
    assert res.stderr.rstrip().endswith(
        "Error: 1 design-rule error(s); nothing written (use --force to write anyway)")
    forced = run("minimal", "--set", "layers.0.wall_mm=0.3", "-o", "pc.stl", "--force", "--json", cwd=tmp_path)
    assert forced.exit_code == 0, forced.output
    assert files_under(tmp_path) == ["pc.stl"]
    rep = json.loads(forced.stdout)
    assert rep["drc"]["passed"] is False
    # the spec rule, and the same thin wall measured on the mesh by the radial ray casts
    assert sorted(f["rule"] for f in rep["drc"]["findings"] if f["severity"] == "error") == [
        "mesh.wall_thickness", "wall.lamella_min"]


def test_3mf_with_json_on_stdout(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    res = run("3layer", "-o", "pc.3mf", "--json", cwd=tmp_path)
    assert res.exit_code == 0, res.output
    assert files_under(tmp_path) == ["pc.3mf"]  # -o given: no default report
    rep = json.loads(res.stdout)
    for key in ("volume_mm3", "resin_ml", "bounding_box_mm", "triangles", "genus"):
        assert key in rep["geometry"]
    for key in ("total_mm3", "total_ml", "mass_g"):
        assert key in rep["fluid"]
    assert [set(c) >= {"layer", "volume_mm3", "analytic_mm3"} for c in rep["cavities"]] == [True] * 3
    scene = trimesh.load(tmp_path / "pc.3mf")
    (mesh,) = scene.geometry.values()
    # the file holds float32 coordinates (as the STL does): a 1e-7 relative rounding at most
    assert mesh.volume == pytest.approx(rep["geometry"]["volume_mm3"], rel=1e-6)
    assert "wrote pc.3mf" in res.stderr


def test_report_file_equals_stdout_and_stl_is_deterministic(tmp_path):
    a = run("3layer", "-o", "a.stl", "--report", "a.json", "--json", cwd=tmp_path)
    b = run("3layer", "-o", "b.stl", "--report", "b.json", cwd=tmp_path)
    assert a.exit_code == b.exit_code == 0
    assert (tmp_path / "a.json").read_text() == a.stdout
    ra, rb = json.loads(a.stdout), json.loads((tmp_path / "b.json").read_text())
    assert (ra.pop("outputs"), rb.pop("outputs")) == (
        [{"kind": "part", "path": "a.stl", "sha256": hashlib.sha256((tmp_path / "a.stl").read_bytes()).hexdigest(),
          "bytes": (tmp_path / "a.stl").stat().st_size}],
        [{"kind": "part", "path": "b.stl", "sha256": hashlib.sha256((tmp_path / "b.stl").read_bytes()).hexdigest(),
          "bytes": (tmp_path / "b.stl").stat().st_size}])
    assert ra == rb  # the report differs only in the names it records
    assert (tmp_path / "a.stl").read_bytes() == (tmp_path / "b.stl").read_bytes()


def test_spec_file_and_overrides(tmp_path):
    spec = tmp_path / "two.yaml"
    spec.write_text((PRESETS / "2layer.yaml").read_text())
    res = run(str(spec), "--set", "layers.gap_mm=1.5", "--set", "ties=none", "-o", "t.stl", "--json", cwd=tmp_path)
    assert res.exit_code == 0, res.output
    rep = json.loads(res.stdout)
    assert [c["outer_radius_mm"] for c in rep["cavities"]] == pytest.approx([5.5, 8.0])
    assert rep["geometry"]["genus"] == 1 and all(c["ties"] == 0 for c in rep["cavities"])


def test_fluid_out_is_the_cavity_volume(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    res = run("3layer", "-o", "p.stl", "--fluid-out", "fluid.stl", "--json", cwd=tmp_path)
    assert res.exit_code == 0, res.output
    rep = json.loads(res.stdout)
    fluid = trimesh.load(tmp_path / "fluid.stl")
    assert fluid.is_watertight and fluid.volume > 0
    total = sum(c["volume_mm3"] for c in rep["cavities"])
    assert fluid.volume == pytest.approx(total, rel=1e-5)  # float32 STL
    assert rep["fluid"]["measured_mm3"] == pytest.approx(total, rel=1e-15)
    assert len(fluid.split(only_watertight=False)) == 3
    # never mixed into the printable file
    part = trimesh.load(tmp_path / "p.stl")
    assert part.volume == pytest.approx(rep["geometry"]["volume_mm3"], rel=1e-5)


@pytest.mark.parametrize("args, msg", [
    (("-o", "pc.obj"), "Error: pc.obj: -o: unsupported output type '.obj' (a file name ending in .stl or .3mf)\n"),
    (("-o", "pc"), "Error: pc: -o: unsupported output type '(none)' (a file name ending in .stl or .3mf)\n"),
    (("--fluid-out", "f.ply"), "Error: f.ply: --fluid-out: unsupported output type '.ply' (a file name ending in .stl or .3mf)\n"),
])
def test_unsupported_output_type_is_bad_input(tmp_path, args, msg):
    res = run("minimal", *args, cwd=tmp_path)
    assert res.exit_code == 2
    assert res.stderr == msg
    assert files_under(tmp_path) == []


def test_verification_failure_writes_nothing(tmp_path, monkeypatch):
    real = B.tie_sinks_mm
    monkeypatch.setattr(B, "tie_sinks_mm", lambda d, g: (real(d, g)[0], -0.1))  # ties miss the lamella
    res = run("3layer", "-o", "pc.stl", "--report", "r.json", "--fluid-out", "f.stl", cwd=tmp_path)
    assert res.exit_code == 3
    assert res.stderr.startswith("Error: geometry verification failed at stage 'genus': genus 1, expected 73")
    assert res.stderr.count("\n") == 1 and "Traceback" not in res.output
    assert files_under(tmp_path) == []
    # also with default outputs: no out/ files
    res = run("3layer", cwd=tmp_path)
    assert res.exit_code == 3 and files_under(tmp_path) == []


def test_triangle_budget_refusal(tmp_path):
    res = run("5layer", "--set", "mesh.max_triangles=5000", cwd=tmp_path)
    assert res.exit_code == 2
    m = re.fullmatch(
        r"Error: preset 5layer:\d+:\d+: mesh\.chord_tolerance_mm: the mesh would have about ([0-9,]+) triangles at a "
        r"chord tolerance of 0\.005 mm, over the budget of 5,000 \(a coarser mesh\.chord_tolerance_mm, or raise the "
        r"budget with --set mesh\.max_triangles=(\d+)\)\n",
        res.stderr,
    )
    assert m, res.stderr
    assert int(m.group(1).replace(",", "")) == int(m.group(2))
    assert files_under(tmp_path) == []
    ok = run("5layer", "--set", f"mesh.max_triangles={m.group(2)}", "-o", "ok.stl", cwd=tmp_path)
    assert ok.exit_code == 0, ok.output


def test_existing_output_is_replaced_atomically(tmp_path):
    (tmp_path / "pc.stl").write_bytes(b"old")
    res = run("minimal", "-o", "pc.stl", cwd=tmp_path)
    assert res.exit_code == 0
    raw = (tmp_path / "pc.stl").read_bytes()
    n = int.from_bytes(raw[80:84], "little")
    assert len(raw) == 84 + 50 * n and n > 0
    assert files_under(tmp_path) == ["pc.stl"]  # no temp files left
    # a failed build leaves the previous file untouched
    res = run("minimal", "-o", "pc.stl", "--set", "mesh.max_triangles=10", cwd=tmp_path)
    assert res.exit_code == 2 and (tmp_path / "pc.stl").read_bytes() == raw


def test_output_onto_a_directory_is_refused(tmp_path):
    (tmp_path / "d.stl").mkdir()
    res = run("minimal", "-o", "d.stl", cwd=tmp_path)
    assert res.exit_code == 2  # click's own check of the option value
    assert "'d.stl' is a directory" in res.stderr and "Traceback" not in res.output
    # a report path whose folder cannot be made: exit 3 (could not finish), nothing else written
    (tmp_path / "blocker").write_text("a file, not a folder")
    res = run("minimal", "-o", "ok.stl", "--report", "blocker/r.json", cwd=tmp_path)
    assert res.exit_code == 3 and res.stderr.startswith("Error: cannot create folder blocker")
    assert files_under(tmp_path) == ["blocker"]


def test_help_documents_exit_codes():
    res = CliRunner().invoke(main, ["build", "--help"])
    assert res.exit_code == 0
    text = " ".join(res.output.split())
    assert "Exit codes: 0 ok; 1 design-rule errors; 2 bad input" in text and "3 could not finish" in text
    for flag in ("-o, --output", "--json", "--report", "--fluid-out", "--set", "--preset-dir"):
        assert flag in res.output


@pytest.mark.parametrize("extra", [["--fluid-out", "x.stl"], ["--report", "x.stl"], ["--fluid-out", "./x.stl"]])
def test_two_outputs_onto_one_file_are_refused(tmp_path, extra):
    res = run("minimal", "-o", "x.stl", *extra, cwd=tmp_path)
    assert res.exit_code == 2, res.output
    option = extra[0]
    assert res.stderr == f"Error: {extra[1]}: {option} names the same file as -o (a different file for each output)\n"
    assert files_under(tmp_path) == []


def test_forced_build_reports_each_finding_once(tmp_path):
    res = run("minimal", "--set", "print.resin=XYZ", "--force", "-o", "x.stl", cwd=tmp_path)
    assert res.exit_code == 0, res.output
    assert res.stderr.count("error print.resin_known: unknown resin 'XYZ'") == 1
    assert res.stderr.count("writing anyway (--force)") == 1


def test_an_unwritable_target_is_one_line_exit_3(tmp_path):
    # /proc refuses new files: the temp file itself cannot be made
    res = run("minimal", "-o", "/proc/pcprint-test.stl", cwd=tmp_path)
    assert res.exit_code == 3, res.output
    assert res.stderr.splitlines()[-1] == "Error: cannot write /proc/pcprint-test.stl: No such file or directory"


def test_overrides_are_named_in_the_summary_and_recorded_in_the_report(tmp_path):
    res = run("minimal", "--set", "layers.count=2", "--set", "ties={per_ring: 8, rings: 1, diameter_mm: 0.8}",
              cwd=tmp_path)
    assert res.exit_code == 0, res.output
    assert res.stderr.splitlines()[-1] == (
        "wrote out/minimal.stl, out/minimal.json "
        "(with --set layers.count=2 --set 'ties={per_ring: 8, rings: 1, diameter_mm: 0.8}')"
    )
    rep = json.loads((tmp_path / "out/minimal.json").read_text())
    assert rep["overrides"] == ["layers.count=2", "ties={per_ring: 8, rings: 1, diameter_mm: 0.8}"]
    assert len(rep["cavities"]) == 2
    # without overrides the key is there and empty (a key is never missing)
    res = run("minimal", cwd=tmp_path)
    assert res.stderr.splitlines()[-1] == "wrote out/minimal.stl, out/minimal.json"
    assert json.loads((tmp_path / "out/minimal.json").read_text())["overrides"] == []
