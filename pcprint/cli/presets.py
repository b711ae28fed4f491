"""``pcprint presets list|show|copy``: browse the preset library, start a design from one."""

from __future__ import annotations

import math
import os
import re
import sys
from pathlib import Path

import click

from pcprint.cli.common import OutputPath, PRESET_PATH_ENV, guard, info, preset_dir_option, preset_dirs_from, say, summary_options
from pcprint.errors import EXIT_INPUT, SpecError

from pcprint.io import jsonio
from pcprint import versions as pcprint_versions

__lazy_modules__ = [
    "pcprint.io.atomic", "pcprint.library", "pcprint.spec.loader", "pcprint.gallery", "pcprint.checks.records",
    "pcprint.spec.yamltree",
]
import pcprint.io.atomic as atomic
import pcprint.library as library
import pcprint.spec.loader as loader
import pcprint.gallery as pcprint_gallery
import pcprint.checks.records as records
import pcprint.spec.yamltree as yamltree

# the shared --preset-dir; here its help also says the folders come before the built-ins
_PRESET_DIR_HELP = (
    "Extra folder of presets, searched before the built-in ones (repeatable; also "
    f"${PRESET_PATH_ENV}, os.pathsep-separated)."
)


def _num(v, digits: int = 4) -> str:
    if v is None:
        return "-"
    return f"{float(f'{v:.{digits}g}'):g}"


def _fixed(v, sig: int = 3) -> str:
    """``v`` to ``sig`` significant digits in plain decimals, trailing zeros kept (8.50,
    12.3, 0.0000725): one format down a column, never an exponent."""
    if v is None:
        return "-"
    if v == 0 or not math.isfinite(v):
        return f"{v:g}"
    places = max(sig - 1 - math.floor(math.log10(abs(float(f"{v:.{sig}g}")))), 0)
    return f"{v:.{places}f}"


def format_table(rows: list[dict]) -> str:
    """The human table of ``presets list`` (plain text, aligned columns)."""
    head = ["name", "layers", "size", "fluid mL", "-3 dB Hz", "trust", "rules", "tags"]
    body = [
        [r["name"], "-", "-", "-", "-", "-", "error", r["error"]]
        if r.get("error")
        else [
            r["name"],
            str(r["layers"]),
            r["size"],
            _fixed(r["fluid_ml"], 3),
            "-" if r["corner_hz"] is None else f"{r['corner_hz']:.0f}",
            r["trust"]["verdict"] if r["trust"]["verdict"] == "inside" else "OUTSIDE",
            "✓" if r["rules"] == "pass" else "✗",
            ", ".join(r["tags"]),
        ]
        for r in rows
    ]
    # a broken preset's message (in the last column) does not widen the ruler line
    sized = [b for b, r in zip(body, rows) if not r.get("error")]
    widths = [max([len(h)] + [len(b[i]) for b in (sized if i == len(head) - 1 else body)]) for i, h in enumerate(head)]
    right = {1, 3, 4}

    def line(cells):
        out = []
        for i, (c, w) in enumerate(zip(cells, widths)):
            out.append(c.rjust(w) if i in right else c.ljust(w))
        return "  ".join(out).rstrip()

    return "\n".join([line(head), line(["-" * w for w in widths])] + [line(b) for b in body]) + "\n"


def summary_comment(row: dict) -> str:
    """The computed summary as YAML comments (so ``presets show X > my.yaml`` stays a valid spec)."""
    lines = [
        "# --- computed summary (pcprint presets show) ---",
        *([f"# name:     {row['design_name']} (the spec's name: field; the preset is {row['name']!r})"]
          if row.get("design_name", row["name"]) != row["name"] else []),
        f"# layers:   {row['layers']}",
        f"# size:     {row['size']} (outer diameter x length)",
        f"# fluid:    {_num(row['fluid_ml'])} mL (analytic, ties subtracted)",
        f"# -3 dB:    {_num(row['corner_hz'])} Hz" if row["corner_hz"] is not None else "# -3 dB:    none (no crossing)",
        "# trust:    " + ("inside the model's trust region" if row["trust"]["verdict"] == "inside" else
                          f"OUTSIDE the model's trust region ({', '.join(row['trust']['failed'])}; pcprint response "
                          "for each check)"),
        f"# rules:    {row['rules']} ({row['rule_errors']} errors, {row['rule_warnings']} warnings; spec rules only)",
        *([f"# failed:   {', '.join(row['failed_rules'])} (pcprint check for details)"] if row["failed_rules"] else []),
        f"# tags:     {', '.join(row['tags'])}",
        f"# file:     {row['path']}",
    ]
    return "\n".join(yamltree.comment_text(x) for x in lines) + "\n"  # a file name cannot end a comment


