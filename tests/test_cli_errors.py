"""Usage errors are bad input like any other: one line, `Error: ...`, exit 2 (not click's three)."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from pcprint.cli import main


@pytest.mark.parametrize("args, line", [
    (["build"], "Error: pcprint build: Missing argument 'SPEC'. (see 'pcprint build --help')"),
    (["bild", "3layer"], "Error: pcprint: No such command 'bild'. Did you mean 'build'? (see 'pcprint --help')"),
    (["build", "minimal", "--xyzzy"], "Error: pcprint build: No such option '--xyzzy'. (see 'pcprint build --help')"),
    (["check", "minimal", "--format", "xml"],
     "Error: pcprint check: Invalid value for '--format': 'xml' is not one of 'text', 'github', 'json'. "
     "(see 'pcprint check --help')"),
])
def test_usage_errors_are_one_line_exit_2(args, line):
    res = CliRunner().invoke(main, args, prog_name="pcprint")
    assert res.exit_code == 2
    assert res.stderr == line + "\n"
    assert res.stdout == ""


def test_output_onto_a_directory_is_one_line(tmp_path):
    res = CliRunner().invoke(main, ["build", "minimal", "-o", str(tmp_path)], prog_name="pcprint")
    assert res.exit_code == 2
    assert res.stderr.count("\n") == 1 and "is a directory" in res.stderr
    assert list(tmp_path.iterdir()) == []


def test_help_and_version_still_exit_0():
    assert CliRunner().invoke(main, ["--help"]).exit_code == 0
    assert CliRunner().invoke(main, ["build", "--help"]).exit_code == 0
    res = CliRunner().invoke(main, ["--version"], prog_name="pcprint")
    assert res.exit_code == 0 and res.stdout.startswith("pcprint 0.1.0\n")


@pytest.mark.parametrize("args, usage", [
    ([], "Usage: pcprint [OPTIONS] COMMAND [ARGS]..."),
    (["presets"], "Usage: pcprint presets [OPTIONS] COMMAND [ARGS]..."),
])
def test_bare_group_prints_help_exit_0(args, usage):
    res = CliRunner().invoke(main, args, prog_name="pcprint")
    assert res.exit_code == 0
    assert res.stderr == ""
    assert res.stdout.startswith(usage + "\n")
    assert res.stdout == CliRunner().invoke(main, args + ["--help"], prog_name="pcprint").stdout


def test_main_help_lists_the_commands_as_click_would_without_importing_them():
    # `pcprint --help` prints each command's short line from pcprint.cli.SHORT_HELP: the same
    # list click makes by importing every command's module, here with none of them imported
    import subprocess
    import sys

    code = ("import sys, click\n"
            "from pcprint.cli import COMMANDS, main\n"
            "ctx = click.Context(main, info_name='pcprint')\n"
            "text = main.get_help(ctx)\n"
            "print(sorted(n for n in COMMANDS if 'pcprint.cli.' + n in sys.modules))\n"
            "f = ctx.make_formatter()\n"
            "click.Group.format_commands(main, ctx, f)\n"
            "rows = [line.split()[0] for line in f.getvalue().splitlines()[1:] if line[:3].strip() and line[:2] == '  ']\n"
            "print(f.getvalue() in text, rows)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    from pcprint.cli import COMMANDS

    assert out.splitlines() == ["[]", f"True {sorted(COMMANDS)}"]
