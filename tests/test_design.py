"""pcprint design: inverse design from a target response and a printer to a verified spec.

The searches are run once per module (a fixture), with a small global sample so the file
stays fast; the properties checked: the written spec loads, passes
`pcprint check`, is on target, and no printable neighbour is better."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from conftest import cli_in, paper_spec
from pcprint import api, inverse
from pcprint.inverse import evaluate
from pcprint.checks import resolve_profile


TARGETS = (300.0, 600.0, 1000.0, 2000.0)
SAMPLES = 150


@pytest.fixture(scope="module")
def designed(tmp_path_factory):
    out = {}
    folder = tmp_path_factory.mktemp("design")
    for hz in TARGETS:
        path = folder / f"pc{int(hz)}.yaml"
        # 2 kHz is beyond what flexible80a reaches inside the model's trust region
        # (docs/model-notes.md, The trust region): searched with --trust any
        res = api.design(geometry="cad", margin_pct=0.0, output=str(path), corner_hz=hz, samples=SAMPLES, trust="any" if hz > 1600 else "inside")
        path.write_text(res.spec_text)
        out[hz] = (path, res)
    return out


@pytest.mark.parametrize("hz", TARGETS)
def test_the_written_spec_loads_passes_check_and_is_on_target(designed, hz):
    path, res = designed[hz]
    d = api.load(str(path))
    assert d == res.design
    corner = api.respond(d).corner_hz
    assert abs(corner / hz - 1.0) <= 0.01
    assert corner == res.made.response.corner_hz
    assert res.winner.corner_hz == pytest.approx(corner, rel=1e-8)  # the search's bisection, to CORNER_RTOL
    r = cli_in(path.parent, "check", path.name)
    assert r.exit_code == 0, r.output
    assert "0 error(s), 0 warning(s)" in r.output, r.output
    text = path.read_text()
    assert text.startswith("# Designed by pcprint design")
    for needle in (f"target: -3 dB point {hz:g} Hz +- 1 %", "achieves: -3 dB point", "objective: least diameter",
                   "binding limits:", "free: layers.count=1..8"):
        assert needle in text, needle
    assert "expect:" not in text  # the --from preset's expectations described it, not this


@pytest.mark.parametrize("hz", (600.0, 2000.0))
def test_no_printable_neighbour_is_better(designed, hz):
    """Every grid point within one step of every free field (3^6 - 1) and two steps along
    each: none that is printable and on target has a smaller diameter."""
    _, res = designed[hz]
    sp = res.search.space
    x = np.array(res.winner.row)
    import itertools

    steps = [np.array(s) for s in itertools.product((-1, 0, 1), repeat=sp.k) if any(s)]
    steps += [sgn * 2 * np.eye(sp.k, dtype=int)[j] for j in range(sp.k) for sgn in (-1, 1)]
    rows = np.unique(np.clip(x + np.array(steps), 0, sp.sizes - 1), axis=0)
    rows = rows[np.any(rows != x, axis=1)]
    designs = [sp.design(r) for r in rows]
    from pcprint.physics import respond_many

    corners = np.array([np.nan if r.corner_hz is None else r.corner_hz for r in respond_many(designs)])
    obj = inverse.objective_values(designs, "diameter")
    rules = inverse.Rules(sp, resolve_profile(res.design))
    # the constraints on the curve (stop band at a tenth of the target, peak, grazing) hold
    meets = res.search.evaluator.violation(res.search.evaluator(rows)) == 0
    least = res.search.least_objective
    assert least <= res.winner.objective <= least * (1 + inverse.CLOSE_OBJECTIVE)
    better = [i for i in range(len(rows)) if abs(corners[i] / hz - 1) <= 0.01 and obj[i] < least - 1e-9
              and meets[i] and rules.ok(rows[i])]
    assert better == [], [sp.values(rows[i]) for i in better]


def test_binding_rules_are_at_their_limit(designed):
    _, res = designed[600.0]
    assert res.binding, "a least-diameter design sits at some rule"
    sp, x = res.search.space, np.array(res.winner.row)
    rules = inverse.Rules(sp, resolve_profile(res.design))
    assert rules.failures(x) == ()
    for rule_id in res.binding:  # some one-step move breaks it
        hit = False
        for d in range(sp.k):
            for sgn in (-1, 1):
                y = x.copy()
                y[d] += sgn
                if 0 <= y[d] < sp.sizes[d] and rule_id in rules.failures(y):
                    hit = True
        assert hit, rule_id


def test_json_keys_and_summary(tmp_path):
    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", "600", "-o", "pc.yaml", "--json", "--samples", "200",
               "--top", "3", "--pareto", "front.csv", "--from", "1layer", "--free", "length_mm=5..40",
               "--free", "ties.diameter_mm=0.2..1.5", "--free", "core.radius_mm=1.6..8")
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    for key in ("target", "achieved", "objective", "spec_path", "binding", "evaluated", "seconds"):
        assert key in out
    from pcprint.versions import versions

    assert out["tool"] == versions()
    assert out["target"] == {"kind": "corner", "corner_hz": 600.0, "tolerance_pct": 1.0, "constraints": {
        "stopbands": [{"min_attenuation_db": 20.0, "freq_hz": 60.0, "corner_ratio": 0.1}], "max_peak_db": 1.0,
        "graze_db": 0.5}}
    cv = out["curve"]
    assert cv["stopbands"][0]["attenuation_db"] >= 20.0 and cv["peak_db"] <= 1.0
    assert cv["stopbands"][0]["margin_db"] == pytest.approx(cv["stopbands"][0]["attenuation_db"] - 20.0)
    assert abs(out["achieved"]["corner_hz"] / 600 - 1) <= 0.01
    assert out["spec_path"] == "pc.yaml" and out["evaluated"] > 200
    assert 1 <= len(out["top"]) <= 3
    # the winner: the closest to the target among those within 1 % of the least diameter;
    # then the others, least diameter first
    least = min(c["diameter"] for c in out["top"])
    assert out["top"][0]["diameter"] <= least * (1 + inverse.CLOSE_OBJECTIVE)
    assert [c["diameter"] for c in out["top"][1:]] == sorted(c["diameter"] for c in out["top"][1:])
    # --top says why: a smaller design than the winner ranks lower for being farther from the target
    assert out["top"][0]["rank_reason"].startswith("the winner: the closest to the target among those within 1 %")
    for c in out["top"][1:]:
        if c["diameter"] < out["top"][0]["diameter"]:
            err = abs(c["corner_hz"] / 600 - 1) * 100
            assert c["rank_reason"].startswith(f"smaller, but {err:.3g} % from the target against the winner's ")
        else:
            assert c["rank_reason"] == "a larger diameter"
    assert (tmp_path / "pc.yaml").exists()
    lines = (tmp_path / "front.csv").read_text().splitlines()
    assert lines[0] == "error_pct,diameter,corner_hz,length_mm,ties.diameter_mm,core.radius_mm"
    # a corner target's front: the least diameter found per -3 dB point (bins of 5 %), by corner
    front = [tuple(map(float, ln.split(",")[:3])) for ln in lines[1:]]
    corners = [c for _, _, c in front]
    assert len(front) > 3 and corners == sorted(corners)
    bins = [int(np.floor(np.log(c) / np.log(1.05))) for c in corners]
    assert len(set(bins)) == len(bins)  # one design per bin
    assert all(e == pytest.approx(100 * abs(c / 600 - 1)) for e, _, c in front)
    w = out["top"][0]
    here = [d for (_, d, c), b in zip(front, bins) if b == int(np.floor(np.log(w["corner_hz"]) / np.log(1.05)))]
    assert here and here[0] <= w["diameter"] + 1e-9  # the least of its bin: no more than the winner's


LOW = ("--corner-hz", "1", "-o", "low.yaml", "--samples", "200",
       "--free", "layers.count=2..3", "--free", "gap_mm=0.5..3", "--free", "length_mm=5..20")


def test_an_unreachable_target_is_exit_1_naming_the_range_and_the_bound(tmp_path):
    # --trust any: this is about the reach message; inside the trust region these ranges
    # hold no design that meets the default stop band (the next test)
    # under lamella_mid, where the least corner is bound by the stop band alone (under the
    # default gap_mid also by the upper end of length_mm)
    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", *LOW, "--trust", "any",
               "--from", paper_spec(tmp_path, "3layer"))
    assert r.exit_code == 1, r.output
    lines = r.stderr.rstrip("\n").splitlines()
    assert re.fullmatch(r"Error: 1 Hz is out of reach \(below the lowest reachable target, [0-9.]+ Hz\)", lines[0]), lines
    assert all(ln.startswith("  ") and len(ln) <= 100 for ln in lines[1:]), lines  # a few short lines under it
    assert re.fullmatch(r"  reachable: [0-9.]+ Hz to [0-9.]+ Hz on form2 within 1 %", lines[1]), lines
    text = " ".join(" ".join(lines).split())
    assert "with: attenuation of at least 20 dB at a tenth of the target, " in text
    assert "in: layers.count=2..3, gap_mm=0.5..3, length_mm=5..20" in text
    lowest = next(i for i, ln in enumerate(lines) if ln.startswith("  lowest "))
    bound = next(ln for ln in lines[lowest:] if ln.startswith("    bound by "))
    # the least corner of these ranges is where the stop band at a tenth of it gives out,
    # and a weaker stop band is the flag that would widen it
    assert bound == "    bound by the stop band (20 dB at a tenth of the target)", lines
    widen = text.split("to widen it: ", 1)[1]
    assert widen.startswith("a weaker --stopband, ") and widen.endswith("a wider --tolerance-pct (now 1 %)"), text
    assert not (tmp_path / "low.yaml").exists()


def test_no_design_inside_the_trust_region_meeting_the_stop_band_says_so_not_no_printable_design(tmp_path):
    """Inside the trust region (the default) none of these ranges' designs gives 20 dB at a
    tenth of its corner, while printable ones outside it do: the message says that, and
    names the way out, instead of blaming the rules or the constraints alone."""
    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", *LOW)
    assert r.exit_code == 1, r.output
    lines = r.stderr.rstrip("\n").splitlines()
    assert lines[0] == ("Error: no printable design found within these ranges on form2 inside the lumped model's trust "
                        "region meets the constraints"), lines
    assert all(ln.startswith("  ") and len(ln) <= 100 for ln in lines[1:]), lines
    msg = " ".join(" ".join(lines[1:]).split())
    assert msg.startswith("with: attenuation of at least 20 dB at a tenth of the target, "), msg
    assert " in: layers.count=2..3, gap_mm=0.5..3, length_mm=5..20 " in msg, msg
    n = int(re.search(r" (\d+) printable designs evaluated outside it do \(failing trust:", msg).group(1))
    assert n > 0 and msg.endswith("to try: --trust any (admits them), or relax --stopband or --max-peak-db, or free "
                                  "another field"), msg
    assert not (tmp_path / "low.yaml").exists()


@pytest.mark.parametrize("args, message", [
    (["--free", "bogus=1..2"], "--free bogus=1..2: bogus cannot be searched (one of layers.count, gap_mm"),
    (["--free", "gap_mm=3..1"], "--free gap_mm=3..1: 3..1 is not a range (finite LO <= HI)"),
    (["--free", "layers.count=1.5..3"], "--free layers.count=1.5..3: layers.count is a count"),
    (["--free", "gap_mm=1..2", "--set", "layers.0.gap_mm=2"], "--free gap_mm=1..2: gap_mm is also pinned by --set"),
])
def test_bad_ranges_and_paths_are_exit_2_in_one_line(tmp_path, args, message):
    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", "600", "-o", "x.yaml", *args)
    assert r.exit_code == 2, r.output
    assert r.stderr.count("\n") == 1 and r.stderr.startswith("Error: " + message), r.stderr


def test_match_biological_beats_ten_thousand_random_printable_designs(tmp_path):
    res = api.design(geometry="cad", margin_pct=0.0, output=str(tmp_path / "bio.yaml"), match="biological", band="5..1000", samples=SAMPLES)
    assert res.made.stopped_at is None
    sp, t = res.search.space, res.search.target
    ev = inverse.Evaluator(sp, t, "diameter")
    rows = sp.sample(np.random.default_rng(12345), 10_000)
    rms = ev(rows)[:, 1]
    rules = inverse.Rules(sp, resolve_profile(res.design))
    # the best printable random design: walk them best first (the rules are checked lazily)
    for i in np.argsort(rms):
        if rules.ok(rows[i]):
            best_random = rms[i]
            break
    assert res.winner.rms_db <= best_random + 1e-12, (res.winner.rms_db, best_random)
    # the winner's RMS error is the response's, recomputed independently
    db = api.respond(res.design, t.freq_hz).db
    assert res.winner.rms_db == pytest.approx(float(np.sqrt(np.mean((db - t.match_db) ** 2))), rel=1e-12)


def test_tie_volume_matches_the_geometry_layer():
    from pcprint.geometry.analytic import tie_volume_mm3

    rho = np.array([0.4, 0.15, 0.6])
    ra, rb = np.array([4.0, 2.0, 7.0]), np.array([6.0, 2.5, 9.5])
    got = evaluate._tie_volume_mm3(rho, ra, rb)
    want = [tie_volume_mm3(2 * p, a, b) for p, a, b in zip(rho, ra, rb)]
    assert got == pytest.approx(want, rel=1e-12)


def test_free_resin_chooses_a_library_resin_the_printer_accepts(tmp_path):
    from pcprint import resins

    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", "1500", "-o", "r.yaml", "--json", "--samples", "100",
               "--from", "1layer", "--free", "resin", "--free", "length_mm=5..40", "--free", "ties.diameter_mm=0.2..1.5",
               "--trust", "any")  # 1.5 kHz from one layer is beyond the trust region
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    name = out["values"]["resin"]
    assert name in resins.accepted_by("form2")
    d = api.load(str(tmp_path / "r.yaml"))
    entry = resins.get(name)
    assert entry.accepts("form2", d.print.layer_height_mm) and d.print.layer_height_mm == out["layer_height_mm"]
    assert (d.lamella.modulus_pa, d.fluid.viscosity_pa_s, d.print.resin) == (entry.modulus_pa, entry.viscosity_pa_s,
                                                                            entry.code)
    assert d.spec["resin"] == name
    assert abs(api.respond(d).corner_hz / 1500 - 1) <= 0.01
    assert cli_in(tmp_path, "check", "r.yaml").exit_code == 0


def test_free_resin_refuses_a_resin_the_printer_does_not_take(tmp_path):
    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", "400", "-o", "r.yaml", "--free", "resin=nosuch")
    assert r.exit_code == 2
    assert r.stderr.startswith("Error: --free resin=nosuch: resin 'nosuch' is not in the resin library (resin, or "
                               "resin=NAME,... of clear, durable"), r.stderr


def test_a_bad_target_csv_row_is_exit_2_naming_the_row(tmp_path):
    (tmp_path / "bad.csv").write_text("freq_hz,transmittance_db\n10,-20\n20,x\n")
    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--match", "bad.csv", "--band", "5..1000", "-o", "c.yaml")
    assert r.exit_code == 2
    assert r.stderr == "Error: bad.csv:3: transmittance_db is 'x' (a finite number)\n"


def test_a_winner_the_mesh_rules_refuse_gives_way_to_the_next(tmp_path, monkeypatch):
    real = api.make
    made = []

    def make_refusing_the_first(design, **kw):
        res = real(design, **kw)
        made.append(design)
        if len(made) == 1:
            res.stopped_at = "mesh"  # as if a mesh rule had refused the first candidate
        return res

    monkeypatch.setattr(api, "make", make_refusing_the_first)
    res = api.design(geometry="cad", margin_pct=0.0, output=str(tmp_path / "m.yaml"), corner_hz=1500, from_spec="1layer", samples=100,
                     free=["length_mm=5..40", "ties.diameter_mm=0.2..1.5"], trust="any")
    assert len(made) == 2 and made[0] != made[1]
    assert res.design == made[1] and len(res.rejected_by_mesh) == 1
    assert res.winner.row == res.search.candidates[1].row


def test_set_pins_a_field_into_the_written_spec(tmp_path):
    r = cli_in(tmp_path, "design", "--geometry", "cad", "--margin-pct", "0", "--corner-hz", "1800", "-o", "w.yaml", "--samples", "50",
               "--free", "length_mm=5..40", "--set", "layers.0.wall_mm=0.8", "--set", "fluid.viscosity_pa_s=5",
               "--trust", "any")
    assert r.exit_code == 0, r.output
    d = api.load(str(tmp_path / "w.yaml"))
    assert [la.wall_mm for la in d.layers] == [0.8, 1.0, 1.0] and d.fluid.viscosity_pa_s == 5.0
    assert d == api.load("3layer", [f"length_mm={d.length_mm}", "layers.0.wall_mm=0.8", "fluid.viscosity_pa_s=5",
                                    "name=w", f"description={d.description}"])


def test_the_same_command_gives_the_same_spec(tmp_path):
    kw = dict(output=str(tmp_path / "s.yaml"), corner_hz=1500, from_spec="1layer", samples=60, seed=7,
              free=["length_mm=5..40", "ties.diameter_mm=0.2..1.5", "core.radius_mm=1.6..8"], trust="any")
    a, b = api.design(**kw), api.design(**kw)
    assert a.spec_text == b.spec_text and a.search.evaluated == b.search.evaluated
