"""Wall time, CPU time and peak memory of the whole-part continuum solve (``pcprint validate
--whole``) of the paper's 3-layer part, oval and point load, at the default refinement,
beside the previous algorithm in the same run (a ratio); with ``--sample``, the printed
presets solved both ways (the lumped-to-whole table of docs/model-notes.md, "The whole part").

    python bench/bench_whole.py                  # 3layer, oval and point, refine 1, now and before
    python bench/bench_whole.py --refine 2 --load oval
    python bench/bench_whole.py --no-baseline    # the current solver only
    python bench/bench_whole.py --sample         # 1-5 layer presets and graded, oval load
    python bench/bench_whole.py --load point --against ../base   # beside another checkout's solver
    python bench/bench_whole.py --stop-gaps --spec 5layer        # how long a stop may wait

Each solve runs in its own process, so its peak memory is its own (the maximum resident set,
getrusage, which includes SuperLU's factors). "before" is the previous algorithm: every mode
assembled on its own mesh from scratch, every frequency's matrices rebuilt and sliced from
the assembled ones, the point load's mode sum taken frequency by frequency, the BLAS left
at its own thread count, the point load summed to the same N as now (the N the current
solver chooses over the whole band); "now" is :func:`pcprint.continuum.whole.solve_whole` (one assembly
per mesh, each mode's matrices split once, the BLAS on one thread while SuperLU factorises). Both make the same LUs and give the same curve (the largest difference of |T| is
printed). The machine's load moves the wall time: the CPU time of the process is printed
beside it, and the ratio is the measure, not either number.

``--against DIR`` runs the same solve with the pcprint of another checkout (``DIR`` on
PYTHONPATH; e.g. ``git worktree add --detach ../base main``) in the same run, and prints
now/then: CPU, peak memory, the point load's N and the largest |T| difference (under the
point load that is the mode sum's changed N, not round-off). ``--stop-gaps`` measures how
long a solve told to stop may run on: the largest CPU time between two of its questions
(``should_stop``), inside a mesh's assembly and between LUs, on this checkout (and on
``--against``'s, whose assembly asks only before it).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import time

import numpy as np

from pcprint import api


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _baseline(design, load: str, refine: int, n_max: int | None = None):
    """The previous algorithm's curve of the finest level and its corners per level; the
    point load's sum to ``n_max`` (the current solver's N, so both sum the same modes)."""
    from pcprint.continuum import section as sec
    from pcprint.continuum import whole

    class Point(whole.PointProblem):
        def _mode(self, n):
            if n not in self.modes:
                m = sec.assemble(self.section, n, outer="traction", shape=self.shape)  # its own assembly
                m.out_dof = sec.point_dof(m, self.r_out, self.half)
                m.core_dof = sec.point_dof(m, self.r_core, self.half)
                self.modes[n] = m
            return self.modes[n]

        def terms(self, f_hz, n):
            m = self._mode(n)
            solver = sec.ModeSolver(m)  # every matrix rebuilt and sliced, the BLAS as it is
            u = solver(2.0 * math.pi * f_hz)
            self.info = solver.info
            return self.coef[n] * u[m.core_dof], self.coef[n] * u[m.out_dof]

    class Oval(whole.OvalProblem):
        def __call__(self, f_hz):
            return self._value(sec.ModeSolver(self.mode)(2.0 * math.pi * f_hz))

    freqs = whole.DEFAULT_FREQS_HZ
    lumped = api.respond(design, freqs)
    corners, values, modes = [], None, None
    for lv in range(refine + 1):
        section = whole.design_section(design, lv)
        problem = Oval(section, design) if load == "oval" else Point(section, design)
        if load == "point":
            if lv == 0:
                modes = n_max or problem.choose_modes(lumped.corner_hz or float(np.sqrt(freqs[0] * freqs[-1])))
            problem.n_max = modes
        values = np.array([problem(f) for f in freqs])  # frequency by frequency
        corners.append(whole.first_rise(problem, freqs, values)[0])
    return np.abs(values), corners, modes


def child(name: str, load: str, refine: int, baseline: bool, n_max: int | None = None) -> None:
    """One solve in this process: a JSON line on stdout."""
    design = api.load(name, mesh=False)
    api.respond(design)  # imports and warm-up outside the timing
    t0, c0 = time.perf_counter(), time.process_time()
    if baseline:
        mag, corners, modes = _baseline(design, load, refine, n_max)
        mesh = {}
    else:
        result = api.whole(design, load=load, refine=refine)
        mag, corners = result.transmittance, [c for _, c in result.convergence]
        modes, mesh = max(result.modes), dict(result.mesh)
    print(json.dumps({"wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0, "peak_mb": peak_mb(),
                      "magnitude": [float(x) for x in mag], "corners": corners, "modes": modes,
                      "dofs": mesh.get("dofs"), "solves": mesh.get("solves")}))


def stop_gaps(name: str, refine: int) -> None:
    """One oval solve told never to stop: the largest CPU time between two of its
    questions, and whether an LU came between them (a JSON line on stdout)."""
    from pcprint.continuum import section as sec
    from pcprint.continuum import whole

    design = api.load(name, mesh=False)
    api.respond(design)
    whole.solve_whole(api.load("1layer", mesh=False), refine=0)  # the first solve's imports, outside the gaps
    lus: list[int] = []
    real = sec.ModeSolver.__call__

    def call(self, omega, **kw):
        out = real(self, omega, **kw)
        lus.append(1)
        return out

    sec.ModeSolver.__call__ = call
    asks: list[tuple[float, int]] = []

    def should_stop() -> bool:
        asks.append((time.process_time(), len(lus)))
        return False

    t0 = time.process_time()
    whole.solve_whole(design, load="oval", refine=refine, should_stop=should_stop)
    gaps = [(b[0] - a[0], b[1] > a[1]) for a, b in zip(asks[:-1], asks[1:])]
    assembly = [g for g, lu in gaps if not lu]
    print(json.dumps({"cpu_s": time.process_time() - t0, "asks": len(asks), "largest_gap_s": max(g for g, _ in gaps),
                      "largest_gap_without_lu_s": max(assembly) if assembly else None, "pcprint": api.__file__}))


def run(name: str, load: str, refine: int, baseline: bool, n_max: int | None = None, against: str | None = None,
        what: str = "--child") -> dict:
    cmd = [sys.executable, __file__, what, name, load, str(refine)] + (["--baseline"] if baseline else [])
    cmd += ["--modes", str(n_max)] if n_max else []
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([against, os.environ.get("PYTHONPATH", "")])) if against else None
    out = subprocess.run(cmd, check=True, capture_output=True, text=True, env=env).stdout
    return json.loads(out.strip().splitlines()[-1])


def compare_against(name: str, load: str, refine: int, against: str) -> None:
    """This checkout's solve beside ``against``'s, each in its own process, in one run."""
    now, then = run(name, load, refine, False), run(name, load, refine, False, against=against)
    diff = float(np.max(np.abs(np.array(now["magnitude"]) / np.array(then["magnitude"]) - 1.0)))
    for tag, r in (("now", now), ("then", then)):
        print(f"{name:8} {load:5} refine {refine} {tag:5} {r['wall_s']:6.1f} s wall, {r['cpu_s']:6.1f} s CPU, peak RSS "
              f"{r['peak_mb']:5.0f} MB, {r['solves']} LU solves" + (f", modes 0..{r['modes']}" if load == "point" else ""),
              flush=True)
    print(f"{name:8} {load:5} refine {refine} now/then: CPU {now['cpu_s'] / then['cpu_s']:.2f}, wall "
          f"{now['wall_s'] / then['wall_s']:.2f}, peak {now['peak_mb'] / then['peak_mb']:.2f}; largest |T| difference "
          f"{diff:.1e}" + (f" (modes 0..{now['modes']} against 0..{then['modes']})" if load == "point" else ""),
          flush=True)


def compare(name: str, load: str, refine: int, baseline: bool) -> None:
    now = run(name, load, refine, False)
    corners = ", ".join("none" if c is None else f"{c:.1f}" for c in now["corners"])
    print(f"{name:8} {load:5} refine {refine} now:    {now['wall_s']:6.1f} s wall, {now['cpu_s']:6.1f} s CPU, "
          f"peak RSS {now['peak_mb']:5.0f} MB; {now['dofs']} dofs, {now['solves']} LU solves, corners {corners}"
          + (f", modes 0..{now['modes']}" if load == "point" else ""), flush=True)
    if not baseline:
        return
    before = run(name, load, refine, True, now["modes"] if load == "point" else None)
    diff = float(np.max(np.abs(np.array(now["magnitude"]) / np.array(before["magnitude"]) - 1.0)))
    print(f"{name:8} {load:5} refine {refine} before: {before['wall_s']:6.1f} s wall, {before['cpu_s']:6.1f} s CPU, "
          f"peak RSS {before['peak_mb']:5.0f} MB; now/before: wall {now['wall_s'] / before['wall_s']:.2f}, "
          f"CPU {now['cpu_s'] / before['cpu_s']:.2f}; largest |T| difference {diff:.1e}", flush=True)


def main() -> None:
    if "--child-stop" in sys.argv:
        i = sys.argv.index("--child-stop")
        stop_gaps(sys.argv[i + 1], int(sys.argv[i + 3]))
        return
    if "--child" in sys.argv:
        i = sys.argv.index("--child")
        n_max = int(sys.argv[sys.argv.index("--modes") + 1]) if "--modes" in sys.argv else None
        child(sys.argv[i + 1], sys.argv[i + 2], int(sys.argv[i + 3]), "--baseline" in sys.argv, n_max)
        return
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--refine", type=int, default=1)
    ap.add_argument("--load", choices=["oval", "point", "both"], default="both")
    ap.add_argument("--sample", action="store_true", help="the printed presets, oval load, both models")
    ap.add_argument("--no-baseline", action="store_true", help="the current solver only")
    ap.add_argument("--spec", default="3layer")
    ap.add_argument("--against", metavar="DIR", help="beside the pcprint of another checkout (on PYTHONPATH)")
    ap.add_argument("--stop-gaps", action="store_true", help="the largest CPU time between two stop questions")
    args = ap.parse_args()
    if args.stop_gaps:
        for tree in [None] + ([args.against] if args.against else []):
            r = run(args.spec, "oval", args.refine, False, against=tree, what="--child-stop")
            print(f"{args.spec} oval refine {args.refine} ({'this checkout' if tree is None else tree}): {r['asks']} "
                  f"questions in {r['cpu_s']:.1f} s CPU; the largest gap {1e3 * r['largest_gap_s']:.0f} ms, the largest "
                  f"with no LU in it (an assembly) {1e3 * (r['largest_gap_without_lu_s'] or 0):.0f} ms", flush=True)
        return
    if args.against:
        for load in (["oval", "point"] if args.load == "both" else [args.load]):
            compare_against(args.spec, load, args.refine, args.against)
        return
    if args.sample:
        for name in ("1layer", "2layer", "3layer", "4layer", "5layer", "graded"):
            compare(name, "oval", args.refine, False)
        return
    for load in (["oval", "point"] if args.load == "both" else [args.load]):
        compare(args.spec, load, args.refine, not args.no_baseline)


if __name__ == "__main__":
    main()
