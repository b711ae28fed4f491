"""The README as a new user meets it: its commands run, its generated parts are current."""

from __future__ import annotations

import importlib.util
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text(encoding="utf-8")
VENV = "python3 -m venv .venv && . .venv/bin/activate && "
INSTALL_AND_BUILD = 'pip install . && pcprint build 3layer'
INSTALL_AND_TEST = 'pip install ".[test]" && python -m pytest -q'
NOT_RUN = re.compile(r"<!-- not run by tests/test_readme\.py: (\S[^>]*\S) -->\n$")
#: options whose value is a file the command writes
OUTPUT_OPTIONS = {"-o", "--output", "--plot", "--csv", "--pareto", "--junit", "--fluid-out", "--gallery"}


def _tool():
    spec = importlib.util.spec_from_file_location("update_readme", ROOT / "tools" / "update_readme.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def console_commands(text: str) -> list[tuple[str, int]]:
    """Every ``$ pcprint ...`` line of the README's console blocks, with its expected exit code."""
    out = []
    for block in re.findall(r"```console\n(.*?)```", text, re.S):
        for line in block.replace("\\\n", " ").splitlines():  # a trailing backslash continues the line
            if line.startswith("$ "):
                cmd, _, comment = line[2:].partition("  #")
                m = re.search(r"exit (\d)", comment)
                out.append((" ".join(cmd.split()), int(m.group(1)) if m else 0))
    return out


def fenced_blocks(text: str) -> list[tuple[str, str, str]]:
    """(language, body, the text before the fence) of every fenced block."""
    return [(m.group(1), m.group(2), text[:m.start()])
            for m in re.finditer(r"^```(\w*)\n(.*?)^```$", text, re.S | re.M)]


def test_every_command_block_runs_or_says_why_not():
    """A block of shell commands is a ``console`` block (run below, top to bottom) or is
    preceded by ``<!-- not run by tests/test_readme.py: REASON -->``."""
    unrun = []
    for lang, body, before in fenced_blocks(README):
        if lang in ("", "shell", "sh", "bash", "console") and lang != "console" and not NOT_RUN.search(before):
            unrun.append(body.splitlines()[0])
        if lang == "console":
            assert not NOT_RUN.search(before), body
    assert unrun == [], f"command blocks neither run nor marked not-run with a reason: {unrun}"
    reasons = [NOT_RUN.search(before).group(1) for lang, _, before in fenced_blocks(README) if NOT_RUN.search(before)]
    assert len(reasons) >= 4 and all(len(r) > 20 for r in reasons)


def test_the_block_check_catches_an_unmarked_block():
    text = "Do this:\n\n```\npcprint design --corner-hz 800\n```\n"
    (lang, body, before), = fenced_blocks(text)
    assert lang == "" and not NOT_RUN.search(before)
    marked = "Do this:\n\n<!-- not run by tests/test_readme.py: it needs a printer attached -->\n" + text[10:]
    assert NOT_RUN.search(fenced_blocks(marked)[0][2])


def test_no_readme_command_writes_over_a_tracked_file():
    tracked = set(subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True).stdout.split())
    if not tracked:
        pytest.skip("not a git checkout")
    written = []
    for cmd, _ in console_commands(README):
        args = shlex.split(cmd)
        written += [b for a, b in zip(args, args[1:]) if a in OUTPUT_OPTIONS]
    assert written and [w for w in written if w in tracked] == []


def test_generated_sections_are_current():
    assert _tool().render(README) == README, "README.md is stale: run `python tools/update_readme.py`"


def test_two_setup_commands_and_ci_runs_the_test_command():
    blocks = re.findall(r"```\n(.*?)\n```", README, re.S)
    # complete on a fresh Debian/Ubuntu machine: each makes and enters the virtual environment
    assert blocks[:2] == [VENV + INSTALL_AND_BUILD, VENV + INSTALL_AND_TEST]
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert INSTALL_AND_TEST in ci.splitlines()


def test_the_tour_covers_every_command():
    used = {cmd.split()[1] for cmd, _ in console_commands(README)}
    assert {"build", "check", "rules", "response", "sweep", "presets", "render", "schema"} <= used


