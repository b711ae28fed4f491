"""The lines ``pcprint validate --whole`` prints: the whole part's -3 dB point beside the
lumped one, the convergence over the refinement levels, and what was solved."""

from __future__ import annotations

import math

from pcprint.cli.common import format_g


def lines(name: str, result) -> list[str]:
    """The summary of a :class:`pcprint.continuum.whole.WholeResult`, one finding a line."""
    r = result
    whole = "none" if r.corner_hz is None else f"{format_g(r.corner_hz)} Hz"
    lumped = "none" if r.lumped_corner_hz is None else f"{format_g(r.lumped_corner_hz)} Hz"
    rows = [f"{name}: whole part, {r.load} load (refine {r.refine}): -3 dB point {whole}; lumped model {lumped}"
            + ("" if r.difference_pct is None else f" (lumped {r.difference_pct:+.1f} % of the whole part's)")]
    if r.no_corner:
        rows.append(f"  no -3 dB point: {r.no_corner}")
    if r.remark:
        rows.append(f"  note: {r.remark}")
    levels = ", ".join(f"level {lv} {'none' if c is None else format_g(c) + ' Hz'}" for lv, c in r.convergence)
    rows.append(f"  convergence: {levels}")
    if r.extrapolated_corner_hz is not None:
        rows.append(f"  extrapolated {format_g(r.extrapolated_corner_hz)} Hz (observed order {r.observed_order:.2f})")
    elif len(r.convergence) >= 2 and all(c is not None for _, c in r.convergence[-2:]):
        a, b = r.convergence[-2][1], r.convergence[-1][1]
        rows.append(f"  last refinement moved it {100.0 * (b / a - 1.0):+.2f} % (three levels give the observed "
                    "order and an extrapolated value: --refine 2)")
    change = r.level_change
    if change is not None:
        rows.append(f"  |T| on the grid: the last refinement moved it by at most {100.0 * change[0]:.2f} % "
                    f"(at {format_g(change[1])} Hz)")
    if r.load == "point":
        rows.append(_modes_line(r))
    mesh = dict(r.mesh)
    rows.append(f"  mesh h {mesh['h_mm']:.3g} mm, {mesh['cells']:,} cells, {mesh['dofs']:,} displacement dofs")
    for key, value in r.options:
        rows.append(f"  {key}: {value}")
    return rows


def _modes_line(r) -> str:
    """The point load's mode sum: N, the bound on what it leaves out, where it is met."""
    f = r.freqs_hz
    band = f"{format_g(f[0])}-{format_g(f[-1])} Hz"
    bound = r.mode_bound
    if bound is None or not math.isfinite(bound):
        told = "no bound on T's remainder (too few modes to fit their decay)"
    else:
        q = [x for x in r.mode_exponents if math.isfinite(x)]
        told = (f"T's remainder bounded by {bound:.1e} over {band}, the responses falling as n^-{min(q):.1f} "
                f"to n^-{max(q):.1f}")
    line = f"  modes n = 0, 2, ..., {max(r.modes)} ({told}; last two terms at most {r.mode_tail:.1e} of the sum"
    missed = [(x, b) for x, b in zip(f, r.mode_bounds) if x not in set(r.modes_converged_at_hz)]
    if not missed:
        return line + f": converged at all {len(f)} frequencies)"
    worst = max(b for _, b in missed)
    there = "no bound" if not math.isfinite(worst) else f"the bound there up to {worst:.1e}"
    return line + (f"; NOT converged at {len(missed)} of {len(f)} frequencies, {format_g(missed[0][0])}-"
                   f"{format_g(missed[-1][0])} Hz: the sum stopped at its cap n = {r.mode_cap}, {there})")
