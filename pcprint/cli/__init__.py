"""The ``pcprint`` command: a thin layer over :mod:`pcprint.api`.

Each command lives in its own module and is registered here. Commands never
compute; they parse options, call the API, print, and map errors to exit codes
(:func:`pcprint.cli.common.guard`).
"""

from __future__ import annotations

import errno
import importlib
import logging
import os
import signal
import sys
import threading
import warnings
from gettext import gettext

# One BLAS thread unless the user says otherwise, set before numpy is first imported: the
# model's eigenvalue problems are small (a few hundred rows), where OpenBLAS's threads only
# spin against each other and against other processes - measured on a loaded 2-core
# machine, `pcprint response 3layer --set layers.count=100 --json` took 82 s wall (13.5 s
# CPU) with the default two threads and 12 s (0.85 s CPU) with one.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import click  # noqa: E402

from pcprint.errors import EXIT_INPUT  # noqa: E402

from pcprint.cli import common
from pcprint import versions


def _sigterm_as_interrupt():
    """SIGTERM is handled like SIGINT (KeyboardInterrupt) while a command runs: outputs in
    progress are removed and the command says "interrupted" (exit 3). Returns the previous
    handler, which the caller puts back when the command ends (a SIGTERM during the
    interpreter's own shutdown must not print a traceback)."""
    def interrupt(_signum, _frame):
        raise KeyboardInterrupt

    if threading.current_thread() is not threading.main_thread():
        return None
    return signal.signal(signal.SIGTERM, interrupt)


class _OneLineErrors(click.Group):
    """Usage errors (unknown option, bad option value, missing argument) as one line,
    ``Error: ...``, exit 2 - like every other bad input - instead of click's three."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        # matplotlib logs warnings to stderr when it is imported (e.g. "created a temporary
        # cache directory" when HOME is not writable); only pcprint's one line goes there
        logging.getLogger("matplotlib").setLevel(logging.ERROR)
        previous = _sigterm_as_interrupt()
        restore = common.protect_streams()
        try:
            return self._main(args, prog_name, complete_var, **extra)
        except KeyboardInterrupt:  # outside a command body (which says so itself)
            common.interrupted()
        except OSError as exc:  # `pcprint --version > /dev/full`: click printed outside a command
            if exc.errno == errno.EPIPE:  # `pcprint --help | head -1`: the reader had enough
                os.dup2(os.open(os.devnull, os.O_WRONLY), 1)
                sys.exit(0)
            if exc.errno not in (errno.ENOSPC, errno.EIO, errno.EDQUOT, errno.EFBIG, errno.EBADF):
                raise
            common.stdout_failed(exc)
        finally:
            restore()
            if previous is not None:
                signal.signal(signal.SIGTERM, previous)

    def _main(self, args, prog_name, complete_var, **extra):
        # numpy's floating-point RuntimeWarnings (overflow in an intermediate at extreme
        # valid values) are not for users: results are checked for finiteness and a
        # non-finite quantity is reported as null. stderr carries only pcprint's lines.
        warnings.filterwarnings("ignore", category=RuntimeWarning)
        try:
            rv = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except click.exceptions.NoArgsIsHelpError as exc:
            # bare `pcprint` or `pcprint presets`: the normal help on stdout, exit 0
            click.echo(exc.ctx.get_help())
            sys.exit(0)
        except click.UsageError as exc:
            where = exc.ctx.command_path if exc.ctx is not None else (prog_name or "pcprint")
            msg = " ".join(exc.format_message().split())
            click.echo(f"Error: {where}: {msg} (see '{where} --help')", err=True)
            sys.exit(EXIT_INPUT)
        except click.ClickException as exc:
            exc.show()
            sys.exit(exc.exit_code)
        except click.Abort:
            click.echo("Aborted!", err=True)
            sys.exit(1)
        sys.exit(rv if isinstance(rv, int) else 0)


#: every command, by name; each is ``command`` in ``pcprint.cli.<name>``, imported only when
#: it runs (or is listed by ``--help``): start-up pays for one command, not all of them
COMMANDS = ("build", "check", "rules", "response", "sweep", "presets", "render", "schema", "validate",
            "compare", "resins", "fit", "sensitivity", "design", "studio", "slice", "coupons", "calibrate")


#: what `pcprint --help` says of each command (its docstring's first sentence is too long)
SHORT_HELP = {
    "build": "Build a spec into a verified STL/3MF part and its report.",
    "check": "Check specs against the printer's design rules (CI gate).",
    "rules": "List the design rules: limits, units, sources.",
    "response": "Predict the frequency response and its -3 dB point.",
    "sweep": "Vary spec fields and compare the responses.",
    "presets": "Browse the presets and start a design from one.",
    "render": "Draw the section through the built part's axis.",
    "schema": "Print the JSON Schema of the spec format.",
    "validate": "Check the lumped elements against finite elements.",
    "compare": "Compare measured shaker data with the model (QA gate).",
    "resins": "List the resin library, or one resin with its sources.",
    "fit": "Fit uncertain spec values to measured data.",
    "sensitivity": "How much each spec value moves the -3 dB point.",
    "design": "Search for a printable spec that meets a target response.",
    "studio": "Open the design page: live response, live part, rules at the field.",
    "slice": "Slice and expose the part as the printer makes it (layer images).",
    "coupons": "Write the calibration prints and their measurement sheet.",
    "calibrate": "Fit a lab's constants from filled coupon sheets (a lab data folder).",
}


def _command(name: str) -> click.Command:
    cmd = importlib.import_module(f"pcprint.cli.{name}").command
    cmd.short_help = cmd.short_help or SHORT_HELP.get(name)
    return common.add_data_dir_option(cmd)  # every command takes --data-dir, as pcprint itself does


class _Pcprint(_OneLineErrors):
    """The top-level group: its commands are loaded on first use (click's documented lazy
    group: ``list_commands`` and ``get_command``)."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(COMMANDS)

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        return _command(cmd_name) if cmd_name in COMMANDS else None

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        """The list of commands in ``pcprint --help``, each with its ``SHORT_HELP`` line:
        the command modules are not imported to print it (a command without such a line is)."""
        names = self.list_commands(ctx)
        limit = formatter.width - 6 - max(len(name) for name in names)
        rows = [(name, SHORT_HELP[name] if name in SHORT_HELP else _command(name).get_short_help_str(limit))
                for name in names]
        with formatter.section(gettext("Commands")):
            formatter.write_dl(rows)

    def resolve_command(self, ctx: click.Context, args: list[str]):
        try:
            return super().resolve_command(ctx, args)
        except click.exceptions.NoSuchCommand as exc:  # "did you mean" looks in self.commands
            raise click.exceptions.NoSuchCommand(exc.command_name, possibilities=COMMANDS, ctx=ctx) from None


