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

import dataclasses
import itertools
import math
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from pcprint.inverse.evaluate import COL_CORNER, Evaluator, constraint_names, curve_summary
from pcprint.inverse.local import _box, _polish, _polish_many
from pcprint.inverse.printer_worst import allowance, attach
from pcprint.inverse.rules import MAX_LAZY_CHECKS, Rules, rule_text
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
    return ", ".join(rule_text(k) for k, _ in sorted(counts.items(), key=lambda kv: (-kv[1], kv[0]))[:n])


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
    #: the target of the end first found, whose design did not hold after every tightening
    #: (the end was then stepped inward to one that holds: :func:`_stepped_inward`)
    stepped_inward_from_hz: float | None = None

    def to_dict(self) -> dict[str, Any]:
        out = {"target_hz": self.target_hz, "corner_hz": self.corner_hz,
               "values": {k: (int(v) if PARAMS[k].kind == "count" else v) for k, v in self.values.items()},
               "bound_by": self.bound_by, "estimate": self.estimate, "curve": self.curve}
        if self.holds is not None:
            out["holds_across_printer_spread"] = self.holds
            if self.stepped_inward_from_hz is not None:
                out["stepped_inward_from_hz"] = self.stepped_inward_from_hz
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
                hold: Callable[[tuple[int, ...], float], dict[str, Any]] | None = None,
                memo: dict[float, ReachEnd] | None = None) -> tuple[ReachEnd, ReachEnd] | None:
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
            ev.own = _own(sign, hold)
            end = (memo or {}).get(sign) or _held_end(space, ev, rules, sign, starts, hold)
            if end is None:
                return None
            ends.append(end)
        for n, sign in ((0, 1.0), (1, -1.0)):
            other = ends[1 - n]
            if hold is not None and not ends[n].holds and other.holds:
                ev.own = "lo"
                ends[n] = _stepped_inward(space, ev, rules, sign, ends[n], other, hold)
        if hold is not None:
            ends = [_at_target(space, ev, e) for e in ends]
        return ends[0], ends[1]
    finally:
        ev.own = False


def _stepped_inward(space: Space, ev: Evaluator, rules: Rules, sign: float, unheld: ReachEnd, held: ReachEnd,
                    hold) -> ReachEnd:
    """An end whose design does not hold after every tightening, stepped inward: the designs
    on the grid's straight line from the other end's design (which holds) to this one's,
    halved towards the farthest that holds at a target of this end's side
    (:data:`WINDOW_HALVINGS` halvings), then refined (:func:`_refined`). The other end's own
    design is the last resort (it serves a target on this side too)."""
    a, b = np.array(held.row, float), np.array(unheld.row, float)

    def at(lam: float):
        row = tuple(int(v) for v in np.rint(a + lam * (b - a)))
        e = ev(np.array([row]))[0]
        c = float(e[COL_CORNER])
        if not (np.isfinite(c) and rules.ok(row)):
            return None
        got = _held_target(hold, row, c, c * ev.own_scale["lo" if sign > 0 else "hi"], sign)
        return None if got is None else (row, c, *got)

    best = at(0.0)
    if best is None:
        return unheld
    ok, bad = 0.0, 1.0
    for _ in range(WINDOW_HALVINGS):
        mid = 0.5 * (ok + bad)
        got = at(mid)
        if got is not None and sign * got[2] <= sign * best[2]:
            ok, best = mid, got
        else:
            bad = mid
    row, c, target_hz, w = best
    e = ev(np.array([row]))[0]
    start = ReachEnd(row, c, space.values(row), [], True, curve_summary(ev, e, own=ev.own), target_hz, True,
                     [0.0] * len(ev.stops), 0.0)
    attach(start.curve, w)
    end = _refined(space, ev, rules, sign, start, hold)
    if end is start:  # not moved: what bounds it, as the constraints hold it
        _bound_as_held(space, ev, rules, sign, end, w)
    end.stepped_inward_from_hz = unheld.target_hz
    return end


