"""What the rules' margin (``--margin-pct``) costs a design: the rules the winner sits on
through the margin only, the search at ``--margin-pct 0`` beside it (its fit, its sizes, and
the rules the printer's 95 % dimensional tolerance breaks on it), and a target the margin
alone puts out of reach, whose message says what ``--margin-pct 0`` reaches.

The searches here run on the CAD geometry over one or two free fields (``--geometry cad``,
``--trust any``, no stop band): a fraction of a second each, their targets read from the
model itself, so that no number below depends on the default model or the trust region."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from pcprint import api, checks, inverse
from pcprint.cli import main
from pcprint.inverse.rules import Rules, margin_bound
from pcprint.inverse.space import Space

#: the Form 2's warning band above the sealed gap's minimum ends here [mm] (gap.sealed_warn)
SEALED_WARN_MM = 1.5


def _space(free, overrides=()):
    base = api.load("3layer", list(overrides), mesh=False)
    req = inverse.DesignRequest(corner_hz=1000.0, free=free, stopband=["none"])
    return base, Space(base, req.frees(base))


def _row(space, **values):
    return np.array([int(np.argmin(np.abs(np.array(f.values) - values[f.path.replace(".", "_")])))
                     for f in space.frees])


def _corner(**sets):
    return api.respond(api.load("3layer", [f"{k}={v}" for k, v in sets.items()], mesh=False)).corner_hz


def _search(base, free, corner_hz, margin_pct):
    req = inverse.DesignRequest(corner_hz=corner_hz, free=free, stopband=["none"], margin_pct=margin_pct,
                                trust="any", geometry="cad")
    return inverse.search(base, req.frees(base), req.target(None), margin_pct=margin_pct, trust="any",
                          geometry="cad")


def test_tolerance_breaks_move_each_size_by_the_printers_tolerance():
    base, space = _space(["ties.diameter_mm=0.2..1.5", "wall_mm=0.2..2"])
    profile = checks.resolve_profile(base)
    floor = profile.value("dimensional_tolerance_floor")
    rules = Rules(space, profile)
    # the least tie on the grid the rule passes (its limit depends on the gap it spans)
    limit = next(d for d in space.frees[0].values if "ties.wire_min" not in rules.failures_of(
        space.design(_row(space, ties_diameter_mm=d, wall_mm=1.0)), trust=False))
    at_limit = rules.tolerance_breaks(_row(space, ties_diameter_mm=limit, wall_mm=1.0))
    wire = next(b for b in at_limit if b["rule"] == "ties.wire_min")
    assert wire == {"rule": "ties.wire_min", "field": "ties.diameter_mm", "direction": "-",
                    "change_mm": pytest.approx(floor)}
    # one floor above the limit (plus a grid step), the tolerance leaves the tie printable
    clear = rules.tolerance_breaks(_row(space, ties_diameter_mm=round(limit + floor + 0.01, 2), wall_mm=1.0))
    assert "ties.wire_min" not in [b["rule"] for b in clear]
    wall_min = profile.value("wall_supported_min")
    walls = rules.tolerance_breaks(_row(space, ties_diameter_mm=0.8, wall_mm=wall_min))
    assert [b["rule"] for b in walls] == ["wall.lamella_min"] and walls[0]["field"] == "wall_mm"


def test_the_margin_of_a_warning_band_rule_is_the_change_that_enters_the_band():
    # gap.sealed_warn fires only between the sealed gap's minimum and 1.5 mm: a gap of 1.67 mm
    # enters it at 1 - 1.5/1.67 = 10.18 % narrower (and leaves it, for the error rule, at 40 %)
    base, space = _space(["gap_mm=1.0..2.0"])
    rules = Rules(space, checks.resolve_profile(base))
    row = _row(space, gap_mm=1.67)
    m = rules.margins(row, ["gap.sealed_warn"])[0]
    assert m["field"] == "gap_mm" and m["direction"] == "-"
    assert m["margin_pct"] == pytest.approx(100.0 * (1.0 - SEALED_WARN_MM / 1.67), abs=0.06)


def test_margin_bound_names_the_rules_only_the_margin_binds():
    base, space = _space(["gap_mm=1.0..2.0"])
    profile = checks.resolve_profile(base)
    row = _row(space, gap_mm=1.67)  # 1.66 mm is within 10 % of the 1.5 mm band, 1.67 mm not
    assert margin_bound(space, Rules(space, profile, margin_pct=10.0), row) == ["gap.sealed_warn"]
    assert margin_bound(space, Rules(space, profile, margin_pct=0.0), row) == []
    assert margin_bound(space, Rules(space, profile, margin_pct=10.0), _row(space, gap_mm=1.72)) == []


@pytest.mark.slow  # (two searches, ~2.5 s idle)
def test_a_corner_winner_on_a_margin_limit_states_the_search_at_margin_zero():
    # the least diameter wants the thinnest walls: under the margin they stop at 0.4/0.9 mm
    free = ["wall_mm=0.3..1.0", "core.radius_mm=2..6"]
    base, _ = _space(free)
    target = _corner(**{"layers.wall_mm": 0.4, "core.radius_mm": 2.7})
    res = _search(base, free, target, 10.0)
    win, cost = res.candidates[0], res.margin_cost
    wall_min = checks.resolve_profile(base).value("wall_supported_min")
    assert win.values["wall_mm"] * 0.9 >= wall_min - 1e-9
    assert cost.bound_by == ["wall.lamella_min"] and cost.edge is not None
    edge = cost.edge
    assert edge.values["wall_mm"] * 0.9 < wall_min <= edge.values["wall_mm"]  # inside the margin, at the rule
    assert abs(edge.corner_hz / target - 1.0) <= 0.01 and edge.objective < win.objective
    assert [b["rule"] for b in cost.edge_breaks] == ["wall.lamella_min"]
    out = inverse.margin_cost_dict(cost, win, res.rules, "corner", "diameter")
    assert out["compared"] and out["margin_pct"] == 10.0 and out["winner_tolerance_breaks"] == []
    assert out["cost"]["value"] == pytest.approx(win.objective - edge.objective)
    assert out["cost"]["pct"] == pytest.approx(100.0 * (win.objective / edge.objective - 1.0))
    assert out["at_margin_0"]["values"] == edge.values and out["at_margin_0"]["same_as_winner"] is False
    line = inverse.margin_line(out, "corner", "diameter", "mm")
    assert out["held"] is False  # (the CAD: no printed part to hold the constraints on)
    assert line.startswith(f"margin: --margin-pct 10 costs {out['cost']['value']:.3g} mm of diameter "
                           f"({out['cost']['pct']:+.1f} %): --margin-pct 0 (sizes at the rules' edge) gives "
                           f"{edge.objective:.4g} mm"), line
    assert "the printer's 95 % tolerance breaks wall.lamella_min (wall_mm -" in line, line


@pytest.mark.slow  # (two or three searches)
def test_a_winner_clear_of_the_margin_runs_no_second_search():
    free = ["wall_mm=0.3..1.0", "core.radius_mm=2..6"]
    base, _ = _space(free)
    res = _search(base, free, _corner(**{"layers.wall_mm": 0.8, "core.radius_mm": 3.0}), 10.0)
    cost = res.margin_cost
    assert cost.bound_by == margin_bound(res.space, res.rules, np.array(res.candidates[0].row))
    assert (cost.edge is None) == (not cost.bound_by)
    if not cost.bound_by:
        assert cost.why_not == "the winner sits on no limit of the margin"
    assert _search(base, free, _corner(**{"layers.wall_mm": 0.8, "core.radius_mm": 3.0}), 0.0).margin_cost is None


def test_a_target_only_the_margin_puts_out_of_reach_names_what_margin_zero_reaches():
    # the gap sets the corner; 1.52 mm is inside the margin of gap.sealed_warn (1.5 mm), the
    # least gap the margin allows is 1.67 mm, whose corner is far above the target's tolerance
    free = ["gap_mm=1.0..2.0"]
    base, _ = _space(free)
    target = _corner(**{"layers.gap_mm": 1.52})
    with pytest.raises(inverse.TargetError) as info:
        _search(base, free, target, 10.0)
    err = info.value
    assert str(err).startswith(f"{target:g} Hz is out of reach (below the lowest reachable target")
    line = err.details[-1]
    assert line == ("margin: every free size here keeps a 10 % margin from every rule (--margin-pct 10): "
                    "--margin-pct 0 (designs at the rules' edge) reaches it with gap_mm=1.52 "
                    f"(-3 dB point {err.reach['at_margin_0']['corner_hz']:.5g} Hz)"), line
    assert err.reach["at_margin_0"]["values"] == {"gap_mm": 1.52}
    # and it does
    edge = _search(base, free, target, 0.0).candidates[0]
    assert edge.values == {"gap_mm": 1.52} and abs(edge.corner_hz / target - 1.0) <= 0.01


def test_out_of_reach_even_at_margin_zero_says_so_on_the_command_line(tmp_path):
    r = CliRunner().invoke(main, ["design", "--corner-hz", "100000", "--free", "gap_mm=1.0..2.0", "--stopband",
                                  "none", "--trust", "any", "--geometry", "cad", "-o", str(tmp_path / "x.yaml"),
                                  "--json"])
    assert r.exit_code == 1, r.output
    assert " ".join(r.stderr.split()).endswith(
        "margin: every free size here keeps a 10 % margin from every rule (--margin-pct 10); the search at "
        "--margin-pct 0 finds no design on target either"), r.stderr
    assert json.loads(r.stdout)["reach"]["at_margin_0"] is None
    assert not (tmp_path / "x.yaml").exists()


@pytest.mark.slow  # (the whole design command on the printed part, ~10 s)
def test_the_biological_match_states_what_its_margin_costs(tmp_path):
    r = CliRunner().invoke(main, ["design", "--match", "biological", "--band", "5..1000", "-o",
                                  str(tmp_path / "m.yaml"), "--json"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    cost = out["margin_cost"]
    assert cost["margin_pct"] == 10.0 and cost["compared"] == bool(cost["bound_by"])
    if not cost["compared"]:
        return
    edge = cost["at_margin_0"]
    # the match's measure on both sides is the search's closed form of the printed part
    assert cost["cost"]["rms_db"] == pytest.approx(out["achieved"]["rms_db"] - edge["rms_db"])
    assert edge["same_as_winner"] or cost["cost"]["rms_db"] > 0
    # the margin-0 design passes the rules as given, and its tolerance breaks are real
    base = api.load("3layer", mesh=False)
    req = inverse.DesignRequest(match="biological", band="5..1000")
    space = Space(base, req.frees(base))
    row = np.array([f.values.index(edge["values"][f.path]) for f in space.frees])
    rules = Rules(space, checks.resolve_profile(base))
    assert rules.ok(row)
    assert rules.tolerance_breaks(row) == edge["tolerance_breaks"]
    line = next(ln for ln in r.stderr.splitlines() if ln.startswith("margin: "))
    in_order = {f.path: edge["values"][f.path] for f in space.frees}  # (the JSON sorts its keys)
    assert line == inverse.margin_line({**cost, "at_margin_0": {**edge, "values": in_order}}, "match", "diameter",
                                          "mm")
    if not edge["same_as_winner"]:
        assert cost["held"] is True  # the printed part, held across the printer's spread: --margin-pct 0 is not
        assert line.startswith(f"margin: --margin-pct 10 costs {cost['cost']['rms_db']:.3g} dB RMS: --margin-pct 0 "
                               "(sizes at the rules' edge; the stop bands and the peak limit held on the nominal "
                               f"printed part only) gives {edge['rms_db']:.3g} dB (the search's closed form) with "), line


def _limits_by_hand(out, free, from_spec="3layer"):
    """The limits the winner of ``out`` (design's JSON) sits on, found again from its values:
    the rules a one-grid-step move of a free size or count breaks (with the margin), the free
    ranges at an end (a resin is a choice, never an end), the curve constraints within
    EDGE_DB."""
    base = api.load(from_spec, mesh=False)
    req = inverse.DesignRequest(corner_hz=1000.0, free=free, stopband=["none"])
    space = Space(base, req.frees(base))
    rules = Rules(space, checks.resolve_profile(base), margin_pct=out["margin_pct"], trust=out["trust_mode"])
    row = np.array([f.names.index(out["values"][f.path]) if f.names else f.values.index(out["values"][f.path])
                    for f in space.frees])
    broken = set()
    for d, f in enumerate(space.frees):
        for sign in (-1, 1):
            y = row.copy()
            y[d] += sign
            if not f.names and 0 <= y[d] < f.size:
                broken |= {r.split(" (within ")[0] for r in rules.failures(y)}
    ends = [f.path for f, j in zip(space.frees, row) if not f.names and f.size > 1 and j in (0, f.size - 1)]
    curve = [sb for sb in out["curve"]["stopbands"] if sb["margin_db"] is not None and sb["margin_db"] < inverse.EDGE_DB]
    peak = out["curve"]["peak_margin_db"] is not None and out["curve"]["peak_margin_db"] < inverse.EDGE_DB
    return sorted(broken), ends, len(broken) + len(ends) + len(curve) + int(peak)


@pytest.mark.slow  # (the whole design command: build, mesh rules, interval; ~4 s idle)
@pytest.mark.parametrize("what", [
    ["--match", "biological", "--band", "5..1000", "--free", "gap_mm=1..3", "--free", "wall_mm=0.4..1.5",
     "--free", "core.radius_mm=2..6"],
    ["--corner-hz", "900", "--free", "resin=elastic50a,flexible80a", "--free", "gap_mm=1..3", "--free",
     "wall_mm=0.4..1.5", "--free", "core.radius_mm=2..6", "--stopband", "none"],
], ids=["match", "free-resin"])
def test_the_summary_counts_the_limits_the_winner_sits_on(tmp_path, what):
    r = CliRunner().invoke(main, ["design", *what, "--geometry", "cad", "--trust", "any", "-o",
                                  str(tmp_path / "x.yaml"), "--json"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    free = [w for prev, w in zip(what, what[1:]) if prev == "--free"]
    binding, ends, total = _limits_by_hand(out, free)
    assert out["binding"] == binding and out["at_range_end"] == ends
    assert "resin" not in out["at_range_end"]  # (two resins: either is at an "end" of the list)
    edge = out["limits_at_edge"]
    assert edge["total"] == total and edge["rules"] == len(binding) and edge["range_ends"] == len(ends)
    line = next(ln for ln in r.stderr.splitlines() if ln.startswith("at the edge: "))
    assert line.startswith(f"at the edge: the winner sits on {total} limit{'s' if total != 1 else ''} "
                           f"({len(binding)} rule"), line
