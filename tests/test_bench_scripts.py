"""The benchmark scripts (README "Development") still run: each once, at a tiny size.

These check that the scripts work and print their ratio line, not how fast anything is
(timings belong to the benchmarks themselves, never to assertions)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parent.parent / "bench"


@pytest.mark.parametrize("script, args, expect", [
    pytest.param("bench_build.py", ["--repeat", "1", "--stack", ""], "ratio 3MF / STL build:",
                 marks=pytest.mark.slow),  # builds and writes each format: one of the longest scripts
    ("bench_startup.py", ["--repeat", "1"], "ratio build / floor:"),
    pytest.param("bench_startup.py", ["--repeat", "1", "--baseline", str(BENCH.parent)], "ratio this / baseline",
                 marks=pytest.mark.slow),  # this checkout against itself: three commands twice, twice
    ("bench_check.py", ["--repeat", "1", "--preset", "minimal"], "check: spec + mesh rules"),
    ("bench_response.py", ["--designs", "50", "--points", "20", "--loop", "5", "--repeat", "1",
                           "--sweep-values", "3"], "ratio loop/batch"),
    ("bench_spec.py", [], "ratio"),
    ("bench_resins.py", ["--repeat", "1"], "ratio shipped / ruamel"),
    ("bench_layers.py", ["--layers", "5,400", "--repeat", "1"], "ratio dense/now"),
    ("bench_presets.py", ["--repeat", "1"], "build every printable preset"),
    ("bench_continuum.py", ["--refine", "0"], "convergence"),
    ("bench_calibrate.py", ["--draws", "20", "--loop", "5"], "ratio loop / batch:"),
    pytest.param("bench_design.py", ["--samples", "50", "--repeat", "1", "--targets", "1000"], "ratio",
                 marks=pytest.mark.slow),  # design searches: the longest script by far
    ("bench_lazy.py", ["--repeat", "1", "--importer", "pcprint.io.threemf"], "pcprint.io.threemf -> xml.etree.ElementTree"),
    pytest.param("bench_trust.py", ["--samples", "100", "--targets", "600"], "ratio inside / any wall time",
                 marks=pytest.mark.slow),  # two design searches
    ("bench_interval_seeds.py", ["--presets", "1layer", "--seeds", "3", "--samples", "40", "--scaling"],
     "ratio sd at 40 / at 160 draws"),
    ("bench_studio.py", ["--repeat", "1", "--no-browser"], "ratio server / api:"),
    ("bench_slice.py", ["--layers", "1", "--repeat", "1", "--pixel-mm", "0.1"], "ratio slice / build"),
    ("bench_slice.py", ["--interval", "1layer", "--repeat", "1", "--pixel-mm", "0.2"],
     "the same corner and elasticities: True"),
    pytest.param("bench_interval.py", ["--draws", "50,100", "--seeds", "2"], "ratio 100 / 50 draws:",
                 marks=pytest.mark.slow),  # one of the longest scripts
    pytest.param("bench_frontier.py", ["--samples", "200", "--printers", "form2", "--resins", "flexible80a", "--plot",
                                       "frontier.png"], "ratio slowest / fastest",
                 marks=pytest.mark.slow),  # a design search per printer and resin
])
def test_bench_script_runs(script, args, expect, tmp_path):
    if script == "bench_continuum.py":
        pytest.importorskip("skfem")
    if script == "bench_studio.py":
        pytest.importorskip("starlette")
        pytest.importorskip("uvicorn")
    res = subprocess.run([sys.executable, str(BENCH / script), *args], cwd=tmp_path, capture_output=True,
                         text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert expect in res.stdout, res.stdout
    if "--plot" in args:
        png = tmp_path / args[args.index("--plot") + 1]
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"wrote {png.name} (1 points)" in res.stdout


def test_frontier_plot_has_units_every_resin_and_its_legend_outside_the_points():
    import importlib.util

    pytest.importorskip("matplotlib")
    spec = importlib.util.spec_from_file_location("bench_frontier", BENCH / "bench_frontier.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    points = [("form2", "flexible80a", 22.2, 0.086), ("form2", "clear", 18.9, 10.4),
              ("form3", "flexible80a", 24.5, 0.136), ("form3", "tough1500", 16.6, 10.4)]
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = bench.figure(points)
    FigureCanvasAgg(fig).draw()
    (ax,) = fig.axes
    assert ax.get_xlabel().endswith("(mm)") and ax.get_ylabel().endswith("(dB)")
    assert ax.get_yscale() == "log"
    legend = ax.get_legend()
    assert [t.get_text() for t in legend.get_texts()] == ["form2", "form3"]
    renderer = fig.canvas.get_renderer()
    box = legend.get_window_extent(renderer)
    assert box.x0 >= ax.get_window_extent(renderer).x1  # outside the axes: covers no point
    labels = [t for t in ax.texts]
    assert sorted(t.get_text() for t in labels) == sorted(r for _, r, _, _ in points)
    together = bench.figure(points + [("form2", "grey", 18.9, 10.4)])  # on top of form2 clear: one label
    assert sorted(t.get_text() for t in together.axes[0].texts) == ["clear, grey", "flexible80a", "flexible80a",
                                                                     "tough1500"]
    fig_box = fig.bbox
    for t in labels + [legend]:  # nothing drawn off the figure
        b = t.get_window_extent(renderer)
        assert fig_box.x0 <= b.x0 and b.x1 <= fig_box.x1 and fig_box.y0 <= b.y0 and b.y1 <= fig_box.y1
    (xs, ys) = zip(*[(d, e) for _, _, d, e in points])
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    assert x0 < min(xs) and max(xs) < x1 and y0 < min(ys) and max(ys) < y1
