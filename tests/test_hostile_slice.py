"""Hostile input, round 3: the slicer's and validate's work bounds, links and folders as
outputs, and no "inf" in a report. Each work bound is refused before the work (exit 2,
one line naming the option and the limit, nothing written) and answers in seconds under
a 3 GiB address-space cap."""

from __future__ import annotations

import json
import os
import re
import stat
import textwrap
from pathlib import Path

import pytest
from hostile_helpers import cli, listing, run


# ---- 1. the slicer's layers, layer-pixels and kept images are counted before the build ----------
@pytest.mark.parametrize("args, line", [
    (["--layer-height", "1e-5"], "Error: --layer-height: a 1e-05 mm layer cuts the 20 mm part into 2,000,000 layers "
                                 "(at most 10,000 layers: a layer height of at least 0.002 mm)"),
    (["--layer-height", "1e-9"], "Error: --layer-height: a 1e-09 mm layer cuts the 20 mm part into 20,000,000,000 "
                                 "layers (at most 10,000 layers: a layer height of at least 0.002 mm)"),
    (["--layer-height", "0.005", "--pixel-mm", "0.01"],
     "Error: --layer-height: 4,000 layers of 6,927,424 pixels are 27,709,696,000 layer-pixels to expose "
     "(at most 5,000,000,000: a coarser --pixel-mm or --layer-height)"),
    (["--layer-height", "0.01", "--pixel-mm", "0.03", "-o", "l.zip"],
     "Error: -o: 2,000 layer images of 774,400 pixels are 1,548,800,000 pixels to keep "
     "(at most 1,000,000,000 pixels of layer images: a coarser --pixel-mm or --layer-height, or no images)"),
    (["--layer-height", "0.01", "--pixel-mm", "0.03", "--png-dir", "p"],
     "Error: --png-dir: 2,000 layer images of 774,400 pixels are 1,548,800,000 pixels to keep "
     "(at most 1,000,000,000 pixels of layer images: a coarser --pixel-mm or --layer-height, or no images)"),
])
def test_slice_work_over_a_bound_is_refused_before_the_build(tmp_path, args, line):
    res = run(["slice", "3layer", *args], tmp_path, capped=True, timeout=30)
    assert (res.returncode, res.stderr) == (2, line + "\n")
    assert listing(tmp_path) == []


def test_a_spec_layer_height_over_the_layer_bound_names_the_spec_line(tmp_path):
    (tmp_path / "s.yaml").write_text(textwrap.dedent("""\
        pcprint: 1
        name: thin
        length_mm: 20
        end_cap_mm: 1
        core: {radius_mm: 2, bore_diameter_mm: 0}
        ties: none
        layers: {count: 1, gap_mm: 0.5, wall_mm: 0.5}
        lamella_material: {modulus_pa: 5.5e6, density_kg_m3: 1150, poisson_ratio: 0.45}
        fluid: {viscosity_pa_s: 4.5, density_kg_m3: 1100}
        print: {orientation: axis-vertical, layer_height_mm: 0.0001, resin: FLFL8001}
        """))
    res = run(["slice", "s.yaml"], tmp_path, capped=True, timeout=30)
    assert res.returncode == 2
    assert res.stderr == ("Error: s.yaml:10:54: print.layer_height_mm: a 0.0001 mm layer cuts the 20 mm part into "
                          "200,000 layers (at most 10,000 layers: a layer height of at least 0.002 mm)\n")


def test_the_bounds_pass_every_preset_at_its_own_and_the_finest_layer_height():
    from pcprint import api, checks, library
    from pcprint.slicing import bounds

    for row in library.list_presets(()):
        design = api.load(row["path"])
        if design.print.orientation != "axis-vertical":
            continue
        for h in (None, 0.025):
            model = api.exposure(design, layer_height_mm=h)
            bounds.refuse_slice_work(design, model, keep_images=True)  # raises if a preset is refused
    # and the bound is where the docs put it: the Form 2's build height at its finest layer
    assert 195 / 0.025 <= bounds.MAX_SLICE_LAYERS < 2 * 195 / 0.025
    assert checks.resolve_profile(api.load("3layer"), None).name == "form2"


