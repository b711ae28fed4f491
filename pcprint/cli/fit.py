"""``pcprint fit SPEC DATA.csv --free PATH``: fit spec values to a measured batch."""

from __future__ import annotations

import numpy as np
from pathlib import Path

import click

from pcprint.cli.common import (OutputPath, EXIT_CODES_HELP, FiniteFloat, exit_code_on_closed_pipe, format_g, format_pm, guard,
                                info, load_design, say, spec_options, summary_options)
from pcprint.errors import EXIT_RULES

from pcprint.io import jsonio
from pcprint.io import measured_plots
from pcprint import versions as pcprint_versions
from pcprint.io import plots

__lazy_modules__ = [
    "pcprint.api", "pcprint.io.atomic", "pcprint.calibrate.compare", "pcprint.calibrate.fit", "pcprint.spec",
]
import pcprint.api as api
import pcprint.io.atomic as atomic
import pcprint.calibrate.compare as calibrate_compare
import pcprint.calibrate.fit as calibrate_fit
import pcprint.spec as spec

FIT_EXIT_HELP = (EXIT_CODES_HELP + " For fit: 1 = the data do not fix the free values (fit.identifiable false; "
                 "nothing written).")


def summary_lines(fit: dict, name: str, source: str, output: str | None = None) -> list[str]:
    """The human summary. Not identifiable: one line, the verdict (no values, no rms)."""
    if not fit["identifiable"]:
        written = f"; nothing written to {output}" if output is not None else ""
        return [f"not identifiable: {fit['reason']}{written}"]
    lines = [f"{name} fitted to {source}: rms {fit['rms_db']:.3g} dB over {fit['points']} points "
             f"(start {fit['initial_rms_db']:.3g} dB)"]
    for p in fit["parameters"]:
        edge = f" AT ITS BOUND {p['bounds'][0]:g}..{p['bounds'][1]:g}" if p["at_bound"] else ""
        lines.append(f"  {p['path']} = {format_pm(p['value'], p['stderr'], p['unit'] or '')} "
                     f"(start {format_g(p['initial'], 5)}){edge}")
    corr = fit["correlation"]
    if corr is not None and len(corr) > 1:
        for i, a in enumerate(fit["parameters"]):
            for j in range(i + 1, len(corr)):
                lines.append(f"  correlation {a['path']} / {fit['parameters'][j]['path']}: {corr[i][j]:+.4f}")
    offs = fit.get("offsets_db")
    if offs:
        lines.append("  scale fitted per specimen (its absolute level is unknown; the normalisation does not "
                     "matter): offsets " + ", ".join(f"{k} {v:+.2f}" for k, v in offs.items()) + " dB")
    c = fit["corner_hz"]
    if c["fitted"] is not None:
        start = f"{format_g(c['initial'])} Hz" if c["initial"] is not None else "none"
        lines.append(f"  -3 dB point {format_pm(c['fitted'], c['stderr'], 'Hz')} (start {start})")
    t = fit.get("trust")
    if t is not None:
        lines.append(f"  model trust region of the fitted design: inside ({t['reference']})" if t["verdict"] == "inside"
                     else f"  model trust region of the fitted design: OUTSIDE ({', '.join(t['failed'])}): each ± "
                          f"is the points' scatter about the model, not the model's own error ({t['reference']})")
    return lines


@click.command("fit", epilog=FIT_EXIT_HELP)
@click.argument("spec_ref", metavar="SPEC")
@click.argument("data_path", metavar="DATA.csv")
@click.option("--free", "free", multiple=True, required=True, metavar="PATH[=LO..HI]",
              help="A spec value to fit (repeatable), within LO..HI (default: the field's validity range); "
              "positive values are fitted in log space.")
@click.option("-o", "--output", type=OutputPath(dir_okay=False, path_type=str), default=None,
              help="Write the calibrated spec (the input spec with the fitted values, each commented with its "
              "standard error, and the data file) to this YAML file.")
@click.option("--json", "json_out", is_flag=True, help="Print the result as JSON on stdout (fit.parameters, "
              "fit.correlation, fit.rms_db, fit.identifiable).")
@click.option("--weights", type=click.Choice(["uniform", "specimen"]), default="uniform", show_default=True,
              help="uniform: every point counts the same; specimen: every specimen counts the same in total.")
@click.option("--mains", type=click.Choice(["50", "60"]), default=None,
              help="Mask the mains frequency and its harmonics (as pcprint compare).")
@click.option("--mains-width-hz", type=FiniteFloat(1e6), default=None,
              help="Half-width of each masked band, Hz (inclusive; default 2).")
