"""``pcprint calibrate SHEET.csv... -o LAB_DIR``: a lab's constants from filled coupon sheets."""

from __future__ import annotations

import os
from pathlib import Path

import click

from pcprint.cli.common import guard, info, summary_options
from pcprint.cli.coupons import _check_date
from pcprint.errors import SpecError

from pcprint.io import jsonio

__lazy_modules__ = ["pcprint.api", "pcprint.io.atomic"]
import pcprint.api as api
import pcprint.io.atomic as atomic

CALIBRATE_EXIT_HELP = (
    "Exit codes: 0 ok; 2 bad input (a sheet that is not a filled pcprint coupons sheet, named by file, line and "
    "column; sheets of different setups; sheets that fix no constant; an -o folder that is not new or empty); "
    "3 output not written; 4 internal error (a bug: PCPRINT_DEBUG=1 shows the traceback)."
)


def _fmt(x) -> str:
    return "-" if x is None else f"{x:.4g}"


def _entry_of(manifest) -> dict[str, str]:
    """Each fit the lab folder holds -> the entry it is written in (a fit in none is only
    reported: lab.yaml has it, no command reads it)."""
    out: dict[str, str] = {}
    for rel, entry in manifest["entries"].items():
        for key in (*entry.get("values", {}), *entry.get("limits", {})):
            out.setdefault(key, rel)
    return out


@click.command("calibrate", epilog=CALIBRATE_EXIT_HELP)
@click.argument("sheets", nargs=-1, required=True, metavar="SHEET.csv...")
@click.option("-o", "--output", "out_dir", required=True, type=click.Path(file_okay=False, path_type=str),
              metavar="LAB_DIR", help="The lab data folder to write (created; must be empty if it exists).")
@click.option("--date", default=None, metavar="YYYY-MM-DD", help="The calibration date (default today, UTC).")
@click.option("--json", "json_out", is_flag=True, help="Print the manifest (lab.yaml's content) as JSON on stdout.")
@guard
@summary_options
def command(sheets, out_dir, date, json_out) -> None:
    """Fit each constant the filled sheets of pcprint coupons fix, with its 95 % interval,
    and write LAB_DIR: lab.yaml (the date, the sheets, every fit, each entry's SHA-256 and
    number of specimens), resins/NAME.yaml and printers/NAME.yaml (the entries in use with
    the measured values, confidence M). `pcprint --data-dir LAB_DIR COMMAND` (or
    $PCPRINT_DATA_DIR) then looks there before the shipped library, and the corner's
    interval uses the measured spreads. Methods: docs/coupons.md."""
    if date is not None:
        _check_date(date, "--date")
    if os.path.exists(out_dir) and (not os.path.isdir(out_dir) or os.listdir(out_dir)):
        raise SpecError("exists and is not an empty folder" if os.path.isdir(out_dir) else "exists and is not a folder",
                        file=out_dir, expected="a new or empty folder for -o")
    files, manifest = api.calibrate(list(sheets), date=date)
    atomic.write_all([(str(Path(out_dir) / rel), raw) for rel, raw in files])
    info(f"lab data folder {out_dir} ({manifest['printer']} / {manifest['resin']}, {manifest['date']}):")
    entry_of = _entry_of(manifest)
    for name, fit in manifest["fits"].items():
        ci = fit.get("ci95") or [None, None]
        info(f"  {name:<28} {_fmt(fit.get('value'))} {fit['unit']}  95 % {_fmt(ci[0])} .. {_fmt(ci[1])}  "
             f"({fit['specimens']} specimens; {entry_of.get(name, 'reported only, not written')})")
    ex = manifest["fits"].get("penetration_depth_mm", {}).get("exposure_fit")
    if ex is not None:
        roots = [r for r in ex["roots"] if r["consistent"]]
        info(f"  exposure fit: ladders at {', '.join(f'{h:g}' for h in ex['layer_heights_mm'])} mm, "
             f"reduced chi-square {ex['reduced_chi2']:.3g}, "
             + ("one root" if ex["separated"] else f"{len(roots)} roots the ladder cannot separate: " + "; ".join(
                 f"Dp {r['penetration_depth_mm']:.3g} mm, ratio {r['cure_depth_ratio']:.3g}" for r in roots)))
        bound = [k for k in ("penetration_depth_mm", "cure_depth_ratio") if manifest["fits"][k]["prior_bound"]]
        if not ex.get("model_fits", True):
            info(f"  the slicer's model does not explain this ladder (chi-square {ex['chi2']:.4g} above its 99.9 % "
                 f"point {ex['chi2_999']:.4g}): Dp, the cure-depth ratio and the ceiling allowance they give "
                 "(z_overcure_allowance) are not written to the lab folder")
        elif bound:
            info(f"  the library's prior, not the ladder, sets the interval of {' and '.join(bound)}: a second "
                 "sealed-gap ladder at another layer height separates them (docs/coupons.md section 3)")
    for rel in manifest["entries"]:
        info(f"  wrote {rel}")
    if json_out:
        click.echo(jsonio.dumps(manifest), nl=False)
