"""3MF: geometry, unit and the embedded spec read back (never bytes: 3MF carries UUIDs)."""

from __future__ import annotations

import zipfile

import pytest

from conftest import make_design
from pcprint import api
from pcprint.io.threemf import SPEC_METADATA, read_spec, write_part_3mf

trimesh = pytest.importorskip("trimesh")


def test_3mf_round_trip(tmp_path):
    spec = {"pcprint": 1, "name": "rt", "layers": [{"gap_mm": 2.0, "wall_mm": 1.0}], "note": "a <b> & \"c\""}
    d = make_design(2, name="rt", description="round trip", spec=spec)
    part = api.build(d)
    path = write_part_3mf(tmp_path / "rt.3mf", part)
    scene = trimesh.load(path)
    assert scene.metadata["units"] == "millimeter"
    assert scene.metadata["Title"] == "rt" and scene.metadata["Description"] == "round trip"
    (mesh,) = scene.geometry.values()
    assert mesh.is_watertight
    assert len(mesh.faces) == part.geometry["triangles"]
    assert mesh.volume == pytest.approx(part.geometry["volume_mm3"], rel=1e-9)
    assert read_spec(path) == spec
    with zipfile.ZipFile(path) as z:
        model = z.read("3D/3dmodel.model").decode()
    assert f'name="{SPEC_METADATA}"' in model and 'unit="millimeter"' in model


def test_3mf_without_spec_reads_back_empty(tmp_path):
    part = api.build(make_design(1))
    path = write_part_3mf(tmp_path / "a.3mf", part)
    assert read_spec(path) == {}
