"""pcprint design: each resin at a layer height it runs at, every resin left out named with
why, reach ends that are the same in every run, and the out-of-reach message as a few
short lines (target, range, each end's design and bounds, the flags that would widen it).

The written specs are checked by loading them back and running the model and the rules on
them, not against the search's own numbers."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from conftest import cli_in, paper_spec
from pcprint import api, checks, inverse, resins
from pcprint.errors import SpecError
from pcprint.inverse import reach, space as inverse_space
from pcprint.spec import loader


def _base(*overrides: str):
    path, text = loader.resolve_spec("3layer", ())
    return loader.parse_design(text, path, list(overrides), mesh=False)


#: the library's resins the Form 2 does not run (the Form 4's versions)
NOT_ON_FORM2 = {r.name for r in resins.all_resins() if not r.accepts("form2")}


def _left_out_but_not_on_form2(sp) -> list:
    """``sp.left_out`` less the resins the Form 2 does not run, each of which must be left
    out of a form2 search saying so."""
    off = {n: why for n, why in sp.left_out if n in NOT_ON_FORM2}
    assert all(why.startswith("form2 does not run it (it runs on ") for why in off.values()), off
    return [(n, why) for n, why in sp.left_out if n not in NOT_ON_FORM2]


def _space(free, *overrides: str, printer: str | None = None):
    req = inverse.DesignRequest(corner_hz=600, free=free, overrides=overrides, printer=printer)
    base = _base(*req.all_overrides)
    return inverse.Space(base, req.frees(base))


# ---- each resin at its own layer height ------------------------------------------------------
def test_a_free_resin_is_searched_at_a_layer_height_it_runs_at_from_a_005_mm_spec():
    """3layer prints at 0.05 mm; Elastic 50A runs at 0.1 mm only (FL-MATJSON): it is searched,
    at 0.1 mm, every length snapped to its grid, and its designs pass the layer rules."""
    sp = _space(["resin", "length_mm=5..40"])
    assert sp.base.print.layer_height_mm == 0.05
    assert sp.resin_height["elastic50a"] == 0.1
    assert {n: h for n, h in sp.resin_height.items() if n != "elastic50a"} == {
        "clear": 0.05, "durable": 0.05, "flexible80a": 0.05, "grey": 0.05, "tough1500": 0.05}
    assert NOT_ON_FORM2 and set(NOT_ON_FORM2) == {n for n, _ in sp.left_out}  # left out, each saying why
    assert _left_out_but_not_on_form2(sp) == []
    rules = inverse.Rules(sp, checks.resolve_profile(sp.base, None))
    j_resin, j_len = sp.paths.index("resin"), sp.paths.index("length_mm")
    row = sp.nearest(sp.base)
    lengths = set()
    for name in ("elastic50a", "flexible80a"):
        row[j_resin] = sp.frees[j_resin].names.index(name)
        for k in (0, 1, 301, 699, sp.sizes[j_len] - 1):  # odd and even steps of the 0.05 mm grid
            row[j_len] = k
            d = sp.design(row)
            h = d.print.layer_height_mm
            assert h == (0.1 if name == "elastic50a" else 0.05)
            n = d.length_mm / h
            assert abs(n - round(n)) < 1e-9 and 5.0 <= d.length_mm <= 40.0, (name, k, d.length_mm)
            assert sp.values(row)["length_mm"] == d.length_mm  # what is written is what was searched
            bad = set(rules.failures(row))
            assert not bad & {"print.layer_height", "print.layer_grid"}, (name, k, bad)
            if name == "elastic50a":
                lengths.add(d.length_mm)
                assert d.print.resin == "FLELCL01" and d.lamella.modulus_pa == 1.6e6
    assert lengths == {5.0, 5.1, 20.1, 40.0}  # 5.05 -> 5.1, 20.05 -> 20.1, 39.95 -> 40 (the nearest, half up)


def test_snap_is_the_nearest_multiple_inside_the_range():
    snap = inverse_space._snap
    assert snap(20.05, 0.1, 5.0, 40.0) == 20.1
    assert snap(20.04, 0.1, 5.0, 40.0) == 20.0
    assert snap(39.95, 0.1, 5.0, 39.95) == 39.9  # rounding up would leave the range
    assert snap(5.05, 0.1, 5.05, 40.0) == 5.1
    assert snap(20.05, 0.1, 20.05, 20.05) is None  # no multiple of 0.1 in it
    assert snap(0.04, 0.1, 0.01, 0.09) is None


def test_a_pinned_layer_height_leaves_out_the_resins_that_do_not_run_at_it_with_why():
    sp = _space(["resin"], "print.layer_height_mm=0.05")
    assert "elastic50a" not in sp.resin_height and set(sp.resin_height.values()) == {0.05}
    assert _left_out_but_not_on_form2(sp) == [("elastic50a", "form2 runs it at 0.1 mm layers, not the 0.05 mm "
                                                              "--set print.layer_height_mm=0.05 pins")]
    with pytest.raises(SpecError) as exc:
        _space(["resin=elastic50a"], "print.layer_height_mm=0.05")
    assert exc.value.one_line() == (
        "--free resin=elastic50a: resin 'elastic50a' is not usable here: form2 runs it at 0.1 mm layers, not the "
        "0.05 mm --set print.layer_height_mm=0.05 pins (resin, or resin=NAME,... of clear, durable, flexible80a, "
        "grey, tough1500)")


def test_a_resin_the_printer_does_not_run_is_left_out_with_why():
    sp = _space(["resin"], printer="form3")
    assert "durable" not in sp.resin_height
    assert ("durable", "form3 does not run it (it runs on form2)") in sp.left_out
    assert sp.resin_report()["left_out"] == [{"name": n, "reason": why} for n, why in sp.left_out]


def test_a_resin_whose_layers_leave_no_free_length_is_left_out_and_none_left_is_exit_2():
    sp = _space(["resin=elastic50a,flexible80a", "length_mm=20.05..20.05"])
    assert list(sp.resin_height) == ["flexible80a"] and sp.sizes[sp.paths.index("resin")] == 1
    assert sp.left_out == [("elastic50a", "its 0.1 mm layers leave no length_mm in 20.05..20.05 mm")]
    with pytest.raises(SpecError) as exc:
        _space(["resin=elastic50a", "length_mm=20.05..20.05"])
    assert exc.value.one_line() == (
        "--free resin=elastic50a: no resin is left to search (elastic50a: its 0.1 mm layers leave no length_mm in "
        "20.05..20.05 mm) (a resin whose layer height fits the free ranges)")


ELASTIC = ("--corner-hz", "700", "--from", "3layer", "--free", "resin=elastic50a", "--free", "length_mm=5..40",
           "--free", "gap_mm=0.5..3", "--free", "wall_mm=0.2..2", "--geometry", "cad", "--trust", "any",
           "--samples", "100", "--margin-pct", "0")


@pytest.mark.slow
def test_elastic50a_is_designed_at_01_mm_from_a_005_mm_from_spec(tmp_path):
    """The old search left Elastic 50A out of a 0.05 mm --from spec (exit 2 when named). Now
    it is searched at 0.1 mm and the spec written says so: it loads back at 0.1 mm, on its
    grid, passing every rule, on target (the model run on the written spec). Under lamella_mid,
    where 700 Hz was chosen."""
    args = [paper_spec(tmp_path, "3layer") if a == "3layer" else a for a in ELASTIC]
    r = cli_in(tmp_path, "design", *args, "-o", "e.yaml", "--json")
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    assert out["values"]["resin"] == "elastic50a" and out["layer_height_mm"] == 0.1
    assert out["resins"] == {"searched": [{"name": "elastic50a", "layer_height_mm": 0.1, "own_layer_height": True}],
                             "left_out": [], "from_layer_height_mm": 0.05}
    d = api.load(str(tmp_path / "e.yaml"))
    assert d.print.layer_height_mm == 0.1 and d.print.resin == "FLELCL01"
    assert abs(d.length_mm / 0.1 - round(d.length_mm / 0.1)) < 1e-9
    found = {f.rule_id for f in checks.run_checks(d).findings if f.severity in ("error", "warning")}
    assert not found, found
    assert abs(api.respond(d).corner_hz / 700 - 1) <= 0.01
    text = (tmp_path / "e.yaml").read_text()
    assert "# resins searched: elastic50a at 0.1 mm (its own) (the --from spec prints at 0.05 mm)\n" in text
    assert "# layer height: 0.1 mm, resin elastic50a's own (not the --from spec's 0.05 mm)\n" in text
    assert re.search(r"\n  layer_height_mm: 0\.1 +# resin elastic50a's own layer height on form2 \(the --from "
                     r"spec's 0\.05 mm is not one it runs at\)\n", text), text
    assert "layer height: 0.1 mm, resin elastic50a's own (not the --from spec's 0.05 mm)" in r.stderr


@pytest.mark.slow
def test_elastic50a_on_the_printed_part_is_exposed_and_sliced_at_01_mm(tmp_path):
    """--geometry printed (the default): the search's closed form and the winner's full slice
    run at the resin's own 0.1 mm, and the printed part is on target."""
    # under lamella_mid, where 700 Hz was chosen
    args = [paper_spec(tmp_path, "3layer") if a == "3layer" else a for a in ELASTIC if a not in ("--geometry", "cad")]
    r = cli_in(tmp_path, "design", *args, "-o", "p.yaml", "--json")
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    a = out["as_printed"]
    assert a["exposure"]["layer_height_mm"] == 0.1 and a["exposure"]["resin"] == "elastic50a"
    assert abs(out["achieved"]["error_pct"]) <= 1.0 and out["achieved"]["corner_hz"] == a["corner_hz"]
    assert abs(a["fast_vs_slice_pct"]) <= 1.0  # the closed form's bound on sampled designs (docs/printing.md section 9)
    assert api.load(str(tmp_path / "p.yaml")).print.layer_height_mm == 0.1


