"""The trust region against the whole part: the ``whole_part_corner`` check, the
``sealed_ends`` check over every gap, the ``whole_part`` statement and the corner interval's
model-form part, from the arbiter sample (docs/model-notes.md, "The arbiter sample"). The
numbers come from small fixed tables, not from a solve; the last tests check that the
shipped constants are the committed sample's summary."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from conftest import make_design
from pcprint import api
from pcprint.calibrate import uncertainty as U
from pcprint.physics import trust
from pcprint.physics.elements import network_elements

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
import bench_arbiter  # noqa: E402  (the sample's sampler, classification and summary)

#: a small table in place of the sample's: (designs, with a corner, median, low, high)
TABLE = {
    "1": {"lamella_mid": (10, 8, -20.0, -40.0, -10.0), "gap_mid": (10, 8, 5.0, -20.0, 25.0)},
    "2": {"lamella_mid": (8, 6, -30.0, -50.0, 0.0), "gap_mid": (8, 6, 0.0, -10.0, 10.0)},
    "3+": {"lamella_mid": (2, 2, -50.0, -50.0, -50.0), "gap_mid": (2, 2, -25.0, -25.0, -25.0)},
    "1 thick film": {"lamella_mid": (6, 1, -5.0, -5.0, -5.0), "gap_mid": (6, 1, 5.0, 5.0, 5.0)},
    "deep": {"lamella_mid": (20, 2, -30.0, -40.0, -20.0), "gap_mid": (20, 2, -10.0, -20.0, 0.0)},
}


@pytest.fixture
def table(monkeypatch):
    monkeypatch.setattr(trust, "WHOLE_PART_SAMPLE", TABLE)
    return TABLE


def _d(ref, *sets):
    return api.load(ref, list(sets), mesh=False)


#: the paper's radius convention (the default before gap_mid): the tests that read the
#: table's lamella_mid row name it
LM = "model.radius=lamella_mid"


# ---- the whole_part_corner check -------------------------------------------------------------
@pytest.mark.parametrize("core_mm, passes", [(3.25, False), (4.0, True)])
def test_the_whole_part_corner_check_bites_at_a_core_of_0_36_of_the_outer_radius(core_mm, passes):
    """Two 2 mm gaps and 1 mm walls: the outer radius is core + 6 mm, so core / outer is
    3.25 / 9.25 = 0.351 (outside: the sample's stacks below 0.36 have no oval corner) or
    4 / 10 = 0.4 (inside)."""
    d = make_design(n_layers=2, core_radius_mm=core_mm, bore_diameter_mm=2.0)
    c = trust.assess(d, effects=False)["checks"]["whole_part_corner"]
    n, layers = c["numbers"]
    assert n["value"] == pytest.approx(core_mm / (core_mm + 6.0), rel=1e-12)
    assert (n["limit"], n["kind"], c["passed"]) == (0.36, "at least", passes)
    assert (layers["value"], layers["limit"], layers["kind"], layers["passed"]) == (2, 2, "at most", True)
    assert ("whole_part_corner" in trust.violations(d)) is not passes
    assert trust.whole_part_group(d) == ("2" if passes else "deep")


def test_the_whole_part_corner_check_is_not_judged_where_the_sample_has_no_designs():
    """The biological design (30 layers, core / outer 0.096, no ties) and a 10 mm part are
    outside the sample's ranges: the core ratio is not evaluated (no verdict from it), and
    says why; the tied 10 mm part is still judged by its layer count (3: outside), the
    untied biological one not at all."""
    bio = trust.assess(_d("biological"), effects=False)["checks"]["whole_part_corner"]
    assert bio["passed"] is None and bio["numbers"] == []
    assert bio["note"] == "not evaluated: not sampled (layers 30 is outside the sampled 1-5)"
    assert not {"whole_part_corner", "whole_part_layers"} & set(trust.violations(_d("biological")))
    short = _d("3layer", "length_mm=10")
    c = trust.assess(short, effects=False)["checks"]["whole_part_corner"]
    assert c["passed"] is False and [(n["value"], n["limit"], n["kind"]) for n in c["numbers"]] == [(3, 2, "at most")]
    assert c["note"] == ("the layer count only; core radius / outer radius not evaluated: not sampled "
                         "(length_mm 10 is outside the sampled 15-30)")
    assert "whole_part_corner" not in trust.violations(short) and "whole_part_layers" in trust.violations(short)


def test_a_stack_of_three_or_more_layers_is_outside_wherever_the_part_is_tied():
    """The layer count of the whole_part_corner check: two layers pass, three and four fail,
    inside the sample's ranges (0.8 mm walls, 1.2 mm gaps on a 5 mm core: the core ratio 0.38
    to 0.56 passes) and outside them (0.45 mm walls: the layer count alone is judged)."""
    for n, passes in ((2, True), (3, False), (4, False)):
        for wall, judged in ((0.8, 2), (0.45, 1)):
            d = make_design(n_layers=n, gap_mm=1.2, wall_mm=wall, core_radius_mm=5.0, bore_diameter_mm=2.0)
            c = trust.assess(d, effects=False)["checks"]["whole_part_corner"]
            assert len(c["numbers"]) == judged and all(x["passed"] for x in c["numbers"][:-1]), (n, wall, c)
            assert c["numbers"][-1]["value"] == n and c["passed"] is passes, (n, wall, c)
            assert ("whole_part_layers" in trust.violations(d)) is not passes


def test_the_printed_presets_of_three_or_more_layers_are_outside_for_the_oval_corner():
    """Under the default gap_mid the sealed-ends factors are read at the gap's mid radius and
    held to 1.62: 4layer's outermost 1.98 fails it (2.21 under lamella_mid, whose 1.932 it
    fails too), 3layer's 1.58 and minimal's 1.50 pass (1.76 and 1.89 under lamella_mid): the
    same verdicts under both conventions."""
    names = ("1layer", "2layer", "3layer", "4layer", "5layer", "graded", "minimal", "biological")
    verdicts = {name: trust.assess(_d(name), effects=False) for name in names}
    assert {k: v["failed"] for k, v in verdicts.items()} == {
        "1layer": [], "2layer": [], "3layer": ["whole_part_corner"], "4layer": ["sealed_ends", "whole_part_corner"],
        "5layer": ["sealed_ends", "whole_part_corner"], "graded": ["sealed_ends", "whole_part_corner"],
        "minimal": ["long_cylinder"], "biological": []}
    paper = {name: trust.assess(_d(name, LM), effects=False)["failed"] for name in names}
    assert paper == {k: v["failed"] for k, v in verdicts.items()}
    line = trust.summary_line(trust.assess(_d("3layer")))
    assert line.startswith("model trust region: OUTSIDE (whole_part_corner); ")
    assert "whole_part_corner 0.308 >= 0.36, 3 <= 2 FAIL" in line
    assert line.endswith("so the lumped corner has no counterpart")


# ---- sealed ends: every gap ------------------------------------------------------------------
def test_the_sealed_ends_check_reads_every_gap_not_only_the_innermost():
    """The 5-layer preset under lamella_mid (docs/model-notes.md, Sealed ends): B sealed / open
    grows outward (1.17 ... 2.76); the check's number is the largest, the model's own factor
    of the outermost gap, and fails the 1.932 limit (lamella_mid's) that the innermost alone
    (1.17) would pass. Under the default gap_mid the factors are 1.09 ... 2.48, and fail its
    1.62 too."""
    assert trust.ratios(_d("5layer"))["sealed_ends"] == pytest.approx(2.4774, abs=1e-4)
    d = _d("5layer", LM)
    sealed = network_elements(_d("5layer", LM, "model.squeeze_film=sealed-ends")).layers()
    factors = [la["B_sealed_over_open"] for la in sealed]
    assert trust.sealed_factors(d) == pytest.approx(factors, rel=1e-12)
    assert factors[0] < 1.25 < 1.932 < factors[-1]
    c = trust.assess(d, effects=False)["checks"]["sealed_ends"]
    assert c["numbers"][0]["value"] == pytest.approx(max(factors), rel=1e-12)
    assert (c["numbers"][0]["limit"], c["passed"]) == (1.932, False)
    default = trust.assess(_d("5layer"), effects=False)["checks"]["sealed_ends"]
    assert (default["numbers"][0]["limit"], default["passed"]) == (1.62, False)
    assert trust.ratios(d)["sealed_ends"] == pytest.approx(2.7647, abs=1e-4)  # docs/model-notes.md, Sealed ends


def _promised_rows(radius):
    """The committed sample's designs of the groups whose verdict promises a range (1, 2: one
    and two layers only), each with its group, its sealed_ends number and limit under
    ``model.radius`` ``radius``, and its lumped corner against the whole part's (None without
    a whole-part high-pass corner)."""
    key = {"gap_mid": "gap_mid", "lamella_mid": "default"}[radius]
    out = []
    for row in bench_arbiter.table(_sample()):
        if row["layers"] > 2:
            continue
        d = _d(row["preset"], *row["overrides"], f"model.radius={radius}")
        group = trust.whole_part_group(d)
        if group not in ("1", "2"):
            continue
        diff = bench_arbiter.pct(row["lumped"][key], row["whole_hz"]) if row["kind"] == "high-pass" else None
        out.append({"design": row["design"], "group": group, "factor": trust.ratios(d)["sealed_ends"],
                    "limit": trust.limit("sealed_ends", d), "diff": diff, "row": row})
    return out


@pytest.mark.parametrize("radius", ["gap_mid", "lamella_mid"])
def test_the_sealed_ends_limit_sits_where_the_sample_backs_the_promise(radius):
    """The verdicts of groups 1 and 2 promise the lumped corner within the sample's range of
    the whole part's. Every such sampled design with a whole-part corner is admitted by
    sealed_ends and within its group's promised range; the next sampled design of those
    groups past the largest of their factors has no whole-part corner, and the limit admits
    no factor that far (2.0, held before, admits 1.64 under gap_mid: it fails here)."""
    rows = _promised_rows(radius)
    assert len(rows) == 32 and sum(r["diff"] is not None for r in rows) == 28
    (limit,) = {r["limit"] for r in rows}
    assert limit == trust.SEALED_ENDS_LIMITS[radius]
    backed = [r for r in rows if r["diff"] is not None]
    for r in backed:
        _, _, _, low, high = trust.WHOLE_PART_SAMPLE[r["group"]][radius]
        assert r["factor"] <= limit and low - 0.5 <= r["diff"] <= high + 0.5, r
    largest = max(r["factor"] for r in backed)
    beyond = min((r for r in rows if r["factor"] > largest), key=lambda r: r["factor"])
    assert beyond["diff"] is None and beyond["row"]["kind"] != "high-pass"
    assert largest <= limit < beyond["factor"], (largest, limit, beyond["factor"])
    assert bench_arbiter.sealed_limit([r["row"] for r in rows], radius)["limit"] == limit  # the bench derives it


@pytest.mark.parametrize("radius, limit, inside, outside", [("gap_mid", 1.62, 1.6048, 1.6411),
                                                            ("lamella_mid", 1.932, 1.9303, 1.9346)])
def test_the_sealed_ends_check_passes_the_last_backed_design_and_fails_the_next(radius, limit, inside, outside):
    """The two sampled 2-layer designs the limit sits between (docs/model-notes.md, The
    trust region): the graded 1.85-2.4 mm stack, 15 mm long, whose whole part has a corner,
    passes; the 2.45 mm stack on a 5 mm core, 17.5 mm long, which has none, fails."""
    near = _d("graded", "layers.count=2", "layers.wall_mm=1.25", "core.radius_mm=4", "core.bore_diameter_mm=3",
              "length_mm=15", "layers.gap_mm.from=1.85", "layers.gap_mm.to=2.4", f"model.radius={radius}")
    far = _d("3layer", "layers.count=2", "layers.wall_mm=1.35", "core.radius_mm=5", "core.bore_diameter_mm=3",
             "length_mm=17.5", "layers.gap_mm=2.45", f"model.radius={radius}")
    for d, value, passes in ((near, inside, True), (far, outside, False)):
        (n,) = trust.assess(d, effects=False)["checks"]["sealed_ends"]["numbers"]
        assert n["value"] == pytest.approx(value, abs=1e-4) and (n["limit"], n["passed"]) == (limit, passes)
        assert ("sealed_ends" in trust.violations(d)) is not passes


# ---- the whole_part statement ------------------------------------------------------------------
def test_each_group_gets_its_rows_numbers(table):
    one = trust.whole_part(_d("1layer", LM))
    assert (one["sampled"], one["group"], one["designs"], one["counterpart"]) == (True, "1", 10, True)
    assert one["expected_difference_pct"] == {"median": -20.0, "low": -40.0, "high": -10.0}
    assert one["statement"] == ("lumped corner -40 to -10 % of the whole part's (median -20 %; 8 of 10 sampled "
                                "1-layer designs whose film passes thin_film have one)")
    assert trust.whole_part(_d("1layer", "model.radius=gap_mid"))["expected_difference_pct"] == {
        "median": 5.0, "low": -20.0, "high": 25.0}
    assert trust.whole_part(_d("1layer"))["expected_difference_pct"]["median"] == 5.0  # the default: gap_mid
    deep = trust.whole_part(_d("3layer"))
    assert (deep["group"], deep["counterpart"], deep["designs"]) == ("deep", False, 20)
    assert deep["statement"] == ("expected to have no high-pass -3 dB point: 18 of 20 sampled stacks of 2 to 5 "
                                 "layers whose core radius / outer radius fails whole_part_corner rise through "
                                 "1/sqrt(2) only on a resonance's flank or not at all, so the lumped corner has no "
                                 "counterpart")
    thick = trust.whole_part(_d("1layer", "layers.gap_mm=2.8"))  # H/R = 2.8 / 5.4 = 0.52
    assert (thick["group"], thick["counterpart"]) == ("1 thick film", False)
    assert trust.whole_part(_d("3layer", "core.radius_mm=5", "layers.gap_mm=1.3"))["group"] == "3+"  # 5 / 11.9


@pytest.mark.parametrize("name, overrides, why", [
    ("biological", (), "layers 30 is outside the sampled 1-5"),
    ("minimal", (), "length_mm 10 is outside the sampled 15-30"),
    ("3layer", ("layers.gap_mm=1.1",), "gap_mm 1.1 is outside the sampled 1.2-3"),
    ("3layer", ("fluid.viscosity_pa_s=1",), "the sample has the paper's materials only (E 5.5 MPa, viscosity 4.5 Pa s)"),
    ("3layer", ("model.squeeze_film=sealed-ends",), "the sample has the default conventions only (but model.radius)"),
])
def test_a_design_the_sample_does_not_cover_is_not_promised_anything(name, overrides, why):
    w = trust.whole_part(_d(name, *overrides))
    assert (w["sampled"], w["counterpart"], w["expected_difference_pct"], w["group"]) == (False, None, None, None)
    assert w["statement"] == f"not sampled ({why}); pcprint response --model whole solves it"


# ---- the model-form part of the corner interval ----------------------------------------------
def test_the_model_form_part_is_the_nominal_times_the_whole_over_lumped_range(table):
    """1 layer, lumped -40 to -10 % of the whole part: the whole part's corner is 1/0.9 to
    1/0.6 times the lumped one."""
    got = U.model_form_part(_d("1layer", LM), 1000.0)
    assert got["factor"] == pytest.approx([1.0 / 0.9, 1.0 / 0.6], rel=1e-12)
    assert got["corner_hz_ci95"] == pytest.approx([1000.0 / 0.9, 1000.0 / 0.6], rel=1e-12)
    assert got["spread_pct"] == pytest.approx(100.0 * (1.0 / 0.6 - 1.0 / 0.9), rel=1e-12)
    assert (got["designs"], got["load"]) == (10, "oval")
    gm = U.model_form_part(_d("1layer", "model.radius=gap_mid"), 1000.0)
    assert gm["factor"] == pytest.approx([1.0 / 1.25, 1.0 / 0.8], rel=1e-12)  # straddles 1 under gap_mid


def test_where_the_whole_part_has_no_corner_no_factor_is_invented(table):
    got = U.model_form_part(_d("3layer"), 1270.0)
    assert (got["corner_hz_ci95"], got["spread_pct"], got["factor"]) == (None, None, None)
    assert got["reason"].startswith("no factor: the whole part is expected to have no high-pass -3 dB point: 18 of 20")
    few = U.model_form_part(_d("3layer", "core.radius_mm=5", "layers.gap_mm=1.3"), 1000.0)  # group 3+: 2 designs
    assert few["factor"] is None and few["reason"] == ("no factor: 2 sampled design(s) of its group have a whole-part "
                                                       "corner (a range needs at least 5)")
    unsampled = U.model_form_part(_d("minimal"), 1300.0)
    assert unsampled["factor"] is None and unsampled["reason"].startswith("not sampled (length_mm 10")


def _interval(lo, hi, nominal):
    return {"corner_hz_ci95": [lo, hi], "corner_hz_nominal": nominal, "spread_pct": 100.0 * (hi - lo) / nominal,
            "parts": {"resin": {"corner_hz_ci95": [lo, hi], "spread_pct": 100.0 * (hi - lo) / nominal}}}


def test_the_total_is_the_hull_of_the_interval_and_the_interval_times_the_factor(table):
    """Resin and printer: 800-1200 Hz about 1000 Hz. 1 layer, factor 1.11-1.67: the total
    is 800 (the lumped interval's own end) to 1200 / 0.6 = 2000 Hz. 2 layers under gap_mid,
    factor 0.909-1.111: 727.3-1333.3 Hz."""
    got = U.with_model_form(_interval(800.0, 1200.0, 1000.0), _d("1layer", LM))
    assert got["corner_hz_ci95"] == pytest.approx([800.0, 2000.0], rel=1e-12)
    assert got["spread_pct"] == pytest.approx(120.0, rel=1e-12)
    assert got["without_model_form"] == {"corner_hz_ci95": [800.0, 1200.0], "spread_pct": pytest.approx(40.0)}
    assert got["model_form"] is True and got["parts"]["model_form"]["factor"] == pytest.approx([1 / 0.9, 1 / 0.6])
    two = U.with_model_form(_interval(800.0, 1200.0, 1000.0), _d("2layer"))  # the default: gap_mid
    assert two["corner_hz_ci95"] == pytest.approx([800.0 / 1.1, 1200.0 / 0.9], rel=1e-12)


def test_left_out_the_interval_is_the_resin_and_printer_alone_and_says_so(table):
    got = U.with_model_form(_interval(800.0, 1200.0, 1000.0), _d("1layer"), included=False)
    assert got["corner_hz_ci95"] == [800.0, 1200.0] and got["model_form"] is False
    assert "without_model_form" not in got
    part = got["parts"]["model_form"]
    assert part["corner_hz_ci95"] is None and part["reason"].startswith("left out (--no-model-form)")
    deep = U.with_model_form(_interval(800.0, 1200.0, 1000.0), _d("3layer"))
    assert deep["corner_hz_ci95"] == [800.0, 1200.0]  # nothing to add where there is no factor


def test_the_response_line_and_json_carry_it_and_no_model_form_leaves_it_out(tmp_path):
    from conftest import cli_in

    res = cli_in(tmp_path, "response", "1layer", "--samples", "200", "--json")
    assert res.exit_code == 0, res.output
    ci = json.loads(res.stdout)[0]["response"]["corner_interval"]
    lo, hi = ci["parts"]["model_form"]["factor"]
    wlo, whi = ci["without_model_form"]["corner_hz_ci95"]
    assert lo < 1 < hi  # the default gap_mid: the factor straddles 1, both ends move out
    assert ci["corner_hz_ci95"] == pytest.approx([wlo * lo, whi * hi], rel=1e-12)
    paper = json.loads(cli_in(tmp_path, "response", "1layer", "--samples", "200", "--json", "--set", LM).stdout)
    pci = paper[0]["response"]["corner_interval"]
    plo, phi = pci["parts"]["model_form"]["factor"]
    pwlo, pwhi = pci["without_model_form"]["corner_hz_ci95"]
    assert 1 < plo and pci["corner_hz_ci95"] == pytest.approx([pwlo, pwhi * phi], rel=1e-12)  # the lumped end stays
    line = next(x for x in res.stderr.splitlines() if x.startswith("-3 dB point 95 % interval"))
    assert "and the model form): " in line and f"model form: the whole part's corner (oval load) {lo:.2f}-{hi:.2f} x" in line
    res = cli_in(tmp_path, "response", "1layer", "--samples", "200", "--json", "--no-model-form")
    off = json.loads(res.stdout)[0]["response"]["corner_interval"]
    assert off["corner_hz_ci95"] == pytest.approx([wlo, whi], rel=1e-12) and off["model_form"] is False


# ---- the shipped constants are the committed sample's --------------------------------------------
def _sample():
    return json.loads((ROOT / "bench" / "arbiter-sample.json").read_text())


def test_the_committed_sample_is_the_seeded_sampler_s_list():
    data = _sample()
    assert [d["id"] for d in data["designs"]] == [r["id"] for r in bench_arbiter.sample()]
    assert len(data["designs"]) >= 100 and len(data["phases"]["oval"]) == len(data["designs"])
    assert len(data["phases"]["point"]) >= 10


def test_the_constants_are_the_sample_s_summary():
    rows = bench_arbiter.table(_sample())
    assert bench_arbiter.constants(rows) == trust.WHOLE_PART_SAMPLE


@pytest.mark.slow  # one whole-part solve at refine 0
def test_the_bench_solves_a_design_with_both_models(tmp_path):
    import subprocess

    out = tmp_path / "sample.json"
    res = subprocess.run([sys.executable, str(ROOT / "bench" / "bench_arbiter.py"), "--limit", "1", "--workers", "0",
                          "--phases", "oval", "--json", str(out)], capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    data = json.loads(out.read_text())
    (design,) = data["designs"]
    assert design["id"] == "1layer" and design["lumped_hz"]["default"] == pytest.approx(945.3, rel=1e-3)
    assert design["lumped_hz"]["gap_mid"] == pytest.approx(1384.0, rel=1e-3)
    solve = data["phases"]["oval"]["1layer"]
    assert solve["whole_hz"] == pytest.approx(_sample()["phases"]["oval"]["1layer"]["whole_hz"], rel=1e-9)
    assert solve["whole_hz"] == pytest.approx(1169.0, rel=0.01)  # docs/model-notes.md, The whole part
    assert "| 1layer | 1384 | 945 | 1336 | 1.09 | 1169 | high-pass |" in res.stdout  # gap_mid, lamella_mid, sealed


def _notes():
    return (ROOT / "docs" / "model-notes.md").read_text(encoding="utf-8")


@pytest.mark.slow  # loads the 136 designs a few times over
def test_the_docs_arbiter_tables_are_the_committed_sample_s():
    """docs/model-notes.md, The arbiter sample: the per-design table, the per-family and
    per-group summaries and every convention's row are what the bench prints from the
    committed run, the lumped columns under gap_mid and lamella_mid both (a stale table, or
    one computed under the other convention, fails)."""
    rows = bench_arbiter.table(_sample())
    notes = _notes()
    for block in (bench_arbiter.markdown(rows), bench_arbiter.conventions(rows), bench_arbiter.groups_markdown(rows),
                  bench_arbiter.presets_sealed_markdown()):
        for part in block.split("\n\n"):
            assert part in notes, part.splitlines()[0]
    assert "| 1layer | 1384 | 945 | 1336 | 1.09 | 1169 | high-pass | 1.06 | +18% | -19% |" in notes


@pytest.mark.slow  # loads the 136 designs a few times over
def test_the_docs_sealed_ends_tables_are_the_bench_s():
    """The sealed_ends limit's derivation in docs/model-notes.md ("Where the whole part has a
    corner: the thresholds") is bench_arbiter.sealed_markdown of the committed run."""
    text = bench_arbiter.sealed_markdown(bench_arbiter.table(_sample()))
    notes = _notes()
    for part in text.split("\n\n"):
        assert part.strip() in notes, part.splitlines()[0]


def test_the_targeted_draw_is_shallow_stacks_that_pass_whole_part_corner():
    """The 16 designs appended to the sample: 3- and 4-layer stacks (graded among them), each
    passing whole_part_corner as the trust region computes it (so group 3+), and the
    sampler's own ratio is the trust region's (it filters on it without loading a spec)."""
    rows = bench_arbiter.shallow()
    assert len(rows) == bench_arbiter.N_SHALLOW >= 15
    assert bench_arbiter.sample()[-len(rows):] == rows
    designs = bench_arbiter.designs_of(rows)
    for row, design in zip(rows, designs):
        ratio = trust.ratios(design)["whole_part_corner"]
        assert bench_arbiter._core_ratio(row) == pytest.approx(ratio, rel=1e-12)
        assert ratio >= trust.THRESHOLDS["whole_part_corner"][1] and trust.whole_part_group(design) == "3+"
    assert sorted({len(d.layers) for d in designs}) == [3, 4]
    assert sum(row["graded"] for row in rows) == 5
