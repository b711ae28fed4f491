"""The README as a new user meets it: its commands run, its generated parts are current."""

from __future__ import annotations

import importlib.util
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text(encoding="utf-8")
INSTALL_AND_BUILD = 'pip install . && pcprint build 3layer'
INSTALL_AND_TEST = 'pip install ".[test]" && python -m pytest -q'


def _tool():
    spec = importlib.util.spec_from_file_location("update_readme", ROOT / "tools" / "update_readme.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def console_commands(text: str) -> list[tuple[str, int]]:
    """Every ``$ pcprint ...`` line of the README's console blocks, with its expected exit code."""
    out = []
    for block in re.findall(r"```console\n(.*?)```", text, re.S):
        for line in block.splitlines():
            if line.startswith("$ "):
                cmd, _, comment = line[2:].partition("  #")
                m = re.search(r"exit (\d)", comment)
                out.append((cmd.strip(), int(m.group(1)) if m else 0))
    return out


def test_generated_sections_are_current():
    assert _tool().render(README) == README, "README.md is stale: run `python tools/update_readme.py`"


def test_two_setup_commands_and_ci_runs_the_test_command():
    blocks = re.findall(r"```\n(.*?)\n```", README, re.S)
    assert INSTALL_AND_BUILD in blocks[:2] and INSTALL_AND_TEST in blocks[:2]
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert INSTALL_AND_TEST in ci.splitlines()


def test_the_tour_covers_every_command():
    used = {cmd.split()[1] for cmd, _ in console_commands(README)}
    assert {"build", "check", "rules", "response", "sweep", "presets", "render", "schema"} <= used


def test_every_readme_command_runs(tmp_path):
    """The tour, top to bottom, in an empty folder (shell globs as a user's shell expands them)."""
    commands = console_commands(README)
    assert len(commands) >= 15
    py = shlex.quote(sys.executable)
    for cmd, expected in commands:
        assert cmd.startswith("pcprint ")
        res = subprocess.run(f"{py} -m {cmd}", shell=True, cwd=tmp_path, capture_output=True, text=True, timeout=300)
        assert res.returncode == expected, f"{cmd}: exit {res.returncode}\n{res.stderr}"
        assert "Traceback" not in res.stderr, cmd
    for produced in ("out/3layer.stl", "out/3layer.json", "out/pc.3mf", "out/fluid.stl", "designs/my3layer.yaml",
                     "out/pc.stl", "out/drc.xml", "out/r.csv", "out/r.png", "out/compare.png", "out/mu.png",
                     "out/3layer.png", "out/spec.schema.json"):
        assert (tmp_path / produced).is_file(), produced
    assert not (tmp_path / "out" / "biological.stl").exists()  # refused: nothing written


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
    assert stopped == "None" and int(corner) == 1336 and float(fluid) == pytest.approx(8.5, abs=0.01)
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["pc4.json", "pc4.stl"]
    assert (tmp_path / "out" / "pc4.stl").read_bytes().startswith(b"pcprint binary STL")
