"""``pcprint design --corner-hz F | --match SPEC_OR_CSV --band LO..HI -o SPEC.yaml``: inverse design."""

from __future__ import annotations

import shlex
import sys
from pathlib import Path
from typing import Callable

import click

from pcprint.cli.common import (OutputPath, EXIT_CODES_HELP, FiniteFloat, guard, info, preset_dir_option, preset_dirs_from,
                                say, summary_options)
from pcprint.errors import SpecError
from pcprint.inverse import request as inverse_request

from pcprint.cli import response as cli_response
from pcprint import inverse
from pcprint.io import jsonio
from pcprint.physics import trust as physics_trust
from pcprint.spec import plausibility
from pcprint.io import plots

__lazy_modules__ = ["pcprint.api", "pcprint.io.atomic", "pcprint.io.design_plots", "pcprint.io.designed_spec"]
import pcprint.api as api
import pcprint.io.atomic as atomic
import pcprint.io.design_plots as design_plots
import pcprint.io.designed_spec as designed_spec

#: design's exit 1 is also a target out of reach (the generic footer says only rule errors)
DESIGN_EXIT_HELP = EXIT_CODES_HELP.replace(
    "1 design-rule errors;", "1 out of reach: no printable design within the free ranges reaches the target;")

def _v(v) -> str:
    return v if isinstance(v, str) else f"{v:g}"


def _click_option(opt: inverse_request.Option) -> Callable:
    """The click option of one row of the request's table."""
    names = [opt.flag] if opt.flag.lstrip("-").replace("-", "_") == opt.name else [opt.flag, opt.name]
    kw: dict = {"help": opt.help}
    if opt.kind == "flag":
        return click.option(*names, is_flag=True, **kw)
    if opt.metavar:
        kw["metavar"] = opt.metavar
    if opt.show_default:
        kw["show_default"] = True
    if opt.kind == "list":
        return click.option(*names, multiple=True, **kw)
    kw["default"] = opt.default
    if opt.kind == "float":
        kw["type"] = FiniteFloat()
    elif opt.kind == "int":
        kw["type"] = click.IntRange(opt.lo, opt.hi)
    elif opt.kind == "choice":
        kw["type"] = click.Choice(opt.choices)
    return click.option(*names, **kw)


#: what the command does with the answer (not part of the request), listed after --minimize
_OUTPUT_OPTIONS = (
    click.option("-o", "--output", required=True, type=OutputPath(dir_okay=False, path_type=str),
                 help="The spec file to write (.yaml); an existing file is refused unless --force."),
    click.option("--force", is_flag=True, help="Overwrite the -o file if it exists."),
    click.option("--json", "json_out", is_flag=True, help="Print the result as JSON on stdout."),
    click.option("--pareto", "pareto_path", type=OutputPath(dir_okay=False, path_type=str), default=None,
                 help="Write the trade-off between the objective and the target measure: .csv (the front) or "
                 ".png/.svg/.pdf (a plot)."),
    click.option("--plot", "plot_path", type=OutputPath(dir_okay=False, path_type=str), default=None,
                 help="Write the Bode plot of the design against the target (.png, .svg or .pdf)."),
)


def design_options(fn: Callable) -> Callable:
    """Every option of the request's table (:data:`pcprint.inverse.request.OPTIONS`, in its
    order) and the output options after --minimize."""
    decorators: list[Callable] = []
    for opt in inverse_request.OPTIONS:
        decorators.append(_click_option(opt))
        if opt.name == "minimize":
            decorators.extend(_OUTPUT_OPTIONS)
    for deco in reversed(decorators):  # click lists options in the order they are applied, last first
        fn = deco(fn)
    return fn


def _files(res, output: str, pareto_path: str | None, plot_path: str | None) -> list[tuple[str, bytes | str]]:
    """The files the command writes: the spec, and the --pareto and --plot files when asked."""
    files: list[tuple[str, bytes | str]] = [(output, res.spec_text)]
    if pareto_path:
        if pareto_path.lower().endswith(".csv"):
            files.append((pareto_path, design_plots.pareto_csv(res)))
        else:
            files.append((pareto_path, plots.figure_bytes(design_plots.pareto_figure(res), pareto_path)))
    if plot_path:
        files.append((plot_path, plots.figure_bytes(design_plots.match_figure(res), plot_path)))
    return files