@click.group("presets")
def group() -> None:
    """Browse the preset library and start a design from a preset.

    Presets are spec files found by name: first in --preset-dir folders, then in
    $PCPRINT_PRESET_PATH, then in the built-in library (an earlier folder shadows a
    later one). Any command that takes a SPEC accepts a preset name."""


@group.command("list", short_help="Table (or JSON) of every preset; --gallery writes the gallery page.")
@preset_dir_option(help=_PRESET_DIR_HELP)
@click.option("--json", "as_json", is_flag=True, help="Print the summaries as JSON on stdout.")
@click.option(
    "--gallery",
    "gallery",
    type=OutputPath(dir_okay=False, path_type=str),
    default=None,
    metavar="FILE",
    help="Also write a markdown gallery page (section view and Bode plot of every preset, "
    "images in a folder named after FILE without its extension).",
)
@guard
@summary_options
def list_cmd(preset_dirs: tuple[str, ...], as_json: bool, gallery: str | None) -> None:
    """Table of every preset: name, layers, size, fluid mL, -3 dB Hz, trust (the model's trust region:
    inside or OUTSIDE), rules ✓/✗, tags."""
    # A preset file that does not load is listed with rules "error" and its message (also
    # on stderr); the others are still listed, and the exit code is then 2. (The help text
    # stays as it is: the README's generated CLI reference shows it.)
    dirs = preset_dirs_from(preset_dirs)
    rows = library.list_presets(dirs, broken="row")
    broken = [r for r in rows if r["error"]]
    if gallery and broken:
        # the gallery prunes images of presets it does not list: never write it partial
        say(f"{gallery} not written: {len(broken)} preset(s) do not load")
    elif gallery:
        written = pcprint_gallery.write_gallery(gallery, dirs, rows=rows)
        info(f"wrote {gallery} and {len(written)} images in {Path(gallery).with_suffix('')}")
    if as_json:
        tool = pcprint_versions.versions()  # per entry: the output stays a list
        click.echo(jsonio.dumps([{**r, "tool": dict(tool)} for r in rows]), nl=False)
    else:
        click.echo(format_table(rows), nl=False)
    for r in broken:
        click.echo(f"Error: {r['error']}", err=True)
    if broken:
        sys.exit(EXIT_INPUT)


@group.command("show", short_help="A preset's YAML, comments included, then its computed summary.")
@click.argument("name")
@preset_dir_option(help=_PRESET_DIR_HELP)
@guard
def show_cmd(name: str, preset_dirs: tuple[str, ...]) -> None:
    """Print preset NAME's YAML verbatim (comments included), then its computed summary."""
    dirs = preset_dirs_from(preset_dirs)
    path = library.preset_path(name, dirs)
    text = yamltree.read_text(str(path))  # the spec reader's guards: a regular file of at most 1 MiB
    row = library.preset_summary(str(path), dirs)
    click.echo(text if text.endswith("\n") else text + "\n", nl=False)
    click.echo("")
    click.echo(summary_comment(row), nl=False)


_NAME_LINE = re.compile(r"^name:[ \t]*([^#\n]*?)([ \t]*#.*)?$", re.MULTILINE)


def _yaml_string(value: str) -> str:
    """``value`` as a YAML scalar that reads back as that string: plain when YAML 1.2 reads
    it as a string, else double-quoted (``123``, ``1e3``, ``true``, ``null`` are not)."""
    try:
        plain = yamltree.compose_value(value, "name", yamltree.Where("name"))[0] == value
    except SpecError:
        plain = False
    if plain:
        return value
    return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'


#: the top-level blocks a copy leaves out: they describe the preset, not the design the
#: copy becomes (``meta:`` its title, source and tags; ``expect:`` the numbers computed for
#: it, which the library's tests hold it to). ``pcprint fit`` and ``pcprint design --from``
#: leave them out of the specs they write for the same reason.
PRESET_ONLY_BLOCKS = ("meta", "expect")


