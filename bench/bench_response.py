"""Benchmark: the response of 10,000 five-layer designs on a 200-point grid (a sweep).

Vectorised (``respond_many``: one batch) against a plain per-design loop
(``respond`` once per design: the same code, a batch of one), in the same run.
Both produce the full summary (transmittance, -3 dB point refined to 1e-9, static
level, peak, roll-off, poles and resonances), and the results are compared.

The designs are the paper's 5-layer printed design with viscosity, modulus, every gap
and every wall drawn at random (seeded), so no two share their elements.

    python bench/bench_response.py                 # 10,000 designs, loop over 1,000
    python bench/bench_response.py --loop 10000    # time the loop over all of them
    python bench/bench_response.py --sweep-values 100 --designs 0   # only the spec sweep

The loop is timed over ``--loop`` designs (default 1,000; it costs ~10 ms a design) and
its time per design is scaled to the batch size; the ratio printed compares the two
per-design costs.

``--sweep-values N`` (default 100) also times building the N designs of
``pcprint sweep 3layer --vary fluid.viscosity_pa_s=...`` (``vary_designs``: one parse,
validated copies) against one full ``api.load`` per value.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

from conftest import make_design  # noqa: E402

from pcprint.design import Fluid, Material  # noqa: E402
from pcprint.physics.response import frequency_grid, respond  # noqa: E402
from pcprint.physics.sweep import respond_many  # noqa: E402


def designs(n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        gaps = [float(x) for x in rng.uniform(1.5, 2.5, 5)]
        walls = [float(x) for x in rng.uniform(0.8, 1.2, 5)]
        d = make_design(5, gaps, walls, name=f"d{i}")
        out.append(
            dataclasses.replace(
                d,
                lamella=Material(float(rng.uniform(2e6, 10e6)), 1150.0, 0.45),
                fluid=Fluid(float(rng.uniform(1.0, 10.0)), 1100.0),
            )
        )
    return out


def bench_spec_sweep(n: int, repeat: int) -> None:
    from pcprint import api
    from pcprint.physics.sweep import vary_designs

    values = [repr(1.0 + 0.1 * i) for i in range(n)]
    per_value = lambda: [api.load("3layer", overrides=[f"fluid.viscosity_pa_s={v}"]) for v in values]  # noqa: E731
    once = lambda: vary_designs("3layer", "fluid.viscosity_pa_s", values)  # noqa: E731
    assert once() == per_value()
    times = {}
    for name, fn in (("api.load per value", per_value), ("vary_designs", once)):
        best = float("inf")
        for _ in range(repeat):
            t0 = time.perf_counter()
            fn()
            best = min(best, time.perf_counter() - t0)
        times[name] = best
        print(f"spec sweep, {n} values of 3layer, {name:18}: {best * 1e3:8.1f} ms (best of {repeat})")
    print(f"ratio: {times['api.load per value'] / times['vary_designs']:.1f}x")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--designs", type=int, default=10_000)
    ap.add_argument("--points", type=int, default=200)
    ap.add_argument("--loop", type=int, default=1_000, help="designs timed in the per-design loop")
    ap.add_argument("--repeat", type=int, default=3, help="best of N for the vectorised batch")
    ap.add_argument("--sweep-values", type=int, default=100, help="values of the spec sweep timed (0: skip)")
    args = ap.parse_args()

    if args.sweep_values:
        bench_spec_sweep(args.sweep_values, args.repeat)
    if not args.designs:
        return

    ds = designs(args.designs)
    grid = frequency_grid(1.0, 1.0e5, args.points)
    respond_many(ds[:10], grid)  # warm-up (imports, first calls)

    best = float("inf")
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        batch = respond_many(ds, grid)
        best = min(best, time.perf_counter() - t0)

    n_loop = min(args.loop, args.designs)
    t0 = time.perf_counter()
    looped = [respond(d, grid) for d in ds[:n_loop]]
    t_loop = time.perf_counter() - t0
    per_loop = t_loop / n_loop
    per_batch = best / args.designs

    worst = 0.0
    for a, b in zip(batch[:n_loop], looped):
        if not np.array_equal(a.transmittance, b.transmittance):
            worst = max(worst, float(np.max(np.abs(a.transmittance - b.transmittance))))
        assert a.corner_hz == b.corner_hz, (a.corner_hz, b.corner_hz)
    corners = np.array([r.corner_hz for r in batch if r.corner_hz is not None])

    print(f"{args.designs} five-layer designs x {args.points} frequencies (1 Hz - 100 kHz)")
    print(f"vectorised batch : {best:8.3f} s  ({per_batch * 1e6:8.1f} us/design, best of {args.repeat})")
    print(f"per-design loop  : {t_loop:8.3f} s over {n_loop} designs ({per_loop * 1e6:8.1f} us/design)"
          f" -> {per_loop * args.designs:8.2f} s for {args.designs}")
    print(f"ratio loop/batch : {per_loop / per_batch:8.1f}x")
    print(f"results identical over the {n_loop} compared: "
          f"{'yes' if worst == 0.0 else f'max |dT| = {worst:.2e}'}; "
          f"-3 dB points {corners.min():.0f} - {corners.max():.0f} Hz")


if __name__ == "__main__":
    main()
