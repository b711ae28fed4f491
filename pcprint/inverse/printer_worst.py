"""The constraints on the curve held across the printer's part of the interval: the stop
bands and the peak limit met not only by the nominal part as printed but at the worse end
of the 95 % range that the printer's dimensional tolerance and the exposure constants'
spread give each of them (docs/printing.md section 9).

The printer's part (the same as the corner interval's, docs/resins.md section 6): every
printed size d (gaps, walls, core, length, caps, ties, bore) lognormal with a 95 % bound of
max(``dimensional_tolerance_pct`` x d, ``dimensional_tolerance_floor``), each drawn on its
own; the resin's penetration depth Dp and the printer's cure-depth ratio lognormal with the
spread of their confidence tag. Ec is not a parameter: the exposure is set from the
cure-depth ratio, so every dose is relative to Ec and the printed geometry does not move
with it.

The method, first order (the design point of a first-order reliability analysis): in the
standard normals z of these parameters, the level L(z) [dB] of each constraint (the stop
band's |T| at its frequency, the whole curve's highest level) is evaluated at z = 0 and at
+1 sd of each parameter alone, which gives its gradient g (a secant over one standard
deviation, as the interval's exposure elasticities are). The worse end of its 95 % range is
then L(0) + 1.96 |g|, reached at z* = 1.96 g / |g|; the model is run at z* too, and the
larger of the two is the constraint's worst level. Each evaluation is the part as printed
by the closed form (:mod:`pcprint.slicing.fast`), so a candidate costs k + 2 + stop bands
model runs (k parameters: 13 for a 4-layer part), a few tens of milliseconds: it is run on
the candidates the search ranks, not on every design it evaluates.

What it leaves out: the response's curvature away from the gradient's direction (the
design point is evaluated, the rest of the 95 % ellipsoid is not) and the sizes' joint
errors (a printer that scales every size at once moves them together; the interval and this
draw them on their own)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from pcprint.design import Design, make_layers
from pcprint.inverse.evaluate import COL_PEAK, Candidate, Evaluator

__lazy_modules__ = ["pcprint.slicing.fast"]
import pcprint.slicing.fast as fast

#: the standard normal's 97.5th percentile: the worse end of a 95 % range
BETA = 1.959963984540054
#: the exposure constants that move the printed geometry, by their name in
#: :class:`pcprint.slicing.ExposureModel`
EXPOSURE = ("penetration_depth_mm", "cure_depth_ratio")
METHOD = ("first order: the level's gradient over +1 sd of each printer parameter (the part as printed by the "
          "closed form), the worse end of its 95 % range L0 + 1.96 |g| and the model at that point (the larger "
          "counts); the sizes drawn on their own, Dp and the cure-depth ratio lognormal by their confidence")


@dataclass(frozen=True)
class Parameter:
    """One parameter of the printer's part: a printed size (its spec path) or an exposure
    constant, its nominal value and the standard deviation of its logarithm."""

    name: str
    kind: str  # "size" | "exposure"
    nominal: float
    sd_ln: float
    confidence: str | None = None

    def to_dict(self) -> dict[str, Any]:
        out = {"name": self.name, "kind": self.kind, "nominal": self.nominal, "sd_pct": 100.0 * self.sd_ln}
        if self.confidence is not None:
            out["confidence"] = self.confidence
        return out


def parameters(design: Design, model, profile, spread) -> list[Parameter]:
    """The printer's part of ``design``'s interval as parameters (see the module text):
    ``spread`` hands down the sizes the tolerance acts on and the exposure constants' spreads
    (:class:`pcprint.inverse.robust.Spread`)."""
    rel = profile.value("dimensional_tolerance_pct") / 100.0
    floor = profile.value("dimensional_tolerance_floor")
    out = [Parameter(path, "size", size, max(rel * size, floor) / 1.96 / size)
           for path, size in spread.printed_sizes(design) if size > 0]
    for row in spread.exposure_spreads(design, profile):
        if row["constant"] in EXPOSURE and row["percent"] > 0:
            out.append(Parameter(row["constant"], "exposure", float(getattr(model, row["constant"])),
                                 row["percent"] / 100.0, row.get("confidence")))
    return out


def with_sizes(design: Design, values: dict[str, float]) -> Design:
    """``design`` with printed sizes (the paths of ``printed_sizes``) set to ``values``."""
    gaps = [values.get(f"layers.{i}.gap_mm", la.gap_mm) for i, la in enumerate(design.layers)]
    walls = [values.get(f"layers.{i}.wall_mm", la.wall_mm) for i, la in enumerate(design.layers)]
    r = values.get("core.radius_mm", design.core_radius_mm)
    changes: dict[str, Any] = {"layers": make_layers(r, list(zip(gaps, walls))), "core_radius_mm": r}
    for path, attr in (("length_mm", "length_mm"), ("end_cap_mm", "end_cap_mm"),
                       ("core.bore_diameter_mm", "bore_diameter_mm")):
        if path in values:
            changes[attr] = values[path]
    if design.ties is not None and "ties.diameter_mm" in values:
        changes["ties"] = dataclasses.replace(design.ties, diameter_mm=values["ties.diameter_mm"])
    return dataclasses.replace(design, **changes)


def moved(design: Design, model, params: Sequence[Parameter], z: np.ndarray):
    """(the CAD design, the exposure model) with each parameter at ``nominal exp(sd z)``."""
    sizes, expo = {}, {}
    for p, zi in zip(params, z):
        if zi:
            (sizes if p.kind == "size" else expo)[p.name] = p.nominal * math.exp(p.sd_ln * float(zi))
    return (with_sizes(design, sizes) if sizes else design), (dataclasses.replace(model, **expo) if expo else model)


def _levels(ev: Evaluator, design: Design, model, params, zs: np.ndarray) -> tuple[np.ndarray, list[bool]]:
    """The evaluator's columns of the part printed at each row of ``zs``, and which cure shut."""
    cads, printed = [], []
    for z in zs:
        d, m = moved(design, model, params, z)
        cads.append(d)
        printed.append(fast.as_printed(d, m)[0])
    shut = np.array([p is None for p in printed], bool)
    return ev.columns(cads, [c if p is None else p for c, p in zip(cads, printed)], shut), list(shut)


