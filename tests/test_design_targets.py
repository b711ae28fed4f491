"""pcprint design: targets are responses (stop bands, a peak ceiling, no grazing curves),
the reachable range is computed, and the written spec is clean (no overwrite, no stale
comments, the closest design among equals).

Each property is checked against the model run independently on the written spec
(``api.respond`` and ``Response.at``), not against the search's own numbers."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from conftest import cli_in, paper_spec
from pcprint import api, inverse
from pcprint.inverse import evaluate, local
from pcprint.checks import resolve_profile
from pcprint.physics import respond_many
from pcprint.physics import trust
from pcprint.physics.response import DBDROP


SAMPLES = 150


def _att_db(design, hz: float) -> float:
    return -20.0 * math.log10(abs(api.respond(design).at([hz])[0]))


def _whole_curve(design):
    """Static level and highest level of the whole curve, on a dense independent grid."""
    r = api.respond(design, np.logspace(-3, 7, 4001))
    return r.static_db, max(float(np.max(r.db)), r.peak_db)


@pytest.fixture(scope="module")
def at_1200(tmp_path_factory):
    folder = tmp_path_factory.mktemp("targets")
    out = {}
    for name, extra in (("default", []), ("none", ["--stopband", "none"])):
        r = cli_in(folder, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", "1200", "-o", f"{name}.yaml", "--samples", str(SAMPLES),
                   "--json", "-q", *extra)
        assert r.exit_code == 0, r.output
        out[name] = (folder / f"{name}.yaml", json.loads(r.stdout))
    return out


def test_the_default_stop_band_is_20_db_at_a_tenth_of_the_target(at_1200):
    path, out = at_1200["default"]
    d = api.load(str(path))
    att = _att_db(d, 120.0)
    assert att >= 20.0 - 1e-9, att
    sb = out["curve"]["stopbands"]
    assert [(s["freq_hz"], s["min_attenuation_db"]) for s in sb] == [(120.0, 20.0)]
    assert sb[0]["attenuation_db"] == pytest.approx(att, abs=1e-6)
    assert sb[0]["margin_db"] == pytest.approx(att - 20.0, abs=1e-6)
    static, peak = _whole_curve(d)
    assert out["curve"]["static_db"] == pytest.approx(static, abs=1e-6)
    assert out["curve"]["peak_db"] == pytest.approx(peak, abs=0.02)
    assert out["curve"]["peak_margin_db"] == pytest.approx(1.0 - out["curve"]["peak_db"])
    text = path.read_text()
    assert f"# stop band: attenuation {att:.2f} dB at 120 Hz (required 20 dB, margin {att - 20:+.2f} dB)" in text
    assert f"# static level: {static:+.2f} dB" in text
    assert "# peak: highest level " in text and "(limit +1 dB, margin " in text


def test_without_the_stop_band_the_search_takes_the_barely_attenuating_part(at_1200):
    """--stopband none is the old search: the least diameter, whatever the curve (a part a
    researcher would not print); the default costs diameter and buys attenuation."""
    d_none = api.load(str(at_1200["none"][0]))
    d_def = api.load(str(at_1200["default"][0]))
    assert at_1200["none"][1]["curve"]["stopbands"] == []
    assert _att_db(d_none, 120.0) < 15.0
    assert d_none.outer_radius_mm < d_def.outer_radius_mm


def test_a_stop_band_option_and_a_peak_ceiling_hold_on_the_written_spec(tmp_path):
    # --trust any: this is about the options holding; inside the trust region no design of
    # the default ranges found meets these two stop bands and a -1.5 dB ceiling at once
    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", "2000", "-o", "s.yaml", "--samples", str(SAMPLES), "--json", "-q",
               "--stopband", "300=12", "--stopband", "100=25", "--max-peak-db", "-1.5", "--trust", "any")
    assert r.exit_code == 0, r.output
    d = api.load(str(tmp_path / "s.yaml"))
    assert _att_db(d, 300.0) >= 12.0 and _att_db(d, 100.0) >= 25.0
    assert _whole_curve(d)[1] <= -1.5 + 0.02
    out = json.loads(r.stdout)
    assert [(s["freq_hz"], s["min_attenuation_db"]) for s in out["curve"]["stopbands"]] == [(300.0, 12.0), (100.0, 25.0)]


@pytest.mark.parametrize("text, message", [
    ("100", "--stopband 100: cannot parse '100' (HZ=DB, e.g. 100=20"),
    ("0=20", "--stopband 0=20: frequency '0' (a positive frequency in Hz)"),
    ("100=-20", "--stopband 100=-20: attenuation '-20' (a positive attenuation in dB"),
])
def test_a_bad_stop_band_is_exit_2_in_one_line(tmp_path, text, message):
    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", "600", "-o", "x.yaml", "--stopband", text)
    assert r.exit_code == 2, r.output
    assert r.stderr.strip().splitlines() == [r.stderr.strip()]
    assert r.stderr.startswith("Error: " + message), r.stderr
    assert not (tmp_path / "x.yaml").exists()


def test_a_grazing_curve_is_refused_as_a_candidate():
    """A static level within 0.5 dB below -3.01 dB has a "corner" but is a flat curve: the
    score refuses it however small it is, and accepts the same design once it is clear."""
    base = api.load("1layer", mesh=False)
    frees = [inverse.parse_free("length_mm=5..40")]
    target = inverse.Target("corner", corner_hz=100.0, tolerance_pct=100.0 - 1e-9)
    ev = inverse.Evaluator(inverse.Space(base, frees), target, "diameter")
    row = np.zeros(ev.ncols)
    row[evaluate.COL_CORNER], row[evaluate.COL_OBJ] = 100.0, 5.0
    row[evaluate.COL_PEAK] = 0.0
    for static, grazes in ((DBDROP - 0.001, True), (DBDROP - 0.49, True), (DBDROP - 0.51, False)):
        row[evaluate.COL_STATIC] = static
        assert bool(ev.score(row[None, :])[0] >= 1e9) is grazes, static
    row[evaluate.COL_STATIC] = -20.0
    for peak, grazes in ((DBDROP + 0.001, True), (DBDROP + 0.49, True), (DBDROP + 0.51, False)):
        row[evaluate.COL_PEAK] = peak
        assert bool(ev.score(row[None, :])[0] >= 1e9) is grazes, peak


@pytest.mark.slow
def test_the_near_flat_design_of_a_very_low_target_is_not_returned(tmp_path):
    """0.7 Hz within 5 % without a stop band: the old search returned a part whose static
    level was 5e-5 dB below the threshold. Now: out of reach, or a design clear of it."""
    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", "0.7", "--tolerance-pct", "5", "--stopband", "none",
               "-o", "flat.yaml", "--samples", str(SAMPLES))
    if r.exit_code == 0:
        static, peak = _whole_curve(api.load(str(tmp_path / "flat.yaml")))
        assert static <= DBDROP - 0.5 and peak >= DBDROP + 0.5
    else:
        assert r.exit_code == 1, r.output
        assert "0.7 Hz is out of reach (below the lowest reachable target, " in r.stderr


# --trust any: the reach search over the rules and the stop band (in these ranges no design
# inside the trust region meets the default stop band; the trust region as a bound is
# test_an_end_bounded_by_the_trust_region_names_its_check)
REACH = ("--free", "length_mm=5..20", "--free", "gap_mm=0.5..3", "--samples", "100", "--trust", "any")


def _ends(message: str) -> tuple[float, float]:
    m = re.search(r"\n  reachable: ([0-9.]+) Hz to ([0-9.]+) Hz ", message)
    assert m, message
    return float(m.group(1)), float(m.group(2))


def test_the_reachable_range_ends_just_inside_succeed_just_outside_exit_1(tmp_path):
    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", "1", "-o", "low.yaml", "--json", *REACH)
    assert r.exit_code == 1, r.output
    msg = r.stderr.strip()
    lo, hi = _ends(msg)
    assert 1.0 < lo < hi
    reach = json.loads(r.stdout)["reach"]  # the same ends for a script
    # the same ends for a script; the message states them to four digits rounded inward
    assert reach["lowest"]["target_hz"] <= lo < reach["lowest"]["target_hz"] * 1.001
    assert reach["highest"]["target_hz"] * 0.999 < hi <= reach["highest"]["target_hz"]
    for end, k in ((reach["lowest"], 1.01), (reach["highest"], 0.99)):  # c / (1 + tol), c / (1 - tol)
        assert end["target_hz"] == pytest.approx(end["corner_hz"] / k)
    assert not (tmp_path / "low.yaml").exists()
    assert msg.count("\n    bound by ") == 2 and "length_mm=" in msg and "gap_mm=" in msg  # each end's design and bound
    # the ends are targets (a design serves those within the 1 % tolerance of its corner)
    for hz, ok in ((lo * 1.02, True), (hi / 1.02, True), (lo / 1.02, False), (hi * 1.02, False)):
        r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", f"{hz:.6g}", "-o", "e.yaml", "--force", *REACH)
        assert r.exit_code == (0 if ok else 1), (hz, r.output)
        if ok:
            d = api.load(str(tmp_path / "e.yaml"))
            assert abs(api.respond(d).corner_hz / hz - 1) <= 0.01 and _att_db(d, hz / 10) >= 20.0 - 1e-9
        else:
            lo2, hi2 = _ends(r.stderr)
            assert not lo2 <= hz <= hi2, r.stderr  # never a range that holds the target


def test_a_target_in_a_gap_of_the_reachable_corners_names_no_range_holding_it(tmp_path):
    """One free length: the attenuation at a tenth of the corner passes 20 dB twice, so the
    reachable corners are two intervals and 1500 Hz lies between them."""
    # --trust any: the two intervals are the model's over the length; the trust region's
    # long-cavity check cuts off the short lengths that make the upper one
    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", "1500", "-o", "w.yaml", "--samples", "50", "--trust", "any",
               "--free", "length_mm=5..40", "--set", "layers.0.wall_mm=0.8", "--set", "fluid.viscosity_pa_s=5",
               "--from", paper_spec(tmp_path, "3layer"))
    assert r.exit_code == 1, r.output
    msg = r.stderr.strip()
    m = re.search(r"\n  nearest reachable target found below: ([0-9.]+) Hz, .*\n"
                  r"  nearest reachable target found above: ([0-9.]+) Hz, ", msg, re.S)
    assert m, msg
    below, above = float(m.group(1)), float(m.group(2))
    assert below < 1500 < above
    assert "reachable: " not in msg


@pytest.mark.slow  # (one of the longest tests of the default run; CI runs it)
def test_o_onto_an_existing_file_is_refused_unless_force(tmp_path):
    (tmp_path / "mine.yaml").write_text("my notes\n")
    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", "600", "-o", "mine.yaml", "--samples", "50")
    assert r.exit_code == 2, r.output
    assert r.stderr.strip() == "Error: mine.yaml: file exists (pass --force to overwrite it)"
    assert (tmp_path / "mine.yaml").read_text() == "my notes\n"
    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", "600", "-o", "mine.yaml", "--samples", "50", "--force")
    assert r.exit_code == 0, r.output
    assert (tmp_path / "mine.yaml").read_text().startswith("# Designed by pcprint design")


@pytest.mark.slow  # (one of the longest tests of the default run; CI runs it)
def test_comments_on_what_the_search_changed_are_dropped(tmp_path):
    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", "1200", "-o", "c.yaml", "--samples", "50")
    assert r.exit_code == 0, r.output
    text = (tmp_path / "c.yaml").read_text()
    d = api.load(str(tmp_path / "c.yaml"))
    assert d.length_mm != 20 and d.ties.diameter_mm != 0.8
    for stale in ("z = 5.5, 10, 14.5 mm", "0.8 mm diameter", "each layer is a 2 mm fluid gap", "Table 1: length 2 cm"):
        assert stale not in text, stale
    # what the search did not touch keeps its source
    for kept in ("# Table 1: elastic modulus of lamella 5.5 MPa", "# Section 3: \"a 3 mm diameter hole",
                 "# the printer cannot see 5 um facets"):
        assert kept in text, kept


def test_comments_stay_when_their_block_is_untouched(tmp_path):
    # 1150 Hz from the 2-layer part under lamella_mid: its core radii inside the trust region
    # reach about 1100..1180 Hz (1436..1576 Hz under the default gap_mid) (a thinner core makes the gap's film too thick for its radius:
    # trust:thin_film; a 3-layer part this long has no core radius inside both long_cylinder
    # and whole_part_corner)
    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", "1150", "-o", "k.yaml", "--samples", "50", "--stopband", "none",
               "--free", "core.radius_mm=1.6..8", "--from", paper_spec(tmp_path, "2layer"))
    assert r.exit_code == 0, r.output
    text = (tmp_path / "k.yaml").read_text()
    assert "z = 5.5, 10, 14.5 mm" in text and "each layer is a 2 mm fluid gap" in text
    assert "# searched in 1.6..8 mm" in text


@pytest.mark.slow
def test_the_closest_design_wins_among_equal_objectives(tmp_path):
    """Among printable designs on target within 1 % of the least diameter, none in the
    whole one-step box around the winner is closer to the target than it."""
    # trust="any": 2000 Hz (where the audit found 1981 Hz returned for a 0.003 % design) lies
    # above what the default ranges reach inside the trust region
    res = api.design(geometry="cad", margin_pct=0.0, output=str(tmp_path / "cl.yaml"), corner_hz=2000, samples=SAMPLES, trust="any")
    s = res.search
    sp, ev = s.space, s.evaluator
    x = np.array(res.winner.row)
    rows = local._box(sp, x)
    e = ev(rows)
    corners = np.array([np.nan if r.corner_hz is None else r.corner_hz
                        for r in respond_many([sp.design(r) for r in rows])])
    err = np.abs(corners / 2000 - 1)
    within = (err <= 0.01) & (ev.violation(e) == 0) & (e[:, evaluate.COL_OBJ] <= s.least_objective * 1.01)
    rules = inverse.Rules(sp, resolve_profile(res.design))
    win_err = abs(res.made.response.corner_hz / 2000 - 1)
    closer = [sp.values(r) for r, w, c in zip(rows, within, err) if w and c < win_err - 1e-12 and rules.ok(r)]
    assert closer == []
    assert res.winner.objective <= s.least_objective * 1.01


def test_match_keeps_working_and_meets_a_stop_band(tmp_path):
    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--match", "3layer", "--band", "50..3000", "-o", "m.yaml", "--samples", "100",
               "--stopband", "50=25", "--json", "-q")
    assert r.exit_code == 0, r.output
    d = api.load(str(tmp_path / "m.yaml"))
    assert _att_db(d, 50.0) >= 25.0
    out = json.loads(r.stdout)
    assert out["target"]["constraints"]["stopbands"] == [{"min_attenuation_db": 25.0, "freq_hz": 50.0}]


@pytest.mark.slow
def test_margin_pct_keeps_every_free_size_clear_of_every_rule_by_m_percent(tmp_path):
    # under lamella_mid, where 1200 Hz was chosen
    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", "1200", "-o", "m.yaml", "--samples", "100", "--json", "-q",
               "--margin-pct", "5", "--from", paper_spec(tmp_path, "3layer"))
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    assert out["margin_pct"] == 5.0 and out["binding"]
    assert sorted(m["rule"] for m in out["binding_margins"]) == sorted(out["binding"])
    for m in out["binding_margins"]:
        # the margin is from the printer's rules; a binding trust check is listed with its
        # own margin (the trust region is the model's, not what a print's deviation breaks)
        if not m["rule"].startswith("trust:"):
            assert m["margin_pct"] is None or m["margin_pct"] > 5.0, m
    # independently: the written spec with any one free size 5 % smaller or larger passes
    d = api.load(str(tmp_path / "m.yaml"))
    sp = inverse.Space(d, inverse.default_free(d, []))
    rules = inverse.Rules(sp, resolve_profile(d))
    assert rules.failures_of(d) == ()
    values = {"layers.count": len(d.layers), "gap_mm": d.layers[0].gap_mm, "wall_mm": d.layers[0].wall_mm,
              "core.radius_mm": d.core_radius_mm, "length_mm": d.length_mm, "ties.diameter_mm": d.ties.diameter_mm}
    for path in ("gap_mm", "wall_mm", "core.radius_mm", "ties.diameter_mm", "length_mm"):
        for f in (0.95, 1.05):
            v = dict(values)
            v[path] = values[path] * f
            if path == "length_mm":  # on the layer grid, outward
                n = v[path] / 0.05
                v[path] = round((math.floor(n + 1e-9) if f < 1 else math.ceil(n - 1e-9)) * 0.05, 9)
            assert rules.failures_of(sp.design_of(v)) == (), (path, f)
    # without the margin the same target sits at the limits (the whole family: inside the
    # trust region the 1200 Hz winner is held off them by the region's own edge)
    r0 = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", "1200", "--trust", "any",
                "-o", "m0.yaml", "--samples", "100", "--json", "-q", "--from", paper_spec(tmp_path, "3layer"))
    assert r0.exit_code == 0, r0.output
    assert any(m["margin_pct"] is not None and m["margin_pct"] < 1.0 for m in json.loads(r0.stdout)["binding_margins"])


def test_an_end_bounded_by_the_trust_region_names_its_check(tmp_path):
    """Only the core radius free, no stop band: a thinner core lowers the corner until the
    fluid gap is too thick for its radius (H / R_gap above 0.45). Inside the trust region
    (the default) that is the lower end, named as the trust check, and the ends hold
    (just inside succeeds); --trust any reaches the target past it. Under lamella_mid (under
    the default gap_mid the lower end is a core radius of 5 mm, trust:long_cylinder_radius)."""
    args = ("--stopband", "none", "--free", "core.radius_mm=1.6..8", "--samples", "50", "--from",
            paper_spec(tmp_path, "2layer"))
    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", "1000", "-o", "t.yaml", "--json", *args)
    assert r.exit_code == 1, r.output
    msg = r.stderr.strip()
    assert "\n  reachable: " in msg and " on form2 within 1 %, inside the lumped model's trust region\n" in msg, msg
    lo, hi = _ends(msg)
    assert 1000 < lo < hi
    low_end = msg.split("\n  lowest ", 1)[1].split("\n  highest ", 1)[0]
    assert "\n    bound by the model's trust region (trust:thin_film)" in low_end, msg
    assert "\n  to widen it: --trust any (designs outside the lumped model's trust region), " in msg, msg
    reach = json.loads(r.stdout)["reach"]
    assert "trust:thin_film" in reach["lowest"]["bound_by"]
    assert not (tmp_path / "t.yaml").exists()
    # the end's own design is inside; one grid step thinner is outside on thin film
    base = api.load("2layer", mesh=False)
    sp = inverse.Space(base, [inverse.parse_free("core.radius_mm=1.6..8")])
    row = sp.nearest(base)
    row[0] = int(np.argmin(np.abs(sp.grids[0] - reach["lowest"]["values"]["core.radius_mm"])))
    assert trust.violations(sp.design(row)) == []
    row[0] -= 1
    assert "thin_film" in trust.violations(sp.design(row))
    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", f"{lo * 1.02:.6g}", "-o", "in.yaml", *args)
    assert r.exit_code == 0, r.output
    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", "1000", "-o", "any.yaml", "--trust", "any", *args)
    assert r.exit_code == 0, r.output
    assert "thin_film" in trust.violations(api.load(str(tmp_path / "any.yaml"), mesh=False))


@pytest.mark.slow  # (one of the longest tests of the default run; CI runs it)
def test_max_spread_and_robust_hold_the_printers_part_of_the_corner_interval(tmp_path):
    """The default winner at 1000 Hz has thin walls whose printer tolerance widens its
    interval past 8 %; --max-spread-pct 8 keeps the printer's part of the 95 % interval
    within 8 % (recomputed independently from the written spec), and --robust takes the
    narrowest of the same candidates (never wider than the constrained winner)."""
    from pcprint.calibrate.uncertainty import corner_interval, printer_spread_pct

    def run(name, *extra):
        r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", "1000", "-o", name, "--samples", "200", "--json", "-q", *extra)
        assert r.exit_code == 0, r.output
        out = json.loads(r.stdout)
        assert abs(out["achieved"]["error_pct"]) <= 1.0
        return out, out["corner_interval"]["parts"]["printer"]["spread_pct"]

    plain, p0 = run("p.yaml")
    assert plain["max_spread_pct"] is None and plain["robust"] is False
    assert p0 > 8.0  # the constraint bites
    capped, p8 = run("c.yaml", "--max-spread-pct", "8")
    assert capped["max_spread_pct"] == 8.0 and p8 <= 8.0
    d = api.load(str(tmp_path / "c.yaml"), mesh=False)
    assert printer_spread_pct(d) <= 8.0
    assert printer_spread_pct(d, samples=400) == pytest.approx(
        corner_interval(d, samples=400)["parts"]["printer"]["spread_pct"], rel=1e-12)  # the same draws
    assert capped["objective"]["value"] >= plain["objective"]["value"]  # robustness costs diameter, never buys it
    robust, pr = run("r.yaml", "--robust")
    assert robust["robust"] is True and pr <= p8 + 1e-9


def test_a_spread_no_candidate_meets_is_exit_1_naming_the_narrowest(tmp_path):
    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", "1150", "-o", "n.yaml", "--samples", "50", "--stopband", "none",
               "--free", "core.radius_mm=1.6..8", "--max-spread-pct", "1", "--from", paper_spec(tmp_path, "2layer"))
    assert r.exit_code == 1, r.output
    msg = r.stderr.strip()
    assert len(msg.splitlines()) == 1
    m = re.search(r"interval under the form2 dimensional tolerance is at most 1 % wide: the narrowest of the "
                  r"\d+ best on target is ([0-9.]+) % \(core.radius_mm=", msg)
    assert m, msg
    assert float(m.group(1)) > 1.0
    assert not (tmp_path / "n.yaml").exists()
    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", "1250", "-o", "n.yaml", "--max-spread-pct", "0")
    assert r.exit_code == 2 and "--max-spread-pct" in r.stderr, r.output
