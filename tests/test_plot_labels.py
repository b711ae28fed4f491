"""What the plots say: axis labels carry units, every drawn line is in the legend."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

from pcprint import api  # noqa: E402


def test_the_sweep_x_label_names_the_unit():
    from pcprint.io.plots import field_label, sweep_plot
    from pcprint.physics.sweep import sweep

    sw = sweep("3layer", "fluid.viscosity_pa_s=1,4.5,18")
    ax = sweep_plot(sw)["axes"][-1]
    assert ax.get_xlabel() == "fluid.viscosity_pa_s [Pa*s]"
    assert field_label("layers.0.gap_mm") == "layers.0.gap_mm [mm]"
    assert field_label("layers.count") == "layers.count"  # no unit: the path alone


def test_the_design_plot_has_the_target_in_its_legend(tmp_path):
    from pcprint.io.design_plots import match_figure

    res = api.design(output=str(tmp_path / "d.yaml"), corner_hz=600, samples=60, margin_pct=0)
    fig = match_figure(res)
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "target: -3 dB at 600 Hz ± 1 %" in labels
    target = [ln for ln in ax.get_lines() if ln.get_label().startswith("target")]
    assert len(target) == 1 and list(target[0].get_xdata()) == [600, 600]
    # searched on the printed part (the default): the curve it was judged on, beside the CAD's
    assert res.geometry == "printed"
    printed = res.as_printed
    (line,) = [ln for ln in ax.get_lines() if ln.get_label().startswith("d as printed")]
    assert line.get_label() == f"d as printed (-3 dB at {printed['corner_hz']:.4g} Hz)"
    assert list(line.get_xdata()) == printed["curve"]["freq_hz"] and list(line.get_ydata()) == printed["curve"]["db"]
    cad = res.made.response.corner_hz
    assert f"d (CAD) (-3 dB at {cad:.4g} Hz)" in labels and line.get_label() in labels
    assert fig.axes[0].get_title().endswith("(as printed)")


def test_log_axis_ticks_stay_mathtext_while_user_text_is_drawn_as_typed():
    # a user's "$\frac{$" in a title or label is plain text (mathtext would fail to parse it),
    # but the log axis's own "10^3" tick labels are matplotlib's mathtext and must render as such
    from pcprint.io.plots import bode, figure_bytes

    out = bode([api.respond(api.load("3layer", mesh=False))], labels=[r"a$\frac{$b"], title=r"t$\frac{$")
    fig = out["figure"]
    png = figure_bytes(fig, "x.png")
    assert png.startswith(b"\x89PNG")
    ax = fig.axes[0]
    ticks = [t for t in ax.get_xticklabels() if t.get_text()]
    assert ticks and all(t.get_parse_math() for t in ticks)
    assert any(r"\mathdefault{10^{" in t.get_text() for t in ticks)  # drawn as 10 with a superscript
    assert not ax.title.get_parse_math() and ax.title.get_text() == r"t$\frac{$"
    assert all(not t.get_parse_math() for t in ax.get_legend().get_texts())
