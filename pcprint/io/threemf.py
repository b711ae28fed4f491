"""3MF (unit millimetre) via trimesh, with the normalised spec embedded.

trimesh's 3MF writer keeps only the nine metadata names of the 3MF core specification
(Title, Designer, Description, ...). Those carry the name and description. The normalised
spec (``design.spec`` as JSON) goes into a namespaced custom metadata entry,
``<metadata name="pcprint:spec" preserve="1">``, with ``xmlns:pcprint`` declared on the
model element, as the 3MF core spec (section 4.1.1, "Metadata") requires for names outside
the well-known list. It is added by rewriting ``3D/3dmodel.model`` in the zip trimesh
produced; slicers ignore it, :func:`read_spec` reads it back. trimesh is imported only
here (its import alone costs ~0.4 s)."""

from __future__ import annotations

import io
import json
import os
import re
import zipfile
from pathlib import Path
from typing import Any
from xml.sax.saxutils import escape

import numpy as np

from pcprint import __version__
from pcprint.io.atomic import atomic_write

NAMESPACE = "https://pcprint.invalid/3mf/2026"  # an identifier, not a URL that is fetched
SPEC_METADATA = "pcprint:spec"
MODEL_PART = "3D/3dmodel.model"


def threemf_bytes(vertices: np.ndarray, faces: np.ndarray, *, name: str, description: str = "",
                  spec: dict[str, Any] | None = None) -> bytes:
    import trimesh
    from trimesh.exchange.threemf import export_3MF

    mesh = trimesh.Trimesh(vertices=np.asarray(vertices, dtype=np.float64), faces=np.asarray(faces), process=False)
    metadata = {"Title": name, "Application": f"pcprint {__version__}"}
    if description:
        metadata["Description"] = description
    scene = trimesh.Scene({name: mesh}, metadata=metadata)
    raw = export_3MF(scene)
    return _embed_spec(raw, spec or {})


_UUID = re.compile(rb"[0-9a-fA-F]{8}-[0-9a-fA-F]{4}-[0-9a-fA-F]{4}-[0-9a-fA-F]{4}-[0-9a-fA-F]{12}")


def _stable_uuids(parts: dict[str, bytes], seed: str) -> dict[str, bytes]:
    """Replace the writer's random UUIDs by ones derived from the content (same UUID -> same
    replacement in every part), so the same spec gives byte-identical 3MF files."""
    import uuid

    mapping: dict[bytes, bytes] = {}

    def sub(m: re.Match) -> bytes:
        if m.group(0) not in mapping:
            mapping[m.group(0)] = str(uuid.uuid5(uuid.NAMESPACE_URL, f"{NAMESPACE}#{seed}#{len(mapping)}")).encode()
        return mapping[m.group(0)]

    return {name: _UUID.sub(sub, data) if name.endswith((".model", ".rels", ".xml")) else data
            for name, data in parts.items()}


def _embed_spec(raw: bytes, spec: dict[str, Any]) -> bytes:
    import hashlib

    src = zipfile.ZipFile(io.BytesIO(raw))
    spec_json = json.dumps(spec, sort_keys=True, separators=(",", ":"), default=str)
    parts = {info.filename: src.read(info.filename) for info in src.infolist()}
    parts[MODEL_PART] = _add_metadata(parts[MODEL_PART], spec_json)
    seed = hashlib.sha256(b"".join(_UUID.sub(b"", parts[name]) for name in sorted(parts))).hexdigest()
    parts = _stable_uuids(parts, seed)
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=5) as dst:
        for info in src.infolist():
            data = parts[info.filename]
            # a fixed timestamp: the same spec gives the same zip container (trimesh's own
            # part names are stable; the 3MF UUIDs, if any, are what tests must not compare)
            entry = zipfile.ZipInfo(info.filename, date_time=(1980, 1, 1, 0, 0, 0))
            entry.compress_type = zipfile.ZIP_DEFLATED
            entry.external_attr = 0o644 << 16
            dst.writestr(entry, data, compresslevel=5)
    return out.getvalue()


def _add_metadata(model_xml: bytes, spec_json: str) -> bytes:
    text = model_xml.decode("utf-8")
    m = re.search(r"<model\b[^>]*>", text)
    if m is None:  # trimesh changed its output: fail loudly rather than write a file without it
        raise RuntimeError("3MF model part has no <model> element")
    start = m.group(0)
    opened = start[:-1].rstrip("/") + f' xmlns:pcprint="{NAMESPACE}">'
    entry = f'<metadata name="{SPEC_METADATA}" preserve="1">{escape(spec_json)}</metadata>'
    return (text[: m.start()] + opened + entry + text[m.end():]).encode("utf-8")


def write_3mf(path: str | os.PathLike, vertices: np.ndarray, faces: np.ndarray, *, name: str,
              description: str = "", spec: dict[str, Any] | None = None) -> Path:
    """Write a 3MF atomically."""
    return atomic_write(path, threemf_bytes(vertices, faces, name=name, description=description, spec=spec))


def write_part_3mf(path: str | os.PathLike, part) -> Path:
    v, f = part.mesh_arrays()
    d = part.design
    return write_3mf(path, v, f, name=d.name, description=d.description, spec=dict(d.spec))


def read_spec(path: str | os.PathLike) -> dict[str, Any] | None:
    """The normalised spec embedded by :func:`write_3mf` (None if absent)."""
    from lxml import etree

    with zipfile.ZipFile(path) as z:
        root = etree.fromstring(z.read(MODEL_PART))
    for el in root:
        if isinstance(el.tag, str) and el.tag.endswith("metadata") and el.get("name") == SPEC_METADATA:
            return json.loads(el.text or "null")
    return None