# ---- 2. a dangling symlink as an output: what a shell's > does -----------------------------------
@pytest.mark.parametrize("args", [
    ["build", "minimal", "-o", "d.stl"],
    ["build", "minimal", "-o", "ok.stl", "--report", "d.json"],
    ["render", "minimal", "-o", "d.png"],
    ["response", "minimal", "--csv", "d.csv"],
    ["schema", "-o", "d.json"],
    ["slice", "minimal", "-o", "d.zip"],
])
def test_a_dangling_link_into_a_missing_folder_is_exit_2_and_makes_nothing(tmp_path, args):
    target = args[-1]
    (tmp_path / "work").mkdir()
    (tmp_path / "work" / target).symlink_to(f"../elsewhere/a/b/x{Path(target).suffix}")
    res = run(args, tmp_path / "work", timeout=120)
    assert res.returncode == 2, res.stderr
    assert res.stderr.splitlines()[-1] == (
        f"Error: {target}: is a symlink to ../elsewhere/a/b/x{Path(target).suffix}, in a folder that does not "
        "exist (a link into an existing folder, as a shell's > needs)")
    assert listing(tmp_path) == ["work"] and listing(tmp_path / "work") == [target]


def test_a_path_through_a_dangling_link_is_exit_2_and_makes_nothing(tmp_path):
    (tmp_path / "out").symlink_to("gone/x")
    res = run(["build", "minimal", "-o", "out/sub/p.stl"], tmp_path, timeout=120)
    assert res.returncode == 2
    assert res.stderr.splitlines()[-1] == ("Error: out/sub/p.stl: its folder out is a symlink to gone/x, which does "
                                           "not exist (a path through existing folders, as a shell's > needs)")
    assert listing(tmp_path) == ["out"]


def test_a_dangling_link_into_an_existing_folder_is_written_through_as_by_a_shell(tmp_path):
    (tmp_path / "parts").mkdir()
    (tmp_path / "p.stl").symlink_to("parts/new.stl")
    res = run(["build", "minimal", "-o", "p.stl", "-q"], tmp_path, timeout=120)
    assert (res.returncode, res.stderr) == (0, "")
    assert (tmp_path / "p.stl").is_symlink() and (tmp_path / "parts" / "new.stl").read_bytes()[:5] != b""
    assert listing(tmp_path / "parts") == ["new.stl"]


# ---- 3. a PNG folder: the layer images pcprint wrote there are replaced, the rest stays ----------
def pngs(folder: Path) -> list[str]:
    return [n for n in listing(folder) if re.fullmatch(r"\d{5}_z\d+\.\d{4}\.png", n)]


