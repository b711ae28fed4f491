"""The printer's rules on the candidates of inverse design, run lazily.

The spec rules of the printer profile (the registry's own rule functions, errors and
warnings, plus the geometry-that-cannot-exist checks of
:func:`pcprint.spec.feasibility.problems`) cost ~0.4 ms a design, 10x the model: they are
run only on the candidates a decision needs, in the order of that decision (the best
first), and cached (:class:`Rules`); under ``--trust inside`` the model's trust region
(:mod:`pcprint.physics.trust`) counts as a rule. The binding rules of a design are those a
one-step move of a free field would break (:func:`binding_rules`), with the change that
breaks each (:meth:`Rules.margins`)."""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from pcprint.design import Design
from pcprint.inverse.space import Space, _g

from pcprint.physics import trust as physics_trust
from pcprint.spec import feasibility

__lazy_modules__ = ["pcprint.checks", "pcprint.checks.registry"]
import pcprint.checks as checks
import pcprint.checks.registry as registry

#: rule checks one Pareto front or reach search may spend
MAX_LAZY_CHECKS = 400
#: the changes [%] :meth:`Rules.margins` tries, least first, before bisecting below the
#: first that breaks a rule
MARGIN_LADDER_PCT = (2.0, 5.0, 10.0, 20.0, 35.0, 50.0)


class Rules:
    """The printer's spec rules and the feasibility checks on one candidate, cached by row.

    ``failures(row)`` is the sorted tuple of rule ids (and ``geometry:<path>`` for geometry
    that cannot exist) the candidate breaks; () means printable. Warnings count unless
    ``allow_warnings``; info rules never do."""

    def __init__(self, space: Space, profile, *, allow_warnings: bool = False, margin_pct: float = 0.0,
                 trust: str = "any"):
        self.trust = trust  # "inside": outside the model's trust region counts as a failure
        self.space = space
        self.profile = profile
        self.margin_pct = margin_pct
        self.rules = [r for r in checks.RULES.values() if r.kind == "spec" and r.severity != "info"
                      and (r.severity == "error" or not allow_warnings)]
        self.cache: dict[tuple, tuple[str, ...]] = {}
        self.checked = 0

    def failures_of(self, design: Design, *, trust: bool = True) -> tuple[str, ...]:
        """The rule ids ``design`` breaks; then (``trust`` and ``--trust inside``), for a
        printable one, ``trust:<check>`` for each trust-region check it fails."""
        bad = {f"geometry:{path}" for path, _, _ in feasibility.problems(design, mesh=True)}
        if not bad:
            ctx = registry.Context(design, self.profile)
            for r in self.rules:
                for _ in r.fn(ctx):
                    bad.add(r.id)
                    break
        if not bad and trust and self.trust == "inside":
            bad.update(f"trust:{k}" for k in physics_trust.violations(design))
        return tuple(sorted(bad))

    def failures(self, row) -> tuple[str, ...]:
        key = tuple(int(x) for x in row)
        got = self.cache.get(key)
        if got is None:
            self.checked += 1
            got = self.failures_of(self.space.design(key))
            if not got and self.margin_pct > 0:
                # --margin-pct is a clearance from the printer's rules (what a print's deviation
                # could break); the trust region is a judgement on the model, checked on the
                # design itself (its thresholds are not sharp to a few per cent)
                got = tuple(sorted({f"{r} (within {_g(self.margin_pct)} %)"
                                    for d, sign in self.size_moves() for r in self.failures_of(
                                        self.space.design_of(self.moved(key, d, sign * self.margin_pct)),
                                        trust=False)}))
            self.cache[key] = got
        return got

    def size_moves(self):
        """(field index, sign) of every free size (a radial or axial field)."""
        return [(d, sign) for d, f in enumerate(self.space.frees) if f.param.kind in ("radial", "axial")
                for sign in (-1, 1)]

    def moved(self, row, d: int, pct: float) -> dict[str, Any]:
        """The values of ``row`` with free size ``d`` changed by ``pct`` % (an axial size
        snapped outward to the layer grid, so that print.layer_grid still holds)."""
        v = self.space.values(row)
        f = self.space.frees[d]
        x = v[f.path] * (1.0 + pct / 100.0)
        if f.param.kind == "axial":
            step = self.space.layer_height_of(v)  # a free resin's own layer height
            n = x / step
            x = round((math.ceil(n - 1e-9) if pct > 0 else math.floor(n + 1e-9)) * step, 9)
        v[f.path] = x
        return v

    def margins(self, row, rule_ids: Sequence[str], *, most_pct: float = 50.0) -> list[dict[str, Any]]:
        """For each rule of ``rule_ids``: the least change [%] of one free size that breaks
        it (bisection to 0.05 %), with the field and the direction; ``None`` when no change
        up to ``most_pct`` does (the rule is bound by a field that is not a size)."""
        out = []
        for rid in rule_ids:
            best: tuple[float, str, str] | None = None
            for d, sign in self.size_moves():
                def breaks(pct, d=d, sign=sign):
                    return rid in self.failures_of(self.space.design_of(self.moved(row, d, sign * pct)))
                # the least change on a ladder that breaks it (a rule of a band, such as a
                # warning just above an error's limit, is broken only part of the way), then bisected
                ladder = sorted({p for p in MARGIN_LADDER_PCT if p < most_pct} | {most_pct})
                hi = next((p for p in ladder if breaks(p)), None)
                if hi is None:
                    continue
                lo = max([p for p in ladder if p < hi], default=0.0)
                while hi - lo > 0.05:
                    mid = 0.5 * (lo + hi)
                    lo, hi = (lo, mid) if breaks(mid) else (mid, hi)
                if best is None or hi < best[0]:
                    best = (hi, self.space.frees[d].path, "+" if sign > 0 else "-")
            out.append({"rule": rid, "margin_pct": None if best is None else round(best[0], 2),
                        "field": None if best is None else best[1], "direction": None if best is None else best[2]})
        return out

    def ok(self, row) -> bool:
        return not self.failures(row)

    def tolerance_breaks(self, row) -> list[dict[str, Any]]:
        """The rules the printer's 95 % dimensional tolerance breaks on the printable ``row``:
        each free size moved, one at a time and either way, by max(``dimensional_tolerance_pct``
        x size, ``dimensional_tolerance_floor``) (an axial size snapped outward to the layer
        grid), as :mod:`pcprint.calibrate.uncertainty` bounds a printed size; each rule once,
        with the first field, direction and move [mm] that breaks it (the trust region is a
        judgement on the model, not a rule of the print: not checked)."""
        rel = self.profile.value("dimensional_tolerance_pct") / 100.0
        floor = self.profile.value("dimensional_tolerance_floor")
        v = self.space.values(row)
        here = set(self.failures_of(self.space.design_of(v), trust=False))
        out: dict[str, dict[str, Any]] = {}
        for d, sign in self.size_moves():
            f = self.space.frees[d]
            x = float(v[f.path])
            if x <= 0:
                continue
            tol = max(rel * x, floor)
            moved = self.moved(row, d, sign * 100.0 * tol / x)
            for rid in sorted(set(self.failures_of(self.space.design_of(moved), trust=False)) - here):
                out.setdefault(rid, {"rule": rid, "field": f.path, "direction": "+" if sign > 0 else "-",
                                     "change_mm": round(abs(moved[f.path] - x), 6)})
        return sorted(out.values(), key=lambda b: b["rule"])


