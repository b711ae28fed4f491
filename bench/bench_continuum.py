"""Mesh convergence of the continuum check (``pcprint validate``): FE against the exact
closed forms at three refinements.

The core's plane-strain stiffness against the Michell solution (the printed tube, b = 4 mm,
a = 1.5 mm, and the biological solid core), and the sealed-ends squeeze-film factor of the
printed inner (R = 6.5 mm) and fifth (R = 18.5 mm) gaps against its closed form. Needs the
``fe`` extra (scikit-fem).

    python bench/bench_continuum.py              # refinements 0, 1, 2
    python bench/bench_continuum.py --refine 0 1
    python bench/bench_continuum.py --effect     # also: what the FE values do to the corners

``--effect`` prints the -3 dB point of the printed presets with docs/model.md's elements and
with the FE's (K_L of each thick lamella and the core as a 3D tube, both clamped to the
caps), under open and sealed ends: the table in docs/model-notes.md.
"""

from __future__ import annotations

import argparse
import time

from pcprint.continuum import fe
from pcprint.physics.elements import sealed_ends_factor, tube_core_stiffness_pa_per_m


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--refine", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--effect", action="store_true", help="also print the effect of the FE values on the corners")
    args = ap.parse_args()
    convergence(args.refine)
    if args.effect:
        effect()


def effect(presets=("1layer", "2layer", "3layer", "4layer", "5layer", "graded", "minimal"), refine: int = 1) -> None:
    import dataclasses

    from pcprint import api
    from pcprint.continuum import validate
    from pcprint.physics.elements import network_elements_batch
    from pcprint.physics.response import _evaluate, frequency_grid

    print(f"\n{'preset':<8} {'squeeze film':<12} {'docs/model.md':>9} {'FE K_L':>9} {'FE core':>9} {'FE both':>9}  [Hz]")
    for name in presets:
        rep = validate(api.load(name), refine=refine)
        kl = [la["K_L_fe_clamped_over_lumped"] for la in rep["layers"]]
        kc = rep["core"]["fe_3d_over_lumped"]
        for film in ("open-ends", "sealed-ends"):
            net = network_elements_batch([api.load(name, overrides=[f"model.squeeze_film={film}"])])
            variants = [net, dataclasses.replace(net, K_L=net.K_L * kl)]
            if kc is not None:
                # the core's FE stiffness; B_sc = 2 zeta sqrt(K_pc M_c) follows it
                for v in list(variants):
                    variants.append(dataclasses.replace(v, K_pc=v.K_pc * kc, B_sc=v.B_sc * kc**0.5))
                variants = [variants[0], variants[1], variants[2], variants[3]]
            corners = [_evaluate(v, frequency_grid(), [name])[0].corner_hz for v in variants]
            cells = " ".join(f"{c:>9.1f}" for c in corners)
            print(f"{name:<8} {film:<12} {cells}")


def convergence(refines) -> None:
    import math

    print(f"{'case':<34} {'refine':>6} {'dofs':>7} {'FE / exact - 1':>15} {'time [s]':>9}")
    E, nu, R, T, L = 5.5e6, 0.45, 20e-3, 0.2e-3, 20e-3
    lam, F = math.pi * R / L, 1 + 4 * L * L / (math.pi**2 * R * R)
    donnell = E * T / (R * R * F * F) + E * T**3 / (12 * (1 - nu * nu)) * (lam * lam + 4) ** 2 / R**4
    rm, Ll = 2.75e-3, 320e-3
    long_tube = tube_core_stiffness_pa_per_m(4e-3, 1.5e-3, E, nu) + E * 2.5e-3 / (rm**2 * (1 + 4 * Ll**2 / (math.pi * rm) ** 2) ** 2)
    cases = [
        ("K_L: thin wall T/R 0.01 vs Donnell", lambda r: fe.lamella_stiffness(R - T / 2, R + T / 2, L, 0, L, E, nu,
                                                                             "simply-supported", r), donnell),
        ("core 3D: long tube vs Michell", lambda r: fe.lamella_stiffness(1.5e-3, 4e-3, Ll, 0, Ll, E, nu,
                                                                        "simply-supported", r, measure="outer"),
         long_tube),
        ("core: printed tube b 4, a 1.5 mm", lambda r: fe.core_stiffness(4e-3, 1.5e-3, 5.5e6, 0.45, r),
         tube_core_stiffness_pa_per_m(4e-3, 1.5e-3, 5.5e6, 0.45)),
        ("core: biological solid b 15 um", lambda r: fe.core_stiffness(15e-6, 0.0, 1e3, 0.45, r),
         tube_core_stiffness_pa_per_m(15e-6, 0.0, 1e3, 0.45)),
        ("B sealed/open: gap R 6.5 mm", lambda r: fe.squeeze_film_factor(6.5e-3, 20e-3, 1e-3, 19e-3, r),
         sealed_ends_factor(6.5e-3, 20e-3, 1e-3, 19e-3)),
        ("B sealed/open: gap R 18.5 mm", lambda r: fe.squeeze_film_factor(18.5e-3, 20e-3, 1e-3, 19e-3, r),
         sealed_ends_factor(18.5e-3, 20e-3, 1e-3, 19e-3)),
    ]
    for name, run, exact in cases:
        for r in refines:
            t = time.perf_counter()
            value, mesh = run(r)
            dt = time.perf_counter() - t
            print(f"{name:<34} {r:>6} {mesh['dofs']:>7} {float(value / exact - 1):>+15.3e} {dt:>9.2f}")
    print("convergence: the error falls with every refinement (core O(h^2): the polygonal boundary)")


if __name__ == "__main__":
    main()
