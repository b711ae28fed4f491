"""The design as the printer makes it, for the frequency model (``--as-printed``).

From a :class:`pcprint.slicing.SliceResult`, each cavity's as-printed liquid becomes an
annulus of the same volume over its shortened span: the gap narrows by 2 delta (each of its
two walls grows delta into it), the cavity shortens by its ceiling's growth (shared between
the two end caps, so the part keeps its length: the model has one cap height), the walls
thicken by what their gaps lose. The part's outer surface is kept (the model does not
follow the open resin outside). A cavity that cures shut leaves no liquid layer: the
lumped model then has no as-printed counterpart (``reason`` says so).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from pcprint.design import make_layers


def as_printed_design(design, sliced) -> tuple[Any, dict[str, Any]]:
    """(the as-printed Design or None, what changed: per layer the designed and as-printed
    gap and wall, the cap height, and ``reason`` when there is no as-printed design)."""
    cavities = sliced.cavities
    shut = [c.layer for c in cavities if c.cured_shut or c.as_printed_volume_mm3 <= 0.0]
    info: dict[str, Any] = {"method": "equal-volume annulus per cavity over its as-printed span (docs/printing.md section 7)"}
    if shut:
        info["reason"] = f"cavity {', '.join(map(str, shut))} cures shut as printed: no liquid layer left to model"
        return None, info
    span = design.cavity_span_mm
    ceiling = sum(c.ceiling_cured_mm for c in cavities) / len(cavities)
    span_printed = max(span - ceiling, 1e-9)
    deltas = []
    for c in cavities:
        kept = c.as_printed_volume_mm3 / c.designed_volume_mm3 if c.designed_volume_mm3 else 0.0
        width = c.gap_mm * kept * span / span_printed
        deltas.append(max(0.0, 0.5 * (c.gap_mm - width)))
    pairs = []
    for g, layer in enumerate(design.layers):
        d_in = deltas[g]
        d_next = deltas[g + 1] if g + 1 < len(deltas) else 0.0
        gap = layer.gap_mm - 2.0 * d_in
        wall = layer.wall_mm + d_in + d_next
        pairs.append((gap, wall))
    core = design.core_radius_mm + deltas[0]
    printed = dataclasses.replace(design, core_radius_mm=core, layers=make_layers(core, pairs),
                                  end_cap_mm=design.end_cap_mm + 0.5 * ceiling)
    info.update({
        "core_radius_mm": [design.core_radius_mm, core],
        "end_cap_mm": [design.end_cap_mm, printed.end_cap_mm],
        "layers": [{"layer": l.number, "gap_mm": [l.gap_mm, p.gap_mm], "wall_mm": [l.wall_mm, p.wall_mm]}
                   for l, p in zip(design.layers, printed.layers)],
    })
    if not all(math.isfinite(p.gap_mm) and p.gap_mm > 0 for p in printed.layers):
        info["reason"] = "a gap narrows to nothing as printed"
        return None, info
    return printed, info
