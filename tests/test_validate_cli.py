"""``pcprint validate`` without its optional extra: one line naming the install, exit 3
(runs whether or not scikit-fem is installed)."""

from __future__ import annotations

import sys

from click.testing import CliRunner


def test_validate_without_scikit_fem_names_the_extra(monkeypatch):
    from pcprint.cli import main

    monkeypatch.setitem(sys.modules, "skfem", None)  # `import skfem` now raises ImportError
    res = CliRunner().invoke(main, ["validate", "minimal"])
    assert res.exit_code == 3
    assert res.stderr.startswith("Error: the continuum check needs scikit-fem: pip install \"pcprint[fe]\"")
    assert len(res.stderr.strip().splitlines()) == 1
