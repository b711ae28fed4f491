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


def test_3mf_bytes_are_deterministic_and_still_read_back():
    """Fixed zip timestamps and content-derived UUIDs: the same solid gives the same bytes
    (a real check: the writer underneath draws random UUIDs on every call)."""
    import re
    import zipfile
    from io import BytesIO

    from pcprint.io.threemf import threemf_bytes

    part = api.build(make_design(1, name="det"))
    v, f = part.mesh_arrays()
    a = threemf_bytes(v, f, name="det", spec={"pcprint": 1})
    b = threemf_bytes(v, f, name="det", spec={"pcprint": 1})
    assert a == b
    c = threemf_bytes(v, f, name="det", spec={"pcprint": 1, "name": "other"})
    model = zipfile.ZipFile(BytesIO(a)).read("3D/3dmodel.model").decode()
    uuids = re.findall(r'UUID="([0-9a-f-]{36})"', model)
    assert uuids and len(set(uuids)) == len(uuids)  # still one distinct UUID per element
    assert uuids != re.findall(r'UUID="([0-9a-f-]{36})"', zipfile.ZipFile(BytesIO(c)).read("3D/3dmodel.model").decode())
    mesh = trimesh.load(BytesIO(a), file_type="3mf", force="mesh")
    assert mesh.volume == pytest.approx(part.manifold.volume(), rel=1e-6)
