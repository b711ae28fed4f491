"""The search of inverse design, step by step (:func:`search`): a seeded random sample of
the grid, projected onto the target, evaluated in one batch; the best printable samples
polished by the local search; the candidates on target ranked (and, under
``--max-spread-pct``/``--robust``, filtered by their printer interval); the reachable
range when none is on target; the Pareto front of what was evaluated."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from pcprint.design import Design
from pcprint.errors import SpecError
from pcprint.inverse.evaluate import COL_OBJ, OBJECTIVES, Candidate, Evaluator, _candidate
from pcprint.inverse.local import _polish, _polish_many, _project
from pcprint.inverse.pareto import _pareto
from pcprint.inverse.printer_worst import Holder, allowance
from pcprint.inverse.rank import _prefer_closest, _ranked
from pcprint.inverse.reach import _no_design_meets, _nothing_printable, _unreachable_error, beyond_end, reach_range
from pcprint.inverse.robust import Spread, _within_spread
from pcprint.inverse.rules import MAX_LAZY_CHECKS, Rules, binding_rules, margin_bound
from pcprint.inverse.space import Free, Space, _values_text
from pcprint.inverse.target import Target, TargetError

__lazy_modules__ = ["pcprint.checks", "pcprint.slicing.fast"]
import pcprint.checks as checks
import pcprint.slicing.fast as fast

#: what ``--geometry`` may say: the part as printed, or the CAD
GEOMETRIES = ("printed", "cad")


def printed_geometry(base: Design, profile):
    """The as-printed mapping of the search (``--geometry printed``); a --from spec the
    exposure model cannot print (no resin of the library, a horizontal axis) is refused at
    its field, naming ``--geometry cad``."""
    if base.print.orientation != "axis-vertical":
        raise base.spec_error("print.orientation", f"{base.print.orientation} cannot be sliced",
                              "axis-vertical (pcprint slices a part standing on its axis), or --geometry cad")
    geometry = fast.PrintedGeometry(profile)
    try:
        geometry.model(base)
    except SpecError as exc:
        raise SpecError(exc.message, file=exc.file, line=exc.line, col=exc.col, path=exc.path,
                        expected="a resin of the library (pcprint resins; --set resin=NAME), or --geometry cad to "
                        "search on the CAD") from None
    return geometry


#: designs drawn in the global stage
DEFAULT_SAMPLES = 800


@dataclass
class SearchResult:
    """The ranked printable candidates (best first) and what the search measured."""

    space: Space
    target: Target
    objective: str
    candidates: list[Candidate]
    pareto: list[Candidate]
    evaluated: int
    rules_checked: int
    seconds: float
    rules: Rules = field(repr=False)
    evaluator: Evaluator = field(repr=False)
    #: the least objective on target; the winner's is within CLOSE_OBJECTIVE of it (the
    #: closest to the target of those)
    least_objective: float | None = None
    #: what the rules' margin costs the winner (:class:`MarginCost`; None: no margin)
    margin_cost: "MarginCost | None" = None
    #: the constraints on the curve were held across the printer's spread (:mod:`printer_worst`)
    held: bool = False

    def binding(self, cand: Candidate) -> list[str]:
        return binding_rules(self.space, self.rules, np.array(cand.row))


def search(base: Design, frees: Sequence[Free], target: Target, *, objective: str = "diameter", profile=None,
           seed: int = 0, samples: int = DEFAULT_SAMPLES, allow_warnings: bool = False, top: int = 1,
           starts: int = 4, margin_pct: float = 0.0,
           trust: str = "any", max_spread_pct: float | None = None, robust: bool = False,
           spread: Spread | None = None, geometry: str = "cad",
           should_stop: Callable[[], bool] | None = None) -> SearchResult:
    """Search the free fields of ``base`` for printable designs that reach ``target``,
    best first (the least ``objective`` on target; the least RMS error for a match).

    Raises :class:`TargetError` (exit 1) when no printable design in the ranges reaches
    it, naming the reachable range and what bounds it.

    ``max_spread_pct``: the winner candidates are only those whose corner's 95 % interval
    under the printer's dimensional tolerance is at most this wide [% of the corner];
    ``robust``: the narrowest of them wins (:func:`_within_spread`); both need ``spread``, the
    interval's printer part handed down by the caller (the calibration room is not imported
    here: :func:`pcprint.api.design` passes :mod:`pcprint.calibrate.uncertainty`'s).

    ``geometry``: ``"printed"`` runs the model on each candidate as the printer makes it
    (:class:`pcprint.slicing.fast.PrintedGeometry`: its gaps and spans after the spot's and
    the cure's growth), so the target, the stop bands and the peak limit hold for the
    printed part; ``"cad"`` on the CAD geometry.

    ``should_stop`` (a callable answering a bool) is asked before every batch of the model,
    in every stage: true raises :class:`pcprint.inverse.evaluate.SearchStopped` (a page
    whose client has gone stops its search mid-stage)."""
    kw = dict(objective=objective, profile=profile, seed=seed, samples=samples, allow_warnings=allow_warnings, top=top,
              starts=starts, trust=trust, spread=spread, geometry=geometry, should_stop=should_stop)
    keep: dict = {}
    try:
        res = _search(base, frees, target, margin_pct=margin_pct, max_spread_pct=max_spread_pct, robust=robust,
                      keep=keep, **kw)
    except TargetError as exc:
        if margin_pct <= 0 or getattr(exc, "names_margin", False):
            raise
        edge = _at_edge(base, frees, target, kw, keep.get("evaluator"))
        raise _with_margin_line(exc, margin_pct, edge and edge[1], objective, printed=geometry == "printed") from None
    if margin_pct > 0:
        res.margin_cost = _margin_cost(res, base, frees, kw, margin_pct, spread_filtered=max_spread_pct is not None
                                       or robust)
    return res


@dataclass
class MarginCost:
    """What the rules' margin (``--margin-pct``) costs the winner: the rules it sits on through
    the margin only (``bound_by``), and when there are any, the search at ``--margin-pct 0``
    on the same evaluations (``edge``: its winner, or the margin's own when that is no worse;
    ``edge_binding``: the rules it sits on; ``edge_breaks``: those the printer's 95 %
    dimensional tolerance breaks on it, :meth:`Rules.tolerance_breaks`); ``why_not``: why
    no such search was run."""

    margin_pct: float
    bound_by: list[str]
    edge: Candidate | None = None
    edge_binding: list[str] = field(default_factory=list)
    edge_breaks: list[dict[str, Any]] = field(default_factory=list)
    why_not: str | None = None
    seconds: float = 0.0
    #: the margin's search held the constraints across the printer's spread (the printed part
    #: with a margin): ``--margin-pct 0`` holds them on the nominal part only, so the cost
    #: stated is of both
    held: bool = False


def _margin_cost(res: SearchResult, base: Design, frees: Sequence[Free], kw: dict, margin_pct: float, *,
                 spread_filtered: bool) -> MarginCost:
    """:class:`MarginCost` of ``res``'s winner: the search at ``--margin-pct 0`` (no printer's
    spread held, as that option asks) when the winner sits on a limit of the margin."""
    t0 = time.perf_counter()
    win = res.candidates[0]
    bound = margin_bound(res.space, res.rules, np.array(win.row))
    if not bound:
        return MarginCost(margin_pct, [], why_not="the winner sits on no limit of the margin")
    if spread_filtered:
        return MarginCost(margin_pct, bound, why_not="not compared under --max-spread-pct or --robust (the "
                          "printer's interval of every candidate would be needed again)")
    ev = res.evaluator
    saved = (ev.allow_stop_db.copy(), ev.allow_peak_db)
    try:
        edge = _at_edge(base, frees, res.target, kw, ev)
    finally:
        ev.allow_stop_db, ev.allow_peak_db = saved
    if edge is None:  # (the margin's winner passes at 0 too: not expected)
        return MarginCost(margin_pct, bound, why_not="the search at --margin-pct 0 found none on target")
    edge_res, best = edge
    if _better_or_equal(win, best, res.target.kind):
        best = win  # the margin's winner passes at 0 too: the margin cost nothing the search found
    return MarginCost(margin_pct, bound, best, edge_res.binding(best), edge_res.rules.tolerance_breaks(best.row),
                      seconds=time.perf_counter() - t0, held=res.held)


def margin_cost_dict(cost: MarginCost | None, winner: Candidate, rules: Rules, kind: str, objective: str
                     ) -> dict[str, Any] | None:
    """The JSON of :class:`MarginCost` for the verified ``winner`` (the search's closed form on
    both sides): ``margin_pct``, ``bound_by``, ``compared`` (whether the search at
    ``--margin-pct 0`` was run; ``why_not`` when not), ``held`` (the margin's search held the
    constraints across the printer's spread, which ``--margin-pct 0`` does not: the cost is of
    both), ``winner_tolerance_breaks`` (the rules
    the printer's 95 % tolerance breaks on the winner), and when compared ``at_margin_0``
    (its ``values``, ``corner_hz``, ``rms_db``, objective, ``binding``, ``tolerance_breaks``)
    and ``cost`` (``rms_db`` for a match, the objective's ``value``, ``unit`` and ``pct`` for
    a corner target: what the margin adds; 0 when the margin's winner is no worse)."""
    if cost is None:
        return None
    out: dict[str, Any] = {"margin_pct": cost.margin_pct, "bound_by": cost.bound_by, "compared": cost.edge is not None,
                           "held": cost.held, "winner_tolerance_breaks": rules.tolerance_breaks(winner.row)}
    if cost.edge is None:
        out["why_not"] = cost.why_not
        return out
    edge = cost.edge if not _better_or_equal(winner, cost.edge, kind) else winner
    d = edge.to_dict(objective)
    out["at_margin_0"] = {"values": d["values"], "corner_hz": edge.corner_hz, "rms_db": edge.rms_db,
                          objective: edge.objective, "binding": cost.edge_binding if edge is cost.edge else None,
                          "tolerance_breaks": cost.edge_breaks if edge is cost.edge else out["winner_tolerance_breaks"],
                          "same_as_winner": edge is winner}
    if kind == "match":
        out["cost"] = {"rms_db": winner.rms_db - edge.rms_db}
    else:
        out["cost"] = {"value": winner.objective - edge.objective, "unit": OBJECTIVES[objective],
                       "pct": 100.0 * (winner.objective / edge.objective - 1.0)}
    out["seconds"] = cost.seconds
    return out


def _breaks_text(breaks) -> str:
    if not breaks:
        return "no rule"
    return ", ".join(f"{b['rule']} ({b['field']} {b['direction']}{b['change_mm']:.3g} mm)" for b in breaks)


def margin_lines(cost: dict | None, kind: str, minimize: str, unit: str) -> list[str]:
    """The summary's line on the margin's cost (:func:`margin_line`), for a winner that sits on
    a limit of the margin; none otherwise."""
    return [margin_line(cost, kind, minimize, unit)] if cost is not None and cost["bound_by"] else []


def margin_line(cost: dict, kind: str, minimize: str, unit: str) -> str:
    """The summary's line on what the margin costs the winner (the JSON's ``margin_cost``,
    for a winner that sits on a limit of the margin)."""
    m = f"--margin-pct {cost['margin_pct']:g}"
    on = f"the winner sits on {', '.join(cost['bound_by'])} through the margin"
    zero = "--margin-pct 0 (sizes at the rules' edge" + ("; the stop bands and the peak limit held on the nominal printed "
                                                         "part only)" if cost.get("held") else ")")
    if not cost["compared"]:
        return f"margin: {on}; {cost['why_not']}"
    edge = cost["at_margin_0"]
    if edge["same_as_winner"]:
        return (f"margin: {on}; the search at --margin-pct 0 finds nothing better (the printer's 95 % tolerance "
                f"breaks {_breaks_text(edge['tolerance_breaks'])} on the winner)")
    if kind == "match":
        what = f"{cost['cost']['rms_db']:.3g} dB RMS: {zero} gives {edge['rms_db']:.3g} dB"
    else:
        what = (f"{cost['cost']['value']:.3g} {unit} of {minimize} ({cost['cost']['pct']:+.1f} %): {zero} "
                f"gives {edge[minimize]:.4g} {unit}")
    return (f"margin: {m} costs {what} (the search's closed form) with "
            + ", ".join(f"{k} = {_v(v)}" for k, v in edge["values"].items())
            + f"; there the printer's 95 % tolerance breaks {_breaks_text(edge['tolerance_breaks'])}"
            + f" (on the winner: {_breaks_text(cost['winner_tolerance_breaks'])})")


def _v(v) -> str:
    return v if isinstance(v, str) else f"{v:g}"


def _better_or_equal(a: Candidate, b: Candidate, kind: str) -> bool:
    """Whether ``a`` is at least as good as ``b``: the RMS error of a match, else the objective."""
    return (a.rms_db <= b.rms_db) if kind == "match" else (a.objective <= b.objective)


def _at_edge(base: Design, frees: Sequence[Free], target: Target, kw: dict, ev: Evaluator | None
             ) -> tuple[SearchResult, Candidate] | None:
    """The search at ``--margin-pct 0`` on an earlier search's evaluations ``ev`` (that of a
    winner on a limit of the margin, or of a target refused under it): its result and winner,
    None when it finds none on target."""
    if ev is None:
        return None
    try:
        edge = _search(base, frees, target, **{**kw, "top": 1}, margin_pct=0.0, max_spread_pct=None, robust=False,
                       evaluator=ev, reach=False)
    except TargetError:
        return None
    return edge, edge.candidates[0]


def _with_margin_line(exc: TargetError, margin_pct: float, edge: Candidate | None, objective: str, *,
                      printed: bool) -> TargetError:
    """``exc`` with the margin's line: what ``--margin-pct 0`` finds (its design on target, or
    none), since the margin may be what puts the target out of reach."""
    keeps = f"every free size here keeps a {margin_pct:g} % margin from every rule (--margin-pct {margin_pct:g})"
    if edge is None:
        why = f"{keeps}; the search at --margin-pct 0 finds no design on target either"
    else:
        got = (f"-3 dB point {edge.corner_hz:.5g} Hz" if edge.corner_hz is not None else "")
        held = ", the constraints held on the nominal printed part only" if printed else ""
        why = (f"{keeps}: --margin-pct 0 (designs at the rules' edge{held}) reaches it with "
               f"{_values_text(edge.values)} ({got})")
    err = (TargetError(str(exc), [*exc.details, "margin: " + why]) if exc.details else TargetError(f"{exc}; {why}"))
    err.reach = getattr(exc, "reach", None)
    if err.reach is not None:
        err.reach = {**err.reach, "at_margin_0": None if edge is None else
                     {"values": edge.to_dict(objective)["values"], "corner_hz": edge.corner_hz}}
    return err


def _start_rows(space: Space, ev: Evaluator, rules: Rules, rows: np.ndarray, e: np.ndarray, target: Target, *,
                starts: int, trust: str, base: Design) -> tuple[list, bool]:
    """The search's starts, and whether the from-spec is one only as the fallback: the best
    printable samples, for a corner target with the target relaxed tenfold (the local search
    gets them on target), those that meet the constraints on the curve first."""
    sc = ev.score(e)
    if target.kind == "corner":
        m = ev.measure(e)
        bad = ev.violation(e)
        near = m <= 10.0 * target.tolerance_pct
        sc = np.where(near & (bad == 0), e[:, COL_OBJ], np.where(near, 1e8 + bad, 1e9 + m))
    start_rows = []
    for i in np.argsort(sc, kind="stable"):
        if len(start_rows) >= starts or rules.checked > MAX_LAZY_CHECKS:
            break
        if rules.ok(rows[i]):
            start_rows.append(rows[i])
    if not start_rows and trust == "inside" and rules.ok(space.nearest(base)):
        # the trust region is a small part of the box: the from-spec itself starts the search
        return [space.nearest(base)], True
    return start_rows, False


def _holder(ev: Evaluator, profile, spread: Spread | None, start_rows: list, margin_pct: float) -> Holder | None:
    """With a margin on the printed part, what holds the stop bands and the peak limit across
    the printer's spread too: the search runs with them tightened by what the spread takes
    of them at the best start, and the ranked candidates are checked one by one (_held)."""
    if ev.printed is None or margin_pct <= 0 or spread is None or spread.exposure_spreads is None:
        return None
    holder = Holder(ev, profile, spread)
    if start_rows:
        w = holder.of(start_rows[0])
        if not w.get("cures_shut"):
            stop, peak = allowance(w)
            ev.allow_stop_db, ev.allow_peak_db = 1.1 * stop, 1.1 * peak
    return holder


def _search(base: Design, frees: Sequence[Free], target: Target, *, objective: str, profile, seed: int, samples: int,
            allow_warnings: bool, top: int, starts: int, margin_pct: float, trust: str, max_spread_pct: float | None,
            robust: bool, spread: Spread | None, geometry: str, should_stop: Callable[[], bool] | None = None,
            evaluator: Evaluator | None = None, reach: bool = True, keep: dict | None = None) -> SearchResult:
    """:func:`search` itself; ``evaluator``: an earlier search's on the same space, target and
    geometry, whose cached evaluations this one reuses (its tightening set to none);
    ``reach`` False: no reachable range when none is on target (a plain TargetError);
    ``keep`` gets the evaluator as ``keep["evaluator"]`` (for a search after a refusal)."""
    if (max_spread_pct is not None or robust) and spread is None:
        raise ValueError("max_spread_pct and robust need spread (the printer part of the corner interval)")

    t0 = time.perf_counter()
    if objective not in OBJECTIVES:
        raise SpecError(f"unknown objective {objective!r}", file="--minimize", expected="one of " + ", ".join(OBJECTIVES))
    space = Space(base, frees)
    profile = checks.resolve_profile(base, profile)
    rules = Rules(space, profile, allow_warnings=allow_warnings, margin_pct=margin_pct, trust=trust)
    ev = evaluator or Evaluator(space, target, objective,
                                printed=printed_geometry(base, profile) if geometry == "printed" else None)
    ev.allow_stop_db, ev.allow_peak_db = np.zeros(len(ev.stops)), 0.0
    ev.should_stop = should_stop
    if keep is not None:
        keep["evaluator"] = ev
    rng = np.random.default_rng(seed)
    rows = np.vstack([space.nearest(base)[None, :], space.sample(rng, samples)])
    rows = np.unique(rows, axis=0)
    if target.kind == "corner":
        rows = np.unique(np.vstack([rows, _project(space, ev, rows, math.log(target.corner_hz))]), axis=0)
    e = ev(rows)
    log_target = math.log(target.corner_hz) if target.kind == "corner" else None

    def score(evs):
        return ev.score(evs)

    early = _holder(ev, profile, spread, [], margin_pct) if target.kind == "corner" else None
    memo: dict = {}
    if beyond_end(space, ev, rules, e, starts=starts, hold=early.at if early else None, memo=memo):
        # far from every design drawn and beyond the reach's end on its side: the range, for
        # the message, without the main search
        lo, hi = _reach(space, ev, rules, profile, early, rows, memo=memo)
        raise _unreachable_error(space, ev, rules, target, profile, lo, hi)
    start_rows, fallback = _start_rows(space, ev, rules, rows, e, target, starts=starts, trust=trust, base=base)
    if not start_rows and target.kind == "match":
        raise _nothing_printable(space, rules, rows, profile)
    holder = _holder(ev, profile, spread, start_rows, margin_pct)
    if start_rows:  # (none near a corner target: the reach search below says why)
        # each start is polished with moves alone; the best of them then to the end (boxes too)
        quick = _polish_many(space, ev, rules, start_rows, score, log_target=log_target)
        q_ev = ev(np.array(quick))
        q_sc = score(q_ev)
        if not ((fallback or trust == "inside") and target.kind == "corner"
                and ev.measure(q_ev).min() > 10.0 * target.tolerance_pct):
            # inside the trust region, starts that moves alone do not bring within ten tolerances
            # of the target are not polished on (the region's edge stops them: seconds for nothing)
            _polish(space, ev, rules, quick[int(np.argmin(q_sc))], score, log_target=log_target)

    ranked = _ranked(space, ev, rules, top)
    if not ranked and holder is not None:
        # none on target meets the tightened constraints: those that meet them as given are
        # checked one by one (_held), and the reach is the nominal part's
        ev.allow_stop_db, ev.allow_peak_db = np.zeros(len(ev.stops)), 0.0
        ranked = _ranked(space, ev, rules, top)
    if not ranked and target.kind == "corner" and not reach:
        raise TargetError(f"no printable design within {target.tolerance_pct:g} % of {target.corner_hz:g} Hz found")
    if not ranked and target.kind == "corner":
        # the reachable range by optimisation; a target inside it is searched again from
        # the designs at its ends
        lo, hi = _reach(space, ev, rules, profile, holder, rows)
        if lo.target_hz <= target.corner_hz <= hi.target_hz:
            ranked = _from_ends(space, ev, rules, (lo, hi), score, log_target, top)
        if not ranked:
            raise _unreachable_error(space, ev, rules, target, profile, lo, hi)
    if not ranked:
        raise TargetError(f"no printable design within these ranges on {profile.name} meets "
                          f"{target.describe_constraints()}; relax --stopband or --max-peak-db, or free another field")
    least = ranked[0].objective
    ranked = _prefer_closest(space, ev, rules, ranked, log_target)
    if holder is not None:
        try:
            ranked, least = _held(space, ev, rules, ranked, holder, top, log_target, score, least, margin_pct)
        except TargetError as exc:
            if target.kind != "corner":
                raise
            ranked, least = _held_from_reach(space, ev, rules, profile, holder, rows, score, log_target, top, exc)
    if max_spread_pct is not None or robust:
        ranked = _within_spread(space, ev, rules, ranked, max_spread_pct, profile, top, target, spread, robust=robust)
        if holder is not None:
            held = [c for c in ranked if holder(c)]
            if not held:
                raise _not_held(ev, holder, ranked[0], margin_pct)
            ranked = held
    all_rows = np.array(list(ev.cache), int)
    pareto = _pareto(space, ev, rules, all_rows, ev(all_rows))
    return SearchResult(space, target, objective, ranked, pareto, ev.evaluated, rules.checked,
                        time.perf_counter() - t0, rules, ev, least_objective=least, held=holder is not None)


#: rounds of the search with the constraints on the curve tightened by what the printer's
#: spread took of them on the last best candidate
HOLD_ROUNDS = 4


def _reach(space: Space, ev: Evaluator, rules: Rules, profile, holder: Holder | None, rows: np.ndarray,
           memo: dict | None = None):
    """The reachable range (:func:`reach_range`); with a ``holder``, each end held across
    the printer's spread at the target it serves (the same check the ranked candidates
    pass), so that the range stated is the held search's, searched from the constraints as
    given (the evaluator's tightening is set to none first: the ends do not depend on what
    the search before tightened). Exit 1 when nothing is printable or meets the constraints."""
    hold = None
    if holder is not None:  # held from the constraints as given: the same ends whatever the search tightened
        hold = holder.at
        ev.allow_stop_db, ev.allow_peak_db = np.zeros(len(ev.stops)), 0.0
    reach = reach_range(space, ev, rules, profile, hold=hold, memo=memo)
    if reach is None and not any(not bad for bad in rules.cache.values()):
        raise _nothing_printable(space, rules, rows, profile)
    if reach is None:
        raise _no_design_meets(space, ev, rules, ev.target, profile)
    return reach


def _from_ends(space: Space, ev: Evaluator, rules: Rules, ends, score, log_target: float, top: int
               ) -> list[Candidate]:
    """The search polished again from the designs at the reach's ends, for a target inside
    the range (the nearer end first, the other only when that finds none on target); a held
    range's search runs under the tightening its nearer end was found under (the one that
    made that end hold)."""
    lo, hi = ends
    near = lo if abs(log_target - math.log(lo.target_hz)) <= abs(log_target - math.log(hi.target_hz)) else hi
    if near.holds is not None:
        ev.allow_stop_db = np.array(near.allow_stop_db, float)
        ev.allow_peak_db = near.allow_peak_db
    for end in (near, hi if near is lo else lo):  # (a target just inside an end: its own neighbourhood)
        _polish(space, ev, rules, np.array(end.row), score, log_target=log_target, max_iter=80)
        ranked = _ranked(space, ev, rules, top)
        if ranked:
            return ranked
    return []


def _held_from_reach(space: Space, ev: Evaluator, rules: Rules, profile, holder: Holder, rows: np.ndarray, score,
                     log_target: float, top: int, not_held: TargetError) -> tuple[list[Candidate], float]:
    """No candidate on target holds across the printer's spread: the held reachable range
    says whether the target is in it. Outside it, the out-of-reach message with that range
    (exit 1); inside it, the search from its ends (the nearer end's own design among the
    candidates, as its check held at its end), else ``not_held``."""
    lo, hi = _reach(space, ev, rules, profile, holder, rows)
    target = ev.target
    if not lo.target_hz <= target.corner_hz <= hi.target_hz:
        raise _unreachable_error(space, ev, rules, target, profile, lo, hi)
    ranked = _prefer_closest(space, ev, rules, _from_ends(space, ev, rules, (lo, hi), score, log_target, top),
                             log_target)
    ends = [_candidate(space, ev, e.row) for e in (lo, hi)]
    ends = [c for c in ends if c.measure <= target.tolerance_pct and c.row not in {r.row for r in ranked}]
    kept = [c for c in ranked + ends if holder(c)]
    if not kept:
        raise not_held
    return kept, min(c.objective for c in kept)


def _held(space: Space, ev: Evaluator, rules: Rules, ranked: list[Candidate], holder: Holder, top: int,
          log_target: float | None, score, least: float, margin_pct: float) -> tuple[list[Candidate], float]:
    """The ranked candidates whose stop bands and peak limit hold across the printer's
    spread (:mod:`pcprint.inverse.printer_worst`), in order, and the least objective among
    those on target. When none holds, the constraints are tightened by what the spread
    took of them on the best (10 % more, the spread differs between designs), the search is
    polished again from the best starts under them (the evaluations are cached: only the
    score changes) and the new ranking checked, up to :data:`HOLD_ROUNDS` rounds."""
    for _ in range(HOLD_ROUNDS):
        kept = [c for c in ranked if holder(c)]
        if kept:
            return kept, least
        stop, peak = allowance(holder.of(ranked[0].row))
        ev.allow_stop_db = np.maximum(ev.allow_stop_db, 1.1 * stop + 0.01)
        ev.allow_peak_db = max(ev.allow_peak_db, 1.1 * peak + 0.01)
        # the starts as the first round takes them, from everything evaluated: the best near
        # the target that meet the tightened constraints, then those nearest to meeting them
        all_rows = np.array(list(ev.cache), int)
        e = ev(all_rows)
        m, bad = ev.measure(e), ev.violation(e)
        near = m <= 10.0 * ev.target.tolerance_pct if ev.target.kind == "corner" else np.ones(len(e), bool)
        first = np.where(near & (bad == 0), e[:, COL_OBJ] if ev.target.kind == "corner" else m,
                         np.where(near, 1e8 + bad, 1e9 + m))
        starts = []
        for i in np.argsort(first, kind="stable"):
            if len(starts) >= 4 or rules.checked > 4 * MAX_LAZY_CHECKS:
                break
            if rules.ok(all_rows[i]):
                starts.append(all_rows[i])
        if not starts:  # nothing printable left to start from: the best found does not hold
            break
        quick = _polish_many(space, ev, rules, starts, score, log_target=log_target)
        _polish(space, ev, rules, quick[int(np.argmin(score(ev(np.array(quick)))))], score, log_target=log_target)
        best = _ranked(space, ev, rules, top)
        if not best:
            break
        ranked, least = best, best[0].objective
        ranked = _prefer_closest(space, ev, rules, ranked, log_target)
    raise _not_held(ev, holder, ranked[0], margin_pct)


def _not_held(ev: Evaluator, holder: Holder, best: Candidate, margin_pct: float) -> TargetError:
    """Exit 1: no candidate on target holds the constraints across the printer's spread."""
    w = holder.of(best.row)
    t = ev.target
    if w.get("cures_shut"):
        got = f"a cavity of the best cures shut at {w['cures_shut']}"
    else:
        parts = [f"{sb['worst_printer_db']:.3g} dB at {sb['freq_hz']:.4g} Hz (>= {sb_.min_attenuation_db:g})"
                 for sb, sb_ in zip(w["stopbands"], ev.stops) if sb["worst_printer_db"] is not None
                 and sb["worst_printer_margin_db"] < 0]
        if w["peak"] is not None and (w["peak"]["worst_printer_peak_margin_db"] or 0.0) < 0:
            parts.append(f"a peak of {w['peak']['worst_printer_peak_db']:+.3g} dB (<= {t.max_peak_db:+g})")
        got = "the best found gives " + (", ".join(parts) or "no level") + " at its worse end"
    what = " and ".join([f"the stop band ({sb.describe(t.corner_hz)})" for sb in ev.stops]
                        + [f"the peak limit ({t.max_peak_db:+g} dB)"])
    err = TargetError(f"no printable design on target found holds {what} across the printer's spread (its "
                      f"dimensional tolerance and the exposure constants, 95 %): {got}; --margin-pct {margin_pct:g} "
                      "asks for that, --margin-pct 0 holds them on the nominal printed part only")
    err.names_margin = True
    return err
