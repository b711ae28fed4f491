"""``pcprint schema``: print (or write) the JSON Schema of the spec format."""

from __future__ import annotations

import click

from pcprint.cli.common import guard, info


@click.command("schema")
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, path_type=str),
    default=None,
    help="Write the schema to this file (atomically) instead of stdout, "
    "e.g. docs/spec.schema.json.",
)
@guard
def command(output: str | None) -> None:
    """Print the JSON Schema of the spec format (sorted keys)."""
    from pcprint import spec
    from pcprint.io.jsonio import dumps

    text = dumps(spec.json_schema())
    if output:
        from pcprint.io.atomic import atomic_write

        atomic_write(output, text)
        info(f"wrote {output}")
    else:
        click.echo(text, nl=False)