@click.command("design", epilog=DESIGN_EXIT_HELP)
@design_options
@preset_dir_option
@guard
@summary_options
def command(output, force, json_out, pareto_path, plot_path, quiet, preset_dirs, **options) -> None:
    """Search for a printable spec that reaches a target response: a -3 dB point
    (--corner-hz) or the response of another design or a measurement over a band (--match),
    with the least --minimize, passing every rule of the printer on the spec and on the
    built mesh.

    The free fields are searched on the grids a spec can state (0.01 mm radially, the layer
    height axially) with the vectorised model, the spec rules checked on the candidates
    that matter, then refined locally; the winner is built and mesh-checked (the next
    candidate if the mesh rules refuse it). The written spec records the target, what it
    achieves, the objective, the binding limits and this command.

    A design must also meet the constraints on its whole curve: the stop bands
    (--stopband; for --corner-hz by default at least 20 dB of attenuation at a tenth of the
    target), no level above --max-peak-db, and its peak and static level at least 0.5 dB
    clear of -3.01 dB. A target no printable design in the ranges reaches is exit 1, in a
    few short lines: the reachable range found by optimisation (its least and greatest
    target under the same rules and constraints, the same in every run), each end with its
    design and what bounds it, the resins left out and why, and the flags that would
    widen it."""
    if Path(output).exists() and not force:
        raise SpecError("file exists", file=output, expected="pass --force to overwrite it")
    cmd = "pcprint " + " ".join(shlex.quote(a) for a in sys.argv[1:]) if sys.argv[1:2] == ["design"] else None
    request = inverse_request.DesignRequest(output=output, preset_dirs=tuple(preset_dirs_from(preset_dirs)), command=cmd,
                                            **options)
    try:
        res = api.design(request)
    except inverse.TargetError as exc:
        if json_out and getattr(exc, "reach", None):  # out of reach: the ends for a script, too
            click.echo(jsonio.dumps({"error": exc.one_line(), "reach": exc.reach}), nl=False)
        raise
    files = _files(res, output, pareto_path, plot_path)
    atomic.write_all(files)
    out = res.to_dict()
    if not quiet:
        r = request
        minimize, top, max_peak_db, max_spread_pct, robust = r.minimize, r.top, r.peak_max_db, r.max_spread_pct, r.robust
        s, w = res.search, res.winner
        unit = out["objective"]["unit"]
        ach = out["achieved"]
        printed = "cad_corner_hz" in ach
        got = (f"-3 dB point {ach['corner_hz']:.5g} Hz{' as printed' if printed else ''} ({ach['error_pct']:+.2f} %"
               + (f"; CAD {ach['cad_corner_hz']:.5g} Hz)" if printed else ")") if s.target.kind == "corner"
               else f"RMS error {ach['rms_db']:.3g} dB over {s.target.band_hz[0]:g}..{s.target.band_hz[1]:g} Hz"
               + (" as printed" if out["geometry"] == "printed" else ""))
        info(f"{res.design.name}: {got}; {minimize} {w.objective:.4g} {unit}; passes every {res.design.printer} rule "
             "(spec and mesh)")
        info("values: " + ", ".join(f"{k} = {_v(v)}" for k, v in out["values"].items()))
        cv = out["curve"]
        stops = ", ".join(f"{sb['attenuation_db']:.1f} dB at {sb['freq_hz']:.4g} Hz (>= {sb['min_attenuation_db']:g})"
                          for sb in cv["stopbands"] if sb["attenuation_db"] is not None) or "no stop band"
        info(f"curve: {stops}; peak {cv['peak_db']:+.2f} dB (<= {max_peak_db:+g}); static {cv['static_db']:+.2f} dB")
        if "printer_spread" in cv:
            info(f"across the printer's spread (95 %, docs/printing.md section 9): "
                 + ", ".join(f"{sb['worst_printer_db']:.1f} dB at {sb['freq_hz']:.4g} Hz" for sb in cv["stopbands"]
                             if sb.get("worst_printer_db") is not None)
                 + (", " if any(sb.get("worst_printer_db") is not None for sb in cv["stopbands"]) else "")
                 + (f"peak {cv['worst_printer_peak_db']:+.2f} dB" if cv.get("worst_printer_peak_db") is not None
                    else "no peak limit"))
        if res.as_printed is not None:
            a = res.as_printed
            info(f"as printed: -3 dB point {a['corner_hz']:.5g} Hz, moved {a['moved_pct']:+.2f} % from the CAD's "
                 f"{a['cad_corner_hz']:.5g} Hz (docs/printing.md section 7)"
                 + (f"; the search's closed form {a['fast_corner_hz']:.5g} Hz, {a['fast_vs_slice_pct']:+.2f} % from "
                    "the full slice (section 9)" if a.get("fast_corner_hz") else ""))
        for line in designed_spec.resin_lines(out.get("resins"), out["values"].get("resin")):
            info(line)
        info(f"binding: {', '.join(map(inverse.rule_text, res.binding)) or 'none'}"
             + (f"; at a range end: {', '.join(res.at_range_end)}" if res.at_range_end else ""))
        edge = out["limits_at_edge"]
        info(f"at the edge: the winner sits on {edge['total']} limit{'s' if edge['total'] != 1 else ''} "
             f"({edge['rules']} rule{'s' if edge['rules'] != 1 else ''}, {edge['range_ends']} range end"
             f"{'s' if edge['range_ends'] != 1 else ''}, {len(edge['curve'])} curve constraint"
             f"{'s' if len(edge['curve']) != 1 else ''} within {inverse.EDGE_DB:g} dB"
             + (f": {', '.join(edge['curve'])}" if edge["curve"] else "") + f"); margin {r.margin_pct:g} % "
             "(--margin-pct)")
        for line in inverse.margin_lines(out["margin_cost"], s.target.kind, minimize, unit):
            info(line)
        if top > 1:
            for i, c in enumerate(out["top"], 1):
                meas = (f"{c['corner_hz']:.5g} Hz" if s.target.kind == "corner" else f"{c['rms_db']:.3g} dB")
                info(f"  #{i}: {minimize} {c[minimize]:.4g} {unit}, {meas}: "
                     + ", ".join(f"{k}={_v(v)}" for k, v in c["values"].items()) + f" ({c['rank_reason']})")
        info(physics_trust.summary_line(out["trust"]))
        info(cli_response.interval_line(out["corner_interval"]))
        if max_spread_pct is not None or robust:
            pr = out["corner_interval"]["parts"]["printer"]["spread_pct"]
            info(f"robust: the printer's part of the interval {pr:.3g} %"
                 + (f" (<= {max_spread_pct:g} %)" if max_spread_pct is not None else " (the narrowest found on target)"))
        info(f"searched {res.search.evaluated} designs in {res.seconds:.2f} s; wrote " + ", ".join(p for p, _ in files))
    for line in plausibility.warning_lines(res.design):  # a warning: shown under -q too
        say(line)
    if json_out:
        click.echo(jsonio.dumps(out), nl=False)
