"""The local search of inverse design: a pattern search on the grid.

From the best starts (:func:`_polish`): single moves at several scales, each also
*compensated* along every other free field by the field's local sensitivity of
log(corner), so that a step that shrinks the part keeps the -3 dB point on target; when no
such move improves, the whole one-step box around the point (3^k - 1 neighbours) is
tried, so the result has no better printable neighbour within one grid step of every
field. Before it, the global sample is projected onto the target (:func:`_project`:
secant steps on one field per row, all rows in one batch). Own code, not scipy.optimize:
scipy's local optimisers are continuous, while the candidates must stay on the spec's
grid and the rules are pass/fail."""

from __future__ import annotations

import itertools
import math
from typing import Callable, Sequence

import numpy as np

from pcprint.inverse.evaluate import Evaluator
from pcprint.inverse.rules import Rules
from pcprint.inverse.space import Space

_SCALES = (1, 4, 16, 64)
#: fields each move is compensated along (those whose slope of log(corner) per step is largest)
_COMPENSATORS = 2


def _moves(space: Space, x: np.ndarray, logc: float, slopes: np.ndarray, log_target: float | None) -> np.ndarray:
    """Neighbours of ``x``: each field moved by +-scale steps, alone and (for a corner
    target) compensated along the fields with the steepest slope of log(corner) per step
    (the predicted change undone), so a step that shrinks the part stays on target."""
    out = []
    continuous = np.array([f.param.kind not in ("count", "resin") for f in space.frees])
    reach = np.where(np.isfinite(slopes) & continuous, np.abs(slopes) * (space.sizes - 1), 0.0)
    for d in range(space.k):
        comp = [c for c in np.argsort(-reach, kind="stable") if c != d and reach[c] > 1e-9][:_COMPENSATORS]
        for s in _SCALES:
            if s >= space.sizes[d]:
                break
            for sign in (-1, 1):
                y = x.copy()
                y[d] += sign * s
                out.append(y)
                if log_target is None:
                    continue
                pred = logc + slopes[d] * sign * s
                for c in comp:
                    step = (log_target - pred) / slopes[c]
                    if not np.isfinite(step) or abs(step) > space.sizes[c]:
                        continue
                    for r in {math.floor(step), math.ceil(step)}:  # both sides of the rounding
                        z = y.copy()
                        z[c] += int(r)
                        out.append(z)
    rows = space.clip(np.array(out, int)) if out else np.empty((0, space.k), int)
    return np.unique(rows, axis=0)


def _slopes(space: Space, ev: Evaluator, x: np.ndarray, steer: Callable[[np.ndarray], np.ndarray] | None = None
            ) -> np.ndarray:
    """d log(corner) (or d ``steer``) per grid step of each field, by central (or
    one-sided) differences."""
    lo = space.clip(x[None, :] - np.eye(space.k, dtype=int))
    hi = space.clip(x[None, :] + np.eye(space.k, dtype=int))
    span = (hi - lo)[np.arange(space.k), np.arange(space.k)].astype(float)
    with np.errstate(invalid="ignore", divide="ignore"):
        if steer is None:
            c_lo, c_hi = np.log(ev(lo)[:, 0]), np.log(ev(hi)[:, 0])
        else:
            c_lo, c_hi = steer(ev(lo)), steer(ev(hi))
        return np.where(span > 0, (c_hi - c_lo) / np.where(span > 0, span, 1.0), 0.0)


