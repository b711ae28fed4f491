"""The benchmark's bare manifold3d script builds the same solid as `pcprint build 5layer`
(otherwise the ratio in bench/bench_build.py would compare different work)."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import make_design
from pcprint import api

BENCH = Path(__file__).resolve().parent.parent / "bench"


def test_bare_script_builds_the_paper_design(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    out = tmp_path / "bare.stl"
    subprocess.run([sys.executable, str(BENCH / "bare_build.py"), str(out)], check=True, capture_output=True)
    bare = trimesh.load(out)
    part = api.build(make_design(5))  # the paper design, as presets/5layer.yaml
    assert bare.is_watertight
    # same solid up to tessellation: both within 2 pi r t per unit length of the exact one
    assert bare.volume == pytest.approx(part.geometry["volume_mm3"], rel=2e-3)
    # same topology: genus from the Euler characteristic over all shells
    # (chi = sum(2 - 2 g_i); body genus 1 + 120 ties, five cavities of genus 25)
    assert bare.euler_number == 2 * 6 - 2 * (1 + 5 * 25)
    assert len(bare.split(only_watertight=False)) == 6
    assert bare.bounds[:, 2].tolist() == [0.0, 20.0]
    r = np.hypot(bare.vertices[:, 0], bare.vertices[:, 1])
    assert math.isclose(r.max(), 19.0, rel_tol=1e-6) and math.isclose(r.min(), 1.5, rel_tol=1e-6)
