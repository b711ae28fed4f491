"""``pcprint rules``: every registered design rule with its limit, unit, source and confidence."""

from __future__ import annotations

import click

from pcprint.cli.common import EXIT_CODES_HELP, guard


@click.command("rules", epilog=EXIT_CODES_HELP)
@click.option("--printer", default="form2", show_default=True, metavar="NAME", help="Printer profile whose limits to show.")
@click.option("--json", "json_out", is_flag=True, help="Print the rules (and the profile) as JSON.")
@guard
def command(printer, json_out) -> None:
    """List every design rule: id, severity, limit, unit, source, confidence, description."""
    from pcprint.checks import RULES
    from pcprint.io.jsonio import dumps
    from pcprint.printers import load_profile

    profile = load_profile(printer)
    rows = [r.to_dict(profile) for r in RULES.values()]
    if json_out:
        click.echo(dumps({"printer": profile.name, "title": profile.title, "rules": rows, "profile": profile.to_dict()}), nl=False)
        return
    click.echo(f"{profile.title} ({profile.name}): {len(rows)} rules")
    for r in rows:
        lim = r["limit"]
        if isinstance(lim, list):
            lim = " x ".join(f"{v:g}" if not isinstance(v, list) else "@".join(f"{x:g}" for x in v) for v in lim)
        elif isinstance(lim, float):
            lim = f"{lim:g}"
        limit = f"{lim} {r['unit'] or ''}".strip() if lim is not None else "-"
        conf = r["confidence"] or "-"
        click.echo(f"{r['id']:<24} {r['severity']:<8} {r['kind']:<5} limit {limit} [{conf}]")
        click.echo(f"    {r['description']}")
        click.echo(f"    source: {r['source']}")
