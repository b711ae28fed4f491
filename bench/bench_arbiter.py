"""The arbiter sample: a seeded sample of the printable family (1-5 layers, uniform and
graded gaps, walls, core radii, lengths), every design solved with the lumped model under
each convention and with the whole part (oval load, ``--refine 0``); a subset also under
the point load (at ``--refine 1``, the default) and the oval load at ``--refine 1``. The whole-part solves run as studies on Dask
(``api.respond_whole``), a few designs at a time, and every finished study is written to
the ``--json`` file at once, so a partial run is usable and a rerun continues where it
stopped. Prints the tables of docs/model-notes.md ("The arbiter sample") and writes the plot.

    nice python bench/bench_arbiter.py --workers 2 --json sample.json --plot docs/arbiter-sample.png
    python bench/bench_arbiter.py --from-json sample.json --plot docs/arbiter-sample.png

The times printed are each phase's wall time beside the lumped model's for the same
designs (a ratio, not a bound: the machine's load moves both).
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import statistics
import sys
import time

import numpy as np

from pcprint import api
from pcprint.physics import trust

#: the sampler's seed: the sample is the same list of designs on every machine
SEED = 20261225
#: designs drawn at random after the presets
N_RANDOM = 114
#: the designs solved under the point load and at refine 1 too: the first SUBSET of the sample
SUBSET = 12
#: the presets the sample starts with (the paper's printed family)
PRESETS = ("1layer", "2layer", "3layer", "4layer", "5layer", "graded")
#: the sampled ranges (mm): the printable family about the paper's parts
GAP_MM = (1.2, 3.0)
WALL_MM = (0.8, 1.5)
CORE_MM = (3.0, 5.0)
LENGTH_MM = (15.0, 30.0)
GRADED_SHARE = 0.35
#: the targeted draw appended after the random one: shallow stacks, core radius / outer
#: radius at least the whole_part_corner threshold (0.36), which the random draw rarely gives
#: (it drew 20 such 2-5 layer designs, 1 of them with 3 or more layers). Its own generator,
#: seeded SHALLOW_SEED, draws from the same ranges and steps and keeps a draw only if it
#: passes that threshold; it takes, in turn, a uniform 3-layer, a graded 3-layer and a
#: uniform 4-layer stack. No 5-layer stack reaches 0.36 inside these ranges (core <= 5 mm,
#: every gap + wall >= 2 mm: at most 5/15 = 0.33), nor a graded 4-layer one (its gaps
#: average at least 1.45 mm: at most 5/13.9 = 0.36 only at walls under 0.8 mm).
N_SHALLOW = 16
SHALLOW_SEED = SEED + 1
SHALLOW_KINDS = ((3, False), (3, True), (4, False))
SHALLOW_RATIO = 0.36
#: the point load's frequencies: 13 points 50 Hz - 12 kHz (a corner needs only its bracket;
#: Brent's method finds it between two of them); the oval load keeps the solver's 16
POINT_FREQS_HZ = tuple(float(f) for f in np.geomspace(50.0, 12000.0, 13))
#: the lumped conventions every design is answered under: name -> overrides. Each names
#: model.radius, so a rerun answers what the committed sample did; "default" is the
#: default when the sample was run (model.radius: lamella_mid, the paper's convention)
_LM = "model.radius=lamella_mid"
CONVENTIONS = {
    "default": (_LM,),
    "gap_mid": ("model.radius=gap_mid",),
    "sealed": (_LM, "model.squeeze_film=sealed-ends"),
    "gap_mid_sealed": ("model.radius=gap_mid", "model.squeeze_film=sealed-ends"),
    "cavity_span": (_LM, "model.mechanical_length=cavity_span"),
    "gap_mid_cavity_span": ("model.radius=gap_mid", "model.mechanical_length=cavity_span"),
    "sealed_cavity_span": (_LM, "model.squeeze_film=sealed-ends", "model.mechanical_length=cavity_span"),
    "gap_mid_sealed_cavity_span": ("model.radius=gap_mid", "model.squeeze_film=sealed-ends",
                                   "model.mechanical_length=cavity_span"),
    "fluid_inertance": (_LM, "model.fluid_inertance=true"),
}


def _step(x: float, step: float) -> float:
    return round(round(x / step) * step, 6)


def sample(n_random: int = N_RANDOM, seed: int = SEED, n_shallow: int = N_SHALLOW) -> list[dict]:
    """The presets, then ``n_random`` designs drawn with numpy's default generator from
    ``seed``: layer counts 1-5 in turn, a share GRADED_SHARE of the 2-5 layer ones graded
    (gaps from a to b, a < b), every size on a printable step. Each draws the same numbers
    whichever branch it takes, so the list is stable. Then the targeted draw of
    :func:`shallow` (``n_shallow`` designs), appended, so the first 120 are unchanged."""
    rows = [{"id": name, "preset": name, "overrides": [], "layers": int(name[0]) if name[0].isdigit() else 4,
             "graded": name == "graded"} for name in PRESETS]
    rng = np.random.default_rng(seed)
    for i in range(n_random):
        n = 1 + i % 5
        u = rng.random(6)
        rows.append(_draw(n, u, n >= 2 and u[0] < GRADED_SHARE))
    return rows + shallow(n_shallow)


def shallow(n_designs: int = N_SHALLOW, seed: int = SHALLOW_SEED) -> list[dict]:
    """The targeted draw: ``n_designs`` shallow stacks (SHALLOW_KINDS in turn), each the
    first draw of numpy's default generator from ``seed`` (six numbers, as the random draw's)
    whose core radius / outer radius is at least SHALLOW_RATIO."""
    rng = np.random.default_rng(seed)
    rows = []
    for i in range(n_designs):
        n, graded = SHALLOW_KINDS[i % len(SHALLOW_KINDS)]
        while True:
            row = _draw(n, rng.random(6), graded)
            if _core_ratio(row) >= SHALLOW_RATIO:
                break
        rows.append({**row, "id": row["id"] + " (shallow)"})
    return rows


def _core_ratio(row: dict) -> float:
    """Core radius / outer radius of a drawn row, from its sizes (no spec loaded)."""
    o = {k: float(v) for k, v in (x.split("=") for x in row["overrides"]) if k != "layers.count"}
    n = row["layers"]
    if "layers.gap_mm" in o:
        gaps = [o["layers.gap_mm"]] * n
    else:
        gaps = [o["layers.gap_mm.from"] + (o["layers.gap_mm.to"] - o["layers.gap_mm.from"]) * k / (n - 1)
                for k in range(n)]
    return o["core.radius_mm"] / (o["core.radius_mm"] + sum(gaps) + n * o["layers.wall_mm"])


def _draw(n: int, u: np.ndarray, graded: bool) -> dict:
    """One design of ``n`` layers from six uniform numbers ``u`` (u[0] is the graded coin,
    which the caller reads)."""
    wall = _step(WALL_MM[0] + u[1] * (WALL_MM[1] - WALL_MM[0]), 0.05)
    core = _step(CORE_MM[0] + u[2] * (CORE_MM[1] - CORE_MM[0]), 0.25)
    length = _step(LENGTH_MM[0] + u[3] * (LENGTH_MM[1] - LENGTH_MM[0]), 0.5)
    bore = 3.0 if core >= 3.5 else 2.0
    common = [f"layers.count={n}", f"layers.wall_mm={wall:g}", f"core.radius_mm={core:g}",
              f"core.bore_diameter_mm={bore:g}", f"length_mm={length:g}"]
    if graded:
        g0 = _step(GAP_MM[0] + u[4] * (2.2 - GAP_MM[0]), 0.05)
        g1 = _step(min(GAP_MM[1], g0 + 0.5 + u[5] * (GAP_MM[1] - g0 - 0.5)), 0.05)
        return {"id": f"{n}L graded {g0:g}-{g1:g} w{wall:g} c{core:g} L{length:g}", "preset": "graded",
                "overrides": common + [f"layers.gap_mm.from={g0:g}", f"layers.gap_mm.to={g1:g}"],
                "layers": n, "graded": True}
    gap = _step(GAP_MM[0] + u[4] * (GAP_MM[1] - GAP_MM[0]), 0.05)
    return {"id": f"{n}L g{gap:g} w{wall:g} c{core:g} L{length:g}", "preset": "3layer",
            "overrides": common + [f"layers.gap_mm={gap:g}"], "layers": n, "graded": False}


def family(row: dict) -> str:
    """``1L`` ... ``5L``, ``graded`` for a graded stack of any count."""
    return "graded" if row["graded"] else f"{row['layers']}L"


def lumped_corners(row: dict) -> dict[str, float | None]:
    out = {}
    for name, extra in CONVENTIONS.items():
        out[name] = api.respond(api.load(row["preset"], (*row["overrides"], *extra), mesh=False)).corner_hz
    return out


def _whole_row(result) -> dict:
    return {"whole_hz": result.corner_hz, "no_corner": result.no_corner, "remark": result.remark,
            "lumped_same_hz": result.lumped_corner_hz, "convergence": [c for _, c in result.convergence],
            "freq_hz": [float(f) for f in result.freqs_hz], "magnitude": [float(m) for m in result.transmittance],
            "modes": [int(result.modes[0]), int(result.modes[-1])], "mode_tail": result.mode_tail,
            "dofs": dict(result.mesh)["dofs"], "refine": result.refine,
            **({"mode_remainder_bound": result.to_dict()["mode_remainder_bound"], "modes_capped": result.modes_capped,
                "mode_cap": result.mode_cap} if result.load == "point" else {})}


#: the phases of a run: name -> (load, refine, extra overrides, which designs, designs per study)
PHASES = {
    "oval": ("oval", 0, (), None, 10),
    "point": ("point", 1, (), SUBSET, 2),
    "oval_refine1": ("oval", 1, (), SUBSET, 4),
    "oval_cavity_span": ("oval", 0, ("model.mechanical_length=cavity_span",), None, 10),
}


def run(path: str | None, workers: int, limit: int | None, phases: list[str]) -> dict:
    """Solve the sample's phases, continuing the file at ``path`` (if it has some)."""
    rows = sample()[:limit]
    data = {"seed": SEED, "designs": [], "phases": {}, "times_s": {}}
    if path and os.path.exists(path):
        with open(path) as fh:
            data = json.load(fh)

    def save() -> None:
        if path:
            tmp = path + ".tmp"
            with open(tmp, "w") as fh:
                json.dump(data, fh, indent=1)
            os.replace(tmp, path)

    if len(data["designs"]) < len(rows):
        t0 = time.perf_counter()
        for row in rows[len(data["designs"]):]:
            data["designs"].append({**row, "lumped_hz": lumped_corners(row)})
        data["times_s"]["lumped"] = data["times_s"].get("lumped", 0.0) + time.perf_counter() - t0
        save()
    for phase in phases:
        load, refine, extra, count, chunk = PHASES[phase]
        todo = rows[:count] if count is not None else rows
        done = data["phases"].setdefault(phase, {})
        t0 = time.perf_counter()
        pending = [r for r in todo if r["id"] not in done]
        freqs = POINT_FREQS_HZ if load == "point" else None
        for start in range(0, len(pending), chunk):
            part = pending[start:start + chunk]
            designs = [api.load(r["preset"], (*r["overrides"], *extra)) for r in part]
            out = api.respond_whole(designs, load=load, refine=refine, freq_hz=freqs, workers=workers)
            for r, res in zip(part, out["results"]):
                done[r["id"]] = _whole_row(res)
            data["times_s"][phase] = data["times_s"].get(phase, 0.0) + time.perf_counter() - t0
            t0 = time.perf_counter()
            save()
            print(f"{phase}: {len(done)}/{len(todo)} solved ({data['times_s'][phase]:.0f} s)", file=sys.stderr,
                  flush=True)
    return data