# ---- the out-of-reach message ----------------------------------------------------------------
RANGES = ("--free", "length_mm=5..20", "--free", "gap_mm=0.5..3", "--geometry", "cad", "--trust", "any",
          "--margin-pct", "0")


def _lines(stderr: str) -> list[str]:
    return stderr.rstrip("\n").splitlines()


@pytest.mark.slow
def test_out_of_reach_is_a_few_short_lines_naming_the_resins_left_out_and_the_flags(tmp_path):
    # under lamella_mid (under the default gap_mid the lowest end is bound by length_mm's
    # upper end too, and the flags name it)
    r = cli_in(tmp_path, "design", "--corner-hz", "1", *RANGES, "--free", "resin",
               "--set", "print.layer_height_mm=0.05", "--samples", "60", "-o", "x.yaml", "--json",
               "--from", paper_spec(tmp_path, "3layer"))
    assert r.exit_code == 1, r.output
    lines = _lines(r.stderr)
    assert all(len(ln) <= 100 for ln in lines), [ln for ln in lines if len(ln) > 100]
    assert len(lines) <= 20, lines
    assert re.fullmatch(r"Error: 1 Hz is out of reach \(below the lowest reachable target, [0-9.]+ Hz\)", lines[0])
    assert all(ln.startswith("  ") for ln in lines[1:])  # explained under it, not more errors
    heads = [ln.split()[0].rstrip(":") for ln in lines[1:] if not ln.startswith("    ")]
    left = sorted(NOT_ON_FORM2 | {"elastic50a"})
    assert heads == ["reachable", "with", "in", "lowest", "highest", *["resin"] * len(left), "to"], lines
    text = " ".join(" ".join(lines).split())
    assert ("resin left out: elastic50a: form2 runs it at 0.1 mm layers, not the 0.05 mm --set "
            "print.layer_height_mm=0.05 pins") in text
    for name in NOT_ON_FORM2:
        assert f"resin left out: {name}: form2 does not run it (it runs on " in text
    assert text.endswith("to widen it: a weaker --stopband, each resin at its own layer height (no --set "
                         "print.layer_height_mm), a wider --tolerance-pct (now 1 %)"), text
    err = json.loads(r.stdout)
    assert set(err) == {"error", "reach"} and set(err["reach"]) == {"lowest", "highest", "widen", "resins_left_out"}
    assert sorted(e["name"] for e in err["reach"]["resins_left_out"]) == left
    assert {"name": "elastic50a", "reason": "form2 runs it at 0.1 mm layers, not the 0.05 mm --set "
            "print.layer_height_mm=0.05 pins"} in err["reach"]["resins_left_out"]
    assert text.endswith("to widen it: " + ", ".join(err["reach"]["widen"]))
    assert err["error"].startswith(lines[0][len("Error: "):] + "; reachable: ")
    assert "\n" not in err["error"]
    assert not (tmp_path / "x.yaml").exists()