def _limited(space: Space) -> list[int]:
    """The free fields a design can sit at a limit of: all but a free resin (a choice among
    the library's names, in its order: another resin is not a step towards a rule)."""
    return [d for d, f in enumerate(space.frees) if not f.names]


#: the trust-region check each of the search's finer trust ids belongs to, as the trust
#: line names it, with the number of the check it is
TRUST_PARTS = {"long_cylinder_radius": ("long_cylinder", "span/R"),
               "long_cylinder_gap": ("long_cylinder", "span/gap"),
               "whole_part_layers": ("whole_part_corner", "layer count")}


def rule_text(rule_id: str, *, inner: bool = False) -> str:
    """A rule id as a line of text names it: a trust id by the trust line's check (with the
    number it is of that check: in parentheses, or after a comma when ``inner``, inside
    parentheses already), a geometry id as what cannot be built; the JSON keeps the ids."""
    kind, _, name = rule_id.partition(":")
    if kind == "trust" and name in TRUST_PARTS:
        check, part = TRUST_PARTS[name]
        return f"trust:{check}, {part}" if inner else f"trust:{check} ({part})"
    if kind == "geometry":
        return f"{name} (a part that cannot be built)"
    return rule_id


def _neighbour_failures(space: Space, rules: Rules, x: np.ndarray):
    """The rule ids each one-step move of a free field of ``x`` (a free resin's apart) breaks."""
    for d in _limited(space):
        for sign in (-1, 1):
            y = x.copy()
            y[d] += sign
            if 0 <= y[d] < space.sizes[d]:
                yield rules.failures(y)


def binding_rules(space: Space, rules: Rules, x: np.ndarray) -> list[str]:
    """Rules the printable ``x`` sits at: those a one-step move of a free field (a free
    resin's apart) breaks."""
    here = set(rules.failures(x))
    out = {r for bad in _neighbour_failures(space, rules, x) for r in bad if r not in here}
    return sorted({r.split(" (within ")[0] for r in out})


def margin_bound(space: Space, rules: Rules, x: np.ndarray) -> list[str]:
    """The rules the printable ``x`` sits on through the margin only (``--margin-pct``):
    those a one-step move of a free field breaks within the margin but not as given (the
    limits a search at ``--margin-pct 0`` could pass)."""
    return sorted({r.split(" (within ")[0] for bad in _neighbour_failures(space, rules, x) for r in bad
                   if " (within " in r})