def beyond_end(space: Space, ev: Evaluator, rules: Rules, e: np.ndarray, *, starts: int = 4,
               hold: Callable[[tuple[int, ...], float], dict[str, Any]] | None = None,
               memo: dict[float, ReachEnd] | None = None) -> bool:
    """Whether the target (a corner) lies beyond the end of the reachable range on its
    side, asked only when no design of the search's sample ``e`` (evaluated) is within ten
    tolerances of it: that end searched first, as :func:`reach_range` searches it (held with
    ``hold``; kept in ``memo`` by its sign for it), so that a target far out of reach costs
    the reach alone, not the main search before it too. False when the end cannot be found
    (the main search says why)."""
    t = ev.target
    if t.kind != "corner" or not len(e) or ev.measure(e).min() <= 10.0 * t.tolerance_pct:
        return False
    c = e[:, COL_CORNER]
    c = c[np.isfinite(c)]
    if not len(c):
        return False
    sign = 1.0 if t.corner_hz < float(np.median(c)) else -1.0
    given = (ev.allow_stop_db.copy(), ev.allow_peak_db)
    ev.own, ev.allow_stop_db, ev.allow_peak_db = _own(sign, hold), np.zeros(len(ev.stops)), 0.0
    try:
        end = _held_end(space, ev, rules, sign, starts, hold)
    finally:
        ev.own = False
        ev.allow_stop_db, ev.allow_peak_db = given
    if end is None:
        return False
    if memo is not None:
        memo[sign] = end
    return sign * t.corner_hz < sign * end.target_hz


def _own(sign: float, hold) -> str:
    """The side of the window an end's stop bands are searched at (:attr:`Evaluator.own`):
    the least end at its least target; the greatest at its greatest, or, held, at its least
    too (the greatest held target of a design bound by a stop band lies inside its window,
    not at its top: :func:`_held_target` finds it)."""
    return "lo" if sign > 0 or hold is not None else "hi"


#: rounds of the reach search of one end with the constraints tightened by what the
#: printer's spread took of them at the last end found (each round raises a tightening that
#: was not enough: the rounds end at the first end that holds)
HOLD_ROUNDS = 8
#: halvings of a window (or of the way between two designs) when a design does not hold at
#: its end's target: 2^-7 of a 2 % window, 0.016 %
WINDOW_HALVINGS = 7
#: a window (or what is left of it) is halved until it is this narrow (0.02 %)
HALVED_TO = 2e-4
#: steps of the local refinement of a held end (:func:`_refined`), and the hold checks it
#: spends on the neighbours of one step
REFINE_STEPS = 24
REFINE_CHECKS = 6
#: how far inside the end found the stated end is reproducible [%]: the refinement stops
#: where no neighbour within one grid step (pairs of fields, and single fields at
#: 1 to 64 steps) holds a target beyond it
REPRODUCIBLE_PCT = 0.5