def test_the_stated_ends_are_rounded_inward():
    end = reach.ReachEnd((0,), 1379.9, {}, [], False, {}, 1366.24)
    assert reach.stated_hz(end, True) == "1367"
    end.target_hz = 2779.8
    assert reach.stated_hz(end, False) == "2779"
    end.target_hz = 187.8
    assert reach.stated_hz(end, True) == "187.8" and reach.stated_hz(end, False) == "187.8"


# ---- reproducible ends -----------------------------------------------------------------------
FOUR = ["layers.count=1..4", "gap_mm=0.5..3", "wall_mm=0.2..2", "length_mm=5..20"]


def _reach_of(seed: int, samples: int):
    """The reach of four free fields after a main-search-like history drawn with ``seed``
    (what it evaluated and checked). Started from that history, as the old search was, the
    greatest end came out 3246.9 Hz after seed 0 and 3240.4 Hz after seed 7."""
    base = _base()
    frees = inverse.DesignRequest(corner_hz=5000, free=FOUR).frees(base)
    sp = inverse.Space(base, frees)
    target = inverse.DesignRequest(corner_hz=5000).target(lambda _ref: None)
    ev = inverse.Evaluator(sp, target, "diameter")
    rules = inverse.Rules(sp, checks.resolve_profile(base, None), trust="any")
    rows = sp.sample(np.random.default_rng(seed), samples)
    ev(rows)  # what a search evaluated and checked before the reach
    for r in rows[: samples // 2]:
        rules.ok(r)
    return reach.reach_range(sp, ev, rules, rules.profile)


@pytest.mark.slow
def test_a_reach_end_computed_twice_is_identical_whatever_the_history():
    a, b = _reach_of(0, 80), _reach_of(7, 300)
    assert a is not None and b is not None
    for x, y in zip(a, b):
        assert x.to_dict() == y.to_dict()
    assert a[0].target_hz < a[1].target_hz


def _rounded(x):
    """``x`` with every float to 10 significant digits (an end's design is the same; the
    curve's levels at it may differ in the last bits with the batch it was evaluated in)."""
    if isinstance(x, float):
        return float(f"{x:.10g}")
    if isinstance(x, dict):
        return {k: _rounded(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_rounded(v) for v in x]
    return x


def _ends_of(stdout: str) -> dict:
    reach = json.loads(stdout)["reach"]
    return _rounded({k: reach[k] for k in ("lowest", "highest")})


def _served(tmp_path, hz: float) -> None:
    d = api.load(str(tmp_path / "e.yaml"))
    resp = api.respond(d)
    assert abs(resp.corner_hz / hz - 1) <= 0.01
    assert -20.0 * math.log10(abs(resp.at([hz / 10])[0])) >= 20.0 - 1e-9


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 3])
def test_a_target_just_inside_an_end_is_reached_and_just_outside_is_exit_1(tmp_path, seed):
    """The ends are the same whatever --seed and the target (same ranges and constraints),
    and consistent: 0.5 % inside an end is reached (the end's own design serves it), 0.5 %
    outside is exit 1 with the same range stated."""
    s = ("--seed", str(seed), "--samples", "60")
    r = cli_in(tmp_path, "design", "--corner-hz", "1", *RANGES, *s, "-o", "e.yaml", "--json")
    assert r.exit_code == 1, r.output
    ends = _ends_of(r.stdout)
    lo, hi = ends["lowest"]["target_hz"], ends["highest"]["target_hz"]
    r = cli_in(tmp_path, "design", "--corner-hz", "9000", *RANGES, *s, "-o", "e.yaml", "--json")
    assert r.exit_code == 1, r.output
    assert _ends_of(r.stdout) == ends  # the same ends from the other side
    for hz, ok in ((lo * 1.005, True), (hi * 0.995, True), (lo * 0.995, False), (hi * 1.005, False)):
        r = cli_in(tmp_path, "design", "--corner-hz", f"{hz:.9g}", *RANGES, *s, "-o", "e.yaml", "--force", "--json")
        assert r.exit_code == (0 if ok else 1), (hz, r.output)
        if ok:
            _served(tmp_path, hz)
        else:
            assert _ends_of(r.stdout) == ends, hz


