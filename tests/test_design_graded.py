"""Graded stays graded: a --from spec whose gaps (or walls) differ between layers frees the
two ends of a linear profile (gap_mm.from, gap_mm.to) instead of flattening it to one
gap, and the spec ``pcprint design`` writes keeps the ``{from, to}`` form."""

from __future__ import annotations

import pytest

from conftest import cli_in, paper_spec
from pcprint import api, inverse
from pcprint.io import designed_spec
from pcprint.spec import loader


def test_a_graded_from_spec_frees_its_profile_not_one_gap():
    base = api.load("graded", mesh=False)
    paths = [f.path for f in inverse.default_free(base, set())]
    assert "gap_mm" not in paths and {"gap_mm.from", "gap_mm.to"} <= set(paths)
    assert "wall_mm" in paths  # its walls are all 1 mm: one value
    flat = api.load("3layer", mesh=False)
    assert "gap_mm" in [f.path for f in inverse.default_free(flat, set())]


def test_the_profile_is_spread_as_the_loader_spreads_it_and_written_back(tmp_path):
    base = api.load("graded", mesh=False)
    frees = inverse.default_free(base, set())
    space = inverse.Space(base, frees)
    values = {"layers.count": 5, "gap_mm.from": 1.2, "gap_mm.to": 2.4}
    d = space.design_of(values, name="g")
    assert [la.gap_mm for la in d.layers] == pytest.approx([1.2, 1.5, 1.8, 2.1, 2.4])
    path, text = loader.resolve_spec("graded", ())
    out = designed_spec.spec_text(text, path, d, values, frees, name="g", header=["a graded design"])
    layers_line = next(ln for ln in out.splitlines() if ln.startswith("layers:"))
    assert layers_line.startswith("layers: {count: 5, gap_mm: {from: 1.2, to: 2.4}, wall_mm: 1")
    assert loader.parse_design(out, "g.yaml") == d


@pytest.mark.slow
def test_design_from_graded_writes_a_graded_spec(tmp_path):
    # under lamella_mid, where 1300 Hz was chosen (under the default gap_mid its winner's gaps are uniform)
    paper = paper_spec(tmp_path, "graded")
    r = cli_in(tmp_path, "design", "--corner-hz", "1300", "--from", str(paper), "--set", "layers.count=4",
               "--samples", "100", "--stopband", "none", "--trust", "any", "--geometry", "cad", "--margin-pct", "0",
               "-o", "g.yaml")
    assert r.exit_code == 0, r.output
    d = api.load(str(tmp_path / "g.yaml"))
    gaps = [la.gap_mm for la in d.layers]
    assert len(gaps) == 4 and len(set(gaps)) > 1
    assert "gap_mm: {from: " in (tmp_path / "g.yaml").read_text()
    assert abs(api.respond(d).corner_hz / 1300 - 1) <= 0.01
