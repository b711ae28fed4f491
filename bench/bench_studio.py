"""pcprint studio's speeds, each against a baseline measured in the same run.

1. a response update (POST /api/response, the 5-layer design with a new gap each time),
   server time; baseline: the same api calls in-process (target <= 50 ms);
2. a verified mesh rebuild (POST /api/build, a new gap each time: no cached build);
   baseline: api.make in-process with the same outputs;
3. the page in Chromium (if playwright and chromium are installed), the server a process of
   its own (``pcprint studio``) with an empty cache folder:

   * first curve from start: ``pcprint studio`` started and the page opened as soon as it
     prints its address (as the command opens the browser), to the first curve drawn;
   * first curve: page load to the first curve drawn, cold (the first page after the server
     started, once it is idle) and warm (the page reloaded once the server is idle); target
     <= 1 s;
   * field change: a gap typed in to the new curve drawn (cold: the first change after the
     page loaded; warm: the median of the rest), each change from an idle server; target
     <= 150 ms;
   * change over interval: the same field change, typed in 0.25 s after a new part was drawn,
     while the page's -3 dB point interval (a Monte Carlo run of seconds, asked for 50 ms
     after the part is shown) is being drawn: what a user making one change after another
     meets (the interval of the old state stops, or shares the cores with the response);
   * verified rebuild: the same change to the new part drawn in the 3D view (built,
     verified, its meshes fetched); target <= 1.5 s;
   * the server's CPU time [s] over each of them (user + system, from /proc), and until the
     server is idle again after a change (what the change cost in all: the rebuild and the
     -3 dB point's interval); the browser's CPU time [s] (all its processes: the WebGL of
     the view is drawn in software, SwiftShader, here), over each step and until the browser
     is idle again after a change (what the change cost the page in all: the curve, the
     part and its cut face drawn, the interval); on an idle two-core machine a step's wall
     time is about the larger of the two (at most their sum);
   * the page's work per answer: from a change's answer to its curve, form, table and
     findings drawn (studio.js's marks), the page's main thread alone.

   With ``--baseline DIR`` (another checkout of pcprint, e.g. ``git worktree add DIR
   COMMIT``), the same page measurements for DIR's server, rounds interleaved with this
   checkout's (so both see the same load), and the ratios this / baseline. The machine may
   be shared: the wall times are medians over the rounds, the CPU times say what each step
   costs whatever the load.

    python bench/bench_studio.py [--repeat N] [--rounds R] [--baseline DIR] [--no-browser]

Last measured (two cores shared with other work: load average 15 to 17, so every wall time
is several times an idle machine's; the CPU times and the ratios are the figures to read),
``--rounds 2 --changes 3 --repeat 3 --baseline`` the checkout before the warm-up and the
page's early first request (medians, this / baseline):

* first curve cold 1.98 / 3.85 s (0.51), the server's CPU for it 0.08 / 0.44 s (0.18: the
  warm-up did the rest before the page came); warm 1.79 / 2.36 s (0.76);
* field change warm 0.26 / 0.51 s (0.50), cold 0.43 / 0.58 s; the server's CPU 0.02 s of it,
  the page's 0.09 s: the rest is waiting for the cores;
* verified rebuild warm 1.49 / 1.94 s (0.77), cold 2.23 / 2.21 s;
* from start (start_round alone, two rounds): address printed 0.75-0.94 / 5.7-8.9 s, first
  curve 8.7-9.2 / 13.0-16.9 s (the modules load while the page does).

Not met at that load: the first curve within 1 s and a field change within 150 ms; the
server's own share of each (0.08 s, 0.02 s) is within them.

Measured again on a quiet machine (load average 1 to 3, the bench's own), the same options,
the baseline the checkout before the stoppable interval and the warm-up (this / baseline):

* first curve cold 0.52 / 0.81 s (0.64), warm 0.43 / 0.46 s: within 1 s;
* field change warm 0.083 / 0.109 s (0.76), and typed while the interval is drawn 0.083 /
  0.173 s (0.48): within 150 ms; the page's first change (cold) 0.355 / 0.198 s (1.80: the
  page's CPU 0.63 / 0.33 s, three.js being set up after the first curve): not within it;
* verified rebuild warm 0.71 / 0.73 s, cold 0.93 / 0.79 s: within 1.5 s;
* a response through the server 17.0 ms, the same api call in-process 12.2 ms.

The page's first change, traced (Chrome's tracing and CPU profiler on, load 10 to 17): the
change's handler (18 ms), a frame for the typed value, the answer (80 ms of the page's main
thread, 32 ms of it a layout forced by the plot's getBBox, the layers table made anew), a
frame; in the GPU process each frame of the page costs a SwapBuffers of 0.3-0.7 s there (the
whole page composited in SwiftShader; the same with the 3D canvas hidden), sharing the two
cores with the server. After each part: the view drawn four times, and 2.8 s of the page's
main thread waiting in getProgramInfoLog under the cut face's drawing (its materials were
disposed and made again, so their shader program was freed and compiled again). Now: the
view is made ready in idle time (three.js, the WebGL context, the shaders compiled
asynchronously), a rebuild draws it twice (its frame and the cut face's), no shader is
compiled again, the layers table and the form are filled in place and the plot forces no
layout. The same options, the baseline this checkout's parent on main (this / baseline):

* load average 2.3 to 4.7 as the rounds started (not below 1.5: the machine was shared):
  the page's first change (cold) 0.082 / 0.139 s (0.59), warm 0.085 / 0.124 s (0.69):
  within 150 ms; the page's work per answer 10 ms cold, 3 ms warm; the browser's CPU until
  it is idle after a change 1.56 / 1.97 s cold (0.79), 1.01 / 1.54 s warm (0.66); first
  curve cold 0.63 / 0.51 s, warm 0.81 / 0.81 s: within 1 s (the cold figure's difference is
  the servers' start, the same code: address printed 0.29 / 0.14 s); verified rebuild cold
  0.79 / 0.84 s, warm 0.73 / 0.69 s: within 1.5 s;
* load average 1.0 to 2.5: the first change 0.091 / 0.065 s, warm 0.060 / 0.064 s: within
  150 ms; the browser's CPU for a change 0.080 / 0.115 s cold, 0.055 / 0.110 s warm, until
  idle 1.54 / 1.70 s cold, 1.29 / 1.90 s warm (0.68); the page's work per answer 8 ms cold,
  4 ms warm; first curve cold 0.43 / 0.34 s, warm 0.50 / 0.26 s: within 1 s; rebuild cold
  0.69 / 0.57 s, warm 0.62 / 0.55 s: within 1.5 s. The first part (cold) came later in each
  of four runs: 1.46 / 0.93 s here, 2.09 / 1.45 s, 1.98 / 1.55 s (the checkouts' order
  swapped), 6.2 / 4.3 s at load 15: the shaders compiled in idle time share the cores with
  the server building that part;
* the checkouts' order swapped (the baseline's bench, load 6.1 at the end), main / this:
  the first change 0.144 / 0.074 s, warm 0.112 / 0.105 s; first curve cold 0.57 / 0.76 s,
  warm 0.77 / 0.57 s (two rounds' medians vary by a third whichever goes first);
* load average 6.7 to 7.2: the first change 0.106 / 0.096 s, warm 0.128 / 0.124 s; the
  browser's CPU until idle after a change 1.65 / 2.01 s cold (0.82), 1.31 / 1.77 s warm
  (0.74); first curve cold 0.85 / 0.98 s; rebuild cold 1.01 / 0.92 s, warm 0.98 / 0.94 s.
"""