# ---- the reach held across the printer's spread (the default: the printed part, a margin) --------
HELD = ("--free", "length_mm=5..20", "--free", "gap_mm=0.5..3", "--free", "wall_mm=0.2..2", "--trust", "any")


def _held_served(tmp_path, stdout: str, hz: float) -> None:
    """The written design's part as printed (the full slice) is on target, and its stop band
    holds at the worse end of the printer's spread."""
    js = json.loads(stdout)
    assert abs(js["as_printed"]["corner_hz"] / hz - 1) <= 0.012, js["as_printed"]["corner_hz"]
    (sb,) = js["curve"]["stopbands"]
    assert sb["freq_hz"] == pytest.approx(hz / 10, rel=1e-3)
    assert sb["worst_printer_margin_db"] >= 0.0, sb
    assert (tmp_path / "e.yaml").exists()


def _holds_at_its_end(end: dict) -> None:
    """A stated end's design holds at the worse end of the printer's spread at the target
    stated, its corner serves that target within the tolerance, and its stop band is the
    one of that target."""
    assert end["holds_across_printer_spread"] is True, end
    w = end["curve"]["printer_spread"]
    assert w["holds"] is True and not w.get("cures_shut")
    assert all(sb["worst_printer_margin_db"] >= 0.0 for sb in w["stopbands"]), w["stopbands"]
    assert w["peak"] is None or w["peak"]["worst_printer_peak_margin_db"] >= 0.0, w["peak"]
    assert [sb["freq_hz"] for sb in w["stopbands"]] == pytest.approx([end["target_hz"] / 10], rel=1e-9)
    assert abs(end["corner_hz"] / end["target_hz"] - 1.0) <= 0.01 + 1e-9