def _print_version(ctx: click.Context, _param, value: bool) -> None:
    if not value or ctx.resilient_parsing:
        return
    click.echo(versions.version_text())
    ctx.exit()


MAIN_EXIT_HELP = (
    "Exit codes: 0 ok; 1 design-rule errors, or a target not met (compare's gate, a fit that is not "
    "identifiable, a design target out of reach); 2 bad input (spec, data, options, impossible geometry); "
    "3 could not finish (verification failed, output not written); 4 internal error (a bug: "
    "PCPRINT_DEBUG=1 shows the traceback)."
)


@click.group(cls=_Pcprint, epilog=MAIN_EXIT_HELP, context_settings={"help_option_names": ["-h", "--help"]})
@click.option("--version", is_flag=True, expose_value=False, is_eager=True, callback=_print_version,
              help="Show pcprint's version, its dependencies' and Python's, and exit.")
@click.option("--data-dir", "data_dirs", multiple=True, metavar="LAB_DIR",
              help="A lab data folder of pcprint calibrate, looked in before the shipped resin and printer "
                   "libraries by every command (repeatable, the first wins; also $PCPRINT_DATA_DIR, "
                   "os.pathsep-separated, after these).")
@common.guard
def main(data_dirs: tuple[str, ...] = ()) -> None:
    """Turn a YAML layer spec into a print-ready artificial Pacinian corpuscle for a
    Formlabs SLA printer (the Form 2 first; Form 3 and Form 4 profiles too), check it
    against the printer's design rules, and predict how it filters vibration.

    SPEC arguments are a spec file path or a preset name (see `pcprint presets list`).
    """
    common.use_data_dirs(data_dirs)