def _held_end(space: Space, ev: Evaluator, rules: Rules, sign: float, starts: int,
              hold: Callable[[tuple[int, ...], float], dict[str, Any]] | None) -> ReachEnd | None:
    """One end of :func:`reach_range`; with ``hold``, the outermost end found whose design
    holds across the printer's spread at the target it serves. Each round checks the end
    found (:func:`_checked`); one that does not hold raises each constraint's tightening to
    what the spread took of it there (never lowers one), and the end is searched again
    under it, up to :data:`HOLD_ROUNDS` rounds: a tightening only rises while the end does
    not hold, and an end that met the tightened constraints fails only where the spread
    took more than the tightening, so the rounds end at an end that holds (or at none found
    under the tightening). The end that holds is then refined with the check itself
    (:func:`_refined`: the outermost held target among its neighbours, step by step).
    None holds: the last found is returned as it is (``holds`` False;
    :func:`reach_range` steps it inward from the other end's design). The evaluator's
    tightening is given back as it was."""
    given = (ev.allow_stop_db.copy(), ev.allow_peak_db)
    try:
        found = _end(space, ev, rules, sign, starts)
        if found is None or hold is None:
            return found
        now, last = given, found
        tight = None  # the least tightening under which no design was found
        for _ in range(HOLD_ROUNDS):
            if found is not None:
                last = _checked(found, hold, now, sign, ev.own_scale)
                w = found.curve["printer_spread"]
                if found.holds or w.get("cures_shut"):
                    break
                stop, peak = allowance(w)
                nxt = (np.maximum(now[0], stop), max(now[1], peak))
                if np.allclose(nxt[0], now[0], atol=1e-3) and abs(nxt[1] - now[1]) <= 1e-3:
                    # (the spread took no more than the tightening, to the last digits of the
                    # first-order check) a little more
                    nxt = (now[0] + 0.01 * (stop > 0), now[1] + (0.01 if peak > 0 else 0.0))
                loose = now
            else:
                tight = now
            if tight is not None:  # never past halfway to a tightening under which nothing was found
                nxt = (np.minimum(nxt[0], 0.5 * (loose[0] + tight[0])), min(nxt[1], 0.5 * (loose[1] + tight[1])))
                if np.allclose(nxt[0], loose[0], atol=0.005) and abs(nxt[1] - loose[1]) <= 0.005:
                    break  # the bracket is within 0.01 dB
            ev.allow_stop_db, ev.allow_peak_db = nxt
            now = (nxt[0].copy(), nxt[1])
            found = _end(space, ev, rules, sign, starts, near=last.row)
        ev.allow_stop_db, ev.allow_peak_db = given
        if last.holds:
            return _refined(space, ev, rules, sign, last, hold)
        if not last.curve["printer_spread"].get("cures_shut"):
            seed = _repaired(space, ev, rules, sign, last, hold)
            if seed is not None:
                out = _refined(space, ev, rules, sign, seed, hold)
                out.stepped_inward_from_hz = last.target_hz
                return out
        return last
    finally:
        ev.allow_stop_db, ev.allow_peak_db = given


def _checked(end: ReachEnd, hold, allow, sign: float, scale: dict[str, float]) -> ReachEnd:
    """``end`` with the result of ``hold`` at its target attached to its curve, whether it
    holds, and the tightening ``allow`` it was found under. A design that does not hold at
    the outer target of its window may hold at an inner one (a ratio stop band lies farther
    below the corner there): its target is then the outermost held one of its window
    (:func:`_held_target`; ``scale``: the window's ends as fractions of the corner,
    :attr:`Evaluator.own_scale`)."""
    end.allow_stop_db, end.allow_peak_db = [float(x) for x in allow[0]], float(allow[1])
    end.target_hz = end.corner_hz * scale["lo" if sign > 0 else "hi"]
    got = _held_target(hold, end.row, end.corner_hz, end.target_hz, sign)
    if got is not None:
        end.target_hz, w = got
    else:
        w = hold(end.row, end.target_hz)
    end.holds = bool(w["holds"])
    attach(end.curve, w)
    return end


def _held_target(hold, row, corner_hz: float, outer_hz: float, sign: float,
                 beyond_hz: float | None = None) -> tuple[float, dict[str, Any]] | None:
    """The outermost target of the window of the design ``row`` (corner ``corner_hz``,
    outer target ``outer_hz``: the least it serves for the least end, ``sign`` 1, the
    greatest for the greatest) at which it holds across the printer's spread, with the
    check there; None: it holds at none (or at none beyond ``beyond_hz``). The least end's
    outer target is the easiest of its window for a ratio stop band (the farthest below
    the corner), so it is the one checked; the greatest end's inner targets, down to its
    corner (or to ``beyond_hz``), are halved to (:data:`WINDOW_HALVINGS`)."""
    w = hold(row, outer_hz)
    if w["holds"]:
        return outer_hz, w
    if sign > 0 or w.get("cures_shut"):
        return None
    inner_hz = corner_hz / (1.0 + tol_of(corner_hz, outer_hz))  # the least target of its window
    if beyond_hz is not None:
        inner_hz = max(inner_hz, beyond_hz)
    if not inner_hz < outer_hz:
        return None
    inner = hold(row, inner_hz)
    if not inner["holds"]:
        return None
    ok, bad = inner_hz, outer_hz
    for _ in range(WINDOW_HALVINGS):
        if bad / ok - 1.0 < HALVED_TO:
            break
        mid = math.sqrt(ok * bad)
        at = hold(row, mid)
        if at["holds"]:
            ok, inner = mid, at
        else:
            bad = mid
    return ok, inner


