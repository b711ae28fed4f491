"""Cost of ``pcprint design``: whole-process time and designs evaluated for three targets,
and how the cost grows with the number of free fields, in one run.

    python bench/bench_design.py [--samples N] [--repeat N] [--targets 600,1000,1500]

Part 1 runs ``pcprint design --corner-hz F -o x.yaml --json`` as a fresh process per
target (interpreter start-up, imports, the search, the build and mesh check of the winner,
the write: what a user waits for) over the paper's space (the default free fields: layer
count 1-8, gap, wall, core radius, length, tie diameter) and reports the median seconds and
the designs the model evaluated. The target is <= 10 s whole-process on the 2-core
machine. Part 2 times the search alone (``api.design`` in this process) from the 3-layer
preset with 1, 2, ... 6 free fields, as a ratio against the one-field search measured in
the same run, with the designs evaluated per field count. Part 3 (``--quality``, default
targets 300, 600, 1200, 2400 Hz) runs the default design per target as a fresh process and
reads the written spec back: its -3 dB point, the attenuation at a tenth of the target,
the highest level of the whole curve (peak), the static level, the objective, the trust
verdict (the checks that fail), the corner's 95 % interval (resin and printer; the
printer's part alone) and the wall time (a target out of reach: its one-line answer), for
each ``--trust`` mode given (default: inside, the design default, and any). Part 4
(``--printed``, default targets 300, 600, 1200 Hz and ``--match biological``) runs each
target before (``--geometry cad --margin-pct 0``: the CAD on target, at the rules' edge)
and after (the default: the printed part on target, a 10 % margin) as a fresh process and slices the written spec in
full: the CAD corner, the as-printed corner and its error against the target, the
attenuation at a tenth of the target on the printed curve (for the match: the RMS error
of the printed curve against the biological one), the stop band's margin on the printed
curve, the binding limits' count and their least margin, the corner's 95 % interval and
its printer part, and the wall and CPU time of the design. Run it with ``PYTHONPATH`` on
another checkout to measure that one in the same way. Part 5 (``--spread``, e.g.
300,600,1200,match, with ``--baseline DIR`` a checkout of the code to compare with) runs the
default design of each target by both codes as fresh processes in one run and slices each
written spec in full: the CAD and printed corners, the error, the attenuation at a tenth of
the target on the printed curve and at the worse end of the printer's spread
(docs/printing.md section 9), the printed curve's peak and its worse end, the least rule
margin, the interval with its resin, printer and exposure parts, the wall and CPU time and
the CPU ratio after / before (``--baseline DIR`` alone: part 5 for 300, 600, 1200 Hz and
``--match biological``). Part 6 (``--margin``, e.g. 300,600,1200,match) runs the default design
of each target and its ``--margin-pct 0`` as fresh processes: the fit at each margin, what the
default's JSON states the margin costs (``margin_cost``) and the wall times. Part 7 (``--reach default,3layer-3free,1layer-lamella``, with
``--baseline DIR`` to compare) asks each range's reach (``--corner-hz 5000``, exit 1) of both
codes as fresh processes: the stated range, whether each end's design holds at the worse end
of the printer's spread, and the CPU time with the ratio after / before.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_build import pcprint_cmd  # noqa: E402

FIELDS = ("length_mm=5..40", "ties.diameter_mm=0.2..1.5", "core.radius_mm=1.6..8", "gap_mm=0.5..3",
          "wall_mm=0.2..2", "layers.count=1..8")


def whole_process(targets, samples, repeat) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        for hz in targets:
            times, evaluated, got = [], None, None
            for _ in range(repeat):
                cmd = [*pcprint_cmd(), "design", "--corner-hz", str(hz), "-o", "x.yaml", "--json", "-q"]
                if samples:
                    cmd += ["--samples", str(samples)]
                t0 = time.perf_counter()
                res = subprocess.run(cmd, cwd=tmp, capture_output=True, text=True)
                times.append(time.perf_counter() - t0)
                if res.returncode != 0:
                    raise SystemExit(f"pcprint design --corner-hz {hz} failed: {res.stderr}")
                out = json.loads(res.stdout)
                evaluated, got = out["evaluated"], out["achieved"]["corner_hz"]
            print(f"design --corner-hz {hz:>6}: {statistics.median(times):6.2f} s whole-process (median of {repeat}), "
                  f"{evaluated} designs evaluated, -3 dB point {got:.5g} Hz")


def by_free_count(samples, target_hz) -> None:
    from pcprint import api

    base_t = None
    for n in range(1, len(FIELDS) + 1):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            try:
                res = api.design(output=str(Path(tmp) / "x.yaml"), corner_hz=target_hz, free=FIELDS[:n],
                                 samples=samples or None)
                evaluated = res.search.evaluated
                note = f"diameter {res.winner.objective:.4g} mm"
            except Exception as exc:  # a target one field cannot reach: still a cost
                evaluated, note = None, f"({type(exc).__name__}: {exc})"[:80]
            dt = time.perf_counter() - t0
        base_t = base_t or dt
        print(f"{n} free field(s) {'+'.join(f.split('=')[0] for f in FIELDS[:n])}: {dt:6.2f} s, "
              f"ratio {dt / base_t:5.2f}x vs 1 field, {evaluated} designs evaluated; {note}")


def quality(targets, samples, modes=("inside", "any"), extra=()) -> None:
    import math

    import numpy as np

    from pcprint import api
    from pcprint.physics.response import respond

    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"{'trust':>6} {'target':>7} {'corner':>9} {'att f/10':>9} {'peak':>7} {'static':>7} {'diameter':>9} "
          f"{'verdict':>24} {'corner 95 % [Hz]':>17} {'width':>6} {'printer':>7} {'wall':>6} {'cpu':>6}")
    with tempfile.TemporaryDirectory() as tmp:
        for mode, hz in ((m, h) for m in modes for h in targets):
            out = Path(tmp) / f"q{hz:g}{mode}.yaml"
            cmd = [*pcprint_cmd(), "design", "--corner-hz", f"{hz:g}", "-o", str(out), "-q", "--json",
                   "--trust", mode, *extra]
            if samples:
                cmd += ["--samples", str(samples)]
            ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            res = subprocess.run(cmd, cwd=tmp, capture_output=True, text=True)
            dt = time.perf_counter() - t0
            ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu = (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime)
            if res.returncode != 0:
                print(f"{mode:>6} {hz:7g}  exit {res.returncode} in {dt:.2f} s: {res.stderr.strip()[:400]}")
                continue
            js = json.loads(res.stdout)
            verdict = js["trust"]["verdict"] + (f" ({','.join(js['trust']['failed'])})" if js["trust"]["failed"] else "")
            ci = js["corner_interval"]
            lo_hi = "-" if ci["corner_hz_ci95"] is None else "{:.4g}-{:.4g}".format(*ci["corner_hz_ci95"])
            width = "-" if ci["spread_pct"] is None else f"{ci['spread_pct']:.0f}%"
            pr = ci["parts"]["printer"]["spread_pct"]
            printer = "-" if pr is None else f"{pr:.1f}%"
            d = api.load(str(out))
            f = np.logspace(math.log10(hz) - 3, math.log10(hz) + 3, 601)
            r = respond(d, f)
            att = -20.0 * math.log10(abs(r.at([hz / 10.0])[0]))
            peak = max(float(np.max(r.db)), r.peak_db if r.peak_db is not None else -math.inf)
            print(f"{mode:>6} {hz:7g} {r.corner_hz:9.5g} {att:8.2f}dB {peak:6.2f}dB {r.static_db:6.2f}dB "
                  f"{2 * d.outer_radius_mm:7.3f}mm {verdict:>24} {lo_hi:>17} {width:>6} {printer:>7} "
                  f"{dt:5.2f}s {cpu:5.2f}s")


def printed(targets, samples) -> None:
    import math

    import numpy as np

    from pcprint import api

    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"{'geometry':>8} {'target':>10} {'CAD Hz':>8} {'printed Hz':>10} {'error':>7} {'att f/10':>9} "
          f"{'stop margin':>11} {'binding':>7} {'least margin':>12} {'corner 95 % [Hz]':>17} {'printer':>7} "
          f"{'wall':>6} {'cpu':>6}")
    with tempfile.TemporaryDirectory() as tmp:
        for hz in targets:
            for geometry, how in (("cad", ["--geometry", "cad", "--margin-pct", "0"]), ("printed", [])):
                out = Path(tmp) / f"p{hz}{geometry}.yaml"
                what = ["--match", "biological", "--band", "5..1000"] if hz == "match" else ["--corner-hz", hz]
                cmd = [*pcprint_cmd(), "design", *what, "-o", str(out), "-q", "--json", *how]
                if samples:
                    cmd += ["--samples", str(samples)]
                ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
                t0 = time.perf_counter()
                res = subprocess.run(cmd, cwd=tmp, capture_output=True, text=True)
                dt = time.perf_counter() - t0
                ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
                cpu = (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime)
                if res.returncode != 0:
                    print(f"{geometry:>8} {hz:>10}  exit {res.returncode} in {dt:.2f} s: {res.stderr.strip()[:300]}")
                    continue
                js = json.loads(res.stdout)
                d = api.load(str(out))
                if hz == "match":
                    f = np.logspace(math.log10(5.0), math.log10(1000.0), 40)
                    ref = api.respond(api.load("biological", mesh=False), f).db
                else:
                    f = np.logspace(math.log10(float(hz)) - 2, math.log10(float(hz)) + 2, 401)
                a, resp = api.as_printed_response(d, freq_hz=f)
                cad = api.respond(d).corner_hz
                if hz == "match":
                    err = "-"
                    att = f"{float(np.sqrt(np.mean((resp.db - ref) ** 2))):.3f}dB*"
                else:
                    err = f"{100.0 * (a['corner_hz'] / float(hz) - 1.0):+.2f}%"
                    att = f"{-float(np.interp(math.log(float(hz) / 10.0), np.log(f), resp.db)):.2f}dB"
                stops = [sb for sb in js["curve"]["stopbands"] if sb.get("margin_db") is not None]
                stop = f"{min(sb['margin_db'] for sb in stops):+.2f}dB" if stops else "-"
                margins = [m["margin_pct"] for m in js["binding_margins"] if m.get("margin_pct") is not None]
                least = f"{min(margins):.2f}%" if margins else "-"
                ci = js["corner_interval"]
                lo_hi = "-" if ci["corner_hz_ci95"] is None else "{:.4g}-{:.4g}".format(*ci["corner_hz_ci95"])
                pr = ci["parts"]["printer"]["spread_pct"]
                print(f"{geometry:>8} {hz:>10} {cad:8.5g} {a['corner_hz']:10.5g} {err:>7} {att:>9} {stop:>11} "
                      f"{len(js['binding']):7d} {least:>12} {lo_hi:>17} {'-' if pr is None else f'{pr:.1f}%':>7} "
                      f"{dt:5.2f}s {cpu:5.2f}s")
    print("* for --match biological: the RMS error of the printed curve against the biological one over 5..1000 Hz")


def _worst_at_tenth(d, hz: float):
    """(the attenuation at a tenth of ``hz`` on the closed form's printed curve, at the worse
    end of the printer's spread) of a written design: pcprint.inverse.printer_worst on it."""
    from pcprint import checks, inverse
    from pcprint.inverse import printer_worst
    from pcprint.inverse.evaluate import Evaluator
    from pcprint.inverse.space import Space, parse_free
    from pcprint.slicing import fast

    profile = checks.resolve_profile(d)
    target = inverse.Target(kind="corner", corner_hz=hz, stopbands=(inverse.Stopband(20.0, ratio=0.1),))
    ev = Evaluator(Space(d, [parse_free("gap_mm=0.5..3")]), target, "diameter", printed=fast.PrintedGeometry(profile))
    model = ev.printed.model(d)
    from pcprint import api

    w = printer_worst.worst(ev, d, model, printer_worst.parameters(d, model, profile, api._printer_spread()))
    return w["stopbands"][0]["worst_printer_db"], (w["peak"] or {}).get("worst_printer_peak_db")


def spread(targets, samples, baseline: str | None) -> None:
    """Part 5: the default design of each target by the code at ``baseline`` (a checkout,
    run as a fresh process with it first on PYTHONPATH) and by this one, in one run: the
    full slice of each written spec, its stop band at the nominal and at the printer's
    worst (this checkout's pcprint.inverse.printer_worst on both), the interval and the
    time, with the after / before ratio of the CPU time."""
    import math

    import numpy as np

    from pcprint import api

    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"{'code':>6} {'target':>7} {'CAD Hz':>8} {'printed':>8} {'error':>7} {'att f/10':>9} {'worst':>7} "
          f"{'peak':>6} {'worst pk':>8} {'least rule':>10} {'corner 95 % [Hz]':>17} {'resin':>6} {'printer':>7} "
          f"{'exposure':>8} {'wall':>6} {'cpu':>6} {'ratio':>6}")
    runs = [("before", baseline), ("after", None)] if baseline else [("after", None)]
    with tempfile.TemporaryDirectory() as tmp:
        for hz in targets:
            cpu_of = {}
            for code, where in runs:
                out = Path(tmp) / f"s{hz}{code}.yaml"
                what = ["--match", "biological", "--band", "5..1000"] if hz == "match" else ["--corner-hz", hz]
                env = dict(os.environ)
                cmd = [*pcprint_cmd(), "design", *what, "-o", str(out), "-q", "--json"]
                if where:
                    env["PYTHONPATH"] = str(Path(where).resolve())
                    cmd = [sys.executable, "-c", "from pcprint.cli import main; main()", *cmd[len(pcprint_cmd()):]]
                if samples:
                    cmd += ["--samples", str(samples)]
                ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
                t0 = time.perf_counter()
                res = subprocess.run(cmd, cwd=tmp, capture_output=True, text=True, env=env)
                dt = time.perf_counter() - t0
                ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
                cpu = (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime)
                cpu_of[code] = cpu
                ratio = f"{cpu / cpu_of['before']:.2f}x" if code == "after" and "before" in cpu_of else "-"
                if res.returncode != 0:
                    print(f"{code:>6} {hz:>7}  exit {res.returncode} in {dt:.2f} s wall, {cpu:.2f} s cpu ({ratio}): "
                          f"{res.stderr.strip()[-240:]}")
                    continue
                js = json.loads(res.stdout)
                d = api.load(str(out))
                cad = api.respond(d).corner_hz
                if hz == "match":
                    f = np.logspace(math.log10(5.0), math.log10(1000.0), 40)
                    ref = api.respond(api.load("biological", mesh=False), f).db
                    a, resp = api.as_printed_response(d, freq_hz=f)
                    err = f"{float(np.sqrt(np.mean((resp.db - ref) ** 2))):.3f}dB*"
                    att = worst = "-"
                    _, wpk = _worst_at_tenth(d, a["corner_hz"])
                else:
                    f = np.logspace(math.log10(float(hz)) - 2, math.log10(float(hz)) + 2, 401)
                    a, resp = api.as_printed_response(d, freq_hz=f)
                    err = f"{100.0 * (a['corner_hz'] / float(hz) - 1.0):+.2f}%"
                    att = f"{-float(np.interp(math.log(float(hz) / 10.0), np.log(f), resp.db)):.2f}"
                    w, wpk = _worst_at_tenth(d, float(hz))
                    worst = f"{w:.2f}"
                peak = f"{float(np.max(resp.db)):+.2f}"
                margins = [m["margin_pct"] for m in js["binding_margins"] if m.get("margin_pct") is not None]
                least = f"{min(margins):.1f}%" if margins else "-"
                ci = js["corner_interval"]
                lo_hi = "-" if ci["corner_hz_ci95"] is None else "{:.4g}-{:.4g}".format(*ci["corner_hz_ci95"])
                part = {k: ci["parts"].get(k, {}).get("spread_pct") for k in ("resin", "printer", "exposure")}
                pct = {k: "-" if v is None else f"{v:.0f}%" for k, v in part.items()}
                print(f"{code:>6} {hz:>7} {cad:8.5g} {a['corner_hz']:8.5g} {err:>7} {att:>9} {worst:>7} {peak:>6} "
                      f"{'-' if wpk is None else f'{wpk:+.2f}':>8} {least:>10} {lo_hi:>17} {pct['resin']:>6} "
                      f"{pct['printer']:>7} {pct['exposure']:>8} {dt:5.2f}s {cpu:5.2f}s {ratio:>6}")
    print("att f/10 and worst: dB at a tenth of the target on the printed curve (full slice) and at the worse end of "
          "the printer's spread (closed form, first order); * for --match biological: the RMS error of the printed "
          "curve against the biological one over 5..1000 Hz")


