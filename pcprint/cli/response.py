"""``pcprint response SPEC...``: frequency response, -3 dB point, plots and tables."""

from __future__ import annotations

import math
from typing import Callable

import click

from pcprint.cli.common import (OutputPath, EXIT_CODES_HELP, format_g, guard, temperature_option, info, load_design, say, spec_options, summary_options,
                                table_option,
                                uncertainty_losses, uncertainty_options, uncertainty_spreads)
from pcprint.errors import SpecError
from pcprint.io import response_options
from pcprint.io.summaries import (as_printed_lines, fmt as _fmt, interval_line, response_lines as summary_lines,  # noqa: F401 (sweep, design)
                                  temperature_line, whole_line)

from pcprint.io import jsonio
from pcprint import physics

__lazy_modules__ = [
    "pcprint.api", "pcprint.io.atomic", "pcprint.calibrate.uncertainty", "pcprint.physics.response",
    "pcprint.spec.plausibility", "pcprint.io.plots", "pcprint.io.tables", "pcprint.physics.trust",
]
import pcprint.api as api
import pcprint.io.atomic as atomic
import pcprint.calibrate.uncertainty as calibrate_uncertainty
import pcprint.physics.response as physics_response
import pcprint.spec.plausibility as plausibility
import pcprint.io.plots as plots
import pcprint.io.tables as tables
import pcprint.physics.trust as trust


def grid_options(fn: Callable) -> Callable:
    """``--fmin/--fmax/--points``: the log-spaced frequency grid (shared with ``sweep``)."""
    fn = click.option("--points", type=click.IntRange(2, 1_000_000), default=physics.DEFAULT_POINTS, show_default=True,
                      help="Number of log-spaced grid points.")(fn)
    fn = click.option("--fmax", "fmax_hz", type=float, default=physics.DEFAULT_FMAX_HZ, show_default=True,
                      help=f"Highest frequency of the grid [Hz]; {_GRID_RANGE}.")(fn)
    fn = click.option("--fmin", "fmin_hz", type=float, default=physics.DEFAULT_FMIN_HZ, show_default=True,
                      help=f"Lowest frequency of the grid [Hz]; {_GRID_RANGE}.")(fn)
    return fn


def _grid_range() -> str:
    return f"{physics.GRID_FMIN_LIMIT_HZ:g} Hz <= fmin < fmax <= {physics.GRID_FMAX_LIMIT_HZ:g} Hz"


_GRID_RANGE = _grid_range()


def make_grid(fmin_hz: float, fmax_hz: float, points: int):
    # one line, exit 2 (a SpecError through guard); the physics is only trusted in this range
    def fail(option: str, value: float, what: str) -> SpecError:
        return SpecError(f"{value:g} Hz {what}", file=option, expected=_GRID_RANGE)

    if not (math.isfinite(fmin_hz) and physics.GRID_FMIN_LIMIT_HZ <= fmin_hz <= physics.GRID_FMAX_LIMIT_HZ):
        raise fail("--fmin", fmin_hz, "is out of range")
    if not (math.isfinite(fmax_hz) and fmax_hz <= physics.GRID_FMAX_LIMIT_HZ):
        raise fail("--fmax", fmax_hz, "is out of range")
    if not fmax_hz > fmin_hz:
        raise fail("--fmax", fmax_hz, f"is not above --fmin {fmin_hz:g} Hz")
    return physics_response.frequency_grid(fmin_hz, fmax_hz, points)


@click.command("response", epilog=EXIT_CODES_HELP)
@click.argument("spec_refs", metavar="SPEC...", nargs=-1, required=True)
@click.option("--csv", "csv_path", type=OutputPath(dir_okay=False, path_type=str), default=None,
              help="Write freq_hz and, per SPEC, magnitude, dB and phase to this CSV file.")
@click.option("--plot", "plot_path", type=OutputPath(dir_okay=False, path_type=str), default=None,
              help="Write a Bode plot (.png, .svg or .pdf): one curve per SPEC, -3 dB points and the 5 Hz-1 kHz band marked.")
@click.option("--phase", is_flag=True, help="Add the phase to the plot.")
@table_option(response_options.OPTION["as_printed"])
@click.option("--json", "json_out", is_flag=True,
              help="Print a JSON list on stdout, one report object per SPEC (response, layers, core, model, fluid).")
