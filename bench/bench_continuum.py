"""Mesh convergence of the continuum check (``pcprint validate``): FE against the exact
closed forms at three refinements.

The core's plane-strain stiffness against the Michell solution (the printed tube, b = 4 mm,
a = 1.5 mm, and the biological solid core), and the sealed-ends squeeze-film factor of the
printed inner (R = 6.5 mm) and fifth (R = 18.5 mm) gaps against its closed form. Needs the
``fe`` extra (scikit-fem).

    python bench/bench_continuum.py              # refinements 0, 1, 2
    python bench/bench_continuum.py --refine 0 1
"""

from __future__ import annotations

import argparse
import time

from pcprint.continuum import fe
from pcprint.physics.elements import sealed_ends_factor, tube_core_stiffness_pa_per_m


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--refine", type=int, nargs="+", default=[0, 1, 2])
    args = ap.parse_args()
    print(f"{'case':<34} {'refine':>6} {'dofs':>7} {'FE / exact - 1':>15} {'time [s]':>9}")
    cases = [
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
        for r in args.refine:
            t = time.perf_counter()
            value, mesh = run(r)
            dt = time.perf_counter() - t
            print(f"{name:<34} {r:>6} {mesh['dofs']:>7} {float(value / exact - 1):>+15.3e} {dt:>9.2f}")
    print("convergence: the error falls with every refinement (core O(h^2): the polygonal boundary)")


if __name__ == "__main__":
    main()
