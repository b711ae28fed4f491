"""Outputs of ``pcprint design``: the Pareto front (CSV or plot) and the design against
its target (Bode plot). They take the API's result object (duck-typed: ``search``,
``winner``, ``made``), never compute a response of their own beyond the design's."""

from __future__ import annotations

from typing import Any

import numpy as np

from pcprint.io.tables import _num

from pcprint.io import plots

__lazy_modules__ = ["matplotlib.figure", "pcprint.inverse", "pcprint.calibrate.params"]
import matplotlib.figure as mpl_figure
import pcprint.inverse as inverse
import pcprint.calibrate.params as params


def _measure_name(res) -> tuple[str, str]:
    if res.search.target.kind == "match":
        return "rms_db", "RMS error against the target [dB]"
    return "error_pct", f"|-3 dB point error| against {res.search.target.corner_hz:g} Hz [%]"


def pareto_rows(res) -> list[dict[str, Any]]:
    """The front: for a match, printable candidates no other evaluated printable candidate
    beats on both the RMS error and the objective, by error; for a corner target, the least
    objective found at each -3 dB point, by corner (:mod:`pcprint.inverse.pareto`)."""
    key, _ = _measure_name(res)
    obj = res.search.objective
    rows = []
    for c in res.search.pareto:
        row: dict[str, Any] = {key: c.measure, obj: c.objective, "corner_hz": c.corner_hz}
        row.update(c.to_dict(obj)["values"])
        rows.append(row)
    return rows


def _tidy(x):
    """A number to 12 significant digits (grid arithmetic leaves 18.240000000000002)."""
    return params.tidy(x) if isinstance(x, float) else x


def pareto_csv(res) -> str:
    rows = pareto_rows(res)
    key, _ = _measure_name(res)
    cols = [key, res.search.objective, "corner_hz", *[f.path for f in res.search.space.frees]]
    lines = [",".join(cols)] + [",".join(_num(_tidy(r.get(c))) for c in cols) for r in rows]
    return "\n".join(lines) + "\n"


def pareto_figure(res):
    """Objective against target measure: the front, the tolerance and the chosen design
    (for a corner target: the objective against the -3 dB point, the target's band shaded)."""
    key, label = _measure_name(res)
    s = res.search
    fig = mpl_figure.Figure(figsize=(7.0, 4.2), layout="constrained")
    ax = fig.subplots()
    rows = pareto_rows(res)
    if s.target.kind == "corner":
        return _corner_figure(res, fig, ax, rows)
    x = np.array([r[key] for r in rows], float)
    y = np.array([r[s.objective] for r in rows], float)
    xp = np.maximum(x, 1e-3)
    ax.step(xp, y, where="post", color="C0", lw=1.2)
    ax.plot(xp, y, "o", color="C0", ms=4, label=f"Pareto front ({len(rows)} printable designs)")
    if s.target.kind == "corner":
        ax.axvline(s.target.tolerance_pct, color="0.4", ls=":", lw=0.9, label=f"tolerance {s.target.tolerance_pct:g} %")
    w = res.winner
    ax.plot([max(w.measure, 1e-3)], [w.objective], "*", color="C3", ms=14, label=f"chosen: {res.design.name}")
    ax.set_xscale("log")
    ax.set_xlabel(label)
    ax.set_ylabel(f"{s.objective} [{inverse.OBJECTIVES[s.objective]}]")
    ax.grid(True, which="both", lw=0.3, alpha=0.6)
    ax.set_title(f"pcprint design: {s.target.describe()} on {res.design.printer}", fontsize="medium")
    ax.legend(fontsize="small")
    return fig


def _corner_figure(res, fig, ax, rows):
    s, t = res.search, res.search.target
    x = np.array([r["corner_hz"] for r in rows], float)
    y = np.array([r[s.objective] for r in rows], float)
    ax.plot(x, y, "o-", color="C0", ms=4, lw=1.0, label=f"least {s.objective} found ({len(rows)} printable designs)")
    lo, hi = t.corner_hz * (1 - t.tolerance_pct / 100.0), t.corner_hz * (1 + t.tolerance_pct / 100.0)
    ax.axvspan(lo, hi, color="0.85", label=f"target {t.corner_hz:g} Hz ± {t.tolerance_pct:g} %")
    w = res.winner
    ax.plot([w.corner_hz], [w.objective], "*", color="C3", ms=14, label=f"chosen: {res.design.name}")
    ax.set_xscale("log")
    ax.set_xlabel("-3 dB point [Hz]" + (" (as printed)" if getattr(res, "geometry", "cad") == "printed" else ""))
    ax.set_ylabel(f"{s.objective} [{inverse.OBJECTIVES[s.objective]}]")
    ax.grid(True, which="both", lw=0.3, alpha=0.6)
    ax.set_title(f"pcprint design: {s.target.describe()} on {res.design.printer}", fontsize="medium")
    ax.legend(fontsize="small")
    return fig


def match_figure(res):
    """Bode plot of the design (and, for --match, the target curve over the band); a search on
    the printed part (``geometry`` "printed") draws the as-printed curve the winner was judged
    on beside the CAD's."""
    s = res.search
    t = s.target
    what = (f"match {t.source}, {t.band_hz[0]:g}..{t.band_hz[1]:g} Hz" if t.kind == "match"
            else f"-3 dB at {t.corner_hz:g} Hz ± {t.tolerance_pct:g} %")
    printed = getattr(res, "as_printed", None) or {}
    curve = printed.get("curve") if getattr(res, "geometry", "cad") == "printed" else None
    name = res.design.name
    h = plots.bode([res.made.response], labels=[f"{name} (CAD)" if curve else name],
                   title=f"pcprint design {name}: {what}" + (" (as printed)" if curve else ""))
    ax = h["axes"][0]
    if curve:  # the part the search judged: the printed one (its closed form's numbers, the slice's curve)
        c = printed.get("corner_hz")
        (line,) = ax.semilogx(curve["freq_hz"], curve["db"], lw=1.6, color="C1",
                              label=f"{name} as printed" + (f" (-3 dB at {c:.4g} Hz)" if c is not None
                                                            else " (no -3 dB crossing)"))
        if c is not None:
            ax.semilogx([c], [plots.DB_3], "o", color=line.get_color(), ms=5, label="_nolegend_")
    if s.target.kind == "match":
        ax.semilogx(s.target.freq_hz, s.target.match_db, "k--", lw=1.4, label=f"target: {s.target.source}")
        ax.legend(fontsize="small", loc="lower right", framealpha=0.85)
    else:
        ax.axvline(s.target.corner_hz, color="C3", ls="--", lw=0.9,
                   label=f"target: -3 dB at {s.target.corner_hz:g} Hz ± {s.target.tolerance_pct:g} %")
        ax.legend(fontsize="small", loc="best", framealpha=0.85)
    return h["figure"]