@table_option(response_options.OPTION["model"])
@table_option(response_options.OPTION["load"])
@table_option(response_options.OPTION["refine"])
@table_option(response_options.OPTION["no_model_form"])
@grid_options
@uncertainty_options
@temperature_option
@spec_options
@guard
@summary_options
def command(spec_refs, csv_path, plot_path, phase, as_printed, json_out, model, load, refine, no_model_form, fmin_hz,
            fmax_hz, points, uncertainty, samples, seed, overrides, preset_dirs) -> None:
    """Predict how SPEC filters vibration: the transmittance X0/XN of the lumped network of
    docs/model.md, its -3 dB point (|T| rising through 1/sqrt(2) of the locked-fluid limit),
    static level, peak, upper -3 dB point and lightly damped resonances.

    Several SPECs are overlaid in one plot and one CSV (like the paper's Fig. 4). The
    summary table goes to stderr; --set applies to every SPEC. --model whole also solves
    each SPEC as a whole part (docs/model-notes.md, "The whole part"): slow."""
    if model == "lumped":
        for option, given in (("--load", load != "oval"), ("--refine", refine != 1)):
            if given:
                raise SpecError("only with --model whole", file=option, expected="--model whole, or no " + option)
    else:
        api.whole_solver()  # refused (exit 2) before anything is computed when this build has none
    grid = make_grid(fmin_hz, fmax_hz, points)
    designs = [load_design(ref, overrides, preset_dirs, mesh=False) for ref in spec_refs]  # no mesh: no tessellation rules
    physics.check_batch(designs, grid, stages=True)  # every SPEC together, counted before any is computed
    mc_samples = samples if samples is not None else calibrate_uncertainty.DEFAULT_SAMPLES
    for d in designs if uncertainty else ():  # bad --uncertainty input: refused before anything is drawn
        spreads = [calibrate_uncertainty.parse_uncertainty(text, d) for text in uncertainty]
        calibrate_uncertainty.sample_designs(d, spreads, 1, seed)  # a field given twice
        calibrate_uncertainty.check_size(mc_samples, grid.size)
        physics.check_draws(d, mc_samples, grid.size)  # the --uncertainty draws, counted too
    responses = [api.respond(d, freq_hz=grid) for d in designs]
    reports = [api.report(d, response=r) for d, r in zip(designs, responses)]
    for d, r, rep in zip(designs, responses, reports):
        # the corner under the resin's stated uncertainty and the printer's tolerance
        rep["response"]["corner_interval"] = calibrate_uncertainty.corner_interval(
            d, samples=samples, seed=seed, nominal_corner_hz=r.corner_hz, model_form=not no_model_form)
    bands = [None] * len(designs)
    if uncertainty:
        bands = [api.uncertainty(d, uncertainty, grid, samples=mc_samples, seed=seed, nominal_corner_hz=r.corner_hz)
                 for d, r in zip(designs, responses)]
        for rep, u in zip(reports, bands):
            api.add_uncertainty(rep, u)

    printed_curves = []  # the as-printed curves, after the CAD's in the CSV
    wholes = []
    if model == "whole":
        info(f"whole part: {len(designs)} solve(s), {load} load, refine {refine} (slow: seconds to a minute each)")
        wholes = api.respond_whole(designs, load=load, refine=refine, freq_hz=_whole_grid(grid),
                                   workers=0 if len(designs) == 1 else None)["results"]
        for rep, w in zip(reports, wholes):
            rep["whole"] = w.to_dict()

    if as_printed:
        for ref, rep in zip(spec_refs, reports):
            built = load_design(ref, overrides, preset_dirs)
            part = api.build(built)
            with api.shared_slices():  # its slice and its interval's two cut the part's layers once
                rep["as_printed"], resp = api.as_printed_response(built, freq_hz=grid, part=part)
                printed_curves += [resp] if resp is not None else []
                # the printed part's interval: centred on it, with the exposure constants
                rep["as_printed"]["corner_interval"] = api.printed_interval(built, rep["as_printed"], part=part,
                                                                            samples=samples, seed=seed)

    # render everything before writing anything
    files = []
    if csv_path:
        files.append((csv_path, "csv", tables.response_csv(responses + printed_curves)))
    if plot_path:
        title = "compression transmittance X0/XN"
        files.append((plot_path, "plot", plots.bode(responses, phase=phase, title=title, bands=bands)["figure"]))
    _write(files)

    for line in summary_lines(reports):
        info(line)
    for rep in reports:
        lead = "" if len(reports) == 1 else f"{rep['name']}: "
        info(lead + trust.summary_line(rep["trust"]))
        if temperature_line(rep):
            info(lead + temperature_line(rep))
        info(lead + interval_line(rep["response"]["corner_interval"]))

    for d, w in zip(designs, wholes):
        info(whole_line(d.name, w))

    for d in designs:  # a value far from every plausible one: name the likely unit slip
        for line in plausibility.warning_lines(d):
            say(line if len(designs) == 1 else f"{d.name}: {line}")  # a warning: shown under -q too
    for rep in reports if uncertainty else ():
        u = rep["response"]["uncertainty"]
        ci = u["corner_hz_ci95"]
        where = f"{format_g(ci[0])}-{format_g(ci[1])} Hz" if ci else "none (no draw has a -3 dB point)"
        info(f"{rep['name']}: -3 dB point 95 % interval {where}, median {format_g(u['corner_hz_median'])} Hz "
             f"({u['used']} draws, seed {u['seed']}; {uncertainty_spreads(u)}){uncertainty_losses(u)}")
    for rep in reports if as_printed else ():
        for line in as_printed_lines(rep):
            info(line)
    for path, kind, _ in files:
        info(f"wrote {path}")
    if json_out:
        click.echo(jsonio.dumps(reports), nl=False)


def _whole_grid(grid):
    """The whole-part solve's frequencies: the caller's grid when --fmin/--fmax/--points
    were given, else the whole-part model's own (``None``: 20 Hz-20 kHz, 16 points; the
    lumped default of 421 points would make it 26 times slower)."""
    ctx = click.get_current_context()
    given = any(ctx.get_parameter_source(name) is not click.core.ParameterSource.DEFAULT
                for name in ("fmin_hz", "fmax_hz", "points"))
    return grid if given else None


def _write(files) -> None:
    """Render every output to bytes (a bad --plot name fails here), then write them all or
    none: a failing plot never leaves a CSV behind."""
    atomic.write_all([(path, payload if kind == "csv" else plots.figure_bytes(payload, path)) for path, kind, payload in files])