@pytest.mark.slow
def test_every_readme_command_runs(tmp_path):
    """The tour, top to bottom, in an empty folder (shell globs as a user's shell expands them)."""
    commands = console_commands(README)
    assert len(commands) >= 15
    shutil.copytree(ROOT / "examples", tmp_path / "examples")  # "from a checkout": the shipped data
    py = shlex.quote(sys.executable)
    for cmd, expected in commands:
        assert cmd.startswith("pcprint ")
        res = subprocess.run(f"{py} -m {cmd}", shell=True, cwd=tmp_path, capture_output=True, text=True, timeout=300)
        assert res.returncode == expected, f"{cmd}: exit {res.returncode}\n{res.stderr}"
        assert "Traceback" not in res.stderr, cmd
    for produced in ("out/3layer.stl", "out/3layer.json", "out/pc.3mf", "out/fluid.stl", "designs/my3layer.yaml",
                     "out/pc.stl", "out/drc.xml", "out/r.csv", "out/r.png", "out/compare.png", "out/mu.png",
                     "out/3layer.png", "out/spec.schema.json", "designs/pc500.yaml", "designs/bio-like.yaml",
                     "out/match.png", "designs/pc1600.yaml", "out/pareto.csv", "out/compare-3layer.png",
                     "out/fitted.yaml", "out/fit.png"):
        assert (tmp_path / produced).is_file(), produced
    assert not (tmp_path / "out" / "biological.stl").exists()  # refused: nothing written


#: the tour's commands that take well under a second in-process (no build, search, slice,
#: fit or Monte Carlo): the default run's share of the tour above, which CI runs whole
QUICK_TOUR = ("presets", "rules", "schema", "resins")


def test_the_quick_part_of_the_readme_tour_runs_in_process(tmp_path, monkeypatch):
    """The tour's commands of :data:`QUICK_TOUR`, and its ``check``/``response`` lines
    without --slice/--uncertainty/--junit, in order in one empty folder, through click's
    runner (one process); each must exit as the README says, with no traceback."""
    import glob
    import os

    from click.testing import CliRunner

    from pcprint.cli import main

    monkeypatch.chdir(tmp_path)
    ran = []
    for cmd, expected in console_commands(README):
        args = shlex.split(cmd)[1:]
        quick = args[0] in QUICK_TOUR or (args[0] in ("check", "response") and not {"--slice", "--uncertainty"} & set(args)
                                          and not any(a.startswith("out/") for a in args))
        if not quick:
            continue
        args = [m for a in args for m in (sorted(glob.glob(a)) or [a] if "*" in a else [a])]  # as a shell expands
        if any("/" in a and not a.startswith("-") and not os.path.exists(a) for a in args[1:]) and args[0] in ("check", "response"):
            continue  # a spec a skipped command writes (a design search's)
        res = CliRunner().invoke(main, args, prog_name="pcprint")
        assert res.exit_code == expected, f"{cmd}: exit {res.exit_code}\n{res.stderr}"
        assert res.exception is None or isinstance(res.exception, SystemExit), cmd
        ran.append(args[0])
    assert {"presets", "check", "rules", "response", "schema", "resins"} <= set(ran) and len(ran) >= 12
    assert (tmp_path / "designs" / "my3layer.yaml").is_file() and (tmp_path / "out" / "spec.schema.json").is_file()


@pytest.mark.parametrize("path", ["docs/gallery/3layer-section.png", "docs/model-notes.md", "docs/spec.schema.json",
                                  "docs/gallery.md", ".pre-commit-hooks.yaml"])
def test_files_the_readme_links_exist(path):
    assert path in README or path == ".pre-commit-hooks.yaml"
    assert (ROOT / path).is_file()


def test_the_python_api_example_runs(tmp_path, monkeypatch, capsys):
    block = re.search(r"## Python API\n.*?```python\n(.*?)\n```", README, re.S).group(1)
    monkeypatch.chdir(tmp_path)
    exec(compile(block, "README.md", "exec"), {})
    stopped, corner, fluid = capsys.readouterr().out.split()
    assert stopped == "None" and int(corner) == 1675 and float(fluid) == pytest.approx(8.5, abs=0.01)
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["pc4.json", "pc4.stl"]
    assert (tmp_path / "out" / "pc4.stl").read_bytes().startswith(b"pcprint binary STL")


def test_the_pre_commit_snippet_is_the_shipped_hook():
    """The README's local hook is the one `.pre-commit-hooks.yaml` ships, except the
    language (system: the pcprint on PATH), as the README says."""
    from ruamel.yaml import YAML

    shipped = YAML(typ="safe").load((ROOT / ".pre-commit-hooks.yaml").read_text(encoding="utf-8"))[0]
    block = re.search(r"As a \[pre-commit\].*?```yaml\n(.*?)```", README, re.S).group(1)
    local = YAML(typ="safe").load(block)["repos"][0]["hooks"][0]
    assert {k: v for k, v in local.items() if k != "language"} == {
        k: shipped[k] for k in ("id", "name", "entry", "files")}
    assert local["language"] == "system" and shipped["language"] == "python"
    pattern = re.compile(local["files"])
    assert pattern.search("designs/pc.yaml") and pattern.search("sub/designs/pc.yml")
    assert not pattern.search(".github/workflows/ci.yaml")
