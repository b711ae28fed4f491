"""Inverse design: from a target response to a printable spec.

The kernel of ``pcprint design`` (the API's :func:`pcprint.api.design` hands down the
steps above this room - the spec writer of :mod:`pcprint.io.designed_spec`, the build and
mesh check, the slice - and this package runs them; it never builds a mesh itself). The
steps, each in its module:

0. **The request** (:mod:`~pcprint.inverse.request`): one table of the options
   (:data:`OPTIONS`, from which the command's flags are built) and the
   :class:`DesignRequest` they make, validated when made.

1. **The space** (:mod:`~pcprint.inverse.space`). Each free field (``--free PATH=LO..HI``)
   lives on a grid, so that every candidate is exactly what a spec file can say and what
   the rules accept: counts are integers; radial sizes (gaps, walls, radii, tie diameter)
   are on a 0.01 mm grid (:data:`~pcprint.inverse.space.RADIAL_STEP_MM`); axial sizes
   (``length_mm``, ``end_cap_mm``) on the design's layer-height grid (rule
   ``print.layer_grid``); material values on a log grid, written with three significant
   digits. A candidate is a row of integer grid indices.
2. **Global** (:mod:`~pcprint.inverse.solve`, :mod:`~pcprint.inverse.evaluate`). A seeded
   random sample of the grid (``--seed``) is evaluated in one vectorised batch
   (:func:`pcprint.physics.sweep.respond_many`: the exact -3 dB search; the band response
   for ``--match``), by default on each design as printed (``--geometry printed``:
   :class:`pcprint.slicing.fast.PrintedGeometry`, docs/printing.md section 9).
3. **Rules, lazily** (:mod:`~pcprint.inverse.rules`). The spec rules of the printer
   profile (the registry's own rule functions, errors and warnings, plus the
   geometry-that-cannot-exist checks of :func:`pcprint.spec.feasibility.problems`) cost
   ~0.4 ms a design, 10x the model: they are run only on the candidates a decision needs,
   in the order of that decision (the best first), and cached.
4. **Local** (:mod:`~pcprint.inverse.local`). A pattern search on the grid from the best
   starts: single moves at several scales, each also *compensated* along every other free
   field by the field's local sensitivity of log(corner), so that a step that shrinks the
   part keeps the -3 dB point on target; when no such move improves, the whole one-step
   box around the point (3^k - 1 neighbours) is tried, so the result has no better
   printable neighbour within one grid step of every field. Before it, the global sample
   is projected onto the target (secant steps on one field per row, all rows in one
   batch). Own code, not scipy.optimize: scipy's local optimisers are continuous, while
   the candidates must stay on the spec's grid and the rules are pass/fail.
5. **The whole curve** (:mod:`~pcprint.inverse.target`). Every candidate must also meet
   the target's constraints (:class:`Target`): each stop band (by default for a corner
   target at least 20 dB of attenuation at a tenth of it), no level above
   ``max_peak_db``, and no peak or static level within ``graze_db`` of -3.01 dB (a curve
   that only grazes the level is not a corner). The score puts every design that breaks
   one behind every design that meets them all, by its shortfall in dB, so the local
   search walks towards them.
6. **Answers.** The winner (among designs within 1 % of the least objective, the closest
   to the target: :mod:`~pcprint.inverse.rank`) and the next best distinct candidates
   (``top``); under ``--max-spread-pct``/``--robust`` those whose printer interval is
   narrow enough (:mod:`~pcprint.inverse.robust`); the reachable range when the target is
   out of reach (:mod:`~pcprint.inverse.reach`: the same pattern search run for the least
   and the greatest corner from a fixed set of starts, the same in every run, its moves
   compensated along the binding constraint's boundary; :class:`TargetError`, exit 1,
   each end with its design and the rules, constraints or free ranges that bound it); the
   binding rules (those a one-step move of a free field would break) with the change that
   breaks each (:meth:`Rules.margins`); and the Pareto front of objective against target
   measure (:mod:`~pcprint.inverse.pareto`).
7. **Verified** (:mod:`~pcprint.inverse.verify`): the candidates, best first, written as
   a spec, loaded back, built and mesh-checked, judged by the trust region's
   finite-element check and (on the printed part) sliced in full, until one passes.
"""

from __future__ import annotations

from pcprint.inverse.evaluate import EDGE_DB, OBJECTIVES, Candidate, Evaluator, SearchStopped, curve_summary, limits_at_edge, objective_values
from pcprint.inverse.rank import CLOSE_OBJECTIVE, rank_reasons
from pcprint.inverse.reach import ReachEnd, reach_range
from pcprint.inverse.request import OPTIONS, DesignRequest, Option, options_table
from pcprint.inverse.robust import Spread
from pcprint.inverse.rules import Rules, binding_rules, rule_text
from pcprint.inverse.solve import DEFAULT_SAMPLES, MarginCost, SearchResult, margin_cost_dict, margin_line, margin_lines, search
from pcprint.inverse.space import PARAMS, Free, Param, Space, default_free, parse_free, pinned_paths
from pcprint.inverse.target import (DEFAULT_MAX_PEAK_DB, MATCH_POINTS, Stopband, Target, TargetError, parse_band,
                                    parse_stopbands)
from pcprint.inverse.verify import Steps, Verified, verify_candidates

__all__ = [
    "CLOSE_OBJECTIVE", "DEFAULT_MAX_PEAK_DB", "EDGE_DB", "DEFAULT_SAMPLES", "MATCH_POINTS", "OBJECTIVES", "OPTIONS", "PARAMS",
    "Candidate", "DesignRequest", "Evaluator", "Free", "Option", "Param", "ReachEnd", "Rules", "SearchResult", "SearchStopped", "Space",
    "MarginCost", "Spread", "Steps", "Stopband", "Target", "TargetError", "Verified", "binding_rules", "rule_text", "curve_summary", "default_free",
    "limits_at_edge", "margin_cost_dict", "margin_line", "margin_lines", "objective_values", "options_table", "parse_band", "parse_free", "parse_stopbands", "pinned_paths", "rank_reasons", "reach_range",
    "search", "verify_candidates",
]
