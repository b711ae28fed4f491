"""Benchmark: the response section of a report for a design of N layers (the poles, the -3 dB
search and every stage's own -3 dB point, ``stage_corner_hz``), for N = 10 ... 1000.

    python bench/bench_layers.py                     # N = 10, 50, 100, 200, 400, 1000
    python bench/bench_layers.py --layers 10,50 --repeat 1 --dense-max 100

The designs are ``3layer`` with ``layers: {count: N}``. In the same run, for each N, the same
response (``api.respond``) followed by the stage corners computed three ways:

* ``dense``: one network assembled per stage (``truncate`` + ``poles``), every stage of the
  whole chain evaluated for each stage (a (N, N, samples) array) - the oldest baseline;
* ``eigen``: the previous method: the chain assembled once and each inner network's poles
  taken from its leading blocks, one eigenvalue problem per stage (sum of (2i)^3 ~ 2 N^4),
  each stage evaluated only as far as it reaches;
* ``now``: what ``pcprint response`` does: the work bound checked first
  (:func:`pcprint.physics.check_work`), then one shared, pole-free search over every stage
  (``response._stage_corners``: the chain's recursion gives all stages at a frequency in O(N)).

Both baselines are run only up to ``--dense-max`` layers (they grow as N^4: the previous one
was refused by the work bound beyond ~265 layers). The ratios are baseline / now, measured in
this run; each time is the best of ``--repeat`` runs, in CPU seconds of this process
(``time.process_time``: a loaded machine inflates wall times, not these) with the wall time
shown too. The corners are compared with the baselines' (to ``CORNER_RTOL``, 1e-9 relative).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as the pcprint command sets it (pcprint/cli/__init__.py)

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from pcprint import api  # noqa: E402
from pcprint.errors import SpecError  # noqa: E402
from pcprint.physics import check_work  # noqa: E402
from pcprint.physics.response import CORNER_RTOL  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
from dense_reference import dense_stage_corners, eigen_stage_corners  # noqa: E402  (the references the tests use)


def report_now(design):
    """What ``pcprint response --json`` computes for its response section, bound first."""
    try:
        check_work([design], stages=True)
    except SpecError:
        return "refused"
    return api.respond(design).report_sections()["response"]["stage_corner_hz"]


def with_response(method):
    def run(design):
        api.respond(design)  # the same response; only the stage corners differ in method
        return method(design)
    return run


def timed(fn, design, repeat: int):
    """(result, best CPU seconds, wall seconds of that run)."""
    best = None
    for _ in range(max(repeat, 1)):
        c0, w0 = time.process_time(), time.perf_counter()
        out = fn(design)
        c, w = time.process_time() - c0, time.perf_counter() - w0
        if best is None or c < best[0]:
            best = (c, w)
    return out, best[0], best[1]


def agree(got, ref) -> bool:
    if got == "refused" or len(got) != len(ref):
        return False
    for a, b in zip(got, ref):
        if (a is None) != (b is None):
            return False
        if a is not None and not math.isclose(a, b, rel_tol=CORNER_RTOL):
            return False
    return True


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--layers", default="10,50,100,200,400,1000")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--dense-max", type=int, default=200, help="largest N the two baselines are run for")
    args = ap.parse_args()
    counts = [int(x) for x in args.layers.split(",") if x]
    warm = api.load("3layer")
    for fn in (report_now, with_response(dense_stage_corners), with_response(eigen_stage_corners)):
        fn(warm)  # first calls load modules and fill caches: not part of any row
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; CPU s (wall s)")
    print(f"{'layers':>6} {'dense':>16} {'eigen (before)':>16} {'now':>16} {'dense/now':>10} {'eigen/now':>10}  now")
    for n in counts:
        d = api.load("3layer", overrides=[f"layers.count={n}"])
        got, c_now, w_now = timed(report_now, d, args.repeat)
        what = "refused (work bound)" if got == "refused" else f"{len(got)} stage corners"
        now = f"{c_now:.3f} ({w_now:.2f})"
        if n <= args.dense_max:
            ref_d, c_d, w_d = timed(with_response(dense_stage_corners), d, args.repeat)
            ref_e, c_e, w_e = timed(with_response(eigen_stage_corners), d, args.repeat)
            if not (agree(got, ref_d) and agree(got, ref_e)):
                raise SystemExit(f"{n} layers: the stage corners differ from a baseline by more than {CORNER_RTOL:g}")
            print(f"{n:>6} {f'{c_d:.3f} ({w_d:.2f})':>16} {f'{c_e:.3f} ({w_e:.2f})':>16} {now:>16} "
                  f"{c_d / c_now:>9.1f}x {c_e / c_now:>9.1f}x  {what}, equal to both to {CORNER_RTOL:g}")
        else:
            print(f"{n:>6} {'(not run)':>16} {'(not run)':>16} {now:>16} {'-':>10} {'-':>10}  {what}")
    print("ratio dense/now and eigen/now: per row above (baseline CPU time / now, this run; the same stage corners)")


if __name__ == "__main__":
    main()
