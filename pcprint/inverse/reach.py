"""The reachable range of inverse design, and why a target is out of it (exit 1).

When no printable design reaches a corner target, :func:`reach_range` finds the least and
the greatest target a printable design in the free ranges reaches under the same rules and
constraints: the pattern search run for the least and the greatest corner from a fixed set
of starts (:func:`reach_rows`: the same in every run, whatever ``--seed``) and the best of
each layer count among them, its moves compensated along the binding constraint's boundary.
The :class:`~pcprint.inverse.target.TargetError` then states, in a few short lines, the
range, each end with the design that serves it and the rules, constraints or free ranges
that bound it, the resins left out and why, and the flags that would widen it
(:func:`_unreachable_error`), or says that nothing in the ranges is printable
(:func:`_nothing_printable`) or meets the constraints on the curve
(:func:`_no_design_meets`)."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from pcprint.inverse.evaluate import COL_CORNER, Evaluator, constraint_names, curve_summary
from pcprint.inverse.local import _polish, _polish_many
from pcprint.inverse.printer_worst import allowance, attach
from pcprint.inverse.rules import MAX_LAZY_CHECKS, Rules
from pcprint.inverse.space import PARAMS, Free, Space, _g, _values_text
from pcprint.inverse.target import Target, TargetError

__lazy_modules__ = ["pcprint.physics.sweep"]
import pcprint.physics.sweep as sweep

def _bounds_towards(space: Space, ev: Evaluator, rules: Rules, x: np.ndarray, lower: bool) -> list[str]:
    """What stops ``x`` (the printable extreme) from moving its corner further down
    (``lower``) or up: the rules a one-step move that would do so breaks, and the ends of
    the free ranges it would have to leave."""
    out: list[str] = []
    c0 = ev(x[None, :])[0, 0]
    for d in range(space.k):
        for sign in (-1, 1):
            y = x.copy()
            y[d] += sign
            if not 0 <= y[d] < space.sizes[d]:
                f = space.frees[d]
                end = "lower" if sign < 0 else "upper"
                # would leaving the range help? evaluate one step past it (the model needs no grid)
                past = _step_past(space, f, sign)
                if past is not None:
                    cp = _corner_with(space, x, d, past, ev)
                    if np.isfinite(cp) and ((cp < c0) if lower else (cp > c0)):
                        out.append(f"the {end} end of {f.path} ({_g(f.lo if sign < 0 else f.hi)} {f.param.unit})".replace(" )", ")"))
                continue
            ey = ev(y[None, :])
            cy = ey[0, 0]
            if np.isfinite(cy) and ((cy < c0) if lower else (cy > c0)):
                out.extend(r for r in rules.failures(y) if r not in out)
                out.extend(n for n in constraint_names(ev, ey[0]) if n not in out)
    return out


def _step_past(space: Space, f: Free, sign: int) -> float | None:
    if f.names:
        return None  # a list of resins has no value past its ends
    v = f.values[0] if sign < 0 else f.values[-1]
    if f.param.kind == "count":
        nv = v + sign
        return nv if nv >= f.param.minimum else None
    step = (f.values[1] - f.values[0]) if f.size > 1 else (v * 0.01)
    nv = v + sign * step
    return nv if nv > 0 else None


def _corner_with(space: Space, x: np.ndarray, d: int, value: float, ev: Evaluator) -> float:
    grids = list(space.grids)
    grids[d] = np.append(grids[d], value)
    saved = space.grids
    space.grids = grids
    try:
        row = x.copy()
        row[d] = grids[d].size - 1
        design = space.design(row)
    finally:
        space.grids = saved
    try:
        modelled, shut = ev.modelled([design])
        if shut[0]:
            return float("nan")
        r = sweep.respond_many(modelled, ev.freq)[0]
    except Exception:  # a step past the range that the model cannot take (e.g. a zero gap)
        return float("nan")
    return float("nan") if r.corner_hz is None else r.corner_hz


def _most_often(counts: dict[str, int], n: int = 3) -> str:
    return ", ".join(k for k, _ in sorted(counts.items(), key=lambda kv: (-kv[1], kv[0]))[:n])


def _untrusted(rules: Rules, rows) -> list[tuple[int, ...]]:
    """Those of ``rows`` (already checked) that pass every rule and fail only trust checks."""
    out = []
    for r in rows:
        bad = rules.cache.get(tuple(int(x) for x in r))
        if bad and all(b.startswith("trust:") for b in bad):
            out.append(tuple(int(x) for x in r))
    return out


def _nothing_printable(space: Space, rules: Rules, rows: np.ndarray, profile) -> TargetError:
    counts: dict[str, int] = {}
    for r in rows[:200]:
        for f in rules.failures(r):
            counts[f] = counts.get(f, 0) + 1
    printable = _untrusted(rules, rows[:200]) if rules.trust == "inside" else []
    ranges = ", ".join(f.label() for f in space.frees)
    if printable:
        # printable designs exist: it is the trust region that none of them is inside
        trust_counts = {k: v for k, v in counts.items() if k.startswith("trust:")}
        return TargetError(f"no design within these ranges both passes the {profile.name} rules and lies inside the "
                           "lumped model's trust region",
                           [f"in: {ranges}",
                            f"{len(printable)} of the first {min(len(rows), 200)} drawn pass the rules; most often "
                            f"failed: {_most_often(trust_counts)}",
                            *resin_lines(space, rules),
                            "to try: wider or other --free ranges, or --trust any (designs outside it)"])
    inside = (["designs outside the lumped model's trust region count as broken (--trust any admits them)"]
              if rules.trust == "inside" else [])
    return TargetError(f"no design within these ranges passes the {profile.name} rules",
                       [f"in: {ranges}", f"most often broken: {_most_often(counts)}", *inside,
                        *resin_lines(space, rules), "to try: wider or other --free ranges"])


def _no_design_meets(space: Space, ev: Evaluator, rules: Rules, target: Target, profile) -> TargetError:
    """Exit 1 for a corner target when printable designs were found, none of them meeting the
    constraints on the curve at its own corner. Under ``--trust inside`` the message says
    whether printable designs outside the trust region meet them (among those evaluated), so
    that it never blames the constraints for what the trust region excludes."""
    ranges = ", ".join(f.label() for f in space.frees)
    head = (f"no printable design found within these ranges on {profile.name} "
            + ("inside the lumped model's trust region " if rules.trust == "inside" else "") + "meets the constraints")
    lines = [f"with: {target.describe_constraints(own=True)}", f"in: {ranges}"]
    tail = "relax --stopband or --max-peak-db, or free another field"
    if rules.trust == "inside":
        checked = [k for k in rules.cache]
        outside = _untrusted(rules, checked)
        meets = []
        if outside:
            e = ev(np.array(outside, int))
            ok = np.isfinite(e[:, COL_CORNER]) & ((ev.violation(e, own="lo") == 0) | (ev.violation(e, own="hi") == 0))
            meets = [outside[i] for i in np.nonzero(ok)[0]]
        if meets:
            counts: dict[str, int] = {}
            for r in meets:
                for b in rules.cache[r]:
                    counts[b] = counts.get(b, 0) + 1
            return TargetError(head, [*lines, f"{len(meets)} printable designs evaluated outside it do (failing "
                                             f"{_most_often(counts)})", *resin_lines(space, rules),
                                      f"to try: --trust any (admits them), or {tail}"])
    return TargetError(head, [*lines, *resin_lines(space, rules), f"to try: {tail}"])


@dataclass
class ReachEnd:
    """One end of the reachable range: the printable design with the least (or greatest)
    corner that meets the constraints (stop bands at the least, or greatest, target it
    serves within the tolerance: ``target_hz``), what bounds it, and
    whether the search proved it a local optimum (no better printable design in the whole
    one-step box around it) or it is only an estimate."""

    row: tuple[int, ...]
    corner_hz: float
    values: dict[str, Any]
    bound_by: list[str]
    estimate: bool
    curve: dict[str, Any]
    target_hz: float = math.nan  # the least (greatest) target this design serves within the tolerance
    #: held across the printer's spread at ``target_hz`` (None: not asked, the nominal part's
    #: range), and the tightening of the stop bands and the peak limit [dB] it was found under
    holds: bool | None = None
    allow_stop_db: list[float] | None = None
    allow_peak_db: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        out = {"target_hz": self.target_hz, "corner_hz": self.corner_hz,
               "values": {k: (int(v) if PARAMS[k].kind == "count" else v) for k, v in self.values.items()},
               "bound_by": self.bound_by, "estimate": self.estimate, "curve": self.curve}
        if self.holds is not None:
            out["holds_across_printer_spread"] = self.holds
            out["tightened_db"] = {"stopbands": self.allow_stop_db, "peak": self.allow_peak_db}
        return out


#: the reach search's own sample: drawn with this seed whatever the request's ``--seed``,
#: so that the ends are the same in every run over the same ranges, rules and constraints
REACH_SEED = 0
#: designs in that sample (besides the --from design and the corners of the free box)
REACH_SAMPLES = 400
#: the free box's corners are starts too while there are at most this many (2^k)
MAX_BOX_CORNERS = 256


def reach_rows(space: Space) -> np.ndarray:
    """The designs the reach search starts from, the same in every run: the --from design,
    every corner of the free box (each field at an end of its range: the extremes often
    are) and :data:`REACH_SAMPLES` drawn with :data:`REACH_SEED`."""
    parts = [space.nearest(space.base)[None, :]]
    if 2 ** space.k <= MAX_BOX_CORNERS:
        ends = np.array(list(itertools.product((0, 1), repeat=space.k)), int)
        parts.append(ends * (space.sizes - 1)[None, :])
    parts.append(space.sample(np.random.default_rng(REACH_SEED), REACH_SAMPLES))
    return np.unique(np.vstack(parts), axis=0)


def reach_range(space: Space, ev: Evaluator, rules: Rules, profile, *, starts: int = 4,
                hold: Callable[[tuple[int, ...], float], dict[str, Any]] | None = None
                ) -> tuple[ReachEnd, ReachEnd] | None:
    """The least and the greatest target a printable design in the free ranges reaches
    under the target's constraints: a design of corner c serves the targets F with
    c within the tolerance of F, from c / (1 + tol) up to c / (1 - tol), a stop band
    given as a fraction of the corner taken at that F; so a pattern search on log(corner)
    (from the ``starts`` best printable designs of :func:`reach_rows`, and the best of each
    value of a free count, to the end, boxes too) with the stop bands at c / (1 + tol) for
    the least, at c / (1 - tol) for the greatest.

    ``hold(row, target_hz)``: the search's check across the printer's spread
    (:mod:`pcprint.inverse.printer_worst`) of a design at a target. With it, an end whose
    design does not hold at the target it serves is searched again with the stop bands and
    the peak limit tightened by what the spread took of them there (10 % more and 0.01 dB,
    as the search's own rounds, up to :data:`HOLD_ROUNDS`), so that the range stated is
    that of the targets the held search serves, not the nominal part's (each end records
    whether it holds and the tightening it was found under).

    Reproducible: the starts are :func:`reach_rows` (a fixed seed, not the request's), the
    pattern search is deterministic and its budgets count the candidates it tries, not the
    rule checks the cache spares, so the ends depend only on the ranges, the rules and the
    constraints (not on the request's ``--seed``, ``--samples`` or target; a stop band at a
    fixed frequency is the one constraint that moves with the target). None when no
    design of those starts (nor, as a last resort, of those evaluated) is printable and
    meets the constraints."""
    try:
        ends = []
        for sign in (1.0, -1.0):
            ev.own = "lo" if sign > 0 else "hi"
            end = _held_end(space, ev, rules, sign, starts, hold)
            if end is None:
                return None
            ends.append(end)
        return ends[0], ends[1]
    finally:
        ev.own = False


#: rounds of the reach search of one end with the constraints tightened by what the
#: printer's spread took of them at the end (twice the main search's
#: :data:`pcprint.inverse.solve.HOLD_ROUNDS`: a tightening too strict for any design is halved back)
HOLD_ROUNDS = 8


def _held_end(space: Space, ev: Evaluator, rules: Rules, sign: float, starts: int,
              hold: Callable[[tuple[int, ...], float], dict[str, Any]] | None) -> ReachEnd | None:
    """One end of :func:`reach_range`; with ``hold``, the outermost end found whose design
    holds across the printer's spread at the target it serves, by a bracketed search on the
    tightening of the stop bands and the peak limit: an end that does not hold tightens
    them by what the spread took of it (10 % more and 0.01 dB, as the main search), never
    past halfway to a tightening that held or under which no design met them; an end that
    holds loosens them halfway back to the last that did not. :data:`HOLD_ROUNDS` rounds;
    no end held: the last found is returned as it is (``holds`` says so). The evaluator's
    tightening is given back as it was."""
    given = (ev.allow_stop_db.copy(), ev.allow_peak_db)
    try:
        found = _end(space, ev, rules, sign, starts)
        if found is None or hold is None:
            return found
        last, best = found, None
        loose = given  # the greatest tightening whose end did not hold
        tight = None  # the least tightening whose end held, or under which nothing was found
        for _ in range(HOLD_ROUNDS):
            now = (ev.allow_stop_db.copy(), ev.allow_peak_db)
            if found is None:
                tight = now
            else:
                last = _checked(found, hold, now, sign)
                if found.holds or found.curve.get("printer_spread", {}).get("cures_shut"):
                    if best is None or sign * found.target_hz < sign * best.target_hz:
                        best = found
                    tight = now
                    if found.curve["printer_spread"].get("cures_shut"):
                        break
                else:
                    loose = now
            if tight is None:  # (only an end that does not hold so far)
                stop, peak = allowance(found.curve["printer_spread"])
                nxt = (np.maximum(now[0], 1.1 * stop + 0.01), max(now[1], 1.1 * peak + 0.01))
            else:
                nxt = (0.5 * (loose[0] + tight[0]), 0.5 * (loose[1] + tight[1]))
            if np.allclose(nxt[0], now[0], atol=0.005) and abs(nxt[1] - now[1]) <= 0.005:
                break  # the bracket is within 0.01 dB
            ev.allow_stop_db, ev.allow_peak_db = nxt
            found = _end(space, ev, rules, sign, starts, near=last.row)
        return best if best is not None else last
    finally:
        ev.allow_stop_db, ev.allow_peak_db = given


#: halvings of the greatest end's window when its design does not hold at the greatest
#: target it serves (its stop bands nearest its corner there): 2^-6 of a 2 % window, 0.03 %
WINDOW_HALVINGS = 6


def _checked(end: ReachEnd, hold, allow, sign: float) -> ReachEnd:
    """``end`` with the result of ``hold`` at its target attached to its curve, whether it
    holds, and the tightening ``allow`` it was found under. The greatest end (``sign`` -1)
    whose design does not hold at the greatest target it serves, c / (1 - tol), may hold at
    a lesser one of its window (a ratio stop band lies farther below the corner there): its
    target is then the greatest held one, by halving the window from its corner c (the
    least end's own target is the easiest of its window: nothing to look for)."""
    end.allow_stop_db, end.allow_peak_db = [float(x) for x in allow[0]], float(allow[1])
    w = hold(end.row, end.target_hz)
    if not w["holds"] and sign < 0 and not w.get("cures_shut"):
        inner = hold(end.row, end.corner_hz)
        if inner["holds"]:
            ok, bad, w = end.corner_hz, end.target_hz, inner
            for _ in range(WINDOW_HALVINGS):
                mid = math.sqrt(ok * bad)
                at = hold(end.row, mid)
                if at["holds"]:
                    ok, w = mid, at
                else:
                    bad = mid
            end.target_hz = ok
    end.holds = bool(w["holds"])
    attach(end.curve, w)
    return end


def _end(space: Space, ev: Evaluator, rules: Rules, sign: float, starts: int,
         near: tuple[int, ...] | None = None) -> ReachEnd | None:
    """The least (``sign`` 1) or greatest (-1) end of :func:`reach_range` under the
    evaluator's constraints as they are now (``ev.own`` set to its side); ``near`` (the
    end found under the last tightening) is then the one start (a tightening moves the end
    along the same boundary: the local search from it, not the whole multi-start again)."""
    def score(evs):
        c = evs[:, COL_CORNER]
        bad = ev.violation(evs)
        ok = np.isfinite(c) & (c > 0) & (bad == 0)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(ok, sign * np.log(np.where(ok, c, 1.0)), 1e3 + bad)

    if near is not None:
        return _polished_end(space, ev, rules, sign, score, [np.array(near, int)])
    rows = reach_rows(space)
    sc = score(ev(rows))
    # starts: the best printable ones overall, and the best of each value of a
    # free count (the local search moves a count one step at a time, and the
    # extremes of different layer counts are different optima)
    counts = [j for j, f in enumerate(space.frees) if f.param.kind == "count" and f.size > 1]
    groups: dict[tuple, int] = {}
    picked: list[np.ndarray] = []
    tried = 0
    for i in np.argsort(sc, kind="stable"):  # those that meet the constraints first
        if tried > 2 * MAX_LAZY_CHECKS:
            break
        key = tuple(int(rows[i, j]) for j in counts)
        if len(picked) >= starts and groups.get(key, 0) >= 1:
            continue
        tried += 1
        if rules.ok(rows[i]):
            picked.append(rows[i])
            groups[key] = groups.get(key, 0) + 1
    picked += _resin_starts(space, rules, rows, np.argsort(sc, kind="stable"), picked)
    if not picked:  # none of the starts printable: the printable ones the search knows (seed-dependent)
        known = np.array([k for k, bad in rules.cache.items() if not bad] or np.empty((0, space.k)), int)
        if len(known):
            ks = score(ev(known))
            picked = [known[i] for i in np.argsort(ks, kind="stable")[:starts]]
    if not picked:
        return None
    return _polished_end(space, ev, rules, sign, score, picked)


#: rule checks :func:`_resin_starts` may spend on each free resin
RESIN_START_CHECKS = 40


def _resin_starts(space: Space, rules: Rules, rows: np.ndarray, order: np.ndarray, picked: list) -> list:
    """With the resin free, the best printable start of each resin that none of ``picked``
    has (in ``order``, those that meet the constraints first): the reach is over the resins
    jointly with the geometry, and a resin's extreme lies in its own part of the space, which a
    move of the resin alone (one step along the library's order, at another layer height)
    seldom reaches from another's."""
    if "resin" not in space.paths:
        return []
    j = space.paths.index("resin")
    have = {int(r[j]) for r in picked}
    out = []
    for n in range(space.sizes[j]):
        if n in have:
            continue
        mine = [i for i in order if int(rows[i, j]) == n][:RESIN_START_CHECKS]
        first = next((rows[i] for i in mine if rules.ok(rows[i])), None)
        if first is not None:
            out.append(first)
    return out


def _polished_end(space: Space, ev: Evaluator, rules: Rules, sign: float, score, picked: list) -> ReachEnd | None:
    """The end of :func:`_end` from the starts ``picked``: each polished with moves alone,
    the best two to the end (boxes too) along the active constraint's boundary."""
    quick = _polish_many(space, ev, rules, picked, score, log_target=None, prefilter=False, max_iter=30)
    q_sc = score(ev(np.array(quick)))
    best, best_sc, estimate = None, math.inf, True
    for n in np.argsort(q_sc, kind="stable")[:2]:
        rep: dict = {}
        # along the boundary of the active constraint: moves compensated to hold its margin
        x = _polish(space, ev, rules, quick[n], score, log_target=None, prefilter=False, max_iter=80,
                    max_boxes=6, report=rep, steer=lambda evs: ev.margins(evs).min(axis=1))
        v = float(score(ev(x[None, :]))[0])
        if v < best_sc:
            best, best_sc, estimate = x, v, not rep.get("converged", False)
    if best_sc >= 1e3:  # printable designs, none of them meets the constraints
        return None
    e = ev(best[None, :])[0]
    return ReachEnd(tuple(int(v) for v in best), float(e[COL_CORNER]), space.values(best),
                    _bounds_towards(space, ev, rules, best, lower=sign > 0), estimate,
                    curve_summary(ev, e, own=ev.own), float(e[COL_CORNER]) * ev.own_scale[ev.own])


def _nearest_reachable(space: Space, ev: Evaluator, rules: Rules, target: Target, lo: ReachEnd, hi: ReachEnd):
    """The printable designs meeting the constraints (at their own corner) with the
    corners nearest the target below and above it, among those evaluated (the reach
    ends when none nearer is printable)."""
    rows = np.array(list(ev.cache), int)
    e = ev(rows)
    c = e[:, COL_CORNER]
    out = []
    # below: the greatest target a design serves ("hi"), above: the least ("lo")
    for side, own, fallback in (("below at", "hi", lo), ("above at", "lo", hi)):
        served = c * ev.own_scale[own]
        ok = np.isfinite(c) & (ev.violation(e, own=own) == 0)
        mask = ok & ((served < target.corner_hz) if own == "hi" else (served > target.corner_hz))
        idx = np.nonzero(mask)[0]
        best = fallback
        checks = 0  # (rows already checked cost nothing: the budget counts new checks only, so that
        # a free resin's printable designs beyond the many unprintable ones nearer are found)
        for i in idx[np.argsort(np.abs(np.log(served[idx] / target.corner_hz)), kind="stable")]:
            if tuple(int(v) for v in rows[i]) not in rules.cache:
                if checks >= MAX_LAZY_CHECKS:
                    continue
                checks += 1
            if rules.ok(rows[i]):
                best = ReachEnd(tuple(int(v) for v in rows[i]), float(c[i]), space.values(rows[i]), [], True, {},
                                float(served[i]))
                break
        out.append((side, best))
    return out


def _unreachable_error(space: Space, ev: Evaluator, rules: Rules, target: Target, profile, lo: ReachEnd,
                       hi: ReachEnd) -> TargetError:
    """Exit 1 for a corner target: outside the reachable range, both ends with their
    design and bounds; inside it (the search found no design on target nonetheless),
    no range (it would contain the target), what to try."""
    ranges = ", ".join(f.label() for f in space.frees)
    if lo.target_hz <= target.corner_hz <= hi.target_hz:
        # the reachable corners are not one interval here (e.g. one free length whose
        # attenuation at a tenth of the corner passes 20 dB twice): the nearest reachable
        # designs found on either side, never a range that holds the target
        near = _nearest_reachable(space, ev, rules, target, lo, hi)
        def apart(hz: float) -> str:  # as many digits as it takes not to read as the target itself
            for n in range(4, 10):
                if f"{hz:.{n}g}" != f"{target.corner_hz:.{n}g}":
                    return f"{hz:.{n}g}"
            return f"{hz:.10g}"

        tol = _g(target.tolerance_pct)
        inside = " inside the lumped model's trust region" if rules.trust == "inside" else ""
        details = [f"with: {target.describe_constraints()}",
                   f"in: {ranges}",
                   *(f"nearest reachable target found {side.split()[0]}: {apart(e.target_hz)} Hz, served within {tol} % "
                     f"by the -3 dB point {e.corner_hz:.5g} Hz of {_values_text(e.values)}" for side, e in near),
                   "(estimates: the targets reachable here are not one interval)",
                   *resin_lines(space, rules),
                   f"to try: another --seed, more --samples or a wider --tolerance-pct (now {tol} %)"]
        err = TargetError(f"no printable design within {tol} % of {_g(target.corner_hz)} Hz that meets the "
                          f"constraints{inside} was found on {profile.name}", details)
        err.reach = None
        return err

    below = target.corner_hz < lo.target_hz
    side, near = ("below the lowest", lo) if below else ("above the highest", hi)
    tol = _g(target.tolerance_pct)
    inside = ", inside the lumped model's trust region" if rules.trust == "inside" else ""
    widen = _widening(space, rules, target, near)
    held = ", held across the printer's spread" if lo.holds is not None else ""
    details = [f"reachable: {stated_hz(lo, True)} Hz to {stated_hz(hi, False)} Hz on {profile.name} within "
               f"{tol} %{inside}{held}",
               f"with: {target.describe_constraints(own=True)}",
               f"in: {ranges}",
               *_end_lines("lowest", lo, tol), *_end_lines("highest", hi, tol),
               *resin_lines(space, rules),
               "to widen it: " + ", ".join(widen)]
    err = TargetError(f"{_g(target.corner_hz)} Hz is out of reach ({side} reachable target, "
                      f"{stated_hz(near, below)} Hz)", details)
    err.reach = {"lowest": lo.to_dict(), "highest": hi.to_dict(), "widen": widen,
                 "resins_left_out": [{"name": n, "reason": why} for n, why in space.left_out]}
    return err


def stated_hz(end: ReachEnd, lowest: bool) -> str:
    """An end's target as the message states it: four significant digits rounded inward
    (the lowest up, the highest down), so that every target inside the stated range is
    inside the range the end designs serve."""
    x = end.target_hz
    scale = 10.0 ** (math.floor(math.log10(x)) - 3)
    n = math.ceil(x / scale - 1e-9) if lowest else math.floor(x / scale + 1e-9)
    return f"{n * scale:.4g}"


def _end_lines(label: str, e: ReachEnd, tol: str) -> list[str]:
    """One end: its target, the design that serves it (its -3 dB point and values) and what
    bounds it."""
    est = " (an estimate: the search did not prove it a local optimum)" if e.estimate else ""
    checks = [b for b in e.bound_by if b.startswith("trust:")]
    bounds = [b for b in e.bound_by if not b.startswith("trust:")]
    if checks:  # the trust region once, with every check that bounds the end, where the first stood
        at = next(i for i, b in enumerate(e.bound_by) if b.startswith("trust:"))
        bounds.insert(at, f"the model's trust region ({', '.join(checks)})")
    if e.holds is not None:
        tight = [x for x in (e.allow_stop_db or []) + [e.allow_peak_db] if x > 0]
        bounds.append("the printer's spread (its constraints tightened by up to "
                      f"{max(tight):.2f} dB to hold at its worse end)" if tight and e.holds else
                      "the printer's spread" if e.holds else
                      "the printer's spread, which it still does not hold at its worse end")
    return [f"{label} {stated_hz(e, label == 'lowest')} Hz{est}: served within {tol} % by the -3 dB point "
            f"{e.corner_hz:.5g} Hz of {_values_text(e.values)}",
            f"  bound by {_and(bounds)}"]


def resin_lines(space: Space, rules: Rules) -> list[str]:
    """The library resins a free resin leaves out, with why (the printer does not run it,
    or not at the pinned layer height; its layers leave no free axial size), and the resins
    searched of which no design checked passes the rules (with the rules most often broken)."""
    out = [f"resin left out: {name}: {why}" for name, why in space.left_out]
    if "resin" in space.paths:
        j = space.paths.index("resin")
        for n, name in enumerate(space.frees[j].names):
            seen = [bad for row, bad in rules.cache.items() if row[j] == n]
            if seen and all(seen):
                counts: dict[str, int] = {}
                for bad in seen:
                    for b in bad:
                        counts[b] = counts.get(b, 0) + 1
                out.append(f"resin {name} at {_g(space.resin_height[name])} mm layers: none of the {len(seen)} designs "
                           f"of it checked passes the {rules.profile.name} rules (most often broken: {_most_often(counts)})")
    return out


def _widening(space: Space, rules: Rules, target: Target, end: ReachEnd) -> list[str]:
    """The flags that would move ``end`` (the end the target lies beyond) further: those of
    the bounds it names (a range end, the trust region, a warning rule, a curve
    constraint), then the resin and the tolerance, and for a range held across the printer's
    spread ``--margin-pct 0`` (held on the nominal part only). The rules' margin has its
    own line (:func:`pcprint.inverse.solve.search`)."""
    out: list[str] = []
    ranges: list[str] = []
    severity = {r.id: r.severity for r in rules.rules}
    for b in end.bound_by:
        rid = b.split(" (within ")[0]
        if b.startswith(("the lower end of ", "the upper end of ")):
            path = b.split(" end of ", 1)[1].split(" (")[0]
            f = space.frees[space.paths.index(path)]
            ranges.append(f"{path} (now {_g(f.lo)}..{_g(f.hi)})")
        elif b.startswith("trust:") and rules.trust == "inside":
            _add(out, "--trust any (designs outside the lumped model's trust region)")
        elif b.startswith("the stop band"):
            _add(out, "a weaker --stopband")
        elif b.startswith("the peak limit"):
            _add(out, f"a higher --max-peak-db (now {target.max_peak_db:+g} dB)")
        elif severity.get(rid) == "warning" and " (within " not in b:
            _add(out, f"--allow-warnings ({rid} is a warning)")
    if ranges:
        out.insert(0, "a wider --free range of " + ", ".join(ranges))
    if "resin" not in space.paths:
        out.append("--free resin (the library's other resins)")
    elif any("pins" in why for _, why in space.left_out):
        out.append("each resin at its own layer height (no --set print.layer_height_mm)")
    out.append(f"a wider --tolerance-pct (now {_g(target.tolerance_pct)} %)")
    if end.holds is not None:
        out.append("--margin-pct 0 (the constraints held on the nominal printed part only)")
    return out


def _add(items: list[str], item: str) -> None:
    if item not in items:
        items.append(item)


def _and(items: Sequence[str]) -> str:
    items = list(items) or ["the model itself (no one-grid-step change of a free field goes further)"]
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]