from __future__ import annotations

import argparse
import http.client
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
TICK_S = 1.0 / os.sysconf("SC_CLK_TCK")


def post(host_port: str, path: str, body: dict) -> tuple[int, bytes]:
    conn = http.client.HTTPConnection(host_port, timeout=300)
    conn.request("POST", path, json.dumps(body), {"Content-Type": "application/json"})
    r = conn.getresponse()
    data = r.read()
    conn.close()
    return r.status, data


def median_ms(fn, repeat: int) -> float:
    times = []
    for i in range(repeat):
        t = time.perf_counter()
        fn(i)
        times.append(time.perf_counter() - t)
    return statistics.median(times) * 1e3


def in_process(repeat: int) -> float:
    """Parts 1 and 2; returns the server's response update time [ms]."""
    os.environ.setdefault("PCPRINT_CACHE_DIR", tempfile.mkdtemp(prefix="pcprint-bench-cache-"))
    from studio_server import running

    from pcprint import api

    gap = lambda i, k: f"layers.0.gap_mm={1.5 + 0.01 * i + 0.001 * k}"  # noqa: E731: a new design each time
    with tempfile.TemporaryDirectory() as designs, running(designs) as url:
        hp = url.split("//")[1]
        post(hp, "/api/response", {"source": {"preset": "5layer"}, "overrides": []})  # warm imports

        def direct_response(i):
            d = api.load("5layer", [gap(i, 1)], mesh=False)
            api.report(d, response=api.respond(d))
            api.check(d)

        def server_response(i):
            status, _ = post(hp, "/api/response", {"source": {"preset": "5layer"}, "overrides": [gap(i, 2)]})
            assert status == 200

        base = median_ms(direct_response, repeat * 4)
        srv = median_ms(server_response, repeat * 4)
        print(f"response update (5layer): server {srv:.1f} ms, in-process api {base:.1f} ms "
              f"(target <= 50 ms); ratio server / api: {srv / base:.2f}")

        def direct_build(i):
            api.make(api.load("5layer", [gap(i, 3)]), outputs=[("part.stl", "part"), ("fluid.stl", "fluid")], force=True)

        def server_build(i):
            status, _ = post(hp, "/api/build", {"source": {"preset": "5layer"}, "overrides": [gap(i, 4)]})
            assert status == 200

        base_b = median_ms(direct_build, repeat)
        srv_b = median_ms(server_build, repeat)
        print(f"verified mesh rebuild (5layer): server {srv_b:.0f} ms, in-process api.make of the part and "
              f"its cavities {base_b:.0f} ms (target <= 1500 ms); ratio server / api: {srv_b / base_b:.2f}")
    return srv