def _project(space: Space, ev: Evaluator, rows: np.ndarray, log_target: float, iterations: int = 2) -> np.ndarray:
    """The global sample moved onto the target: each row retunes one continuous field
    (round robin over them) by secant steps on log(corner), all rows in one batch per
    step. Returns the final rows (the caller keeps the originals too)."""
    tuners = [j for j, f in enumerate(space.frees) if f.param.kind not in ("count", "resin") and f.size > 2]
    if not tuners or not len(rows):
        return np.empty((0, space.k), int)
    n = len(rows)
    c = np.array(tuners)[np.arange(n) % len(tuners)]
    idx = np.arange(n)
    x_prev = rows.copy()
    f_prev = np.log(ev(x_prev)[:, 0])
    x_cur = rows.copy()
    delta = np.maximum((space.sizes[c] // 10), 1)
    x_cur[idx, c] = np.where(rows[idx, c] + delta < space.sizes[c], rows[idx, c] + delta, rows[idx, c] - delta)
    for _ in range(iterations):
        f_cur = np.log(ev(x_cur)[:, 0])
        dx = (x_cur[idx, c] - x_prev[idx, c]).astype(float)
        df = f_cur - f_prev
        with np.errstate(invalid="ignore", divide="ignore"):
            step = np.where((dx != 0) & np.isfinite(df) & (np.abs(df) > 1e-12), (log_target - f_cur) * dx / df, 0.0)
        step = np.clip(np.nan_to_num(step), -space.sizes[c], space.sizes[c])
        x_next = x_cur.copy()
        x_next[idx, c] = np.clip(np.round(x_cur[idx, c] + step).astype(int), 0, space.sizes[c] - 1)
        x_prev, f_prev, x_cur = x_cur, f_cur, x_next
    return x_cur


def _box(space: Space, x: np.ndarray, most: int | None = None) -> np.ndarray:
    """Every grid point within one step of ``x`` in every field at once (3^k - 1 of them),
    or with ``most``, those that move at most that many fields."""
    steps = np.array(list(itertools.product((-1, 0, 1), repeat=space.k)), int)
    moved = np.count_nonzero(steps, axis=1)
    steps = steps[(moved > 0) & (moved <= (most or space.k))]
    return np.unique(space.clip(x[None, :] + steps), axis=0)


def _polish(space: Space, ev: Evaluator, rules: Rules, x0: np.ndarray, score: Callable[[np.ndarray], np.ndarray],
            *, log_target: float | None, max_iter: int = 40, max_boxes: int = 4, prefilter: bool = True,
            report: dict | None = None, steer: Callable[[np.ndarray], np.ndarray] | None = None) -> np.ndarray:
    """Pattern search on the grid from a printable ``x0``: move to the best printable
    neighbour while the score improves; when no (compensated) single-field move does, the
    whole one-step box around the point is tried, so the result has no better printable
    neighbour within one step of every field.

    ``prefilter``: the score is the target's (:meth:`Evaluator.score`), so a design on
    target may skip the rows whose objective cannot beat it; other scores (the reach
    search) must not. ``report`` gets ``converged``: the last step found no better
    printable design in the whole one-step box (not only among the moves). ``steer``: the
    moves are compensated to hold this function of a row (e.g. the margin of the active
    constraint) at its present value, instead of log(corner) at ``log_target``."""
    x = np.array(x0, int)
    best = float(score(ev(x[None, :]))[0])
    boxes = 0
    if report is not None:
        report["converged"] = False
    for _ in range(max_iter):
        moved = False
        for kind in ("moves", "pairs", "box"):
            if kind == "moves" and steer is not None:
                g0 = float(steer(ev(x[None, :]))[0])
                slopes = _slopes(space, ev, x, steer)
                cand = _moves(space, x, g0, slopes, max(g0, 0.02) if np.isfinite(g0) else None)
            elif kind == "moves":
                c0 = ev(x[None, :])[0, 0]
                logc = math.log(c0) if log_target is not None and np.isfinite(c0) and c0 > 0 else 0.0
                slopes = _slopes(space, ev, x) if log_target is not None else np.zeros(space.k)
                cand = _moves(space, x, logc, slopes, log_target if logc else None)
            elif kind == "pairs":
                cand = _box(space, x, most=2)
            else:
                if space.k > 7 or boxes >= max_boxes:  # 3^k grows fast: the moves and pairs alone
                    break
                boxes += 1
                cand = _box(space, x)
            if prefilter:
                cand = ev.cheaper(cand, best)
            if not len(cand):
                if kind == "box" and report is not None:
                    report["converged"] = True
                continue
            sc = score(ev(cand))
            tried = 0
            for i in np.argsort(sc, kind="stable"):
                if not sc[i] < best - 1e-12 * max(abs(best), 1.0):
                    break
                tried += 1
                if tried > 40:
                    break
                if rules.ok(cand[i]):
                    x, best, moved = cand[i].copy(), float(sc[i]), True
                    break
            if moved:
                break
            if kind == "box" and report is not None and tried <= 40:
                report["converged"] = True  # no better printable design in the whole box
        if not moved:
            break
    return x



def _polish_many(space: Space, ev: Evaluator, rules: Rules, starts: Sequence[np.ndarray],
                 score: Callable[[np.ndarray], np.ndarray], *, log_target: float | None,
                 max_iter: int = 15, prefilter: bool = True) -> list[np.ndarray]:
    """:func:`_polish` with moves alone from several starts in lock step: each iteration
    evaluates the slopes of every start in one batch and their moves in another (the
    model's cost is mostly per batch, not per design)."""
    xs = [np.array(s, int) for s in starts]
    best = list(score(ev(np.array(xs))))
    active = list(range(len(xs)))
    for _ in range(max_iter):
        if not active:
            break
        slopes = {}
        if log_target is not None:
            eye = np.eye(space.k, dtype=int)
            lo = np.vstack([space.clip(xs[a][None, :] - eye) for a in active])
            hi = np.vstack([space.clip(xs[a][None, :] + eye) for a in active])
            c_lo, c_hi = ev(lo)[:, 0], ev(hi)[:, 0]
            for n, a in enumerate(active):
                sl = slice(n * space.k, (n + 1) * space.k)
                span = (hi[sl] - lo[sl])[np.arange(space.k), np.arange(space.k)].astype(float)
                with np.errstate(invalid="ignore", divide="ignore"):
                    slopes[a] = np.where(span > 0, (np.log(c_hi[sl]) - np.log(c_lo[sl])) / np.where(span > 0, span, 1.0),
                                         0.0)
        cands = {}
        for a in active:
            c0 = ev(xs[a][None, :])[0, 0]
            logc = math.log(c0) if log_target is not None and np.isfinite(c0) and c0 > 0 else 0.0
            mv = _moves(space, xs[a], logc, slopes.get(a, np.zeros(space.k)), log_target if logc else None)
            cands[a] = ev.cheaper(mv, best[a]) if prefilter else mv
        allc = np.vstack([cands[a] for a in active] + [np.empty((0, space.k), int)])
        ev(allc)  # one batch for every start's moves
        still = []
        for a in active:
            if not len(cands[a]):
                continue
            sc = score(ev(cands[a]))
            for i in np.argsort(sc, kind="stable")[:40]:
                if not sc[i] < best[a] - 1e-12 * max(abs(best[a]), 1.0):
                    break
                if rules.ok(cands[a][i]):
                    xs[a], best[a] = cands[a][i].copy(), float(sc[i])
                    still.append(a)
                    break
        active = still
    return xs