def _run_design(tmp: str, hz: str, name: str, extra=()) -> tuple[dict | None, float, str]:
    """``pcprint design`` for ``hz`` (``match``: --match biological) as a fresh process:
    (its JSON, or None with the error's first line; the wall time)."""
    what = ["--match", "biological", "--band", "5..1000"] if hz == "match" else ["--corner-hz", hz]
    cmd = [*pcprint_cmd(), "design", *what, "-o", str(Path(tmp) / name), "-q", "--json", *extra]
    t0 = time.perf_counter()
    res = subprocess.run(cmd, cwd=tmp, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if res.returncode != 0:
        return None, dt, (res.stderr.strip().splitlines() or [""])[0].removeprefix("Error: ")
    return json.loads(res.stdout), dt, ""


def _fit(js: dict, hz: str) -> str:
    return f"{js['achieved']['rms_db']:.3f}dB" if hz == "match" else f"{js['objective']['value']:.4g}mm"


def margin(targets) -> None:
    """Part 6: what the default margin costs each target. The default design (10 %) as a fresh
    process: its fit (RMS error of a match, or the diameter on target), the JSON's
    ``margin_cost`` (the rules the winner sits on through the margin, the search at
    --margin-pct 0 beside it: its fit on the search's closed form and the rules the printer's
    95 % tolerance breaks on it, and that search's seconds), the whole run's wall time; then
    ``--margin-pct 0`` as its own fresh process (its own search from the start, its winner built
    and sliced), whose fit checks the one the default states for margin 0."""
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as tmp:
        for hz in targets:
            js, dt, err = _run_design(tmp, hz, f"m{hz}.yaml")
            js0, dt0, err0 = _run_design(tmp, hz, f"m{hz}-0.yaml", ["--margin-pct", "0"])
            if js is None:
                print(f"{hz:>6} margin 10 %: {err} ({dt:.2f} s)")
            else:
                mc = js["margin_cost"]
                line = f"{hz:>6} margin 10 %: {_fit(js, hz)} in {dt:.2f} s; bound by the margin: {mc['bound_by'] or '-'}"
                if mc["compared"]:
                    e = mc["at_margin_0"]
                    fit0 = f"{e['rms_db']:.3f}dB" if hz == "match" else f"{e[js['objective']['name']]:.4g}mm"
                    line += (f"; stated at 0 %: {fit0} (cost {next(iter(mc['cost'].values())):.3g}), its tolerance "
                             f"breaks {[b['rule'] for b in e['tolerance_breaks']]}, searched in {mc['seconds']:.2f} s")
                print(line)
            print(f"{hz:>6} margin 0 %:  " + (f"{_fit(js0, hz)} in {dt0:.2f} s" if js0 is not None else f"{err0} ({dt0:.2f} s)"))


#: part 7's ranges: (name, the arguments of ``pcprint design``; a preset written as
#: NAME@lamella_mid is given as a spec file under that radius convention)
REACH_RANGES = {
    "default": (),
    "3layer-3free": ("--free", "length_mm=5..40", "--free", "gap_mm=0.5..3", "--free", "wall_mm=0.2..2",
                     "--trust", "any"),
    "1layer-lamella": ("--from", "1layer@lamella_mid", "--free", "length_mm=5..40", "--free",
                       "ties.diameter_mm=0.2..1.5"),
}


def reach(names, baseline: str | None) -> None:
    """Part 7: the held reach of each of :data:`REACH_RANGES` (``--corner-hz 5000``, exit 1)
    by the code at ``baseline`` and by this one, as fresh processes in one run: the stated
    range, whether each end's design holds at the printer's spread's worse end, and the
    CPU time with the ratio after / before."""
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    runs = [("before", baseline), ("after", None)] if baseline else [("after", None)]
    root = Path(__file__).resolve().parents[1]
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            args = list(REACH_RANGES[name])
            for i, a in enumerate(args):
                if a.endswith("@lamella_mid"):
                    text = (root / "presets" / f"{a.split('@')[0]}.yaml").read_text(encoding="utf-8")
                    (Path(tmp) / "from.yaml").write_text(text + "\nmodel:\n  radius: lamella_mid\n", encoding="utf-8")
                    args[i] = str(Path(tmp) / "from.yaml")
            cpu_of = {}
            for code, where in runs:
                env = dict(os.environ)
                cmd = [*pcprint_cmd(), "design", "--corner-hz", "5000", *args, "-o", "r.yaml", "--json"]
                if where:
                    env["PYTHONPATH"] = str(Path(where).resolve())
                    cmd = [sys.executable, "-c", "from pcprint.cli import main; main()", *cmd[len(pcprint_cmd()):]]
                ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
                res = subprocess.run(cmd, cwd=tmp, capture_output=True, text=True, env=env)
                ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
                cpu_of[code] = (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime)
                ratio = f"{cpu_of[code] / cpu_of['before']:.2f}x" if code == "after" and "before" in cpu_of else "-"
                try:
                    ends = json.loads(res.stdout)["reach"]
                except (ValueError, KeyError):
                    print(f"{code:>6} {name:>15}  exit {res.returncode}: {res.stderr.strip()[-200:]}")
                    continue
                lo, hi = ends["lowest"], ends["highest"]
                print(f"{code:>6} {name:>15}  {lo['target_hz']:8.5g} - {hi['target_hz']:8.5g} Hz  holds: "
                      f"{lo.get('holds_across_printer_spread')}/{hi.get('holds_across_printer_spread')}  "
                      f"{cpu_of[code]:5.2f} s cpu {ratio:>6}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=0, help="designs in the global stage (0: the default)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--targets", default="600,1000,1500")  # 2000 Hz: above the trust region's reach
    ap.add_argument("--fields-target", type=float, default=1500.0)
    ap.add_argument("--quality", default=None, metavar="HZ,HZ,...",
                    help="only part 3, for these targets (e.g. 300,600,1200,2400)")
    ap.add_argument("--trust", default="inside,any", help="the --trust modes of part 3 (comma-separated)")
    ap.add_argument("--design-args", default="", help="more arguments for part 3's design, e.g. '--max-spread-pct 8'")
    ap.add_argument("--printed", default=None, metavar="HZ,...,match",
                    help="only part 4, for these targets ('match': --match biological), e.g. 300,600,1200,match")
    ap.add_argument("--spread", default=None, metavar="HZ,...,match",
                    help="only part 5, for these targets, e.g. 300,600,1200,match")
    ap.add_argument("--baseline", default=None, metavar="DIR",
                    help="part 5: a checkout of the code to compare with (its default design, as a fresh process); "
                         "alone, part 5 for 300,600,1200,match")
    ap.add_argument("--margin", default=None, metavar="HZ,...,match",
                    help="only part 6 (what the default margin costs), e.g. 300,600,1200,match")
    ap.add_argument("--reach", default=None, metavar="NAME,...",
                    help="only part 7, for these ranges (" + ", ".join(REACH_RANGES) + "), with --baseline to compare")
    args = ap.parse_args()
    if args.margin:
        margin(args.margin.split(","))
        return
    if args.reach:
        reach(args.reach.split(","), args.baseline)
        return
    if args.baseline and not args.spread:  # --baseline alone: part 5 for its four targets
        args.spread = "300,600,1200,match"
    if args.spread:
        spread(args.spread.split(","), args.samples, args.baseline)
        return
    if args.printed:
        printed(args.printed.split(","), args.samples)
        return
    if args.quality:
        import shlex

        quality([float(x) for x in args.quality.split(",")], args.samples, tuple(args.trust.split(",")),
                tuple(shlex.split(args.design_args)))
        return
    whole_process([float(x) for x in args.targets.split(",")], args.samples, args.repeat)
    by_free_count(args.samples, args.fields_target)


if __name__ == "__main__":
    main()