@click.option("--amp-gain", "amp_gain", type=FiniteFloat(1e30), default=None,
              help="Charge amplifier gain, V/C, for an output_v column (as pcprint compare).")
@click.option("--normalise", default=None, metavar="highest|model:HZ|factor:K",
              help="Raw channels to a normalised compression (as pcprint compare).")
@click.option("--offsets", type=click.Choice(["per-specimen", "none"]), default=None,
              help="per-specimen: fit each specimen's dB level as well (its absolute scale is unknown); none: the "
              "data's level is exact. Default: per-specimen for raw channels, none for a transmittance column.")
@click.option("--plot", "plot_path", type=click.Path(dir_okay=False, path_type=str), default=None,
              help="Write the measured points against the fitted model with its 95 % interval and the start model "
              "(.png, .svg or .pdf; not written when the values are not identifiable).")
@spec_options
@guard
@summary_options
def command(spec_ref, data_path, free, output, json_out, weights, mains, mains_width_hz, amp_gain, normalise,
            offsets, plot_path, overrides, preset_dirs) -> None:
    """Fit the --free values of SPEC to the measured transmittance in DATA.csv (the format of
    pcprint compare, docs/measurements.md): weighted least squares in dB over every measured
    point, the model evaluated at each measured frequency (docs/calibration.md).

    Raw channels have no absolute scale, so each specimen's dB level is fitted too (profiled
    out, fit.offsets_db; --offsets). Reports each value with its standard error (the scatter
    of the points about the model, not the spread between specimens) and the correlation
    matrix. When two free
    values correlate beyond 0.95 or the Jacobian is singular, the data do not fix them: the
    fit says so in one line, names the value to fix, prints no values, writes nothing and
    exits 1."""
    design = load_design(spec_ref, overrides, preset_dirs, mesh=False)
    for text in free:  # bad --free before the data are read
        calibrate_fit.parse_free(text, design)
    m = api.load_measurements(data_path, design, amp_gain_v_per_c=amp_gain,
                              mains_hz=float(mains) if mains else None, mains_width_hz=mains_width_hz,
                              normalise=normalise)
    w = None
    if weights == "specimen":
        labels, inv, counts = np.unique(m.specimen, return_inverse=True, return_counts=True)
        w = 1.0 / counts[inv]
    if offsets is None:
        offsets = "per-specimen" if m.kind == "raw" else "none"
    result = api.fit(design, free, m.freq_hz, m.transmittance_db, w, weights_label=weights,
                     offsets_by=m.specimen if offsets == "per-specimen" else None)
    fit = result.to_dict()
    fit["data"] = m.to_dict()
    code = 0 if result.identifiable else EXIT_RULES
    files = []
    if output is not None and result.identifiable:
        text = api.calibrated_spec(design, result, data=data_path, output=output)
        spec.parse_design(text, output, mesh=False)  # it must load back: never write a spec that does not
        files.append((output, text.encode("utf-8")))
        fit["output"] = output
    if plot_path is not None and result.identifiable:
        lo, hi = float(np.min(m.freq_hz)), float(np.max(m.freq_hz))
        band = calibrate_fit.fitted_band(result, np.geomspace(lo, hi, 300))
        free_text = ", ".join(f"{fr.path} = {format_pm(result.values[fr.path], result.stderr[fr.path])}"
                              for fr in result.free)
        fig = measured_plots.fit_plot(band, m, offsets_db=result.extra.get("offsets_db"), free_text=free_text,
                       title=f"{design.name} fitted to {Path(data_path).name}")["figure"]
        files.append((plot_path, plots.figure_bytes(fig, plot_path)))
        fit["plot"] = plot_path
    atomic.write_all(files)  # both or neither
    for line in summary_lines(fit, design.name, data_path, output):
        info(line)
    fit["mains_spikes"] = None
    if not mains:
        # against the starting design's model: a spike a fit would smear into its values
        freq, back = np.unique(np.asarray(m.freq_hz, float), return_inverse=True)  # specimens share frequencies
        model_db = api.respond(design, freq_hz=freq).db[back]
        spikes = calibrate_compare.mains_spikes(m.freq_hz, np.asarray(m.transmittance_db) - model_db, specimen=m.specimen)
        fit["mains_spikes"] = spikes
        if spikes is not None:
            say(calibrate_compare.mains_warning(spikes))
    if files:
        info("wrote " + ", ".join(p for p, _ in files))
    exit_code_on_closed_pipe(code)
    if json_out:
        click.echo(jsonio.dumps({"name": design.name, "fit": fit, "tool": pcprint_versions.versions()}), nl=False)
    raise SystemExit(code)
