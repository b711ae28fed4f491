"""Benchmark: browsing the preset library stays cheap because it needs no mesh.

Measured in one run, whole process (start-up included), best of N:

* ``pcprint presets list --json``       - analytic fluid, spec rules, -3 dB (no mesh)
* baseline: ``python -c "import pcprint.spec; load every preset"`` - the floor: parse only
* for scale: building every printable preset's mesh in one process (what a list that
  measured volumes on the mesh would cost), and ``pcprint render 3layer``.

Prints the times and the ratios to the baseline. No assertions: numbers, not a test.

    python bench/bench_presets.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

LOAD_ONLY = (
    "from pcprint.spec import load_design\n"
    "from pcprint.spec.presets import list_preset_paths\n"
    "[load_design(str(p)) for p in list_preset_paths(())]\n"
)
CLI = "import sys; from pcprint.cli import main; sys.argv[0] = 'pcprint'; main()"
BUILD_ALL = (
    "from pcprint import api\n"
    "from pcprint.spec.presets import list_preset_paths\n"
    "for p in list_preset_paths(()):\n"
    "    d = api.load(str(p))\n"
    "    if api.check(d).passed:\n"
    "        api.build(d)\n"
)


def best(cmd: list[str], repeat: int) -> float:
    env = dict(os.environ, PCPRINT_PRESET_PATH="")
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    py = sys.executable
    with tempfile.TemporaryDirectory() as tmp:
        rows = [
            ("baseline: load every preset", [py, "-c", LOAD_ONLY]),
            ("pcprint presets list --json", [py, "-c", CLI, "presets", "list", "--json"]),
            ("build every printable preset", [py, "-c", BUILD_ALL]),
            ("pcprint render 3layer", [py, "-c", CLI, "render", "3layer", "-o", os.path.join(tmp, "s.png")]),
        ]
        base = None
        print(f"{'what':34s} {'best s':>8s} {'x baseline':>10s}")
        for label, cmd in rows:
            t = best(cmd, args.repeat)
            base = base or t
            print(f"{label:34s} {t:8.3f} {t / base:10.2f}")


if __name__ == "__main__":
    main()
