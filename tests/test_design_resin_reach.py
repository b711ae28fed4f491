"""``pcprint design --free resin``: the reach of a target out of reach is over the resins
jointly with the geometry (the union of each resin's, each at its own layer height), each
stated end is reached with the resin it names, and every library resin not searched is named
with why.

The searches run on the CAD geometry over three sizes (``--geometry cad``, ``--trust any``, no
stop band: seconds each); their numbers are read from the results, not pinned."""

from __future__ import annotations

import json
import re

import pytest
from click.testing import CliRunner

from pcprint import api, inverse, resins
from pcprint.cli import main
from pcprint.inverse import reach

SIZES = ["gap_mm=1..3", "wall_mm=0.4..1.5", "core.radius_mm=2..6"]
#: the softest, a middle and a stiff resin of the library the Form 2 runs (elastic50a at its
#: own 0.1 mm layers, the others at the 3-layer spec's 0.05 mm)
THREE = "resin=elastic50a,flexible80a,durable"


def _search(corner_hz, resin=THREE, overrides=()):
    base = api.load("3layer", list(overrides), mesh=False)
    req = inverse.DesignRequest(corner_hz=corner_hz, free=[*SIZES, resin], stopband=["none"], trust="any",
                                geometry="cad", overrides=tuple(overrides))
    return inverse.search(base, req.frees(base), req.target(None), margin_pct=10.0, trust="any", geometry="cad")


def _reach(corner_hz, resin=THREE):
    with pytest.raises(inverse.TargetError) as info:
        _search(corner_hz, resin)
    return info.value


@pytest.mark.slow  # (four reach searches, ~10 s idle)
def test_the_reach_of_a_free_resin_is_the_union_of_each_resins():
    joint = _reach(1.0).reach
    alone = {n: _reach(1.0, f"resin={n}").reach for n in THREE.partition("=")[2].split(",")}
    lo = min(alone, key=lambda n: alone[n]["lowest"]["target_hz"])
    hi = max(alone, key=lambda n: alone[n]["highest"]["target_hz"])
    # the joint ends are the extremes over the resins, each served with the resin it names
    assert joint["lowest"]["values"]["resin"] == lo
    assert joint["lowest"]["target_hz"] == pytest.approx(alone[lo]["lowest"]["target_hz"], rel=1e-3)
    assert joint["highest"]["values"]["resin"] == hi
    assert joint["highest"]["target_hz"] == pytest.approx(alone[hi]["highest"]["target_hz"], rel=1e-3)


@pytest.mark.slow  # (three searches, two of them reach searches)
def test_a_stated_end_is_reached_with_its_resin_just_inside_and_refused_just_outside():
    err = _reach(1.0)
    low = err.reach["lowest"]
    stated = float(reach.stated_hz(reach.ReachEnd((), low["corner_hz"], low["values"], [], False, {},
                                                  low["target_hz"]), True))
    assert f"reachable: {reach.stated_hz(reach.ReachEnd((), 0, {}, [], False, {}, low['target_hz']), True)} Hz" \
        in err.details[0]
    won = _search(stated, f"resin={low['values']['resin']}").candidates[0]
    assert won.values["resin"] == low["values"]["resin"] and abs(won.corner_hz / stated - 1.0) <= 0.01
    outside = _reach(0.98 * low["target_hz"])
    assert outside.reach["lowest"]["target_hz"] == pytest.approx(low["target_hz"], rel=1e-9)


@pytest.mark.slow  # (a reach search over the library's resins)
def test_every_library_resin_not_searched_is_named_with_why(tmp_path):
    r = CliRunner().invoke(main, ["design", "--corner-hz", "1", *[a for s in SIZES for a in ("--free", s)],
                                  "--free", "resin", "--set", "print.layer_height_mm=0.05", "--stopband", "none",
                                  "--trust", "any", "--geometry", "cad", "-o", str(tmp_path / "x.yaml"), "--json"])
    assert r.exit_code == 1, r.output
    out = json.loads(r.stdout)["reach"]
    left = {e["name"]: e["reason"] for e in out["resins_left_out"]}
    searched = inverse.DesignRequest(corner_hz=1.0, free=["resin"], overrides=("print.layer_height_mm=0.05",)).frees(
        api.load("3layer", ["print.layer_height_mm=0.05"], mesh=False))[-1].names
    # searched and left out are the whole library, and each one left out says why
    assert sorted([*searched, *left]) == sorted(r_.name for r_ in resins.all_resins())
    assert left["elastic50a"] == ("form2 runs it at 0.1 mm layers, not the 0.05 mm --set print.layer_height_mm=0.05 "
                                  "pins")
    for name, why in left.items():
        assert f"resin left out: {name}: {why}" in " ".join(r.stderr.split())
        entry = resins.get(name)
        if not entry.accepts("form2"):
            assert why.startswith("form2 does not run it (it runs on ")
    # the ends name the resin that serves them, and it is one searched
    assert out["lowest"]["values"]["resin"] in searched and out["highest"]["values"]["resin"] in searched


@pytest.mark.slow  # (a search between the resins' ranges, and one at the target it names)
def test_a_target_between_the_resins_ranges_names_the_nearest_each_side_reached_with_its_resin():
    # Flexible 80A tops out near 1.7 kHz here and Durable starts above 17 kHz: 5 kHz lies
    # between; the nearest below is Flexible 80A's, not the range's lowest end (Elastic 50A's)
    err = _reach(5000.0)
    assert err.reach is None and str(err).startswith("no printable design within 1 % of 5000 Hz")
    below = next(d for d in err.details if d.startswith("nearest reachable target found below: "))
    hz = float(re.match(r"nearest reachable target found below: ([0-9.e+]+) Hz", below).group(1))
    resin = re.search(r"resin=(\w+)$", below).group(1)
    lowest = _reach(1.0).reach["lowest"]
    assert hz > 2.0 * lowest["target_hz"] and resin != lowest["values"]["resin"], (below, lowest)
    won = _search(hz, f"resin={resin}").candidates[0]
    assert abs(won.corner_hz / hz - 1.0) <= 0.01