# ---- the page --------------------------------------------------------------------------------
def cpu_s(pid: int) -> float:
    """User + system CPU time [s] of process ``pid`` (and its threads)."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) * TICK_S


def browser_cpu_s(skip: int) -> float:
    """User + system CPU time [s] of this process's descendants but ``skip``'s (and its own):
    the browser's processes (its page, its GPU process drawing WebGL with SwiftShader)."""
    parent: dict[int, int] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    parent[int(entry)] = int(f.read().rsplit(")", 1)[1].split()[1])
            except OSError:
                continue
    me, total = os.getpid(), 0.0
    for pid in parent:
        p, seen = pid, 0
        while p not in (0, 1, me, skip) and seen < 64:
            p, seen = parent.get(p, 0), seen + 1
        if p == me and pid != me:
            try:
                total += cpu_s(pid)
            except OSError:
                continue
    return total


def wait_idle(pid: int, *, window_s: float = 0.4, busy_frac: float = 0.05, limit_s: float = 60.0,
              cpu=None) -> None:
    """Until the server (or what ``cpu()`` measures: the browser) uses under ``busy_frac`` of
    a core over ``window_s``."""
    cpu = cpu or (lambda: cpu_s(pid))
    end = time.monotonic() + limit_s
    while time.monotonic() < end:
        c = cpu()
        time.sleep(window_s)
        if cpu() - c < busy_frac * window_s:
            return


class Server:
    """``pcprint studio`` of checkout ``tree`` as a process, with an empty cache folder."""

    def __init__(self, tree: Path):
        self.started = time.perf_counter()
        self.designs = tempfile.mkdtemp(prefix="pcprint-bench-designs-")
        self.cache = tempfile.mkdtemp(prefix="pcprint-bench-cache-")
        env = {**os.environ, "PYTHONPATH": str(tree), "PCPRINT_CACHE_DIR": self.cache}
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        self.proc = subprocess.Popen([sys.executable, "-m", "pcprint", "studio", "--no-browser", "--port", "0",
                                      "--designs", self.designs], stderr=subprocess.PIPE, text=True, env=env,
                                     cwd=tree)
        line = self.proc.stderr.readline()
        self.address = next(w for w in line.split() if w.startswith("http"))

    def close(self) -> None:
        self.proc.terminate()
        self.proc.wait(20)
        shutil.rmtree(self.designs, ignore_errors=True)
        shutil.rmtree(self.cache, ignore_errors=True)


#: the page's own time [s] from the last response's answer to its curve, table and findings
#: drawn (studio.js's marks studio:answer and studio:drawn; None on a page without them)
PAGE_WORK = """() => { const last = (n) => performance.getEntriesByName(n, 'mark').slice(-1)[0];
    const a = last('studio:answer'), d = last('studio:drawn');
    return a && d && d.startTime >= a.startTime ? (d.startTime - a.startTime) / 1000 : null; }"""