def worst(ev: Evaluator, design: Design, model, params: Sequence[Parameter]) -> dict[str, Any]:
    """Each constraint on the curve at the worse end of its 95 % range under ``params``
    (see the module text): ``stopbands`` (per stop band: ``worst_printer_db``, its
    attenuation there, ``worst_printer_margin_db`` against its limit, ``at``: the parameters
    at the design point), ``peak`` (``worst_printer_peak_db``, ``worst_printer_peak_margin_db``,
    ``at``) and ``holds`` (every one met); ``cures_shut`` names the parameter whose +1 sd
    closes a cavity (then nothing holds)."""
    t = ev.target
    k = len(params)
    cols = [ev.stop_col(i) for i in range(len(ev.stops))]
    peak_limited = t.max_peak_db is not None and math.isfinite(t.max_peak_db)
    if peak_limited:
        cols.append(COL_PEAK)
    zs = np.vstack([np.zeros((1, k)), np.eye(k)])
    e, shut = _levels(ev, design, model, params, zs)
    out: dict[str, Any] = {"method": METHOD, "beta": BETA, "parameters": [p.to_dict() for p in params],
                           "stopbands": [], "peak": None, "holds": True}
    if any(shut):
        at = "the nominal" if shut[0] else f"+1 sd of {params[shut.index(True) - 1].name}"
        out.update(holds=False, cures_shut=at)
        return out
    lv = e[:, cols]
    lv0 = lv[0]
    grad = lv[1:] - lv0[None, :]  # (k, constraints)
    norm = np.sqrt(np.nansum(grad ** 2, axis=0))
    zstar = np.where(norm[None, :] > 0, BETA * grad / np.where(norm > 0, norm, 1.0)[None, :], 0.0).T
    e_star, shut_star = _levels(ev, design, model, params, zstar)
    for j, col in enumerate(cols):
        level = max(lv0[j] + BETA * norm[j], e_star[j, col]) if not shut_star[j] else math.inf
        at = {p.name: p.nominal * math.exp(p.sd_ln * zstar[j, i]) for i, p in enumerate(params)}
        if col == COL_PEAK:
            margin = t.max_peak_db - level
            out["peak"] = {"worst_printer_peak_db": _f(level), "worst_printer_peak_margin_db": _f(margin),
                           "spread_db": _f(level - lv0[j]), "at": at}
        else:
            sb = ev.stops[j]
            att = -level
            margin = att - sb.min_attenuation_db
            out["stopbands"].append({"freq_hz": sb.at(t.corner_hz), "worst_printer_db": _f(att),
                                     "worst_printer_margin_db": _f(margin), "spread_db": _f(level - lv0[j]), "at": at})
        if not margin >= 0.0:
            out["holds"] = False
    return out


