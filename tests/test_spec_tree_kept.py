"""A spec text parsed lately is not composed again (the studio loads the same preset on
every field change): each caller still gets a tree of its own, with the same values and
origins, and bad text is refused every time."""

from __future__ import annotations

import pytest

from pcprint import api
from pcprint.errors import SpecError
from pcprint.spec import loader, yamltree


def test_a_kept_tree_is_a_copy_with_the_same_values_and_origins(monkeypatch):
    monkeypatch.setattr(yamltree, "_TREES", {})
    composed = []
    real = yamltree.compose_value
    monkeypatch.setattr(yamltree, "compose_value", lambda *a, **kw: composed.append(1) or real(*a, **kw))
    path, text = loader.resolve_spec("5layer")
    a = yamltree.parse_tree(text, path)
    b = yamltree.parse_tree(text, path)
    assert len(composed) == 1  # composed once
    assert (a.data, a.values, a.keys, a.file) == (b.data, b.values, b.keys, b.file)
    assert a.where("layers.gap_mm") == b.where("layers.gap_mm") and a.where("layers.gap_mm").line > 1
    # a caller changing its tree (overrides do) changes no other caller's
    a.data["layers"]["gap_mm"] = 99.0
    a.values["layers.gap_mm"] = yamltree.Where("--set layers.gap_mm=99")
    c = yamltree.parse_tree(text, path)
    assert c.data == b.data and c.data["layers"]["gap_mm"] != 99.0
    assert c.values["layers.gap_mm"] == b.values["layers.gap_mm"]
    # another file name is another tree (the origins name the file)
    d = yamltree.parse_tree(text, "other.yaml")
    assert len(composed) == 2 and d.where("layers.gap_mm").file == "other.yaml"


def test_loads_with_overrides_are_those_of_a_fresh_parse(monkeypatch):
    monkeypatch.setattr(yamltree, "_TREES", {})
    for sets in (["layers.0.gap_mm=1.6"], [], ["layers.0.gap_mm=1.7", "resin=elastic50a"], []):
        kept = api.load("5layer", sets, mesh=False)
        monkeypatch.setattr(yamltree, "_TREES", {})
        fresh = api.load("5layer", sets, mesh=False)
        assert kept == fresh and kept.spec == fresh.spec


def test_bad_text_is_refused_every_time_and_long_text_is_not_kept(monkeypatch):
    monkeypatch.setattr(yamltree, "_TREES", {})
    for _ in range(2):
        with pytest.raises(SpecError, match="YAML syntax error"):
            yamltree.parse_tree("pcprint: 1\nname: [a\n", "bad.yaml")
    assert yamltree._TREES == {}
    long = "pcprint: 1\n" + "# " + "x" * yamltree.TREE_KEPT_CHARS + "\nname: long\n"
    assert yamltree.parse_tree(long, "long.yaml").data["name"] == "long"
    assert yamltree._TREES == {}
    monkeypatch.setattr(yamltree, "TREES_KEPT", 2)
    for i in range(3):
        yamltree.parse_tree(f"pcprint: 1\nname: n{i}\n", "n.yaml")
    assert [k[0] for k in yamltree._TREES] == ["pcprint: 1\nname: n1\n", "pcprint: 1\nname: n2\n"]  # oldest out
