"""Hostile input is refused before any work: tie bombs are counted, not listed (each
command under a time limit and a memory cap), and huge integers are one located line."""

from __future__ import annotations

import resource
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

SPEC = textwrap.dedent("""\
    pcprint: 1
    length_mm: 20
    end_cap_mm: 1
    core: {radius_mm: 4, bore_diameter_mm: 3}
    lamella_material: {modulus_pa: 5.5e6, density_kg_m3: 1150, poisson_ratio: 0.45}
    fluid: {viscosity_pa_s: 4.5, density_kg_m3: 1100}
    layers: {count: 5, gap_mm: 2, wall_mm: 1}
    ties: {per_ring: PER_RING, rings: RINGS, diameter_mm: 0.001}
    """)


def _capped():
    cap = 1 << 31  # 2 GiB of address space: a list of 10^8 ties would not fit
    resource.setrlimit(resource.RLIMIT_AS, (cap, cap))


def run_capped(args, cwd: Path, timeout: float = 60):
    return subprocess.run([sys.executable, "-m", "pcprint", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, preexec_fn=_capped)


@pytest.mark.parametrize("command", [
    ["check", "bomb.yaml"], ["check", "bomb.yaml", "--no-mesh"], ["response", "bomb.yaml"],
    ["build", "bomb.yaml", "--force", "-o", "b.stl"], ["render", "bomb.yaml", "-o", "b.png"],
    ["sweep", "bomb.yaml", "--vary", "fluid.viscosity_pa_s=1,2"],
])
def test_a_tie_bomb_is_refused_at_once_by_every_command(tmp_path, command):
    (tmp_path / "bomb.yaml").write_text(SPEC.replace("PER_RING", "100000").replace("RINGS", "100000"))
    res = run_capped(command, tmp_path, timeout=30)
    assert res.returncode == 2, res.stderr
    assert res.stderr.splitlines()[0] == (
        "Error: bomb.yaml:8:18: ties.per_ring: 5 layers x 100000 rings x 100000 per ring = 50,000,000,000 ties, "
        "more than any printable part holds (at most 100,000 ties in all)")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bomb.yaml"]


def test_a_huge_integer_is_one_located_line(tmp_path):
    (tmp_path / "big.yaml").write_text(SPEC.replace("PER_RING", "1" + "0" * 400).replace("RINGS", "3"))
    res = run_capped(["check", "big.yaml", "--no-mesh"], tmp_path)
    assert res.returncode == 2
    assert res.stderr.splitlines()[0] == (
        "Error: big.yaml:8:18: ties.per_ring: an integer of 401 digits is not <= 100000 "
        "(an integer >= 1 and <= 100000)")
