"""Benchmark: the response section of a report for a design of N layers (the poles, the -3 dB
search and every stage's own -3 dB point, ``stage_corner_hz``), for N = 10 ... 1000; with
``--report``, the whole report of ``pcprint response SPEC --json``.

    python bench/bench_layers.py                     # N = 10, 50, 100, 200, 400, 1000
    python bench/bench_layers.py --layers 10,50 --repeat 1 --dense-max 100
    python bench/bench_layers.py --report --repeat 1 --before-max 200

``--report`` runs the ``pcprint response 3layer --set layers.count=N --set layers.gap_mm=2
--set layers.wall_mm=1 --json`` command in this process (its output discarded) two ways:
``now``, as it is, and ``before``, with the trust region's alternatives and the corner
interval's Monte Carlo draws given the corner of a full response with its poles
(``respond_batch``), as they were before the pole-free search (``response.chain_corners``);
``before`` only up to ``--before-max`` layers (it grows as draws x N^3). Two other changes of
the same step are not undone in ``before`` (so its times are, if anything, low): the resin
part of the interval ran its draws a second time when the printer adds no tolerance, and the
cavity volumes scanned every tie per layer (O(N^2)). The two reports' numbers are compared
(corners to ``CORNER_RTOL``).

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

import contextlib  # noqa: E402
import io  # noqa: E402
import json  # noqa: E402

import numpy as np  # noqa: E402

from pcprint import api  # noqa: E402
from pcprint.cli import main as cli_main  # noqa: E402
from pcprint.physics import response  # noqa: E402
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


def _report(n: int):
    """The JSON report of ``pcprint response`` for the N-layer design (exit code, parsed)."""
    out, err = io.StringIO(), io.StringIO()
    args = ["response", "3layer", "--set", f"layers.count={n}", "--set", "layers.gap_mm=2", "--set",
            "layers.wall_mm=1", "--json"]
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            cli_main.main(args, prog_name="pcprint", standalone_mode=False)
            code = 0
        except SystemExit as exc:
            code = exc.code
    return code, (json.loads(out.getvalue()) if code == 0 else err.getvalue().strip())


def _poles_corners_on_grid(designs, freq_hz):
    rs = response.respond_batch(designs, freq_hz)
    return (np.array([r.transmittance for r in rs]), np.array([r.static_magnitude for r in rs]),
            np.array([np.nan if r.corner_hz is None else r.corner_hz for r in rs]))


@contextlib.contextmanager
def _before():
    """The report's extras from full responses with poles (the method before chain_corners)."""
    saved = response.corners, response.corners_on_grid
    response.corners = lambda designs, freq_hz=None: [r.corner_hz for r in response.respond_batch(designs, freq_hz)]
    response.corners_on_grid = _poles_corners_on_grid
    try:
        yield
    finally:
        response.corners, response.corners_on_grid = saved


def _same_numbers(a, b, path="") -> list[str]:
    """Paths where two reports differ by more than CORNER_RTOL (relative; absolute for shifts)."""
    if isinstance(a, dict):
        return [p for k in a for p in _same_numbers(a[k], b.get(k), f"{path}.{k}")]
    if isinstance(a, list):
        if not isinstance(b, list) or len(a) != len(b):
            return [path]
        return [p for i, (x, y) in enumerate(zip(a, b)) for p in _same_numbers(x, y, f"{path}[{i}]")]
    if isinstance(a, float) and isinstance(b, float):
        tol = 10 * CORNER_RTOL if path.endswith("corner_shift") or path.endswith("spread_pct") else CORNER_RTOL
        return [] if math.isclose(a, b, rel_tol=tol, abs_tol=CORNER_RTOL if tol > CORNER_RTOL else 0) else [path]
    return [] if a == b else [path]


def main_report(counts, repeat: int, before_max: int) -> None:
    _report(10)  # first calls load modules and fill caches: not part of any row
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; CPU s (wall s) of the whole "
          "`pcprint response 3layer --set layers.count=N --set layers.gap_mm=2 --set layers.wall_mm=1 --json`")
    print(f"{'layers':>6} {'before':>18} {'now':>16} {'before/now':>10}  now")
    for n in counts:
        (code, got), c_now, w_now = timed(lambda _n: _report(_n), n, repeat)
        now = f"{c_now:.3f} ({w_now:.2f})"
        what = "answered" if code == 0 else f"exit {code}: {got}"
        if n <= before_max:
            with _before():
                (code_b, ref), c_b, w_b = timed(lambda _n: _report(_n), n, repeat)
            if code_b != code:
                raise SystemExit(f"{n} layers: exit {code_b} before, {code} now")
            diff = _same_numbers(ref, got) if code == 0 else []
            # a difference is named: e.g. a draw whose |T| peaks just above the level between the
            # full response's samples has a corner now (the pole-free search refines such peaks)
            same = (f"the same report to {CORNER_RTOL:g}" if not diff else
                    f"differs in {len(diff)} numbers ({', '.join(p.split('.', 2)[-1] for p in diff[:3])}, ...); "
                    f"corner_missing {ref[0]['response']['corner_interval']['corner_missing']} before, "
                    f"{got[0]['response']['corner_interval']['corner_missing']} now")
            print(f"{n:>6} {f'{c_b:.3f} ({w_b:.2f})':>18} {now:>16} {c_b / c_now:>9.1f}x  {what}, {same}")
        else:
            print(f"{n:>6} {'(not run)':>18} {now:>16} {'-':>10}  {what}")
    print(f"load average {os.getloadavg()[0]:.2f} at the end")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--layers", default="10,50,100,200,400,1000")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--dense-max", type=int, default=200, help="largest N the two baselines are run for")
    ap.add_argument("--report", action="store_true", help="time the whole `pcprint response --json` report")
    ap.add_argument("--before-max", type=int, default=200, help="largest N the --report baseline is run for")
    args = ap.parse_args()
    counts = [int(x) for x in args.layers.split(",") if x]
    if args.report:
        main_report(counts, args.repeat, args.before_max)
        return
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
