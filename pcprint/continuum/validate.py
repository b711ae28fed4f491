"""``validate(design)``: every element the continuum check covers, lumped against FE.

Covered: the core's plane-strain stiffness k_c against the exact Michell solution (the
FE's own test: it must agree to mesh accuracy), and each gap's squeeze-film B against
the open-ends (model.md) and sealed-ends closed forms. Not yet covered, and reported as
such: the lamella stiffness K_L (thick-shell elasticity against Donnell's membrane form)
and the ties as no-flow holes in the film."""

from __future__ import annotations

import math
from typing import Any

from pcprint.design import Design

NOT_CHECKED = (
    "K_L: the lamella's linear elasticity against Donnell's membrane form (thick lamellae, "
    "T/R ~ 0.1-0.3) is not computed yet",
    "B: the ties are not holes in the film yet (plain annulus)",
    "core: the FE is plane strain; the lumped k_c adds the axial membrane term (reported apart)",
)


def validate(design: Design, refine: int = 1) -> dict[str, Any]:
    """Lumped vs continuum values, per layer and for the core (SI), with their ratios."""
    from pcprint.continuum import fe
    from pcprint.physics.elements import network_elements, sealed_ends_factor

    net = network_elements(design)
    opts = net.options()
    L = opts["mechanical_length_m"]
    if opts["mechanical_length"] == "cavity_span":
        z0, z1 = 0.0, L
    else:
        z0, z1 = design.end_cap_mm * 1e-3, (design.length_mm - design.end_cap_mm) * 1e-3
    core = net.core()
    k_fe, core_mesh = fe.core_stiffness(core["b_m"], core["a_m"], design.lamella.modulus_pa,
                                        design.lamella.poisson_ratio, refine)
    k_michell = core["k_c_plane_strain_pa_per_m"]
    out_core = {
        "k_c_michell_pa_per_m": k_michell,
        "k_c_fe_pa_per_m": k_fe,
        "fe_over_michell": k_fe / k_michell,
        "k_c_axial_pa_per_m": core["k_c_axial_pa_per_m"],
        "k_c_lumped_pa_per_m": core["k_c_pa_per_m"],
        "mesh": core_mesh,
    }
    layers = []
    fe_cache: dict[float, tuple[float, dict]] = {}
    for la in net.layers():
        r = la["R_fluid_m"]
        # model.md's (corrected) open-ends B at the element's R, A, F - also under
        # `formulas: paper`, whose B (H for H^3) is then only the lumped column
        f_r = 1.0 + 4.0 * L * L / (math.pi**2 * r * r)
        open_b = 12.0 * design.fluid.viscosity_pa_s * L * L * la["A_fluid_m2"] / (math.pi**2 * la["H_m"] ** 3 * f_r)
        sealed = float(sealed_ends_factor(r, L, z0, z1))
        if r not in fe_cache:
            fe_cache[r] = fe.squeeze_film_factor(r, L, z0, z1, refine)
        f_fe, mesh = fe_cache[r]
        layers.append({
            "layer": la["layer"],
            "R_fluid_m": r,
            "B_lumped": la["B"],
            "B_open_ends": open_b,
            "B_sealed_ends": open_b * sealed,
            "B_fe": open_b * f_fe,
            "fe_over_lumped": f_fe * open_b / la["B"],
            "fe_over_open_ends": f_fe,
            "fe_over_sealed_ends": f_fe / sealed,
            "K_L_lumped": la["K_L"],
            "K_L_fe": None,
            "mesh": mesh,
        })
    return {
        "name": design.name,
        "refine": refine,
        "core": out_core,
        "layers": layers,
        "model": {k: opts[k] for k in ("formulas", "radius", "area", "mechanical_length", "squeeze_film",
                                       "lamella_bending")},
        "not_checked": list(NOT_CHECKED),
    }