def _held_ranges(tmp_path, case: str) -> tuple[str, ...]:
    if case == "default":  # the paper's space, inside the trust region
        return ()
    if case == "3layer":  # where the greatest end's design did not hold after its tightenings
        return (*HELD, "--samples", "60")
    # from 1layer under lamella_mid: the greatest end, bound by the stop band, did not hold
    return ("--from", paper_spec(tmp_path, "1layer"), "--free", "length_mm=5..40", "--free",
            "ties.diameter_mm=0.2..1.5", "--samples", "60")


@pytest.mark.slow
@pytest.mark.parametrize("case", ["default", "3layer", "1layer"])
def test_every_stated_held_end_holds_and_is_reached_just_inside_and_refused_just_outside(tmp_path, case):
    """With the printer's spread held (the default --margin-pct), both stated ends' designs
    hold at the spread's worse end at the targets stated (read from the JSON); the ends are
    the same from either side and whatever --seed; a target reach.REPRODUCIBLE_PCT inside
    either end is reached (the printed part on target, its stop band held at the worse
    end), as far outside is exit 1 stating the same range; and a run repeated gives the
    same output."""
    args = _held_ranges(tmp_path, case)
    r = cli_in(tmp_path, "design", "--corner-hz", "1", *args, "-o", "e.yaml", "--json")
    assert r.exit_code == 1, r.output
    ends = _ends_of(r.stdout)
    assert "held across the printer's spread" in " ".join(r.stderr.split())
    for end in ends.values():
        _holds_at_its_end(end)
    lo, hi = ends["lowest"]["target_hz"], ends["highest"]["target_hz"]
    r = cli_in(tmp_path, "design", "--corner-hz", "9000", *args, "--seed", "3", "-o", "e.yaml", "--json")
    assert r.exit_code == 1, r.output
    assert _ends_of(r.stdout) == ends
    step = reach.REPRODUCIBLE_PCT / 100.0
    for hz, ok in ((lo * (1 + step), True), (hi * (1 - step), True), (lo * (1 - step), False),
                   (hi * (1 + step), False)):
        r = cli_in(tmp_path, "design", "--corner-hz", f"{hz:.9g}", *args, "-o", "e.yaml", "--force", "--json")
        assert r.exit_code == (0 if ok else 1), (hz, r.output)
        if ok:
            _held_served(tmp_path, r.stdout, hz)
        else:
            assert "is out of reach" in r.stderr and _ends_of(r.stdout) == ends, hz
    # the same output twice: the refusal above, and the design just inside the greatest end
    again = cli_in(tmp_path, "design", "--corner-hz", f"{hi * (1 + step):.9g}", *args, "-o", "e.yaml", "--force",
                   "--json")
    assert (again.exit_code, again.stdout, again.stderr) == (r.exit_code, r.stdout, r.stderr)
    written = []
    for _ in range(2):
        r = cli_in(tmp_path, "design", "--corner-hz", f"{hi * (1 - step):.9g}", *args, "-o", "e.yaml", "--force", "-q")
        assert r.exit_code == 0, r.output
        written.append((tmp_path / "e.yaml").read_text(encoding="utf-8"))
    assert written[0] == written[1]


