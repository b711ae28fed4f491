"""``pcprint build SPEC``: spec -> verified solid -> STL/3MF (+ the JSON report)."""

from __future__ import annotations

import dataclasses
import os
import shlex
import sys
from pathlib import Path

import click

from pcprint.cli.common import (EXIT_CODES_HELP, Stages, format_g, guard, temperature_option, info, load_design, say, quiet_verbose_options,
                                spec_options, uncertainty_losses, uncertainty_options, uncertainty_spreads)
from pcprint.errors import SpecError

from pcprint.cli import response as cli_response
from pcprint.io import jsonio

__lazy_modules__ = [
    "pcprint.api", "pcprint.calibrate.uncertainty", "pcprint.io.atomic", "pcprint.io.drc_formats",
    "pcprint.geometry.build",
]
import pcprint.api as api
import pcprint.calibrate.uncertainty as calibrate_uncertainty
import pcprint.io.atomic as atomic
import pcprint.io.drc_formats as drc_formats
import pcprint.geometry.build as geometry_build


#: a build estimated above this many triangles is announced before it starts
LARGE_MESH_TRIANGLES = 1_000_000


def _kind(path: str, option: str) -> str:
    if path == "":
        raise SpecError("an empty file name", file=option, expected="a file name ending in .stl or .3mf")

    ext = Path(path).suffix.lower()
    if ext not in api.MESH_FORMATS:
        raise SpecError(
            f"{option}: unsupported output type '{ext or '(none)'}'",
            file=path,
            expected="a file name ending in " + " or ".join(api.MESH_FORMATS),
        )
    return ext


def _drc_summary(result) -> str:
    state = "passed" if result.passed else "FAILED (written with --force)"
    return f"{state}, {len(result.errors)} error(s), {len(result.warnings)} warning(s)"


def _corner_words(response: dict, trust: dict) -> str:
    """``-3 dB point F Hz`` and its standing beside it: the model's trust verdict (each
    check's numbers: pcprint response)."""
    corner = f"{response['corner_hz']:.4g} Hz" if response["corner_hz"] is not None else "none"
    if trust["verdict"] == "inside":
        return f"-3 dB point {corner}, inside the model's trust region"
    return f"-3 dB point {corner}, outside the model's trust region: {', '.join(trust['failed'])}"


def _refuse_same_targets(targets: dict[str, str | None]) -> None:
    """Two outputs onto one file would silently replace the printable part: refuse (exit 2)."""
    seen: dict[str, str] = {}
    for option, path in targets.items():
        if path is None:
            continue
        key = os.path.realpath(path)  # (Path.resolve raises on a symlink loop; the write reports it)
        if key in seen:
            raise SpecError(f"{option} names the same file as {seen[key]}", file=path,
                            expected="a different file for each output")
        seen[key] = option


def _refuse_on_rule_errors(result, force: bool, already_shown=None) -> None:
    """Print the findings (those not printed by an earlier pass); exit 1 (before anything is
    written) on rule errors unless forced."""
    if result is None or result.passed:
        return
    if already_shown is not None and not already_shown.passed:
        shown = {(f.rule_id, f.path, f.message) for f in already_shown.findings}
        fresh = tuple(f for f in result.findings if (f.rule_id, f.path, f.message) not in shown)
        result_new = dataclasses.replace(result, findings=fresh)
    else:
        result_new = result
    for line in drc_formats.finding_lines(result_new):
        info(line)
    if force:
        if already_shown is not None:  # the last pass: say it once
            info(f"warning: {len(result.errors)} design-rule error(s); writing anyway (--force)")
        return
    info(f"Error: {len(result.errors)} design-rule error(s); nothing written (use --force to write anyway)")
    sys.exit(1)


@click.command("build", epilog=EXIT_CODES_HELP)
@click.argument("spec_ref", metavar="SPEC")
@click.option("-o", "--output", type=click.Path(dir_okay=False, allow_dash=True, path_type=str), default=None,
              help="Printable file; .stl or .3mf picks the format (default: out/<name>.stl, plus out/<name>.json); "
              "'-' writes the STL to stdout.")
@click.option("--json", "json_out", is_flag=True, help="Print the JSON report on stdout (the summary goes to stderr).")
@click.option("--report", "report_path", type=click.Path(dir_okay=False, path_type=str), default=None,
              help="Also write the JSON report to this file.")
@click.option("--fluid-out", type=click.Path(dir_okay=False, path_type=str), default=None,
              help="Write the trapped fluid (the sealed cavities) as solids, .stl or .3mf; never mixed into the printable file.")
@click.option("--force", is_flag=True,
              help="Write the geometry even with design-rule errors (the findings are still reported; exit 0).")
@click.option("--as-printed", "as_printed", is_flag=True,
              help="Also slice and expose the part (as pcprint slice does) and put the part as printed in the report "
              "(`as_printed`: its -3 dB point next to the CAD's).")