def test_slicing_again_into_a_png_folder_replaces_the_earlier_layer_images_only(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    (out / "99999_z0.0000.png").write_bytes(b"mine too")  # named like a layer image, written by the user
    res = cli(tmp_path, "slice", "minimal", "--layer-height", "0.05", "--pixel-mm", "0.1", "--png-dir", "out")
    assert res.exit_code == 0, res.stderr
    assert res.stderr.splitlines()[-1] == "wrote 200 PNGs in out"
    assert len(pngs(out)) == 201
    res = cli(tmp_path, "slice", "minimal", "--layer-height", "0.1", "--pixel-mm", "0.1", "--png-dir", "out")
    assert res.exit_code == 0, res.stderr
    assert res.stderr.splitlines()[-1] == "wrote 100 PNGs in out (removed the 200 an earlier slice wrote there)"
    assert len(pngs(out)) == 101 and "00099_z9.9500.png" in pngs(out) and "00000_z0.0250.png" not in pngs(out)
    assert (out / "notes.txt").read_text() == "mine" and (out / "99999_z0.0000.png").read_bytes() == b"mine too"
    manifest = json.loads((out / ".pcprint-layers.json").read_text())
    assert manifest["layer_images"] == sorted(n for n in pngs(out) if n != "99999_z0.0000.png")


def test_a_png_folder_with_a_foreign_list_of_images_is_refused_before_the_slice(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / ".pcprint-layers.json").write_text('{"layer_images": ["../../etc/passwd"]}')
    res = cli(tmp_path, "slice", "minimal", "--png-dir", "out")
    assert res.exit_code == 2
    assert res.stderr == ("Error: --png-dir: out/.pcprint-layers.json is not the list of layer images pcprint writes "
                          "(a folder without a file of that name, or one pcprint sliced into)\n")
    assert listing(out) == [".pcprint-layers.json"]


# ---- 4. the layer height sliced is the layer height the rules check -------------------------------
def test_a_layer_height_the_printer_does_not_make_fails_the_rules(tmp_path):
    res = cli(tmp_path, "slice", "3layer", "--layer-height", "10")
    assert res.exit_code == 1
    lines = res.stderr.splitlines()
    assert lines[0] == ("preset 3layer (--layer-height 10): error print.layer_height: layer height 10 mm is not "
                        "allowed for resin FLFL8001 on the Formlabs Form 2 (allowed: 0.05, 0.1 mm; nearest 0.1 mm) "
                        "[print.layer_height_mm] (measured 10 mm, limit 0.1 mm)")
    assert lines[-1] == "Error: 1 design-rule error(s); not sliced (use --force to slice anyway)"
    res = cli(tmp_path, "slice", "3layer", "--layer-height", "0.05", "-q")
    assert res.exit_code == 0 and "print.layer_height" not in res.stderr, res.stderr



def test_a_layer_of_many_penetration_depths_has_a_finite_dose(tmp_path):
    """At a 10 mm layer (forced past the rules) the window dose is about 1e58 Ec, past single
    precision: the walk keeps its dose in double there, and every dose it reports is finite."""
    (tmp_path / "deep.yaml").write_text(json.dumps({  # JSON is YAML: one open layer whose middle is in the span
        "pcprint": 1, "name": "deep", "length_mm": 26.0, "end_cap_mm": 1.0,
        "core": {"radius_mm": 0.02, "bore_diameter_mm": 0}, "layers": {"count": 1, "gap_mm": 1.0, "wall_mm": 1.0},
        "lamella_material": {"modulus_pa": 5.5e6, "density_kg_m3": 1150, "poisson_ratio": 0.45},
        "fluid": {"viscosity_pa_s": 4.5, "density_kg_m3": 1100}, "ties": "none",
        "print": {"orientation": "axis-vertical", "layer_height_mm": 0.05, "resin": "FLFL8001"}}))
    res = cli(tmp_path, "slice", "deep.yaml", "--layer-height", "10", "--force", "--json", "-o", "l.zip")
    assert res.exit_code == 0 and "error print.layer_height" in res.stderr, res.stderr  # forced: sliced anyway
    cavities = json.loads(res.stdout)["cavities"]
    assert cavities and all(0 < c["max_dose_over_ec"] < 1e300 for c in cavities), cavities
    assert not re.search(r"\b(inf|nan)\b", res.stdout + res.stderr, re.I)

# ---- 5. special and empty targets name the option --------------------------------------------------
@pytest.mark.parametrize("kind, line", [
    ("", "Error: pcprint slice: Invalid value for '--png-dir': an empty folder name (expected a folder name) "
         "(see 'pcprint slice --help')"),
    ("fifo", "Error: --png-dir: t is a FIFO, not a folder (a folder, or the name of a new one)"),
    ("null", "Error: --png-dir: t is a character device, not a folder (a folder, or the name of a new one)"),
    ("dangling", "Error: --png-dir: t is a symlink to gone/x, which does not exist (a folder, or the name of a new one)"),
])
def test_a_special_or_empty_png_dir_is_exit_2_naming_the_option(tmp_path, kind, line):
    target = "" if kind == "" else "t"
    if kind == "fifo":
        os.mkfifo(tmp_path / "t")
    elif kind == "null":
        try:
            os.mknod(tmp_path / "t", 0o666 | stat.S_IFCHR, os.makedev(1, 3))
        except PermissionError:
            pytest.skip("mknod needs root")
    elif kind == "dangling":
        (tmp_path / "t").symlink_to("gone/x")
    before = listing(tmp_path)
    res = run(["slice", "minimal", "--png-dir", target], tmp_path, timeout=30)
    assert (res.returncode, res.stderr) == (2, line + "\n")
    assert listing(tmp_path) == before


def test_an_empty_slice_zip_name_names_the_option(tmp_path):
    res = cli(tmp_path, "slice", "minimal", "-o", "")
    assert res.exit_code == 2
    assert res.stderr == ("Error: pcprint slice: Invalid value for '-o' / '--output': an empty file name "
                          "(expected a file name) (see 'pcprint slice --help')\n")


# ---- 6. no "inf" in any output ---------------------------------------------------------------------
def test_a_cavity_no_layer_measures_prints_no_inf(tmp_path):
    res = cli(tmp_path, "slice", "3layer", "--layer-height", "10", "--force", "--json")
    assert res.exit_code == 0, res.stderr
    assert not re.search(r"\binf\b|Infinity|NaN", res.stdout + res.stderr, re.I)
    assert "  cavity 1: open width not measured (no layer's middle in its span); dose not measured; " in res.stderr
    report = json.loads(res.stdout)
    assert {(c["min_open_width_mm"], c["min_open_z_mm"], c["max_dose_z_mm"]) for c in report["cavities"]} == {
        (None, None, None)}


# ---- 7. validate: a memory estimate before each solve, the whole run's work counted first -----------
def test_validate_refine_4_is_refused_before_the_first_solve(tmp_path):
    res = run(["validate", "3layer", "--refine", "4"], tmp_path, capped=True, timeout=30)
    assert res.returncode == 2
    assert res.stderr == ("Error: --refine 4: the core's plane-strain FE solve would take about 3.3 GB (104,448 "
                          "elements) (at most 2 GB a solve; --refine 3 fits)\n")


def test_a_thousand_layer_validate_is_refused_before_the_first_solve(tmp_path):
    (tmp_path / "many.yaml").write_text(textwrap.dedent("""\
        pcprint: 1
        name: many
        length_mm: 20
        end_cap_mm: 1
        core: {radius_mm: 1, bore_diameter_mm: 0}
        ties: none
        layers: {count: 1000, gap_mm: 0.05, wall_mm: 0.05}
        lamella_material: {modulus_pa: 5.5e6, density_kg_m3: 1150, poisson_ratio: 0.45}
        fluid: {viscosity_pa_s: 4.5, density_kg_m3: 1100}
        print: {orientation: axis-vertical, layer_height_mm: 0.05, resin: FLFL8001}
        """))
    res = run(["validate", "many.yaml"], tmp_path, capped=True, timeout=60)
    assert res.returncode == 2
    assert re.fullmatch(r"Error: --refine 1: its 5,001 FE solves are estimated at [\d,]+ s of CPU \(at most 60 s; "
                        r"no --refine fits: a design with fewer layers\)\n", res.stderr), res.stderr


@pytest.mark.parametrize("kind", ["core", "film", "lamella", "ties"])
def test_the_estimate_counts_the_elements_each_solve_makes(kind):
    pytest.importorskip("skfem")  # the solves it counts against (the fe extra)
    from pcprint.continuum import fe

    if kind == "core":
        for bore in (0.0, 0.3e-3, 1.5e-3):
            _, _, n = fe.core_mesh_size(2e-3, bore, 1)
            assert n == fe.core_stiffness(2e-3, bore, 1e6, 0.45, 1)[1]["elements"]
    elif kind == "film":
        _, _, n = fe.film_mesh_size(2e-3, 20e-3, 1e-3, 19e-3, 1)
        assert n == fe.squeeze_film_factor(2e-3, 20e-3, 1e-3, 19e-3, 1)[1]["elements"]
    elif kind == "lamella":
        _, _, n = fe.lamella_mesh_size(2e-3, 2.3e-3, 1e-3, 19e-3, 1)
        assert n == fe.lamella_stiffness(2e-3, 2.3e-3, 20e-3, 1e-3, 19e-3, 1e6, 0.45, "clamped", 1)[1]["elements"]
    else:
        h, _, _, n = fe.ties_mesh_size(2e-3, 1e-3, 19e-3, 0.4e-3, 0)
        got = fe.squeeze_film_factor_with_ties(2e-3, 20e-3, 1e-3, 19e-3, [(0.0, 10e-3)], 0.4e-3, 0)[1]
        assert got["h_m"] == h and n == got["elements"] + got["holes_elements"]


def test_a_solve_over_the_memory_budget_is_refused_inside_the_solver_too():
    pytest.importorskip("skfem")  # the solver (the fe extra)
    from pcprint.continuum import fe
    from pcprint.errors import SpecError

    with pytest.raises(SpecError, match=r"^--refine: a gap's FE solve with the ties as holes would take about"):
        fe.squeeze_film_factor_with_ties(2e-3, 20e-3, 0.0, 20e-3, [], 0.4e-3, 6)


# ---- 8. no needle facets: admesh finds no normal to fix -------------------------------------------
#: a fuzzed build (tests/test_fuzz_cli.py's strategy) whose kernel triangulation has needle
#: facets (8 of them 0.2 um high and 5.85 mm long) where a tie cuts a flat facet of a wall
NEEDLE_SPEC = {
    "pcprint": 1, "name": "fuzz", "length_mm": 20.928900812659762, "end_cap_mm": 1.9953429929482758,
    "core": {"radius_mm": 1.4941397157930738, "bore_diameter_mm": 1.0},
    "layers": {"count": 5, "gap_mm": 1.9953429929482758, "wall_mm": 1.478092804548175},
    "lamella_material": {"modulus_pa": 5.5e6, "density_kg_m3": 1150, "poisson_ratio": 0.45},
    "fluid": {"viscosity_pa_s": 4.5, "density_kg_m3": 1100},
    "mesh": {"chord_tolerance_mm": 0.2, "max_triangles": 200000},
    "ties": {"per_ring": 3, "rings": 2, "diameter_mm": 0.45, "stagger_deg": 0.0},
}


def test_a_tie_through_a_flat_facet_leaves_no_needle_facet(tmp_path):
    import numpy as np
    import trimesh

    from mesh_clients import ADMESH_CLEAN, admesh_available, admesh_report
    from pcprint import api
    from pcprint.geometry import needles

    (tmp_path / "n.yaml").write_text(json.dumps(NEEDLE_SPEC))
    part = api.build(api.load(str(tmp_path / "n.yaml")))
    kernel = part.manifold.to_mesh64()
    v = np.asarray(kernel.vert_properties)[:, :3]
    critical = needles.needle_limit_mm(v)  # where a client's float32 normal is off by about 1e-3
    assert (needles.heights(v, np.asarray(kernel.tri_verts)) < critical).sum() >= 8  # the kernel's own triangulation
    vertices, faces = part.mesh_arrays()
    assert needles.heights(vertices, faces).min() > critical
    assert np.array_equal(vertices, np.unique(v, axis=0))  # no vertex moved, none added
    res = cli(tmp_path, "build", "n.yaml", "-o", "n.stl", "-q")
    assert res.exit_code == 0, res.stderr
    seen = trimesh.load(tmp_path / "n.stl")
    assert seen.is_watertight and seen.is_winding_consistent
    assert abs(seen.volume - part.manifold.volume()) < 1e-6 * part.manifold.volume()
    if admesh_available():
        report = admesh_report(tmp_path / "n.stl")
        assert {k: report[k] for k in ADMESH_CLEAN} == ADMESH_CLEAN
