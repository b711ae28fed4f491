"""The preset library: every preset is a test, and `pcprint presets list|show|copy`."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from pcprint import api
from pcprint.cli import main
from pcprint.library import SUMMARY_KEYS

REPO = Path(__file__).resolve().parent.parent
PRESET_FILES = sorted((REPO / "presets").glob("*.yaml"))
NAMES = [p.stem for p in PRESET_FILES]


def _in(value, bounds) -> bool:
    lo, hi = bounds
    return value is not None and lo <= value <= hi


def test_library_has_the_promised_presets():
    assert {"1layer", "2layer", "3layer", "4layer", "5layer", "biological", "minimal", "graded"} <= set(NAMES)


@pytest.mark.parametrize("path", PRESET_FILES, ids=NAMES)
def test_preset_builds_checks_and_predicts_as_its_expect_says(path, tmp_path):
    from pcprint import api
    from pcprint.geometry.analytic import fluid_summary

    design = api.load(str(path))
    assert design.name == path.stem
    for key in ("title", "description", "source"):
        assert str(design.meta.get(key, "")).strip(), f"meta.{key} missing"
    exp = design.expect
    assert set(exp) == {"cavities", "fluid_ml", "corner_hz", "rules"}
    assert exp["rules"] in ("pass", "fail")
    assert len(design.layers) == exp["cavities"]

    # predicted (no mesh): analytic fluid volume and the -3 dB point
    fluid_ml = fluid_summary(design)["total_ml"]
    assert _in(fluid_ml, exp["fluid_ml"]), fluid_ml
    response = api.respond(design)
    assert _in(response.corner_hz, exp["corner_hz"]), response.corner_hz

    # checked: the spec rules decide printability
    spec_check = api.check(design)
    assert spec_check.passed == (exp["rules"] == "pass"), spec_check.errors

    if exp["rules"] == "pass":
        # built at the preset's own tolerance: one sealed cavity per layer, volumes in range
        part = api.build(design)
        assert len(part.cavities) == exp["cavities"]
        measured_ml = sum(c["volume_mm3"] for c in part.cavities) * 1e-3
        assert _in(measured_ml, exp["fluid_ml"]), measured_ml
        assert api.check(design, part).passed
    else:
        # not printable: `build` explains with rule errors (exit 1) and writes nothing
        out = tmp_path / "x.stl"
        res = CliRunner().invoke(main, ["build", str(path), "-o", str(out)])
        assert res.exit_code == 1, res.output
        assert "Traceback" not in res.output
        # the rules that fail are named, with where they are in the spec
        for rule in spec_check.fired():
            assert rule in res.stderr
        assert f"preset {path.stem}:" in res.stderr  # a built-in preset, by its name
        assert not out.exists()


# ---- presets list ---------------------------------------------------------------------
def _run(*args, env=None):
    return CliRunner().invoke(main, list(args), env=env or {"PCPRINT_PRESET_PATH": ""})


@pytest.fixture(scope="module")
def listed():
    res = _run("presets", "list", "--json")
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


def test_presets_list_json_keys_and_values(listed):
    assert [r["name"] for r in listed] == sorted(NAMES)
    for r in listed:
        assert set(r) == set(SUMMARY_KEYS) | {"tool"}  # the versions, per entry
    by = {r["name"]: r for r in listed}
    three = by["3layer"]
    assert three["layers"] == 3
    assert three["outer_diameter_mm"] == pytest.approx(26.0)
    assert three["size"] == "26 x 20 mm"
    assert three["rules"] == "pass" and three["rule_errors"] == 0
    assert "paper" in three["tags"]
    assert three["failed_rules"] == []
    assert by["biological"]["rules"] == "fail" and by["biological"]["rule_errors"] > 0
    # why it is not printable: micron lamellae and gaps
    assert {"wall.lamella_min", "gap.sealed_min"} <= set(by["biological"]["failed_rules"])
    assert by["biological"]["layers"] == 30
    # each -3 dB point with its standing: pcprint response's trust verdict of the preset
    from pcprint.physics import trust

    for name in ("1layer", "3layer", "biological"):
        want = trust.assess(api.load(name, mesh=False))
        assert by[name]["trust"] == {"verdict": want["verdict"], "failed": want["failed"]}, name
    # fluid is analytic: 3 annuli of the paper design, minus 24 ties each (~2 %)
    import math

    annuli = sum(math.pi * ((r + 2) ** 2 - r**2) * 18 for r in (4, 7, 10)) * 1e-3
    assert 0.97 * annuli < three["fluid_ml"] < annuli


def test_presets_list_table(listed):
    res = _run("presets", "list")
    assert res.exit_code == 0, res.output
    lines = res.stdout.splitlines()
    assert lines[0].split() == ["name", "layers", "size", "fluid", "mL", "-3", "dB", "Hz", "trust", "rules", "tags"]
    rows = {ln.split()[0]: ln for ln in lines[2:]}
    assert set(rows) == set(NAMES)
    by = {r["name"]: r for r in listed}
    for name, line in rows.items():  # the trust column beside the -3 dB point: the JSON's verdict
        word = "inside" if by[name]["trust"]["verdict"] == "inside" else "OUTSIDE"
        assert line.split("  ")[0] == name and f"  {word}  " in line, line
    assert "✓" in rows["3layer"] and "✗" not in rows["3layer"]
    assert "✗" in rows["biological"]
    assert "26 x 20 mm" in rows["3layer"]


# ---- presets show ---------------------------------------------------------------------
def test_presets_show_prints_yaml_verbatim_then_summary():
    res = _run("presets", "show", "3layer")
    assert res.exit_code == 0, res.output
    text = (REPO / "presets" / "3layer.yaml").read_text(encoding="utf-8")
    assert res.stdout.startswith(text)
    tail = res.stdout[len(text):]
    assert "# --- computed summary" in tail
    assert "# layers:   3" in tail and "Hz" in tail and "mL" in tail
    trust_line = [ln for ln in tail.splitlines() if ln.startswith("# trust:    ")]
    assert trust_line == ["# trust:    inside the model's trust region"] or (
        len(trust_line) == 1 and trust_line[0].startswith("# trust:    OUTSIDE the model's trust region (")
        and trust_line[0].endswith("; pcprint response for each check)"))
    # every line of the summary is a YAML comment: the output is still a valid spec
    assert all(ln.startswith("#") for ln in tail.strip().splitlines())


def test_presets_show_says_why_biological_is_not_printable():
    res = _run("presets", "show", "biological")
    assert res.exit_code == 0, res.output
    failed = [ln for ln in res.stdout.splitlines() if ln.startswith("# failed:")]
    assert len(failed) == 1 and "wall.lamella_min" in failed[0]
    assert "# rules:    fail" in res.stdout


def test_presets_show_unknown_is_exit_2_with_suggestion():
    res = _run("presets", "show", "3layr")
    assert res.exit_code == 2
    assert res.stderr.startswith("Error: ")
    assert "3layer" in res.stderr and len(res.stderr.splitlines()) == 1


# ---- presets copy ---------------------------------------------------------------------
def test_presets_copy_then_build_the_copy(tmp_path):
    dest = tmp_path / "mine.yaml"
    res = _run("presets", "copy", "minimal", str(dest))
    assert res.exit_code == 0, res.output
    text = dest.read_text(encoding="utf-8")
    original = (REPO / "presets" / "minimal.yaml").read_text(encoding="utf-8")
    assert "\nname: mine\n" in text and "name: minimal" not in text
    head = text.splitlines()[:3]
    assert head[0].startswith("# Started from preset 'minimal'")
    assert head[1:] == ["# Its meta: and expect: are left out: they describe the preset, not this design",
                        "# (pcprint presets show minimal prints them; pcprint check and pcprint response give "
                        "this design's numbers)."]
    # comments kept: every other line is the preset's, up to its meta: block
    kept = original.replace("name: minimal", "name: mine").split("\nmeta:")[0].rstrip("\n").splitlines()
    assert text.splitlines()[3:] == kept
    out = tmp_path / "mine.stl"
    res = _run("build", str(dest), "-o", str(out))
    assert res.exit_code == 0, res.output
    assert out.stat().st_size > 10_000


@pytest.mark.parametrize("name", NAMES)
def test_a_copy_leaves_out_the_presets_meta_and_expect_and_is_the_same_design(tmp_path, name):
    # the preset's title, source and computed numbers would describe the copy after its first edit
    from pcprint import api

    dest = tmp_path / f"{name}.yaml"  # its own name, so the two designs compare equal
    res = _run("presets", "copy", name, str(dest))
    assert res.exit_code == 0, res.output
    copy, preset = api.load(str(dest), mesh=False), api.load(name, mesh=False)
    assert copy == preset
    assert "meta" not in copy.spec and "expect" not in copy.spec
    assert "meta" in preset.spec and "expect" in preset.spec
    text = dest.read_text(encoding="utf-8")
    assert "tests/test_presets.py" not in text  # the expect: block's own comment went with it
    assert text.endswith("\n") and not text.endswith("\n\n")


def test_without_blocks_keeps_every_other_line_and_the_comments_of_the_next_key():
    from pcprint.cli.presets import without_blocks

    text = ("pcprint: 1\n# the meta block\nmeta: {title: x}\nlength_mm: 20\n\n# about expect\nexpect:\n"
            "  cavities: 3   # one\n\n  # inside\n  rules: pass\n# about mesh\nmesh:\n  chord_tolerance_mm: 0.01\n"
            "metadata: 1\n")
    out, dropped = without_blocks(text)
    assert dropped == ["meta", "expect"]
    assert out == ("pcprint: 1\nlength_mm: 20\n\n# about mesh\nmesh:\n  chord_tolerance_mm: 0.01\nmetadata: 1\n")
    assert without_blocks("pcprint: 1\n") == ("pcprint: 1\n", [])


def test_presets_copy_refuses_to_overwrite(tmp_path):
    dest = tmp_path / "mine.yaml"
    dest.write_text("keep me\n")
    res = _run("presets", "copy", "3layer", str(dest))
    assert res.exit_code == 2
    assert res.stderr == f"Error: {dest}: file exists (pass --force to overwrite it)\n"
    assert dest.read_text() == "keep me\n"
    res = _run("presets", "copy", "3layer", str(dest), "--force")
    assert res.exit_code == 0, res.output
    assert "name: mine" in dest.read_text()


def test_presets_copy_into_folder(tmp_path):
    res = _run("presets", "copy", "2layer", str(tmp_path))
    assert res.exit_code == 0, res.output
    assert "name: 2layer" in (tmp_path / "2layer.yaml").read_text()


@pytest.mark.parametrize("sub", ["newdir/", "a/b/"])
def test_presets_copy_into_new_folder_with_trailing_slash(tmp_path, sub):
    dest = str(tmp_path / sub.rstrip("/")) + "/"
    res = _run("presets", "copy", "3layer", dest)
    assert res.exit_code == 0, res.output
    target = tmp_path / sub / "3layer.yaml"
    assert target.is_file()
    assert "name: 3layer" in target.read_text()
    assert res.stderr.endswith(f" to {target}\n")
    res = _run("presets", "copy", "3layer", dest)
    assert res.exit_code == 2
    assert res.stderr == f"Error: {target}: file exists (pass --force to overwrite it)\n"


def test_presets_copy_unknown_name(tmp_path):
    res = _run("presets", "copy", "5layers", str(tmp_path / "x.yaml"))
    assert res.exit_code == 2
    assert "5layer" in res.stderr and "Traceback" not in res.output
    assert not (tmp_path / "x.yaml").exists()


# ---- extra preset folders -------------------------------------------------------------
@pytest.fixture
def extra_dir(tmp_path):
    """A folder with `3layer` shadowing the built-in (really a 1-layer design) and a new `mine`."""
    d = tmp_path / "mypresets"
    d.mkdir()
    src = (REPO / "presets" / "minimal.yaml").read_text(encoding="utf-8")
    (d / "3layer.yaml").write_text(src.replace("name: minimal", "name: 3layer"))
    (d / "mine.yaml").write_text(src.replace("name: minimal", "name: mine"))
    return d


@pytest.mark.parametrize("how", ["option", "env"])
def test_extra_preset_folder_shadows_builtin(extra_dir, how, tmp_path):
    if how == "option":
        args, env = ["--preset-dir", str(extra_dir)], {"PCPRINT_PRESET_PATH": ""}
    else:
        args, env = [], {"PCPRINT_PRESET_PATH": str(extra_dir)}
    res = _run("presets", "list", "--json", *args, env=env)
    assert res.exit_code == 0, res.output
    by = {r["name"]: r for r in json.loads(res.stdout)}
    assert set(by) == set(NAMES) | {"mine"}
    assert by["3layer"]["layers"] == 1  # the extra folder's 3layer wins
    assert Path(by["3layer"]["path"]).parent == extra_dir
    res = _run("presets", "show", "3layer", *args, env=env)
    assert res.exit_code == 0
    assert res.stdout.startswith((extra_dir / "3layer.yaml").read_text())
    dest = tmp_path / "copied.yaml"
    res = _run("presets", "copy", "mine", str(dest), *args, env=env)
    assert res.exit_code == 0, res.output
    assert "name: copied" in dest.read_text()


@pytest.mark.parametrize("args", [
    ("presets", "list"), ("presets", "show", "3layer"), ("check", "3layer", "--no-mesh"),
    ("build", "3layer", "-o", "never.stl"),
])
def test_missing_preset_folder_is_exit_2_one_line(tmp_path, args):
    missing = tmp_path / "DOES_NOT_EXIST"
    res = _run(*args, "--preset-dir", str(missing), env={"PCPRINT_PRESET_PATH": ""})
    assert res.exit_code == 2
    assert res.stderr == f"Error: --preset-dir: no such folder: {missing} (an existing folder of preset .yaml files)\n"
    assert res.stdout == ""
    assert not Path("never.stl").exists()


@pytest.mark.parametrize("args", [("presets", "show", "3layer"), ("check", "3layer", "--no-mesh")])
def test_a_missing_folder_in_the_preset_path_is_skipped_with_a_warning(tmp_path, args):
    missing = tmp_path / "DOES_NOT_EXIST"
    res = _run(*args, env={"PCPRINT_PRESET_PATH": str(missing)})
    plain = _run(*args, env={"PCPRINT_PRESET_PATH": ""})
    assert res.exit_code == plain.exit_code == 0
    assert res.stdout == plain.stdout
    assert res.stderr == f"warning: $PCPRINT_PRESET_PATH: no such folder: {missing} (skipped)\n" + plain.stderr


def test_preset_folder_that_is_a_file_is_exit_2(tmp_path):
    f = tmp_path / "file.yaml"
    f.write_text("x: 1\n")
    res = _run("presets", "list", "--preset-dir", str(f), env={"PCPRINT_PRESET_PATH": ""})
    assert res.exit_code == 2
    assert res.stderr == (f"Error: main presets list: Invalid value for '--preset-dir': Directory '{f}' is a file. "
                          "(see 'main presets list --help')\n")
    res = _run("presets", "list", env={"PCPRINT_PRESET_PATH": str(f)})
    assert res.exit_code == 0
    assert res.stderr.startswith(f"warning: $PCPRINT_PRESET_PATH: not a folder: {f} (skipped)\n")


def test_broken_preset_in_extra_folder_is_listed_as_an_error_row_then_exit_2(tmp_path):
    d = tmp_path / "broken"
    d.mkdir()
    (d / "oops.yaml").write_text("pcprint: 1\nlength_mm: [1, 2\n")
    (d / "short.yaml").write_text("pcprint: 1\n")
    oops = (
        f"{d / 'oops.yaml'}:3:1: YAML syntax error: while parsing a flow sequence, expected ',' or ']', "
        "but got '<stream end>' (valid YAML 1.2)"
    )
    # a file with several problems is one row: the first, and how many more (`check` lists them all)
    short = (f"{d / 'short.yaml'}:1:1: length_mm: missing required field (length_mm: a number in mm, > 0 and "
             "<= 1000000) (and 6 more)")
    # the table: every good preset, then one row per broken file; each error once on stderr
    res = _run("presets", "list", "--preset-dir", str(d))
    assert res.exit_code == 2
    assert res.stderr == f"Error: {oops}\nError: {short}\n"
    assert "Traceback" not in res.output
    rows = {ln.split()[0]: ln for ln in res.stdout.splitlines()[2:]}
    assert set(rows) == set(NAMES) | {"oops", "short"}
    assert rows["oops"].split(None, 7) == ["oops", "-", "-", "-", "-", "-", "error", oops]
    assert rows["short"].split(None, 7) == ["short", "-", "-", "-", "-", "-", "error", short]
    assert "✓" in rows["3layer"]
    # the ruler is as wide as the good rows need, not the error message
    assert len(res.stdout.splitlines()[1]) < len(oops)
    # JSON: the same rows, with rules "error" and the message
    res = _run("presets", "list", "--json", "--preset-dir", str(d))
    assert res.exit_code == 2
    by = {r["name"]: r for r in json.loads(res.stdout)}
    assert set(by) == set(NAMES) | {"oops", "short"}
    assert all(set(r) == set(SUMMARY_KEYS) | {"tool"} for r in by.values())
    assert by["oops"]["rules"] == "error" and by["oops"]["error"] == oops
    assert by["oops"]["path"] == str(d / "oops.yaml") and by["oops"]["layers"] is None
    assert by["3layer"]["error"] is None and by["3layer"]["rules"] == "pass"
    # a gallery is never written partial (it would prune the broken preset's images)
    page = tmp_path / "g.md"
    res = _run("presets", "list", "--preset-dir", str(d), "--gallery", str(page))
    assert res.exit_code == 2
    assert res.stderr.splitlines()[0] == f"{page} not written: 2 preset(s) do not load"
    assert not page.exists()
    # the library API raises by default, as before
    from pcprint.errors import SpecError
    from pcprint.library import list_presets

    with pytest.raises(SpecError) as info:
        list_presets([str(d)])
    assert info.value.one_line() == oops
    # show reports every problem of the broken one, a line each
    res = _run("presets", "show", "short", "--preset-dir", str(d))
    assert res.exit_code == 2
    lines = res.stderr.splitlines()
    assert len(lines) == 7 and f"{lines[0]} (and 6 more)" == f"Error: {short}"


def test_renamed_copy_keeps_comments_and_only_touches_the_top_level_name():
    from pcprint.cli.presets import renamed_copy

    text = "pcprint: 1\nname: 3layer   # the preset's name\nprint:\n  name: nested\n"
    out = renamed_copy(text, "3layer", "mine")
    assert out.splitlines()[1:] == ["pcprint: 1", "name: mine   # the preset's name", "print:", "  name: nested"]
    # no name line: the file stem is the default name, nothing to rewrite
    assert renamed_copy("pcprint: 1\n", "x", "y").splitlines()[1:] == ["pcprint: 1"]


@pytest.mark.parametrize(
    "dest, name",
    [
        ("my design.yaml", "my_design"),
        ("désign.yaml", "d_sign"),
        ("_draft v2.yaml", "draft_v2"),
        ("123.yaml", "123"),  # quoted in the copy: plain `123` is a YAML integer
        ("1e3.yaml", "1e3"),
        ("true.yaml", "true"),
    ],
)
def test_presets_copy_names_the_copy_as_the_loader_names_a_stem(tmp_path, dest, name):
    from pcprint import api
    from pcprint.spec.loader import default_name

    assert default_name(dest) == name
    path = tmp_path / dest
    res = _run("presets", "copy", "minimal", str(path))
    assert res.exit_code == 0, res.output
    design = api.load(str(path))
    assert design.name == name
    # the same name the loader gives the file once the `name:` line is gone
    text = path.read_text(encoding="utf-8")
    no_name = "".join(ln for ln in text.splitlines(keepends=True) if not ln.startswith("name:"))
    path.write_text(no_name, encoding="utf-8")
    assert api.load(str(path)).name == name
    res = _run("check", str(path))
    assert res.exit_code == 0, res.output


def test_presets_list_names_a_preset_by_its_file_stem_not_its_name_field(tmp_path):
    d = tmp_path / "extra"
    d.mkdir()
    src = (REPO / "presets" / "minimal.yaml").read_text(encoding="utf-8")
    (d / "mine.yaml").write_text(src.replace("name: minimal", "name: base"), encoding="utf-8")
    res = _run("presets", "list", "--json", "--preset-dir", str(d))
    assert res.exit_code == 0, res.output
    by = {r["name"]: r for r in json.loads(res.stdout)}
    assert "base" not in by
    assert by["mine"]["design_name"] == "base"
    assert by["minimal"]["design_name"] == "minimal"
    # the table's name column is the name that `build` and `show` look up
    res = _run("presets", "list", "--preset-dir", str(d))
    assert res.exit_code == 0, res.output
    names = [ln.split()[0] for ln in res.stdout.splitlines()[2:]]
    assert "mine" in names and "base" not in names
    res = _run("build", "mine", "--preset-dir", str(d), "-o", str(tmp_path / "out.stl"))
    assert res.exit_code == 0, res.output
    res = _run("presets", "show", "mine", "--preset-dir", str(d))
    assert res.exit_code == 0, res.output
    assert "# name:     base (the spec's name: field; the preset is 'mine')\n" in res.stdout
    # a preset whose name matches its stem says nothing extra
    res = _run("presets", "show", "minimal")
    assert "# name:" not in res.stdout.split("# --- computed summary")[1]


def test_presets_list_has_one_number_format_per_column():
    """fluid mL: three significant digits in plain decimals (trailing zeros kept, no
    exponent); -3 dB Hz: whole hertz."""
    import re

    from click.testing import CliRunner

    from pcprint.cli import main
    from pcprint.cli.presets import _fixed

    assert [_fixed(x) for x in (8.5, 12.34, 7.2517e-05, 0.4951, 1.0)] == ["8.50", "12.3", "0.0000725", "0.495", "1.00"]
    out = CliRunner().invoke(main, ["presets", "list"]).stdout.splitlines()[2:]
    for line in out:
        cells = re.split(r"\s{2,}", line)
        fluid, corner = cells[3], cells[4]
        assert re.fullmatch(r"\d+\.\d+", fluid) and "e" not in fluid, line
        assert re.fullmatch(r"\d+", corner), line
        digits = fluid.replace(".", "").lstrip("0")
        assert len(digits) == 3, line
