"""Exact volumes of the trapped fluid, and the tessellation arithmetic (numpy only).

Physics imports this module too, so it must never import manifold3d or trimesh.

* :func:`tie_volume_mm3` - the exact volume of a radial cylinder (a spacer tie) between
  two coaxial cylinders, by Gauss-Legendre quadrature (docs/model.md section 5: "tie volume is
  subtracted from the fluid volume").
* :func:`cavity_analytic` - per layer: annulus x cavity span minus every tie in that gap.
* :func:`segments_for_radius`, :func:`polygon_factor`, :func:`sagitta_mm` - how a circle
  of radius r is tessellated at a chord tolerance, and what that does to areas, so tests
  and the verifier can compare mesh volumes to exact values.
* :func:`fluid_summary` - the report's ``fluid`` block.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

import numpy as np

from pcprint.design import Design

from pcprint.tessellation import (  # noqa: F401  (re-exported: tests and callers use these names)
    MIN_SEGMENTS,
    SEGMENT_MULTIPLE,
    polygon_factor,
    sagitta_mm,
    segments_for_radius,
)


# ---- the tie volume ----------------------------------------------------------------------
@lru_cache(maxsize=None)
def _gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    x, w = np.polynomial.legendre.leggauss(n)
    return x, w


def _tie_integral(rho: float, r_a: float, r_b: float, n: int) -> float:
    # V = integral_{-rho}^{rho} 2 sqrt(rho^2 - y^2) [sqrt(r_b^2 - y^2) - sqrt(r_a^2 - y^2)] dy
    # y = rho sin t:  V = 4 rho^2 integral_0^{pi/2} cos^2 t [ ... ] dt   (even integrand)
    x, w = _gauss_legendre(n)
    t = 0.25 * math.pi * (x + 1.0)  # map [-1, 1] -> [0, pi/2]
    y2 = (rho * np.sin(t)) ** 2
    # the difference of square roots written without cancellation (thin gaps)
    diff = (r_b * r_b - r_a * r_a) / (np.sqrt(r_b * r_b - y2) + np.sqrt(r_a * r_a - y2))
    f = np.cos(t) ** 2 * diff
    return float(4.0 * rho * rho * 0.25 * math.pi * np.dot(w, f))


def tie_volume_mm3(diameter_mm: float, inner_radius_mm: float, outer_radius_mm: float) -> float:
    """Exact volume of a radial cylinder of diameter d between coaxial cylinders r_a < r_b.

    The tie's axis is radial (it passes through the common axis); a point of its disk at
    lateral offset y spans sqrt(r_a^2-y^2) .. sqrt(r_b^2-y^2). The substitution
    y = rho sin t makes the integrand smooth; Gauss-Legendre is doubled until two
    successive results agree to 1e-14 relative (64 nodes suffice unless rho -> r_a)."""
    rho = 0.5 * diameter_mm
    r_a, r_b = inner_radius_mm, outer_radius_mm
    if not (0.0 < rho < r_a < r_b):
        raise ValueError(f"need 0 < tie radius < inner radius < outer radius, got {rho}, {r_a}, {r_b}")
    n = 32
    prev = _tie_integral(rho, r_a, r_b, n)
    while n < 4096:
        n *= 2
        cur = _tie_integral(rho, r_a, r_b, n)
        if abs(cur - prev) <= 1e-14 * abs(cur):
            return cur
        prev = cur
    return cur


# ---- cavities ---------------------------------------------------------------------------
def cavity_analytic(design: Design) -> list[dict[str, Any]]:
    """Per layer: exact cavity volume (annulus x span minus its ties), with the pieces."""
    span = design.cavity_span_mm
    by_layer: dict[int, list] = {}  # grouped once: a scan of every tie per layer is O(N^2)
    for t in design.tie_positions():
        by_layer.setdefault(t.layer, []).append(t)
    out = []
    for layer in design.layers:
        r_a, r_b = layer.gap_inner_radius_mm, layer.gap_outer_radius_mm
        annulus = math.pi * (r_b * r_b - r_a * r_a) * span
        mine = by_layer.get(layer.number, [])
        tie_each = tie_volume_mm3(mine[0].diameter_mm, r_a, r_b) if mine else 0.0
        tie_total = tie_each * len(mine)
        out.append(
            {
                "layer": layer.number,
                "inner_radius_mm": r_a,
                "outer_radius_mm": r_b,
                "span_mm": span,
                "without_ties_mm3": annulus,
                "tie_volume_mm3": tie_each,
                "ties": len(mine),
                "analytic_mm3": annulus - tie_total,
            }
        )
    return out


def fluid_summary(design: Design, part=None) -> dict[str, Any]:
    """The report's ``fluid`` block: trapped resin volume and mass.

    ``total_mm3`` (and ``total_ml``, ``mass_g``) is always the exact analytic volume, so
    ``build``, ``response`` and ``presets list`` report the same number for the same
    design; with a verified part the mesh's own measurement is given beside it
    (``measured_mm3``, ``measured_relative_difference``)."""
    cav = cavity_analytic(design)
    analytic = sum(c["analytic_mm3"] for c in cav)
    without = sum(c["without_ties_mm3"] for c in cav)
    per_layer = [
        {
            "layer": c["layer"],
            "analytic_mm3": c["analytic_mm3"],
            "without_ties_mm3": c["without_ties_mm3"],
            "ties": c["ties"],
        }
        for c in cav
    ]
    out: dict[str, Any] = {
        "analytic_mm3": analytic,
        "without_ties_mm3": without,
        "without_ties_ml": without * 1e-3,
        "per_layer": per_layer,
    }
    measured = None
    if part is not None:
        cavities = getattr(part, "cavities", None)
        if cavities:
            by_layer = {c["layer"]: c["volume_mm3"] for c in cavities}
            for row in per_layer:
                row["measured_mm3"] = by_layer.get(row["layer"])
            measured = sum(by_layer.values())
            out["measured_mm3"] = measured
    if measured is not None:
        out["measured_relative_difference"] = (measured - analytic) / analytic if analytic else 0.0
    total = analytic
    out["basis"] = "analytic"
    out["total_mm3"] = total
    out["total_ml"] = total * 1e-3
    # mm3 -> m3 is 1e-9; kg -> g is 1e3
    out["mass_g"] = total * 1e-9 * design.fluid.density_kg_m3 * 1e3
    return out