# ---- the held end's own parts ------------------------------------------------------------------
def _threshold_hold(limit_hz: float, calls: list):
    """A check across the printer's spread that holds at every target up to ``limit_hz``
    (a ratio stop band at a higher target lies nearer the corner: harder)."""
    def hold(row, target_hz):
        calls.append(target_hz)
        ok = target_hz <= limit_hz
        return {"holds": ok, "stopbands": [], "peak": None}
    return hold


@pytest.mark.parametrize("limit", [0.995, 1.004, 0.9912])
def test_the_greatest_end_holds_at_the_greatest_target_of_its_window_that_holds(limit):
    corner, tol = 1000.0, 0.01
    calls: list = []
    got = reach._held_target(_threshold_hold(limit * corner, calls), (0,), corner, corner / (1 - tol), -1.0)
    assert got is not None and got[1]["holds"]
    assert limit * corner * (1 - reach.HALVED_TO) <= got[0] <= limit * corner
    assert all(corner / (1 + tol) * (1 - 1e-12) <= f <= corner / (1 - tol) * (1 + 1e-12) for f in calls)
    assert len(calls) <= 2 + reach.WINDOW_HALVINGS


def test_a_window_held_nowhere_or_everywhere():
    corner, tol = 1000.0, 0.01
    top = corner / (1 - tol)
    calls: list = []
    assert reach._held_target(_threshold_hold(2000.0, calls), (0,), corner, top, -1.0)[0] == top
    assert calls == [top]  # held at its top: nothing more to look for
    assert reach._held_target(_threshold_hold(corner / (1 + tol) * 0.999, []), (0,), corner, top, -1.0) is None
    # the least end: its least target is the easiest of its window, the one checked
    least = corner / (1 + tol)
    calls = []
    assert reach._held_target(_threshold_hold(least, calls), (0,), corner, least, 1.0)[0] == least
    assert reach._held_target(_threshold_hold(least * 0.999, calls), (0,), corner, least, 1.0) is None
    assert calls == [least, least]
    # beyond a target already held: the window's part past it only
    calls = []
    got = reach._held_target(_threshold_hold(1002.0, calls), (0,), corner, top, -1.0, beyond_hz=1001.0)
    assert got is not None and 1001.0 <= got[0] <= 1002.0 and min(calls) == 1001.0


def _spread_of(margin_db: float, peak_margin_db: float | None = None) -> dict:
    return {"holds": margin_db >= 0 and (peak_margin_db is None or peak_margin_db >= 0),
            "stopbands": [{"freq_hz": 150.0, "worst_printer_db": 20.0 + margin_db, "worst_printer_margin_db": margin_db,
                           "spread_db": 1.2}],
            "peak": None if peak_margin_db is None else {"worst_printer_peak_db": 1.0 - peak_margin_db,
                                                         "worst_printer_peak_margin_db": peak_margin_db,
                                                         "spread_db": 0.3}}


def test_an_end_that_does_not_hold_says_what_its_design_misses_there_with_numbers():
    end = reach.ReachEnd((0,), 1485.0, {"length_mm": 8.6}, ["the stop band (20 dB at a tenth of the target)"], False,
                         {"printer_spread": _spread_of(-0.15, -0.02)}, 1500.0, False, [1.2], 0.3)
    lines = reach._end_lines("highest", end, "1")
    assert lines[1] == ("  bound by the stop band (20 dB at a tenth of the target) and the printer's spread, which it "
                        "does not hold at its worse end (19.9 dB at 150 Hz, -0.15 dB from its limit; a peak of "
                        "+1.02 dB, -0.02 dB from its limit)")
    held = reach.ReachEnd((0,), 1485.0, {"length_mm": 8.6}, [], False, {"printer_spread": _spread_of(0.01)}, 1500.0,
                          True, [1.2], 0.0, stepped_inward_from_hz=1784.53)
    assert reach._end_lines("highest", held, "1")[1] == (
        "  bound by the printer's spread (held with up to 1.20 dB taken at its worse end; stepped inward from 1785 Hz, whose design did not hold)")
    assert held.to_dict()["stepped_inward_from_hz"] == 1784.53