@quiet_verbose_options
@uncertainty_options
@temperature_option
@spec_options
@guard
def command(spec_ref, output, json_out, report_path, fluid_out, force, as_printed, quiet, verbose, uncertainty,
            samples, seed, overrides, preset_dirs) -> None:
    """Build SPEC (a spec file or a preset name) into a sealed-cavity solid, verify it from
    the mesh (one body, one sealed cavity per layer, cavity volumes against the exact
    values, genus from bore and ties, bore open end to end) and write it.

    The design-rule check runs first on the spec, then on the built mesh; with rule
    errors nothing is written and the exit code is 1, unless --force. The report
    includes the frequency model (-3 dB point, static level, peak) and the trapped
    fluid. Nothing is written unless the whole build and verification succeed."""
    design = load_design(spec_ref, overrides, preset_dirs)
    default = output is None
    out = output if output is not None else str(Path("out") / f"{design.name}.stl")
    if out == "-":  # the STL on stdout, as OpenSCAD's `-o -`
        if json_out:
            raise SpecError("writes the STL to stdout, and so would --json its report", file="-o -",
                            expected="one of them")
        if sys.stdout is None or _closed(sys.stdout):
            raise SpecError("standard output is closed", file="-o -",
                            expected="stdout redirected to a file or a pipe")
        if sys.stdout.isatty():
            raise SpecError("a binary STL is not for a terminal", file="-o -",
                            expected="stdout redirected to a file or a pipe")
    else:
        _kind(out, "-o")
    if fluid_out is not None:
        _kind(fluid_out, "--fluid-out")
    if report_path == "":
        raise SpecError("an empty file name", file="--report", expected="a file name")
    if default and report_path is None:
        report_path = str(Path("out") / f"{design.name}.json")
    _refuse_same_targets({"-o": out, "--fluid-out": fluid_out, "--report": report_path})

    # Spec rules first: an unprintable design (e.g. the biological preset) is explained
    # before any geometry is attempted; then the mesh rules on the built part. Everything
    # is rendered to bytes (each mesh verified as read back from its own bytes) before
    # anything is written, all or nothing.
    targets = [(out, "part")] + ([(fluid_out, "fluid")] if fluid_out is not None else [])
    targets += [(report_path, "report")] if report_path is not None else []
    estimate = geometry_build.check_triangle_budget(design)  # over the budget: refused here, before the warning
    if estimate > LARGE_MESH_TRIANGLES and not quiet:
        info(f"warning: about {estimate:,} triangles: this build takes a while "
             "(a coarser mesh.chord_tolerance_mm builds faster)")
    stages = Stages(quiet=quiet, verbose=verbose)
    try:
        # the report carries the corner's interval, as response's (its draws: --samples, --seed)
        result = api.make(design, outputs=targets, force=force, on_stage=stages.start, uncertainty=uncertainty,
                          samples=samples if samples is not None else calibrate_uncertainty.DEFAULT_SAMPLES, seed=seed,
                          interval=True, interval_samples=samples)
        if as_printed and result.stopped_at is None:
            stages.start("as printed")
            with api.shared_slices():  # its slice and its interval's two cut the part's layers once
                result.report["as_printed"] = api.as_printed(design, part=result.part)
                result.report["as_printed"]["corner_interval"] = api.printed_interval(
                    design, result.report["as_printed"], part=result.part, samples=samples, seed=seed)
            fresh = jsonio.dumps(result.report).encode("utf-8")
            result.files = [(p, fresh if p == report_path else b) for p, b in result.files]
        stages.start("write")
        if result.stopped_at is None:
            # the report on stdout is one of the outputs: written with them (streams last),
            # so that "every output is complete" includes it
            atomic.write_all(result.files + ([("-", jsonio.dumps(result.report))] if json_out else []))
    finally:
        stages.done()
    _refuse_on_rule_errors(result.spec_check, force)
    _refuse_on_rule_errors(result.check, force, already_shown=result.spec_check)
    files = result.files
    report, check_result = result.report, result.check

    if not quiet:
        g, fl = report["geometry"], report["fluid"]
        info(
            f"{design.name}: {g['bodies']} body, {g['cavities']} sealed {'cavity' if g['cavities'] == 1 else 'cavities'}, "
            f"fluid {fl['total_ml']:.4g} mL, "
            f"resin {g['resin_ml']:.4g} mL, {g['triangles']:,} triangles"
        )
        r = report["response"]
        info(f"{_corner_words(r, report['trust'])}; reference: {r['reference']}; design rules: {_drc_summary(check_result)}")
        if check_result is not None and check_result.warnings and check_result.passed:
            # the warnings themselves, not only their count (errors were listed above)
            for line in drc_formats.finding_lines(dataclasses.replace(check_result, findings=check_result.warnings)):
                say(line)
        if "as_printed" in report:
            a = report["as_printed"]
            info(f"as printed: -3 dB point {format_g(a['corner_hz'])} Hz (CAD {format_g(a['cad_corner_hz'])} Hz"
                 + (f", moved {a['moved_pct']:+.2f} %)" if a["moved_pct"] is not None else f"; {a.get('reason', '')})"))
        for lead, part in (("", r), ("as printed: ", report.get("as_printed", {}))):
            if "corner_interval" in part:
                info(lead + cli_response.interval_line(part["corner_interval"]))
        if "uncertainty" in r:
            ci = r["corner_hz_ci95"]
            where = f"{format_g(ci[0])}-{format_g(ci[1])} Hz" if ci else "none (no draw has a -3 dB point)"
            u = r["uncertainty"]
            info(f"-3 dB point 95 % interval {where} ({u['used']} Monte Carlo draws, seed {u['seed']}; "
                 f"{uncertainty_spreads(u)}){uncertainty_losses(u)}")
        carries = ""
        if design.overrides:  # say so: out/<name>.stl is then not the spec file's design
            carries = " (with " + " ".join(f"--set {shlex.quote(o)}" for o in design.overrides) + ")"
        info("wrote " + ", ".join("stdout" if path == "-" else path for path, _ in files) + carries)


def _closed(stream) -> bool:
    """Whether a stream's file descriptor is closed (``>&-``): Python then has no sys.stdout
    at all, or one whose descriptor fstat refuses."""
    try:
        os.fstat(stream.fileno())
    except (OSError, ValueError, AttributeError):
        return True
    return False