def tol_of(corner_hz: float, greatest_hz: float) -> float:
    """The tolerance of a window whose greatest target is ``greatest_hz``, c / (1 - tol)."""
    return 1.0 - corner_hz / greatest_hz


def _refined(space: Space, ev: Evaluator, rules: Rules, sign: float, end: ReachEnd, hold) -> ReachEnd:
    """A held end moved, one grid step at a time, to the neighbour whose own held target
    (:func:`_held_target`) lies farthest out, while one does: the end search tightens every
    design by what the spread took at one of them, so the design it finds holds with some
    spread to spare and a neighbour may hold beyond it. The neighbours (:func:`_neighbours`:
    the pairs of fields one step each, each field alone 1 to 64 steps) are tried in the order
    of their predicted held target (:func:`_predicted`), the farthest first,
    :data:`REFINE_CHECKS` of them per step, up to :data:`REFINE_STEPS` steps. ``estimate``
    then says whether the last step found no better neighbour. The evaluator's tightening
    is given back as it was."""
    x = np.array(end.row, int)
    best_hz, best_w = end.target_hz, end.curve["printer_spread"]
    moved, converged = False, False
    for _ in range(REFINE_STEPS):
        step = _refine_step(space, ev, rules, sign, x, best_hz, best_w, hold)
        if step is None:
            converged = True
            break
        x, best_hz, best_w = step
        moved = True
    if not moved:
        end.estimate = end.estimate and not converged
        return end
    e = ev(x[None, :])[0]
    out = ReachEnd(tuple(int(v) for v in x), float(e[COL_CORNER]), space.values(x), [], not converged,
                   curve_summary(ev, e, own=ev.own), best_hz, True, end.allow_stop_db, end.allow_peak_db)
    _bound_as_held(space, ev, rules, sign, out, best_w)
    attach(out.curve, best_w)
    return out


def _bound_as_held(space: Space, ev: Evaluator, rules: Rules, sign: float, end: ReachEnd, w: dict[str, Any]) -> None:
    """``end``'s bounds (:func:`_bounds_towards`) under the tightening its check across the
    printer's spread ``w`` takes (the constraints as they hold it), and that tightening; the
    evaluator's is given back as it was."""
    stop, peak = allowance(w)
    given = (ev.allow_stop_db, ev.allow_peak_db)
    ev.allow_stop_db, ev.allow_peak_db = stop, peak
    try:
        end.bound_by = _bounds_towards(space, ev, rules, np.array(end.row), lower=sign > 0)
    finally:
        ev.allow_stop_db, ev.allow_peak_db = given
    end.allow_stop_db, end.allow_peak_db = [float(v) for v in stop], float(peak)


def _at_target(space: Space, ev: Evaluator, end: ReachEnd) -> ReachEnd:
    """A held end's curve summary at the target it states (its stop bands at that target's
    fractions, as its check across the printer's spread took them), the check attached."""
    there = Evaluator(space, dataclasses.replace(ev.target, corner_hz=float(end.target_hz)), ev.objective,
                      printed=ev.printed)
    w = end.curve.get("printer_spread")
    end.curve = curve_summary(there, there(np.array([end.row]))[0])
    if w is not None:
        attach(end.curve, w)
    return end


#: steps of the walk from an end that does not hold to a neighbour that does (:func:`_repaired`)
REPAIR_STEPS = 6


def _deficit(w: dict[str, Any]) -> float:
    """How far a check across the printer's spread is from holding [dB]: its constraints'
    shortfalls at the worse end, summed (inf: a cavity cures shut)."""
    if w.get("cures_shut"):
        return math.inf
    out = sum(max(-(sb["worst_printer_margin_db"] if sb["worst_printer_margin_db"] is not None else -math.inf), 0.0)
              for sb in w["stopbands"])
    if w["peak"] is not None:
        m = w["peak"]["worst_printer_peak_margin_db"]
        out += max(-(m if m is not None else -math.inf), 0.0)
    return out