def page_round(browser, tree: Path, changes: int, k: int) -> dict[str, list[float]]:
    """One server of ``tree``, one page: the measurements of part 3 (seconds)."""
    out: dict[str, list[float]] = {}

    def add(name, value):
        out.setdefault(name, []).append(value)

    server = Server(tree)
    pid = server.proc.pid
    ctx = browser.new_context(viewport={"width": 1500, "height": 950})
    page = ctx.new_page()

    def page_s() -> float:
        """The browser's CPU time [s] so far (every process of it)."""
        return browser_cpu_s(pid)

    try:
        wait_idle(pid)
        for kind in ("cold", "warm"):
            p0, c0, t0 = page_s(), cpu_s(pid), time.perf_counter()
            if kind == "cold":
                page.goto(server.address)
            else:
                page.reload()
            page.wait_for_function("Number(document.body.dataset.responses || 0) >= 1", timeout=60000, polling=10)
            add(f"first curve {kind}", time.perf_counter() - t0)
            add(f"first curve {kind} cpu", cpu_s(pid) - c0)
            add(f"first curve {kind} page cpu", page_s() - p0)
            marks = page.evaluate("""() => Object.fromEntries(performance.getEntriesByType('mark')
                .map((m) => [m.name, m.startTime / 1000]))""")
            if "studio:script" in marks:  # (the baseline's page has no marks)
                add(f"  page script started {kind}", marks["studio:script"])
                add(f"  page first curve {kind}", marks["studio:first-curve"])
            page.wait_for_function("Number(document.body.dataset.builds || 0) >= 1", timeout=120000, polling=10)
            add(f"first part {kind}", time.perf_counter() - t0)
            wait_idle(pid)
            ready = page.evaluate("(performance.getEntriesByName('studio:view-ready', 'mark')[0] || {}).startTime")
            if ready is not None:  # (the baseline's page has no such mark)
                add(f"  page 3D view ready {kind}", ready / 1000)
        for i in range(changes):
            kind = "cold" if i == 0 else "warm"
            n, b = page.evaluate("[Number(document.body.dataset.responses), Number(document.body.dataset.builds)]")
            gap = 1.6 + 0.01 * i + 0.001 * k
            p0 = page_s()
            c0, t0 = cpu_s(pid), time.perf_counter()
            page.evaluate(f"""() => {{ const el = document.querySelector('input[name="layers.0.gap_mm"]');
                el.value = '{gap}'; el.dispatchEvent(new Event('change')); }}""")
            page.wait_for_function(f"Number(document.body.dataset.responses) > {n}", timeout=60000, polling=5)
            add(f"field change {kind}", time.perf_counter() - t0)
            add(f"field change {kind} cpu", cpu_s(pid) - c0)
            add(f"field change {kind} page cpu", page_s() - p0)
            work = page.evaluate(PAGE_WORK)
            if work is not None:
                add(f"  page work per answer {kind}", work)
            page.wait_for_function(f"Number(document.body.dataset.builds) > {b}", timeout=120000, polling=10)
            add(f"rebuild {kind}", time.perf_counter() - t0)
            add(f"rebuild {kind} cpu", cpu_s(pid) - c0)
            add(f"rebuild {kind} page cpu", page_s() - p0)
            wait_idle(pid)
            add(f"change until idle {kind} cpu", cpu_s(pid) - c0)
            wait_idle(pid, cpu=page_s)
            add(f"change until idle {kind} page cpu", page_s() - p0)

        def change(gap: float) -> int:
            """Type ``gap`` in; the response count before it."""
            n = page.evaluate("Number(document.body.dataset.responses)")
            page.evaluate(f"""() => {{ const el = document.querySelector('input[name="layers.0.gap_mm"]');
                el.value = '{gap}'; el.dispatchEvent(new Event('change')); }}""")
            return n

        for i in range(changes):
            b = page.evaluate("Number(document.body.dataset.builds)")
            change(1.7 + 0.01 * i + 0.001 * k)  # a new part: its interval is drawn once it is shown
            page.wait_for_function(f"Number(document.body.dataset.builds) > {b}", timeout=120000, polling=10)
            time.sleep(0.25)
            b = page.evaluate("Number(document.body.dataset.builds)")
            p0, c0, t0 = page_s(), cpu_s(pid), time.perf_counter()
            n = change(1.75 + 0.01 * i + 0.001 * k)
            page.wait_for_function(f"Number(document.body.dataset.responses) > {n}", timeout=60000, polling=5)
            add("change over interval", time.perf_counter() - t0)
            add("change over interval cpu", cpu_s(pid) - c0)
            add("change over interval page cpu", page_s() - p0)
            page.wait_for_function(f"Number(document.body.dataset.builds) > {b}", timeout=120000, polling=10)
            wait_idle(pid)
    finally:
        ctx.close()
        server.close()
    return out