def _top_key(line: str) -> str | None:
    """The key of a top-level ``key:`` line (None for a comment, an indented or blank line)."""
    m = re.match(r"([A-Za-z_][A-Za-z0-9_]*)[ \t]*:(?:[ \t]|$)", line)
    return m.group(1) if m else None


def without_blocks(text: str, keys: tuple[str, ...] = PRESET_ONLY_BLOCKS) -> tuple[str, list[str]]:
    """``text`` without its top-level blocks ``keys`` (each from its key line to the next
    top-level line, with the comment lines right above it that introduce it), every other
    line and comment kept as it is; and the keys it left out, in file order."""
    lines = text.splitlines(keepends=True)
    keep = [True] * len(lines)
    dropped: list[str] = []
    i = 0
    while i < len(lines):
        key = _top_key(lines[i])
        if key not in keys:
            i += 1
            continue
        dropped.append(key)
        start = i
        while start > 0 and lines[start - 1].startswith("#") and keep[start - 1]:
            start -= 1  # its introduction: the comments just above it, no blank line between
        end = i + 1
        while end < len(lines) and not (lines[end].strip() and not lines[end][0].isspace() and not lines[end].startswith("#")):
            end += 1  # its body: indented lines, blank lines and comments up to the next key
        while end > i + 1 and lines[end - 1].startswith("#"):
            end -= 1  # a column-0 comment right before the next key introduces that key
        for k in range(start, end):
            keep[k] = False
        i = end
    out = "".join(ln for ln, k in zip(lines, keep) if k)
    return out.rstrip("\n") + "\n" if out.strip() else out, dropped


def renamed_copy(text: str, preset: str, new_name: str) -> str:
    """The preset's text with its top-level ``name:`` set to ``new_name`` (comments kept),
    its ``meta:`` and ``expect:`` blocks left out (:data:`PRESET_ONLY_BLOCKS`), and first
    lines saying where it came from and what was left out."""
    m = _NAME_LINE.search(text)
    if m is not None:
        text = text[: m.start()] + f"name: {_yaml_string(new_name)}{m.group(2) or ''}" + text[m.end():]
    text, dropped = without_blocks(text)
    shown = yamltree.comment_text(preset)  # a name from a preset folder: never a YAML line of its own
    header = f"# Started from preset '{shown}' (pcprint presets copy {shown} ...); edit freely.\n"
    if dropped:
        blocks = " and ".join(f"{k}:" for k in dropped)
        header += (f"# Its {blocks} {'are' if len(dropped) > 1 else 'is'} left out: {'they describe' if len(dropped) > 1 else 'it describes'} "
                   f"the preset, not this design\n# (pcprint presets show {shown} prints them; pcprint check and "
                   "pcprint response give this design's numbers).\n")
    return header + text


@group.command("copy", short_help="Copy a preset to a new spec file to start a design.")
@click.argument("name")
@click.argument("dest", type=OutputPath(path_type=str))
@preset_dir_option(help=_PRESET_DIR_HELP)
@click.option("--force", is_flag=True, help="Overwrite DEST if it exists.")
@guard
@summary_options
def copy_cmd(name: str, dest: str, preset_dirs: tuple[str, ...], force: bool) -> None:
    """Start a design from preset NAME: copy its YAML (comments kept) to DEST.

    The copy's `name:` becomes DEST's file stem; its `meta:` and `expect:` are left out
    (they describe the preset, not the design the copy becomes). DEST may be a folder
    (the copy is then DEST/NAME.yaml). Refuses to overwrite an existing file unless
    --force."""
    src = library.preset_path(name, preset_dirs_from(preset_dirs))
    target = Path(dest)
    # a folder: an existing one, or a DEST ending in a separator (made by the write below,
    # which creates a target's missing folders)
    if target.is_dir() or dest.endswith(("/", os.sep)):
        target = target / f"{name}.yaml"
    if target.exists() and not force:
        raise SpecError("file exists", file=str(target), expected="pass --force to overwrite it")
    text = yamltree.read_text(str(src))  # the spec reader's guards: a regular file of at most 1 MiB
    # the stem made a valid name exactly as the loader names a spec without `name:`
    # (`my design.yaml` -> `my_design`), so the copy loads
    atomic.atomic_write(target, renamed_copy(text, name, loader.default_name(str(target))))
    shown = records.display_path(str(src))
    info(f"copied preset {name}{'' if shown.startswith('preset ') else f' ({shown})'} to {target}")


command = group