def _repaired(space: Space, ev: Evaluator, rules: Rules, sign: float, end: ReachEnd, hold) -> ReachEnd | None:
    """An end whose design does not hold after every tightening, stepped inward to a
    neighbour that does: among its printable neighbours (:func:`_neighbours`), those
    predicted to hold (:func:`_predicted`, with the spread at the end) in the order of
    their predicted target, the farthest first, :data:`REFINE_CHECKS` of them checked
    (:func:`_held_target`); none holds: the walk moves to the one checked that came
    nearest to holding (:func:`_deficit` at its window's inner target, where the stop bands
    are easiest), never back, up to :data:`REPAIR_STEPS` steps. None: no design on the walk
    holds."""
    x = np.array(end.row, int)
    w = end.curve["printer_spread"]
    outer = "lo" if sign > 0 else "hi"
    seen = {tuple(int(t) for t in x)}
    for _ in range(REPAIR_STEPS):
        cand = _neighbours(space, x)
        e = ev(cand)
        pred = _predicted(ev, e, w, sign)
        fin = np.isfinite(pred)
        with np.errstate(invalid="ignore"):
            order = np.concatenate([np.nonzero(fin)[0][np.argsort(sign * pred[fin], kind="stable")],
                                    np.nonzero(~fin & np.isfinite(e[:, COL_CORNER]))[0]])
        checks, nearest = 0, None
        for i in order:
            row = tuple(int(t) for t in cand[i])
            if checks >= REFINE_CHECKS or row in seen and checks:
                break
            if row in seen or not rules.ok(row):
                continue
            checks += 1
            c = float(e[i, COL_CORNER])
            got = _held_target(hold, row, c, c * ev.own_scale[outer], sign)
            if got is not None:
                out = ReachEnd(row, c, space.values(row), [], True, curve_summary(ev, e[i], own=ev.own),
                               got[0], True, [0.0] * len(ev.stops), 0.0)
                attach(out.curve, got[1])
                return out
            at = hold(row, c * ev.own_scale["lo"])
            if nearest is None or _deficit(at) < nearest[0]:
                nearest = (_deficit(at), row, at)
        if nearest is None or not math.isfinite(nearest[0]):
            return None
        x, w = np.array(nearest[1], int), nearest[2]
        seen.add(nearest[1])
    return None


def _neighbours(space: Space, x: np.ndarray) -> np.ndarray:
    rows = [_box(space, x, most=2)]
    for d in range(space.k):
        for s in (2, 4, 8, 16, 32, 64):
            for sgn in (-1, 1):
                y = x.copy()
                y[d] += sgn * s
                rows.append(y[None, :])
    rows = space.clip(np.vstack(rows))
    rows = np.unique(rows, axis=0)
    return rows[np.any(rows != x[None, :], axis=1)]


def _predicted(ev: Evaluator, e: np.ndarray, w: dict[str, Any], sign: float) -> np.ndarray:
    """The outermost target of each evaluated row's window at which it is predicted to hold
    across the printer's spread (NaN: nowhere), to first order: its margins as given less
    what the spread took of each constraint at a nearby design (``w``), a stop band's margin
    taken linear in log(frequency) between the window's ends (its columns at the least and
    the greatest target it serves). The least end's outer target is its least."""
    stop, peak = allowance(w)
    c = e[:, COL_CORNER]
    lo, hi = c * ev.own_scale["lo"], c * ev.own_scale["hi"]
    m_lo, m_hi = ev.margins(e, own="lo"), ev.margins(e, own="hi")
    with np.errstate(invalid="ignore", divide="ignore"):
        ok = np.isfinite(c) & (m_lo[:, 0] >= peak) & (m_lo[:, 1] >= 0) & (m_lo[:, 2] >= 0)
        a, b = m_lo[:, 3:] - stop[None, :], m_hi[:, 3:] - stop[None, :]
        if sign > 0:
            return np.where(ok & np.all(a >= 0, axis=1), lo, np.nan)
        u = np.where(b >= 0, 1.0, np.where(a < 0, np.nan, a / (a - b)))  # where each crosses zero
        u = u.min(axis=1) if u.shape[1] else np.ones(len(e))
        return np.where(ok & np.isfinite(u), lo * (hi / lo) ** u, np.nan)