# ---- the analysis (no solve: a run's JSON in, tables and a plot out) -----------------------

#: a whole-part rise above this many times the lumped corner is the structural resonance
#: (6-8 kHz for these parts), not a high-pass corner, even where the 16-point grid is too
#: coarse for the solver's flank test to see the peak above it
RESONANCE_FACTOR = 3.0


def kind(row: dict) -> str:
    """``high-pass``: the whole part has a -3 dB point the lumped one can be compared with;
    ``flank`` (the solver's remark: the rise is a resonance's flank), ``resonance`` (above
    RESONANCE_FACTOR x the lumped corner) or ``none``: it has no counterpart."""
    w, lc = row["whole_hz"], row["lumped_hz"]
    if w is None:
        return "none"
    if row["remark"]:
        return "flank"
    return "resonance" if lc is not None and w > RESONANCE_FACTOR * lc else "high-pass"


def pct(a: float | None, b: float | None) -> float | None:
    return None if a is None or b is None else 100.0 * (a / b - 1.0)


def plateau(solve: dict, below_hz: float = 5000.0) -> float:
    """The largest |T| of a whole-part curve below ``below_hz`` (under the structural
    resonance of these parts): how far the oval transmission rises before it."""
    return max(m for f, m in zip(solve["freq_hz"], solve["magnitude"]) if f <= below_hz)