def start_round(browser, tree: Path) -> dict[str, list[float]]:
    """``pcprint studio`` of ``tree`` started, its page opened at once: the seconds from the
    start to the address printed and to the first curve drawn."""
    server = Server(tree)
    listening = time.perf_counter() - server.started
    ctx = browser.new_context(viewport={"width": 1500, "height": 950})
    page = ctx.new_page()
    try:
        page.goto(server.address)
        page.wait_for_function("Number(document.body.dataset.responses || 0) >= 1", timeout=120000, polling=10)
        first = time.perf_counter() - server.started
    finally:
        ctx.close()
        server.close()
    return {"start: address printed": [listening], "start: first curve from start": [first]}


TARGETS = {"first curve": 1.0, "field change": 0.15, "change over interval": 0.15, "rebuild": 1.5}


def pages(trees: dict[str, Path], rounds: int, changes: int) -> None:
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        print("page: skipped (playwright not installed)")
        return
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        print("page: skipped (chromium not installed)")
        return
    from test_studio_browser import BROWSER_ARGS

    got: dict[str, dict[str, list[float]]] = {name: {} for name in trees}
    loads: list[float] = []  # the load average as each round starts
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=BROWSER_ARGS, headless=True)
        try:
            for k in range(rounds):
                for name, tree in trees.items():  # interleaved: both see the same load
                    loads.append(os.getloadavg()[0])
                    for key, values in [*start_round(browser, tree).items(), *page_round(browser, tree, changes, k).items()]:
                        got[name].setdefault(key, []).extend(values)
        finally:
            browser.close()
    names = list(trees)
    keys = list(got[names[0]])
    print(f"\nthe page ({rounds} rounds; medians; wall [s] and the server's CPU [s]; "
          f"{os.cpu_count()} cores, load average {min(loads):.1f}-{max(loads):.1f} as the rounds started, "
          f"{os.getloadavg()[0]:.1f} at the end)")
    head = f"{'':34}" + "".join(f"{n:>14}" for n in names) + (f"{'ratio':>10}" if len(names) == 2 else "")
    print(head)
    for key in keys:
        vals = [statistics.median(got[n][key]) if got[n].get(key) else None for n in names]
        target = next((t for p, t in TARGETS.items() if key.startswith(p) and not key.endswith("cpu")), None)
        line = f"{key + (f' (<= {target:g} s)' if target else ''):34}" + "".join(
            f"{v:14.3f}" if v is not None else f"{'-':>14}" for v in vals)
        if len(vals) == 2:
            line += f"{vals[0] / vals[1]:10.2f}" if vals[1] else f"{'-':>10}"
        print(line)
    print("(cpu: the server process's; page cpu: the browser's processes' (page, GPU process drawing WebGL\n"
          " in software), which this bench's polling adds to; page ...: the page's own timeline from navigation\n"
          " start [s], the performance marks of studio.js; page work per answer [s]: from a change's answer to\n"
          " its curve, table and findings drawn, the page's main thread alone)")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5, help="repeats of the in-process measurements")
    ap.add_argument("--rounds", type=int, default=2, help="servers started per checkout for the page")
    ap.add_argument("--changes", type=int, default=4, help="field changes per page")
    ap.add_argument("--baseline", type=Path, help="another checkout of pcprint to measure the page against")
    ap.add_argument("--no-browser", action="store_true")
    ap.add_argument("--no-server", action="store_true", help="skip parts 1 and 2")
    args = ap.parse_args()
    if not args.no_server:
        in_process(args.repeat)
    if args.no_browser:
        return
    trees = {"this": ROOT}
    if args.baseline is not None:
        trees["baseline"] = args.baseline.resolve()
    pages(trees, args.rounds, args.changes)


if __name__ == "__main__":
    main()
