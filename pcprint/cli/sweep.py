"""``pcprint sweep SPEC --vary path=v1,v2,... [--vary ...]``: parameters varied, responses overlaid."""

from __future__ import annotations

import math
import sys

import click

from pcprint.cli.common import OutputPath, EXIT_CODES_HELP, guard, temperature_option, info, preset_dirs_from, spec_options, summary_options
from pcprint.cli.response import _fmt, _write, grid_options, make_grid
from pcprint.errors import SpecError

from pcprint.io import jsonio
from pcprint import versions as pcprint_versions

__lazy_modules__ = ["pcprint.api", "pcprint.physics.sweep", "pcprint.io.plots", "pcprint.io.tables"]
import pcprint.api as api
import pcprint.physics.sweep as physics_sweep
import pcprint.io.plots as plots
import pcprint.io.tables as tables


@click.command("sweep", epilog=EXIT_CODES_HELP)
@click.argument("spec_ref", metavar="SPEC")
@click.option("--vary", "varies", required=True, multiple=True, metavar="PATH=V1,V2,...",
              help="The spec field to vary and its values, e.g. fluid.viscosity_pa_s=1,2.25,4.5,9,18 "
              "(each value is validated like a value in the file, and wins over it). Repeat it for "
              "other fields: a grid over every combination (at most 10000 designs). temperature_c=15,22,33,40 "
              "stands for fluid.temperature_c (the operating temperature, degC).")
@click.option("--plot", "plot_path", type=OutputPath(dir_okay=False, path_type=str), default=None,
              help="Write the overlaid Bode curves and the -3 dB point against the (first) varied value "
              "(.png, .svg or .pdf).")
@click.option("--csv", "csv_path", type=OutputPath(dir_okay=False, path_type=str), default=None,
              help="Write the table value, corner_hz, upper_corner_hz, static_db, peak_db, peak_hz "
              "(for a grid: one value column per varied field, named by its path).")
@click.option("--json", "json_out", is_flag=True, help="Print the sweep table as JSON on stdout.")
@click.option("--model", type=click.Choice(["lumped", "whole"]), default="lumped", show_default=True,
              help="lumped: the lumped network, every design in one vectorised batch in this process. whole: "
              "also the whole-part continuum solve of every design (slow: seconds to a minute each; at most 100 "
              "designs), run "
              "as a study on Dask; the table and the JSON rows gain whole_corner_hz.")
@click.option("--load", "load", type=click.Choice(["oval", "point"]), default="oval", show_default=True,
              help="With --model whole: the load of the whole-part solve (oval: the outer surface driven "
              "in cos 2 theta; point: the paper's point load).")
@click.option("--refine", type=click.IntRange(0, 6), default=1, show_default=True,
              help="With --model whole: the mesh refinement level of the whole-part solve.")
@click.option("--workers", type=click.IntRange(0, 64), default=None,
              help="With --model whole: local Dask worker processes (default: the machine's cores, at most "
              "one per design; 0 = in this process, one solve after the other).")
@click.option("--scheduler", metavar="ADDRESS", default=None,
              help="With --model whole: run the solves on an existing Dask cluster (e.g. tcp://host:8786; "
              "its workers need the same pcprint installed) instead of local workers.")
