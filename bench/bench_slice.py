"""Benchmark: ``pcprint slice`` (slice, expose, measure; no images) of the paper's design
with 1, 3, 5 and 20 layers at the Form 2 profile's raster, against building the same part.

For each layer count, in one process and one run (best of --repeat):

* build  - ``build_part`` + ``verify_part`` (the baseline)
* slice  - :func:`pcprint.api.slice_part` on that part (every print layer)

and prints the slice time, its ratio to the build, the print layers (and how many of them
are distinct: identical layers are rasterised once), the raster and the peak of memory
the slice allocates (tracemalloc: numpy's arrays included), which stays at a few layer
images whatever the part's height: the work is layer by layer.

    python bench/bench_slice.py [--layers 1,3,5,20] [--repeat 3] [--pixel-mm P]

With ``--interval SPEC`` (a spec file or preset, e.g. a spec ``pcprint design`` wrote) it
times instead the three slices of the printed part's interval (:func:`pcprint.api.as_printed`
then :func:`pcprint.calibrate.uncertainty.exposure_elasticities`: the nominal slice and the
two with Dp or the cure-depth ratio raised by its spread) each on its own (the baseline)
and inside :func:`pcprint.slicing.shared_layers` (the part's layers cut, rasterised and
blurred once), in the same run, best of --repeat, with the ratio and whether the numbers
are the same.
"""

from __future__ import annotations

import argparse
import time
import tracemalloc


def best(fn, repeat: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--layers", default="1,3,5,20", help="comma-separated layer counts of the 3layer design")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--pixel-mm", type=float, default=None, help="raster pixel (default: the profile's slice_pixel)")
    ap.add_argument("--interval", default=None, metavar="SPEC",
                    help="time the printed interval's three slices of SPEC alone and shared, instead")
    args = ap.parse_args()
    if args.interval:
        interval_slices(args.interval, args.repeat, args.pixel_mm)
        return

    from pcprint import api
    from pcprint.checks import resolve_profile
    from pcprint.geometry import build_part, verify_part

    print(f"{'layers':>6}{'print layers':>14}{'distinct':>10}{'raster':>12}{'build s':>10}{'slice s':>10}"
          f"{'x build':>10}{'peak MB':>10}")
    for n in [int(x) for x in args.layers.split(",") if x]:
        design = api.load("3layer", [f"layers.count={n}"])
        profile = resolve_profile(design)
        model = api.exposure(design, pixel_mm=args.pixel_mm)

        def build():
            part = build_part(design)
            verify_part(design, part)
            return part

        part = build()  # warm up
        t_build, part = best(build, args.repeat)
        t_slice, cut = best(lambda: api.slice_part(part, model, profile), args.repeat)
        tracemalloc.start()
        api.slice_part(part, model, profile)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        print(f"{n:>6}{len(cut.z_mm):>14}{cut.distinct_layers:>10}{cut.grid.nx:>7} px^2{t_build:>10.3f}"
              f"{t_slice:>10.3f}{t_slice / t_build:>10.1f}{peak / 1e6:>10.1f}")
    print(f"pixel {model.pixel_mm:g} mm, spot {model.spot_fwhm_mm:g} mm FWHM; best of {args.repeat}")
    print("ratio slice / build: see the 'x build' column")


def interval_slices(spec: str, repeat: int, pixel_mm: float | None) -> None:
    """The printed interval's three slices of ``spec``: alone, then sharing the part's layers."""
    import os

    from pcprint import api
    from pcprint.calibrate import uncertainty
    from pcprint.checks import resolve_profile
    from pcprint.slicing import shared_layers

    design = api.load(spec)
    part = api.build(design)
    profile = resolve_profile(design)
    model = api.exposure(design, pixel_mm=pixel_mm)

    def three():
        printed = api.as_printed(design, part=part, pixel_mm=pixel_mm)
        rows = uncertainty.exposure_elasticities(design, part, model, profile, printed["corner_hz"])
        return printed["corner_hz"], [(r["constant"], r["elasticity"]) for r in rows]

    def shared():
        with shared_layers():
            return three()

    three()  # warm up (imports)
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    t_alone, alone = best(three, repeat)
    t_shared, same = best(shared, repeat)
    cut = api.slice_part(part, model, profile)
    print(f"{design.name}: {len(cut.z_mm)} print layers ({cut.distinct_layers} distinct), raster {cut.grid.nx} px^2")
    print(f"three slices alone {t_alone:.3f} s, shared {t_shared:.3f} s: ratio shared / alone {t_shared / t_alone:.2f}; "
          f"the same corner and elasticities: {same == alone}")


if __name__ == "__main__":
    main()