def table(data: dict, phase: str = "oval") -> list[dict]:
    """One row per design solved in ``phase``: the lumped corners, the whole part's, kind."""
    out = []
    solved = data["phases"].get(phase, {})
    for d in data["designs"]:
        s = solved.get(d["id"])
        if s is None:
            continue
        row = {"design": d["id"], "family": family(d), "layers": d["layers"], "graded": d["graded"],
               "overrides": d["overrides"], "preset": d["preset"], "lumped": d["lumped_hz"],
               "lumped_hz": d["lumped_hz"]["default"], "whole_hz": s["whole_hz"], "remark": s["remark"],
               "plateau": plateau(s), "solve": s}
        row["kind"] = kind(row)
        out.append(row)
    return out


def fmt(x: float | None, unit: str = "") -> str:
    return "none" if x is None else f"{x:+.0f}{unit}" if unit == "%" else f"{x:.0f}"


def stats(values: list[float]) -> str:
    return f"{statistics.median(values):+.0f} % ({min(values):+.0f} to {max(values):+.0f} %)" if values else "-"


FAMILIES = ("1L", "2L", "3L", "4L", "5L", "graded")


def markdown(rows: list[dict]) -> str:
    """The per-design table, then the per-family summary. The lumped corners under the
    default ``model.radius: gap_mid`` first, then under the paper's ``lamella_mid`` (the
    default when the sample was run; the JSON's ``default`` key), and with sealed ends
    under gap_mid; the largest B sealed/open of any gap at the gap's mid radius (the
    sealed_ends check's number under the default)."""
    factors = [trust.ratios(d)["sealed_ends"] for d in designs_of(rows)]
    lines = ["| design | gap_mid (Hz) | lamella_mid (Hz) | gap_mid, sealed (Hz) | B sealed/open | whole, oval (Hz) "
             "| kind | max \\|T\\| < 5 kHz | gap_mid vs whole | lamella_mid vs whole |",
             "|---|---:|---:|---:|---:|---:|---|---:|---:|---:|"]
    for r, f in zip(rows, factors):
        w = r["whole_hz"] if r["kind"] == "high-pass" else None
        lines.append(f"| {r['design']} | {fmt(r['lumped']['gap_mid'])} | {fmt(r['lumped']['default'])} | "
                     f"{fmt(r['lumped']['gap_mid_sealed'])} | {f:.2f} | {fmt(r['whole_hz'])} | {r['kind']} | "
                     f"{r['plateau']:.2f} | {fmt(pct(r['lumped']['gap_mid'], w), '%')} | "
                     f"{fmt(pct(r['lumped']['default'], w), '%')} |")
    return "\n".join(lines) + "\n\n" + summary(rows)