def _f(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


class Holder:
    """The check of a candidate across the printer's spread (:func:`worst`), with the
    parameters and exposure model of each design made here: ``holder(candidate)`` attaches
    the result to the candidate's ``curve`` (each stop band's ``worst_printer_db`` and
    ``worst_printer_margin_db``, the curve's ``worst_printer_peak_db`` and
    ``worst_printer_peak_margin_db``, and the whole of it as ``printer_spread``) and says
    whether it holds."""

    def __init__(self, ev: Evaluator, profile, spread):
        self.ev, self.profile, self.spread = ev, profile, spread
        self.cache: dict[tuple, dict[str, Any]] = {}

    def of(self, row) -> dict[str, Any]:
        key = tuple(int(x) for x in row)
        if key not in self.cache:
            d = self.ev.space.design(key)
            model = self.ev.printed.model(d)
            self.cache[key] = worst(self.ev, d, model, parameters(d, model, self.profile, self.spread))
        return self.cache[key]

    def at(self, row, target_hz: float) -> dict[str, Any]:
        """:meth:`of` for the target ``target_hz`` (the stop bands at its fractions): a reach
        end's check at the least or greatest target it serves
        (:func:`pcprint.inverse.reach.reach_range`)."""
        key = (tuple(int(x) for x in row), float(target_hz))
        if key not in self.cache:
            ev = self.ev
            there = Evaluator(ev.space, dataclasses.replace(ev.target, corner_hz=float(target_hz)), ev.objective,
                              printed=ev.printed)
            d = ev.space.design(key[0])
            model = ev.printed.model(d)
            self.cache[key] = worst(there, d, model, parameters(d, model, self.profile, self.spread))
        return self.cache[key]

    def __call__(self, cand: Candidate) -> bool:
        w = self.of(cand.row)
        attach(cand.curve, w)
        return bool(w["holds"])


def attach(curve: dict[str, Any], w: dict[str, Any]) -> None:
    """Put the worst levels of :func:`worst` into a candidate's curve summary (only adds keys)."""
    for sb, ws in zip(curve.get("stopbands", ()), w["stopbands"]):
        sb["worst_printer_db"] = ws["worst_printer_db"]
        sb["worst_printer_margin_db"] = ws["worst_printer_margin_db"]
    if w["peak"] is not None:
        curve["worst_printer_peak_db"] = w["peak"]["worst_printer_peak_db"]
        curve["worst_printer_peak_margin_db"] = w["peak"]["worst_printer_peak_margin_db"]
    curve["printer_spread"] = w


def allowance(w: dict[str, Any]) -> tuple[np.ndarray, float]:
    """What the printer's spread took of each constraint on a candidate that did not hold
    [dB]: the stop bands' and the peak's rise from the nominal to the worse end (for the
    search's next round: :attr:`Evaluator.allow_stop_db`, :attr:`Evaluator.allow_peak_db`)."""
    stop = np.array([max(ws["spread_db"] or 0.0, 0.0) for ws in w["stopbands"]])
    peak = max(w["peak"]["spread_db"] or 0.0, 0.0) if w["peak"] is not None else 0.0
    return stop, peak
