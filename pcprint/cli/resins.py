"""``pcprint resins [show NAME]``: the resin library (pcprint/resins, docs/resins.md)."""

from __future__ import annotations

import click

from pcprint.cli.common import guard
from pcprint.errors import SpecError

from pcprint.io import jsonio
from pcprint import versions as pcprint_versions

__lazy_modules__ = ["pcprint.api", "pcprint.printers", "pcprint.resins"]
import pcprint.api as api
import pcprint.printers as printers
import pcprint.resins as resins

RESINS_EXIT_HELP = ("Exit codes: 0 ok; 2 bad input (an unknown resin or printer, options); 4 internal error "
                    "(a bug: PCPRINT_DEBUG=1 shows the traceback).")

_TAGS = "[P] primary (Formlabs), [S] secondary, [I] inference/estimate, [U] unknown placeholder"


def _heights(hs: list[float]) -> str:
    return "/".join(f"{h * 1000:g}" for h in hs)


def format_table(rows: list[dict]) -> str:
    """The human table of ``pcprint resins`` (aligned plain text)."""
    head = ["name", "code", "E MPa", "mu Pa*s", "E/mu 1/s", "printers: layer heights um"]
    body = [
        [
            r["name"],
            r["code"],
            f"{r['modulus_pa'] / 1e6:g} [{r['confidence']['modulus_pa']}]",
            f"{r['viscosity_pa_s']:g} [{r['confidence']['viscosity_pa_s']}]",
            f"{r['e_over_mu_per_s']:.3g}",
            "; ".join(f"{p} {_heights(h)}" for p, h in r["printers"].items()),
        ]
        for r in rows
    ]
    widths = [max([len(h)] + [len(b[i]) for b in body]) for i, h in enumerate(head)]
    right = {2, 3, 4}

    def line(cells):
        return "  ".join(c.rjust(w) if i in right else c.ljust(w) for i, (c, w) in enumerate(zip(cells, widths))).rstrip()

    return "\n".join([line(head), line(["-" * w for w in widths])] + [line(b) for b in body]) + "\n"


def format_entry(d: dict) -> str:
    """``pcprint resins show NAME``: every value with its sources and note."""
    lines = [f"{d['name']}: {d['title']} ({d['code']}, {d['family']})", ""]
    for key, v in d["values"].items():
        lines.append(f"{key:<33} {v['value']:g} {resins.shown_unit(v['unit'])}  {v['state']}  [{v['confidence']}]  "
                     f"{', '.join(v['source'])}")
        if v["note"]:
            lines.append(f"    {v['note']}")
    lines.append(f"{'e_over_mu_per_s':<33} {d['e_over_mu_per_s']:.4g} 1/s  (E/mu: the corner rises with it)")
    pr = d["printers"]
    lines.append("")
    lines.append(f"printers [{pr['confidence']}] {', '.join(pr['source'])}: {pr['note']}")
    for p, hs in pr["table"].items():
        lines.append(f"    {p}: {', '.join(f'{h:g}' for h in hs)} mm")
    lines.append("")
    lines.append("sources:")
    for key, s in d["sources"].items():
        lines.append(f"    {key:<14} [{s['kind']}] {s['title']} ({s['where']})")
    lines.append(f"tags: {_TAGS}")
    return "\n".join(lines) + "\n"


@click.group("resins", invoke_without_command=True, epilog=RESINS_EXIT_HELP,
             subcommand_metavar="[COMMAND] [ARGS]...")  # the same usage line under click 8.4 and 8.5
@click.option("--printer", default=None, metavar="NAME", help="Only the resins this printer profile runs.")
@click.option("--layer-height", "layer_height_mm", type=click.FloatRange(min=0, min_open=True), default=None, metavar="MM",
              help="With --printer: only the resins it runs at this layer height (mm).")
@click.option("--json", "as_json", is_flag=True, help="Print the rows as JSON on stdout.")
@click.pass_context
@guard
def command(ctx: click.Context, printer: str | None, layer_height_mm: float | None, as_json: bool) -> None:
    """List the resin library: name, Formlabs code, lamella modulus E, fluid viscosity mu
    (the same resin uncured), E/mu (the corner rises with it: about E^0.66 mu^-0.31 with
    the masses, pcprint sensitivity), printers and layer heights.

    A spec uses an entry with `resin: NAME` (docs/resins.md). [P]/[S]/[I]/[U]: the value's
    confidence; `pcprint resins show NAME` prints every value's sources and notes."""
    if ctx.invoked_subcommand is not None:
        return
    if layer_height_mm is not None and printer is None:
        raise SpecError("needs --printer", file="--layer-height", expected="--printer NAME --layer-height MM")
    if printer is not None and printer not in printers.list_profiles():  # the option's fault, not a spec's
        raise SpecError(f"unknown printer {printer!r}", file="--printer", expected="one of: " + ", ".join(printers.list_profiles()))
    rows = api.resins(printer, layer_height_mm)
    if as_json:
        tool = pcprint_versions.versions()  # per entry: the output stays a list
        click.echo(jsonio.dumps([{**r, "tool": dict(tool)} for r in rows]), nl=False)
        return
    click.echo(format_table(rows), nl=False)
    click.echo(f"tags: {_TAGS}")


@command.command("show", epilog=RESINS_EXIT_HELP)
@click.argument("name")
@click.option("--json", "as_json", is_flag=True, help="Print the entry as JSON on stdout.")
@guard
def show(name: str, as_json: bool) -> None:
    """Print one resin library entry: every value with its unit, state, confidence,
    sources and note; its printers and layer heights; its source list."""
    if name not in resins.names():  # the argument's fault
        raise SpecError("not a library resin", file=name, expected=resins.unknown_hint(name))
    d = api.resin(name)
    if as_json:
        click.echo(jsonio.dumps({**d, "tool": pcprint_versions.versions()}), nl=False)
        return
    click.echo(format_entry(d), nl=False)