@grid_options
@temperature_option
@spec_options
@guard
@summary_options
def command(spec_ref, varies, plot_path, csv_path, json_out, model, load, refine, workers, scheduler, fmin_hz, fmax_hz,
            points, overrides, preset_dirs, quiet=False) -> None:
    """Vary a field of SPEC and compare the responses (like the paper's Fig. 2b-d); with
    several --vary, every combination of their values (the last varying fastest).

    All designs are evaluated in one vectorised batch. The table goes to stderr, each row
    with its design's place in the model's trust region (inside, or OUTSIDE and the checks it
    fails, as pcprint response heads its trust line; the JSON rows' trust). With
    --model whole, each design is also solved as a whole part on Dask (local worker
    processes, or --scheduler), with a counter of the solves on stderr (not with -q)."""
    grid = make_grid(fmin_hz, fmax_hz, points)
    if model == "lumped":
        for option, given in (("--workers", workers is not None), ("--scheduler", scheduler is not None),
                              ("--load", load != "oval"), ("--refine", refine != 1)):
            if given:
                raise SpecError("only with --model whole", file=option,
                                expected="the lumped model runs in this process, vectorised")
    else:
        api.whole_solver()  # refused (exit 2) before anything is computed when this build has none
        api.check_whole_count(math.prod(len(values) for _, values in physics_sweep.parse_varies(list(varies))))
    sw = physics_sweep.sweep(spec_ref, list(varies), freq_hz=grid, overrides=overrides, preset_dirs=preset_dirs_from(preset_dirs))
    whole = None
    if model == "whole":
        counter = _Counter("whole-part solves", quiet)
        whole = api.respond_whole(sw.designs, load=load, refine=refine, freq_hz=grid, workers=workers,
                                  scheduler=scheduler, on_progress=counter)
        counter.done()

    files = []
    if csv_path:
        files.append((csv_path, "csv", tables.sweep_csv(sw)))
    if plot_path:
        files.append((plot_path, "plot", plots.sweep_plot(sw)["figure"]))
    _write(files)

    keys = sw.value_columns()
    names = sw.paths
    shown = json_out or not quiet  # the trust verdicts (about 0.5 ms a design) only where they are shown
    rows = sw.table(trust=shown)
    extra = ""
    if whole is not None:
        for row, c in zip(rows, whole["corner_hz"]):
            row["whole_corner_hz"] = c
        extra = f" {'whole -3 dB [Hz]':>16}"
    info(" ".join(f"{p:>24}" for p in names)
         + f" {'-3 dB [Hz]':>11} {'static [dB]':>11} {'peak [dB]':>9} {'at [Hz]':>9} {'upper -3 dB [Hz]':>16}" + extra
         + ("  trust" if shown else ""))
    for row in rows:
        info(
            " ".join(f"{str(row[k]):>24}" for k in keys)
            + f" {_fmt(row['corner_hz']):>11} {_fmt(row['static_db'], '.1f'):>11} "
            f"{_fmt(row['peak_db'], '.2f'):>9} {_fmt(row['peak_hz']):>9} {_fmt(row['upper_corner_hz']):>16}"
            + (f" {_fmt(row['whole_corner_hz']):>16}" if whole is not None else "")
            + (f"  {_trust_cell(row['trust'])}" if shown else "")
        )
    info(f"reference: {sw.responses[0].reference}")
    if shown:
        outside = sum(row["trust"]["verdict"] == "outside" for row in rows)
        info(f"model trust region ({sw.trust_reference}): {outside} of {len(rows)} designs outside; "
             "pcprint response SPEC --set PATH=VALUE gives each check's numbers")
    if whole is not None:
        where = (f"the Dask cluster at {whole['scheduler']}" if whole["engine"] == "dask" and whole["scheduler"] != "local"
                 else f"{whole['workers']} local Dask worker processes" if whole["engine"] == "dask"
                 else "this process")
        info(f"whole part: {whole['load']} load, refine {whole['refine']}, {len(rows)} solves in {where}")
    for path, _, _ in files:
        info(f"wrote {path}")
    if json_out:
        out = {**sw.to_dict(), "rows": rows}
        if whole is not None:
            out["whole"] = {k: whole[k] for k in ("load", "refine", "engine", "workers", "scheduler")}
        click.echo(jsonio.dumps({**out, "tool": pcprint_versions.versions()}), nl=False)


def _trust_cell(verdict) -> str:
    """``inside``, or ``OUTSIDE (check, ...)`` as pcprint response's trust line heads it."""
    return "inside" if verdict["verdict"] == "inside" else "OUTSIDE (" + ", ".join(verdict["failed"]) + ")"


class _Counter:
    """``LABEL done/total`` on stderr after every finished solve: one self-rewriting line on a
    terminal, else a line at every tenth of the study and at its end; nothing under -q."""

    def __init__(self, label: str, quiet: bool, stream=None):
        self.label, self.quiet = label, quiet
        self.stream = stream if stream is not None else sys.stderr
        self.live = bool(getattr(self.stream, "isatty", lambda: False)())
        self.shown = -1

    def __call__(self, done: int, total: int) -> None:
        if self.quiet:
            return
        if self.live:
            self.stream.write(f"\r\033[K{self.label} {done}/{total}")
            self.stream.flush()
            return
        tenth = 10 * done // max(total, 1)
        if tenth != self.shown or done == total:
            self.shown = tenth
            self.stream.write(f"{self.label} {done}/{total}\n")
            self.stream.flush()

    def done(self) -> None:
        if self.live and not self.quiet:
            self.stream.write("\r\033[K")
            self.stream.flush()
