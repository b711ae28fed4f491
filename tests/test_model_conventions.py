"""Conventions and the tests that catch formula changes.

Each test below was checked by making the change it names in the code and seeing it
fail (the mutation is named in the test's docstring)."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from conftest import make_design
from pcprint import api
from pcprint.design import ModelOptions
from pcprint.physics.elements import network_elements
from pcprint.physics.response import respond
from pcprint.spec import parse_design
from spec_helpers import MINI, replace, spec_error

REPO = Path(__file__).resolve().parent.parent
NOTES = REPO / "docs" / "model-notes.md"
PRESETS = sorted(p.stem for p in (REPO / "presets").glob("*.yaml"))


def _documented_corners() -> dict[str, float]:
    """The per-preset -3 dB table of docs/model-notes.md (`| name | 1270.2 Hz |` rows)."""
    text = NOTES.read_text(encoding="utf-8")
    block = text[text.index("## What the model gives for the presets"):]
    out = {}
    for m in re.finditer(r"^\| (\w[\w-]*)(?: \([^)]*\))? \| ([0-9.]+) Hz", block, re.M):
        out.setdefault(m.group(1), float(m.group(2)))
    return out


def test_every_preset_corner_is_pinned_to_its_documented_value():
    """0.1 %: catches dropping the core's axial membrane term (-0.5 %) and dropping the
    series lamella mass (+8 %), which the presets' +-10 % `expect` ranges let through."""
    doc = _documented_corners()
    assert set(doc) == set(PRESETS)
    for name in PRESETS:
        assert respond(api.load(name)).corner_hz == pytest.approx(doc[name], rel=1e-3), name


#: every preset's -3 dB point under the paper's radius convention (model.radius:
#: lamella_mid), the default until the whole-part solve supported gap_mid
#: (docs/model-notes.md, The arbiter sample, "The conventions")
PAPER_CORNERS_HZ = {"1layer": 945.3, "2layer": 1163.7, "3layer": 1270.2, "4layer": 1336.4, "5layer": 1383.3,
                    "graded": 1353.8, "minimal": 1305.5, "biological": 205.3}


def test_the_default_radius_is_gap_mid_and_reported():
    """Mutation: the default back to lamella_mid (every preset's corner 12-32 % lower)."""
    assert ModelOptions().radius == "gap_mid"
    assert {api.load(name, mesh=False).model.radius for name in PRESETS} == {"gap_mid"}
    from conftest import cli_in

    res = cli_in(REPO, "response", "3layer", "--json", "--no-model-form", "--samples", "10")
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)[0]["model"]["radius"] == "gap_mid"


def test_lamella_mid_gives_the_papers_model_back(tmp_path):
    """The paper's model stays reachable: `--set model.radius=lamella_mid`, or a `model:`
    block in the spec, reproduces every preset's corner of the old default to 0.1 Hz (the
    table's rounding), and the report says which convention ran."""
    got = {name: respond(api.load(name, ["model.radius=lamella_mid"], mesh=False)).corner_hz for name in PRESETS}
    assert set(got) == set(PAPER_CORNERS_HZ)
    for name, hz in PAPER_CORNERS_HZ.items():
        assert got[name] == pytest.approx(hz, abs=0.06), name
        assert respond(api.load(name, mesh=False)).corner_hz > 1.1 * hz  # the default is another model
    spec = tmp_path / "paper.yaml"
    spec.write_text((REPO / "presets" / "3layer.yaml").read_text(encoding="utf-8") + "\nmodel: {radius: lamella_mid}\n",
                    encoding="utf-8")
    from conftest import cli_in

    res = cli_in(tmp_path, "response", "paper.yaml", "--json", "--no-model-form", "--samples", "10")
    assert res.exit_code == 0, res.output
    (rep,) = json.loads(res.stdout)
    assert rep["model"]["radius"] == "lamella_mid"
    assert rep["response"]["corner_hz"] == pytest.approx(1270.2, abs=1.0)


# ---------------------------------------------------------------------------------------
# the core
# ---------------------------------------------------------------------------------------
def test_core_stiffness_includes_the_axial_membrane_term():
    """Mutation: k_c without its axial membrane term E (b-a) / (R_m^2 F(R_m)^2)."""
    c = network_elements(make_design(3)).core()
    assert c["k_c_axial_pa_per_m"] > 0
    assert c["k_c_pa_per_m"] == pytest.approx(c["k_c_plane_strain_pa_per_m"] + c["k_c_axial_pa_per_m"], rel=1e-14)
    assert c["K_pc"] == pytest.approx(c["k_c_pa_per_m"] * c["A_c_m2"], rel=1e-14)


