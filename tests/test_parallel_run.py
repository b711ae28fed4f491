"""The default run spreads the tests over worker processes (pytest-xdist, pyproject.toml's
addopts), and the tests of a module that share a module-scoped fixture run on one worker, so
the fixture (a design search, a set of built files) is made once a run, not once per worker
(tests/conftest.py)."""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent

#: eight tests that read one module fixture, which notes each process that makes it, and
#: four that do not
SHARED = '''
import os
from pathlib import Path

import pytest


@pytest.fixture(scope="module")
def made():
    with open(Path(__file__).with_name("made.txt"), "a") as f:
        f.write(f"{os.getpid()}\\n")
    return os.getpid()


@pytest.mark.parametrize("i", range(8))
def test_reads_the_fixture(made, i):
    assert made > 0


@pytest.mark.parametrize("i", range(4))
def test_free(i):
    assert i >= 0
'''


def test_the_default_run_uses_every_core_with_groups():
    opts = tomllib.loads((HERE.parent / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["pytest"]["ini_options"]
    assert "-n auto --dist loadgroup" in opts["addopts"] and "-m 'not slow'" in opts["addopts"]


def test_a_module_fixture_is_made_once_on_two_workers(tmp_path):
    pytest.importorskip("xdist")
    (tmp_path / "conftest.py").write_text((HERE / "conftest.py").read_text(encoding="utf-8"), encoding="utf-8")
    (tmp_path / "test_shared.py").write_text(SHARED, encoding="utf-8")
    res = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-n", "2", "--dist", "loadgroup",
                          "--rootdir", str(tmp_path), str(tmp_path)], cwd=tmp_path, capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "12 passed" in res.stdout
    assert len((tmp_path / "made.txt").read_text().split()) == 1