def summary(rows: list[dict]) -> str:
    lines = ["| family | designs | with a whole-part corner | gap_mid vs whole: median (range) "
             "| lamella_mid vs whole | gap_mid, sealed vs whole | max \\|T\\| < 5 kHz of those without |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    for fam in FAMILIES:
        rs = [r for r in rows if r["family"] == fam]
        if not rs:
            continue
        hp = [r for r in rs if r["kind"] == "high-pass"]
        cells = [stats([pct(r["lumped"][k], r["whole_hz"]) for r in hp if r["lumped"][k] is not None])
                 for k in ("gap_mid", "default", "gap_mid_sealed")]
        rest = [r["plateau"] for r in rs if r["kind"] != "high-pass"]
        plat = f"{min(rest):.2f}-{max(rest):.2f}" if rest else "-"
        lines.append(f"| {fam} | {len(rs)} | {len(hp)} | {cells[0]} | {cells[1]} | {cells[2]} | {plat} |")
    return "\n".join(lines)


#: how the tables name the JSON's lumped conventions: its ``default`` is the default when the
#: sample was run, model.radius: lamella_mid (the paper's); the default now is gap_mid
LABELS = {
    "gap_mid": "gap_mid (the default)", "default": "lamella_mid",
    "gap_mid_sealed": "gap_mid, sealed", "sealed": "lamella_mid, sealed",
    "gap_mid_cavity_span": "gap_mid, cavity_span", "cavity_span": "lamella_mid, cavity_span",
    "gap_mid_sealed_cavity_span": "gap_mid, sealed, cavity_span",
    "sealed_cavity_span": "lamella_mid, sealed, cavity_span",
    "fluid_inertance": "lamella_mid, fluid_inertance",
}


def conventions(rows: list[dict]) -> str:
    """Every lumped convention against the whole part over the designs with a corner: the
    median and the largest absolute difference, per family."""
    fams = [f for f in FAMILIES if any(r["family"] == f and r["kind"] == "high-pass" for r in rows)]
    head = "| lumped convention | " + " | ".join(f"{f}: median, worst \\|diff\\|" for f in fams) + " | all |"
    lines = [head, "|---|" + "---:|" * (len(fams) + 1)]
    for name in LABELS:
        cells = []
        for group in [[r for r in rows if r["family"] == f] for f in fams] + [rows]:
            d = [pct(r["lumped"][name], r["whole_hz"]) for r in group
                 if r["kind"] == "high-pass" and r["lumped"][name] is not None]
            cells.append(f"{statistics.median(d):+.0f} %, {max(abs(x) for x in d):.0f} %" if d else "-")
        lines.append(f"| {LABELS[name]} | " + " | ".join(cells) + " |")
    return "\n".join(lines)



def designs_of(rows: list[dict]) -> list:
    return [api.load(r["preset"], r["overrides"], mesh=False) for r in rows]


def constants(rows: list[dict]) -> dict[str, dict[str, tuple]]:
    """trust.WHOLE_PART_SAMPLE from the rows: per group (trust.whole_part_group) and
    model.radius, (designs, with a corner, median, lowest, highest lumped vs whole %)."""
    out: dict[str, dict[str, tuple]] = {}
    groups = [trust.whole_part_group(d) for d in designs_of(rows)]
    for group in trust.WHOLE_PART_GROUPS:
        rs = [r for r, g in zip(rows, groups) if g == group]
        hp = [r for r in rs if r["kind"] == "high-pass"]
        out[group] = {}
        for radius, key in (("lamella_mid", "default"), ("gap_mid", "gap_mid")):
            d = [pct(r["lumped"][key], r["whole_hz"]) for r in hp if r["lumped"][key] is not None]
            out[group][radius] = ((len(rs), len(hp), float(round(statistics.median(d))), float(round(min(d))),
                                   float(round(max(d)))) if d else (len(rs), 0, None, None, None))
    return out


def groups_markdown(rows: list[dict]) -> str:
    lines = ["| group (trust.whole_part_group) | designs | with a whole-part corner | gap_mid (the default) vs whole: "
             "median (range) | lamella_mid vs whole: median (range) |", "|---|---:|---:|---:|---:|"]
    for group, by in constants(rows).items():
        cells = [f"{m:+.0f} % ({lo:+.0f} to {hi:+.0f} %)" if m is not None else "-"
                 for _, _, m, lo, hi in (by["gap_mid"], by["lamella_mid"])]
        n, k = by["gap_mid"][:2]
        lines.append(f"| {group}: {trust.WHOLE_PART_GROUPS[group]} | {n} | {k} | {cells[0]} | {cells[1]} |")
    return "\n".join(lines)


def thresholds_markdown(rows: list[dict]) -> str:
    """Where the whole part stops having a corner: the multi-layer designs above and below
    each core radius / outer radius, and the 1-layer ones by their film's H/R."""
    ds = designs_of(rows)
    ratio = [trust.ratios(d) for d in ds]
    lines = ["| core radius / outer radius at least | 2-5 layers above: designs, with a corner | below: designs, with a corner |",
             "|---:|---:|---:|"]
    multi = [(r, q) for r, q in zip(rows, ratio) if r["layers"] >= 2]
    for thr in (0.30, 0.32, 0.34, 0.35, 0.36, 0.38, 0.40):
        up = [r for r, q in multi if q["whole_part_corner"] >= thr]
        lo = [r for r, q in multi if q["whole_part_corner"] < thr]
        lines.append(f"| {thr:.2f} | {len(up)}, {sum(r['kind'] == 'high-pass' for r in up)} | "
                     f"{len(lo)}, {sum(r['kind'] == 'high-pass' for r in lo)} |")
    lines += ["", "| 1 layer, film H/R | designs | with a high-pass corner |", "|---|---:|---:|"]
    one = [(r, q) for r, q in zip(rows, ratio) if r["layers"] == 1]
    for name, keep in (("at most 0.45", lambda h: h <= 0.45), ("above 0.45", lambda h: h > 0.45)):
        rs = [r for r, q in one if keep(q["thin_film"])]
        lines.append(f"| {name} | {len(rs)} | {sum(r['kind'] == 'high-pass' for r in rs)} |")
    inside = [(r, q) for r, q, d in zip(rows, ratio, ds) if not trust.violations(d)]
    hp = [(r, q) for r, q in inside if r["kind"] == "high-pass"]
    lines += ["", f"Inside the trust region: {len(inside)} designs, {len(hp)} with a whole-part corner; over those "
              f"the largest B sealed/open of any gap {max(q['sealed_ends'] for _, q in hp):.2f}, "
              f"T/R up to {max(q['membrane'] for _, q in hp):.2f}, span/R down to "
              f"{min(q['long_cylinder_radius'] for _, q in hp):.2f}."]
    return "\n".join(lines)


#: the groups whose verdict promises a range of the lumped corner against the whole part's
#: (trust.WHOLE_PART_SAMPLE: more than half of their designs have a whole-part corner)
PROMISED = ("1", "2")


def sealed_factors_of(rows: list[dict], radius: str) -> list[float]:
    """The sealed_ends check's number of every row under ``model.radius`` ``radius``: the
    largest B sealed/open of any gap, read where that convention puts the film."""
    return [trust.ratios(api.load(r["preset"], (*r["overrides"], f"model.radius={radius}"), mesh=False))["sealed_ends"]
            for r in rows]


def sealed_limit(rows: list[dict], radius: str) -> dict:
    """Where the sample puts the sealed_ends limit under ``model.radius`` ``radius``. Over the
    designs of the PROMISED groups, ``supported`` is the largest factor of those with a
    whole-part high-pass corner (the verdict's range holds for it by the sample), ``next`` the
    smallest factor above it (that design has no whole-part corner: the promise fails), and
    ``limit`` halfway between, to the fewest decimals that keep it strictly between; None
    when no sampled design lies beyond the largest backed factor (a partial run)."""
    groups = [trust.whole_part_group(d) for d in designs_of(rows)]
    factors = sealed_factors_of(rows, radius)
    mine = [(f, r) for f, r, g in zip(factors, rows, groups) if g in PROMISED]
    backed = [(f, r) for f, r in mine if r["kind"] == "high-pass"]
    beyond = [(f, r) for f, r in mine if backed and f > max(b[0] for b in backed)]
    if not beyond:  # a partial run (--limit): nothing to put a limit between
        return None
    sup_f, sup = max(backed, key=lambda x: x[0])
    nxt_f, nxt = min(beyond, key=lambda x: x[0])
    mid = 0.5 * (sup_f + nxt_f)
    limit = next(round(mid, k) for k in range(1, 6) if sup_f < round(mid, k) < nxt_f)
    return {"radius": radius, "supported": sup_f, "supported_design": sup["design"], "next": nxt_f,
            "next_design": nxt["design"], "next_kind": nxt["kind"], "limit": limit, "factors": factors,
            "groups": groups}


def sealed_markdown(rows: list[dict]) -> str:
    """The sealed_ends limit under each model.radius (sealed_limit), what it admits of the
    sample, and the promised groups' designs nearest the limit."""
    lines = ["| model.radius | designs of groups 1, 2 (with a whole-part corner) | largest factor with a corner "
             "| next factor (kind) | limit | sample designs past it | of them inside every other check "
             "| admitted with a corner: lumped (this radius) vs whole | correlation with the factor "
             "| admitted: sealed-ends shift, worst |",
             "|---|---:|---|---|---:|---:|---:|---:|---:|---:|"]
    others = [[v for v in trust.violations(d) if v != "sealed_ends"] for d in designs_of(rows)]
    near = {}
    keys = {"gap_mid": ("gap_mid", "gap_mid_sealed"), "lamella_mid": ("default", "sealed")}
    for radius, (key, sealed_key) in keys.items():
        s = sealed_limit(rows, radius)
        if s is None:
            return f"(no sealed_ends limit from {len(rows)} designs: none beyond the largest backed factor)"
        f, g, lim = s["factors"], s["groups"], s["limit"]
        mine = [i for i, gi in enumerate(g) if gi in PROMISED]
        hp = [i for i in mine if rows[i]["kind"] == "high-pass"]
        past = [i for i in range(len(rows)) if f[i] > lim]
        adm = [i for i in hp if f[i] <= lim]
        own = [pct(rows[i]["lumped"][key], rows[i]["whole_hz"]) for i in adm]
        shift = min(pct(rows[i]["lumped"][sealed_key], rows[i]["lumped"][key]) for i in range(len(rows)) if f[i] <= lim)
        lines.append(f"| {radius} | {len(mine)} ({len(hp)}) | {s['supported']:.4f} ({s['supported_design']}) | "
                     f"{s['next']:.4f} ({s['next_design']}: {s['next_kind']}) | {lim:g} | {len(past)} of {len(rows)} | "
                     f"{sum(not others[i] for i in past)} | {min(own):+.1f} to {max(own):+.1f} % | "
                     f"{np.corrcoef([f[i] for i in adm], own)[0, 1]:+.2f} | {shift:+.1f} % |")
        near[radius] = f
    lines += ["", "| design (groups 1, 2, largest factors) | B sealed/open, gap_mid | lamella_mid | kind "
              "| gap_mid vs whole | other checks failed |", "|---|---:|---:|---|---:|---|"]
    order = sorted((i for i, gi in enumerate(s["groups"]) if gi in PROMISED), key=lambda i: near["gap_mid"][i])
    for i in order[-8:]:
        r = rows[i]
        w = r["whole_hz"] if r["kind"] == "high-pass" else None
        lines.append(f"| {r['design']} | {near['gap_mid'][i]:.4f} | {near['lamella_mid'][i]:.4f} | {r['kind']} | "
                     f"{fmt(pct(r['lumped']['gap_mid'], w), '%')} | {', '.join(others[i]) or '-'} |")
    inside = [i for i in range(len(rows)) if not others[i]]
    lines += ["", f"Designs inside every other check: {len(inside)}, their largest factor "
              f"{max(near['gap_mid'][i] for i in inside):.4f} under gap_mid "
              f"({max(near['lamella_mid'][i] for i in inside):.4f} under lamella_mid)."]
    return "\n".join(lines)


#: the presets of the sealed-ends study (docs/model-notes.md, Sealed ends)
SEALED_PRESETS = ("1layer", "2layer", "3layer", "4layer", "5layer", "graded", "minimal", "biological")


def presets_sealed_markdown() -> str:
    """The sealed ends' effect on every preset (lumped only): the -3 dB point with open and
    sealed ends and each gap's B sealed/open, inner and outer, under the default
    ``model.radius: gap_mid`` and under the paper's ``lamella_mid``."""
    lines = ["| preset | open-ends | sealed-ends | change | B sealed/open, layer 1 | last layer "
             "| `lamella_mid`: open | sealed | change | layer 1 | last |", "|---|" + "---:|" * 10]
    for name in SEALED_PRESETS:
        cells = []
        for radius in ("gap_mid", "lamella_mid"):
            rad = f"model.radius={radius}"
            c_open = api.respond(api.load(name, (rad,), mesh=False)).corner_hz
            c_seal = api.respond(api.load(name, (rad, "model.squeeze_film=sealed-ends"), mesh=False)).corner_hz
            f = trust.sealed_factors(api.load(name, (rad,), mesh=False))
            cells += [f"{c_open:.1f} Hz", f"{c_seal:.1f} Hz", f"{pct(c_seal, c_open):+.1f} %",
                      f"{f[0]:.3f}", f"{f[-1]:.3f}"]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _ok(checks: dict, name: str) -> bool:
    return checks[name]["passed"] is not False


def presets_trust_markdown() -> str:
    """Every preset's trust numbers and the corner shift under each check's alternative
    convention (``pcprint response NAME``, the finite-element core evaluated), under the
    default ``model.radius: gap_mid``; the sealed-ends factor under ``lamella_mid`` beside."""
    import pcprint.continuum  # noqa: F401  (the fe extra, which the whole-part solves need: hands the FE core down)
    lines = ["| design | H/R | T/R | span/R1, span/H | B sealed/open | (`lamella_mid`) | core/outer | radius | bending "
             "| length | sealed | FE core (K ratio) | verdict |", "|---|" + "---|" * 12]

    def shift(c):
        return "" if c["corner_shift"] is None else f"{100 * c['corner_shift']:+.1f} %"

    for name in SEALED_PRESETS:
        d = api.load(name, mesh=False)
        t = trust.assess(d, fe=True)
        r, c = trust.ratios(d), t["checks"]
        lam = trust.ratios(api.load(name, ("model.radius=lamella_mid",), mesh=False))["sealed_ends"]
        core = f"{r['whole_part_corner']:.3f}" if c["whole_part_corner"]["numbers"][:1] and len(
            c["whole_part_corner"]["numbers"]) == 2 else "(not sampled)"
        failed = trust.assess(d, effects=False)["failed"]  # pcprint response's: the FE check only when asked
        verdict = "inside" if not failed else f"OUTSIDE ({', '.join(failed)})"
        fe = c["fe_elasticity"]["numbers"][0]["value"] if c["fe_elasticity"]["numbers"] else None
        mark = "" if _ok(c, "fe_elasticity") else " FAIL"
        fe_cell = "" if fe is None else f"{shift(c['fe_elasticity'])} ({fe:.3f}{mark})"
        lines.append(f"| {name} | {r['thin_film']:.3f} | {r['membrane']:.3f} | {r['long_cylinder_radius']:.3g}, "
                     f"{r['long_cylinder_gap']:.3g} | {r['sealed_ends']:.3f} | {lam:.3f} | {core} | "
                     f"{shift(c['thin_film'])} | {shift(c['membrane'])} | {shift(c['long_cylinder'])} | "
                     f"{shift(c['sealed_ends'])} | {fe_cell} | {verdict} |")
    return "\n".join(lines)


def phase_markdown(data: dict, phase: str, ref: str = "oval") -> str:
    """A phase's designs beside the oval refine-0 solve of the same design."""
    base = {r["design"]: r for r in table(data, ref)}
    rows = table(data, phase)
    lines = [f"| design | gap_mid (Hz) | lamella_mid (Hz) | whole, {ref} (Hz) | whole, {phase} (Hz) | kind "
             f"| max \\|T\\| < 5 kHz, {ref} | {phase} | change |", "|---|---:|---:|---:|---:|---|---:|---:|---:|"]
    for r in rows:
        b = base.get(r["design"])
        if b is None:
            continue
        moved = pct(r["whole_hz"], b["whole_hz"])
        change = "none" if moved is None else f"{moved:+.1f} %"
        modes = ""
        if phase == "point":
            s = r["solve"]
            bound = s.get("mode_remainder_bound")
            told = "no bound" if bound is None else f"remainder < {100 * bound:.2f} %"
            modes = (f" (modes 0-{s['modes'][1]}, {told}{', capped' if s.get('modes_capped') else ''})"
                     if "mode_remainder_bound" in s else f" (modes 0-{s['modes'][1]}, last {100 * s['mode_tail']:.2f} %)")
        lines.append(f"| {r['design']} | {fmt(r['lumped']['gap_mid'])} | {fmt(r['lumped_hz'])} | {fmt(b['whole_hz'])} | "
                     f"{fmt(r['whole_hz'])}{modes} | "
                     f"{r['kind']} | {b['plateau']:.3f} | {r['plateau']:.3f} | {change} |")
    return "\n".join(lines)




def cavity_markdown(data: dict) -> str:
    """The mechanical length: each lumped convention against the whole part driven over the
    same length (psi = sin(pi z / L) over the part, or over the cavity span), over the
    designs that have a whole-part corner under both drives."""
    part = {r["design"]: r for r in table(data, "oval")}
    span = {r["design"]: r for r in table(data, "oval_cavity_span")}
    both = [(part[k], span[k]) for k in span if part[k]["kind"] == "high-pass" and span[k]["kind"] == "high-pass"]
    lines = ["| lumped convention | against the whole part, drive over the part | drive over the cavity span |",
             "|---|---:|---:|"]
    for name in ("gap_mid", "gap_mid_cavity_span", "default", "cavity_span"):
        cells = [stats([pct(a["lumped"][name], w["whole_hz"]) for a, w in ((p_, x) for p_, x in
                        ((p0, p0 if which == 0 else s0) for p0, s0 in both))]) for which in (0, 1)]
        lines.append(f"| {LABELS[name]} | {cells[0]} | {cells[1]} |")
    moved = [pct(s0["whole_hz"], p0["whole_hz"]) for p0, s0 in both]
    lines += ["", f"{len(both)} designs have a whole-part corner under both drives; the cavity-span drive moves the whole "
              f"part's corner by {stats(moved)}."]
    return "\n".join(lines)


def plot(data: dict, path: str) -> None:
    """Left: the lumped corner (gap_mid, the default, and lamella_mid) against the whole
    part's, per group, those without a whole-part corner at the right edge. Right: the
    presets' whole-part curves under the oval load (solid) and the point load (dashed), the
    lumped curve (the default gap_mid) dotted."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = table(data)
    groups = [trust.whole_part_group(d) for d in designs_of(rows)]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11.5, 5.0))
    colours = {"1": "tab:blue", "2": "tab:orange", "3+": "tab:green", "1 thick film": "tab:cyan", "deep": "tab:red"}
    top = max(max(r["lumped"]["gap_mid"] or 0, r["whole_hz"] if r["kind"] == "high-pass" else 0) for r in rows) * 1.1
    for group, c in colours.items():
        rs = [r for r, g in zip(rows, groups) if g == group]
        hp = [r for r in rs if r["kind"] == "high-pass"]
        if hp:
            ax.scatter([r["whole_hz"] for r in hp], [r["lumped"]["gap_mid"] for r in hp], color=c, marker="o", s=18,
                       label=f"{group}: lumped, gap_mid (default)")
            ax.scatter([r["whole_hz"] for r in hp], [r["lumped_hz"] for r in hp], color=c, marker="x", s=18,
                       label=f"{group}: lumped, lamella_mid")
        rest = [r for r in rs if r["kind"] != "high-pass"]
        if rest:
            ax.scatter([top * 0.97] * len(rest), [r["lumped"]["gap_mid"] for r in rest], color=c, marker=">", s=14,
                       label=f"{group}: no whole-part corner ({len(rest)}; gap_mid)")
    ax.plot([0, top], [0, top], "k-", lw=0.8, label="equal")
    ax.set_xlim(0, top)
    ax.set_ylim(0, top)
    ax.set_xlabel("whole part, oval load, refine 0: -3 dB point (Hz)")
    ax.set_ylabel("lumped model: -3 dB point (Hz)")
    ax.set_title(f"{len(rows)} designs (right edge: no whole-part high-pass corner)", fontsize=9)
    ax.legend(fontsize=6, loc="upper left")
    oval, point = data["phases"]["oval"], data["phases"].get("point", {})
    for name, c in zip(PRESETS, ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")):
        s = oval[name]
        bx.loglog(s["freq_hz"], s["magnitude"], color=c, lw=1.4, label=f"{name}: whole, oval")
        if name in point:
            bx.loglog(point[name]["freq_hz"], point[name]["magnitude"], color=c, lw=1.0, ls="--",
                      label=f"{name}: whole, point")
        lumped = api.respond(api.load(name, mesh=False), s["freq_hz"])
        bx.loglog(s["freq_hz"], abs(np.asarray(lumped.transmittance)), color=c, lw=0.8, ls=":")
    bx.axhline(1 / math.sqrt(2), color="k", lw=0.6)
    bx.set_ylim(1e-3, 3)
    bx.set_xlabel("frequency (Hz)")
    bx.set_ylabel("|T| = |X0 / XN|")
    bx.set_title("presets: whole part, oval (solid), point (dashed); lumped, gap_mid (dotted)", fontsize=9)
    bx.legend(fontsize=6, loc="lower right", ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=1, help="Dask worker processes (0 = in this process)")
    ap.add_argument("--limit", type=int, default=None, help="only the first N designs")
    ap.add_argument("--phases", default=",".join(PHASES), help=f"comma-separated, of {', '.join(PHASES)}")
    ap.add_argument("--json", help="write the results here as they come (and continue a run written there)")
    ap.add_argument("--from-json", help="read a run written by --json instead of solving")
    ap.add_argument("--plot", help="write the plot (PNG) here")
    args = ap.parse_args()
    if args.from_json:
        with open(args.from_json) as fh:
            data = json.load(fh)
    else:
        data = run(args.json, args.workers, args.limit, [p for p in args.phases.split(",") if p])
    rows = table(data)
    print(markdown(rows))
    print()
    print(conventions(rows))
    print()
    print(groups_markdown(rows))
    print()
    print(thresholds_markdown(rows))
    print()
    print(sealed_markdown(rows))
    for phase in ("point", "oval_refine1", "oval_cavity_span"):
        if data["phases"].get(phase):
            print()
            print(phase_markdown(data, phase))
    if data["phases"].get("oval_cavity_span"):
        print()
        print(cavity_markdown(data))
    print()
    print(presets_sealed_markdown())
    print()
    print(presets_trust_markdown())
    print()
    print("WHOLE_PART_SAMPLE =", constants(rows))
    print("times (s):", {k: round(v) for k, v in data["times_s"].items()})
    if args.plot:
        plot(data, args.plot)


if __name__ == "__main__":
    main()