@pytest.mark.parametrize("n", [1, 3, 5])
def test_common_area_scales_the_core_stiffness_and_mass_together(n):
    """Under `area: common` the core's K_pc is k_c on the common (outer lamella's) area and
    its mass is carried to the same area, so the core's own resonance sqrt(K_pc/M_c) is
    the per-layer one (2697 Hz) for any layer count (was 3438 / 4768 / 5800 Hz for 1 / 3 /
    5 layers). Mutation: `common` using the core's own area 2 pi b L for K_pc."""
    own = network_elements(make_design(n)).core()
    d = make_design(n, model=ModelOptions(area="common"))
    net = network_elements(d)
    c = net.core()
    r_outer = net.layers()[-1]["R_m"]
    a_common = 2 * math.pi * r_outer * 20e-3
    assert c["A_c_m2"] == pytest.approx(a_common, rel=1e-14)
    assert c["K_pc"] == pytest.approx(own["k_c_pa_per_m"] * a_common, rel=1e-14)
    assert c["M_c"] == pytest.approx(own["M_c"] * a_common / own["A_c_m2"], rel=1e-14)
    f_core = math.sqrt(c["K_pc"] / c["M_c"]) / (2 * math.pi)
    assert f_core == pytest.approx(math.sqrt(own["K_pc"] / own["M_c"]) / (2 * math.pi), rel=1e-12)
    assert f_core == pytest.approx(2697, rel=1e-3)
    # every element is on the one area: all layers' A are it
    for la in net.layers():
        assert la["A_m2"] == pytest.approx(a_common) and la["A_fluid_m2"] == pytest.approx(a_common)


# ---------------------------------------------------------------------------------------
# gap-mid radius and the lamella mass
# ---------------------------------------------------------------------------------------
def test_gap_mid_puts_b_and_k_m_on_the_gap_mid_radius():
    """Mutations: the gap-mid option using the lamella's radius for F, or the lamella's
    area, in B or K_M (the corners move -7 to -19 %)."""
    mu, L = 4.5, 20e-3
    for ties in (None, "matrix"):
        d = make_design(3, ties=None, matrix_modulus_pa=50.0 if ties else None,
                        model=ModelOptions(radius="gap_mid"))
        for la, layer in zip(network_elements(d).layers(), d.layers):
            r = layer.gap_mid_radius_mm * 1e-3
            h = layer.gap_mm * 1e-3
            a = 2 * math.pi * r * L
            f = 1 + 4 * L * L / (math.pi**2 * r * r)
            assert la["R_fluid_m"] == pytest.approx(r, rel=1e-14)
            assert la["A_fluid_m2"] == pytest.approx(a, rel=1e-14)
            assert la["B"] == pytest.approx(12 * mu * L * L * a / (math.pi**2 * h**3 * f), rel=1e-12)
            if ties:
                assert la["K_M"] == pytest.approx(50.0 * a / h, rel=1e-12)
            # K_L and M stay on the lamella mid-surface
            rl = layer.lamella_mid_radius_mm * 1e-3
            al = 2 * math.pi * rl * L
            fl = 1 + 4 * L * L / (math.pi**2 * rl * rl)
            assert la["K_L"] == pytest.approx(5.5e6 * 1e-3 * al / (rl * rl * fl * fl), rel=1e-12)
            assert la["M"] == pytest.approx(1150 * 1e-3 * al, rel=1e-12)


def test_gap_mid_corner_pinned():
    """The same mutations seen in the result: 3layer with `radius: gap_mid`."""
    r = respond(api.load("3layer", overrides=["model.radius=gap_mid"]))
    assert r.corner_hz == pytest.approx(GAP_MID_3LAYER_HZ, rel=1e-3)


GAP_MID_3LAYER_HZ = 1631.2


@pytest.mark.parametrize("where", ["series", "node", "none"])
def test_lamella_mass_sits_where_the_option_says(where):
    """Mutation: dropping the series lamella mass (the corners move +8 %)."""
    b = network_elements(make_design(3, model=ModelOptions(lamella_mass=where))).batch
    m = b.layer_arrays["M"]
    assert np.all(m > 0)
    np.testing.assert_array_equal(b.Ms, m if where == "series" else 0.0)
    np.testing.assert_array_equal(b.Mn, m if where == "node" else 0.0)


# ---------------------------------------------------------------------------------------
# layers by step
# ---------------------------------------------------------------------------------------
STEP = replace(MINI, """layers:
  - {gap_mm: 2, wall_mm: 1}
  - {gap_mm: 2, wall_mm: 1}
""", """layers: {count: 3, gap_mm: {from: 2, step: 0.5}, wall_mm: {from: 1, to: 1.4}}
""")


def test_a_profile_by_step_adds_layers_outward():
    d = parse_design(STEP, "t.yaml")
    assert [la.gap_mm for la in d.layers] == [2.0, 2.5, 3.0]
    assert [la.wall_mm for la in d.layers] == pytest.approx([1.0, 1.2, 1.4])
    more = parse_design(STEP, "t.yaml", ["layers.count=5"])
    assert [la.gap_mm for la in more.layers] == [2.0, 2.5, 3.0, 3.5, 4.0]  # the first three kept
    one = parse_design(STEP, "t.yaml", ["layers.2.gap_mm=9"])  # a shorthand expands to its list
    assert [la.gap_mm for la in one.layers] == [2.0, 2.5, 9.0]


def test_a_profile_by_step_is_validated():
    both = replace(STEP, "{from: 2, step: 0.5}", "{from: 2, to: 3, step: 0.5}")
    assert "layers.gap_mm.step" in spec_error(both) and "not both" in spec_error(both)
    neg = replace(STEP, "{from: 2, step: 0.5}", "{from: 2, step: -1.5}")
    msg = spec_error(neg)
    assert "layers.gap_mm" in msg and "layer 3 of 3 gets -1" in msg
    assert "unknown field" in spec_error(replace(STEP, "step: 0.5", "stp: 0.5"))