def _refine_step(space: Space, ev: Evaluator, rules: Rules, sign: float, x: np.ndarray, best_hz: float,
                 best_w: dict[str, Any], hold):
    """One step of :func:`_refined`: the neighbour of ``x`` with a held target beyond
    ``best_hz``, tried in the order of their predicted one (:func:`_predicted`), the
    farthest first; its target and check; None: none."""
    cand = _neighbours(space, x)
    e = ev(cand)
    pred = _predicted(ev, e, best_w, sign)
    with np.errstate(invalid="ignore"):
        idx = np.nonzero(np.isfinite(pred) & (sign * pred < sign * best_hz * (1.0 - sign * 1e-6)))[0]
    checks = 0
    for i in idx[np.argsort(sign * pred[idx], kind="stable")]:
        if checks >= REFINE_CHECKS:
            break
        if not rules.ok(cand[i]):
            continue
        checks += 1
        c = float(e[i, COL_CORNER])
        got = _held_target(hold, tuple(int(v) for v in cand[i]), c, c * ev.own_scale["lo" if sign > 0 else "hi"],
                           sign, beyond_hz=best_hz * (1.0 + 1e-6) if sign < 0 else None)
        if got is not None and sign * got[0] < sign * best_hz:
            return cand[i].copy(), got[0], got[1]
    return None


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
    if lo.holds is False or hi.holds is False:  # (an end that does not hold is stepped inward from the other's)
        held = (", held across the printer's spread where an end says so (an end that does not hold says what "
                "it misses there)") if lo.holds or hi.holds else (
                ", on the nominal printed part: no design found holds across the printer's spread (each end says what "
                "it misses there)")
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
    checks = [rule_text(b, inner=True) for b in e.bound_by if b.startswith("trust:")]
    bounds = [rule_text(b) for b in e.bound_by if not b.startswith("trust:")]
    if checks:  # the trust region once, with every check that bounds the end, where the first stood
        at = next(i for i, b in enumerate(e.bound_by) if b.startswith("trust:"))
        sep = "; " if any(", " in c for c in checks) else ", "
        bounds.insert(at, f"the model's trust region ({sep.join(checks)})")
    if e.holds is not None:
        tight = [x for x in (e.allow_stop_db or []) + [e.allow_peak_db] if x > 0]
        inward = ("" if e.stepped_inward_from_hz is None else
                  f"; stepped inward from {e.stepped_inward_from_hz:.4g} Hz, whose design did not hold")
        bounds.append("the printer's spread (" + (f"held with up to {max(tight):.2f} dB taken at its worse end"
                                                  if tight else "held at its worse end") + f"{inward})"
                      if e.holds else f"the printer's spread, which it does not hold at its worse end ({_missed(e)})")
    return [f"{label} {stated_hz(e, label == 'lowest')} Hz{est}: served within {tol} % by the -3 dB point "
            f"{e.corner_hz:.5g} Hz of {_values_text(e.values)}",
            f"  bound by {_and(bounds)}"]


def _missed(e: ReachEnd) -> str:
    """What an end's design gives at the worse end of the printer's spread, for the
    constraints it misses there."""
    w = e.curve.get("printer_spread", {})
    if w.get("cures_shut"):
        return f"a cavity cures shut at {w['cures_shut']}"
    parts = [f"{sb['worst_printer_db']:.3g} dB at {sb['freq_hz']:.4g} Hz, {sb['worst_printer_margin_db']:+.2f} dB "
             "from its limit" for sb in w.get("stopbands", ())
             if sb["worst_printer_db"] is not None and sb["worst_printer_margin_db"] < 0]
    pk = w.get("peak")
    if pk is not None and (pk["worst_printer_peak_margin_db"] or 0.0) < 0:
        parts.append(f"a peak of {pk['worst_printer_peak_db']:+.3g} dB, {pk['worst_printer_peak_margin_db']:+.2f} dB "
                     "from its limit")
    return "; ".join(parts) or "no level"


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
