"""The Pareto front of inverse design: objective against target measure (``--pareto``)."""

from __future__ import annotations

import math

import numpy as np

from pcprint.inverse.evaluate import Candidate, Evaluator, _candidate
from pcprint.inverse.rules import MAX_LAZY_CHECKS, Rules
from pcprint.inverse.space import Space

def _pareto(space: Space, ev: Evaluator, rules: Rules, rows: np.ndarray, e: np.ndarray) -> list[Candidate]:
    """Printable candidates no other evaluated printable candidate beats on both the
    target measure and the objective (walked in measure order; rules checked lazily)."""
    m = np.where(ev.violation(e) > 0, np.inf, ev.measure(e))
    order = np.lexsort((e[:, 2], m))
    front: list[Candidate] = []
    best = math.inf
    spent = 0
    for i in order:
        if not np.isfinite(m[i]):
            break
        if e[i, 2] < best:
            spent += 1
            if spent > MAX_LAZY_CHECKS:
                break
            if rules.ok(rows[i]):
                front.append(_candidate(space, ev, rows[i]))
                best = e[i, 2]
    return front
