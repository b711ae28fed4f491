"""The slicer's open test is made at a layer's mid-height (docs/printing.md section 1): a
cavity pixel counts as liquid when the dose half a layer below the layer's top, D t^(1/2),
is below Ec. Under a wide cavity's ceiling the cap's light cures the top layers shut; how
many is the hand calculation of ``test_slice._cap_dose_ec`` (the dose at mid-layer), so the
ceiling's cured depth is a whole number of layers that the bottom-of-layer test would make
one fewer."""

from __future__ import annotations

import math

import pytest
from test_slice import _cap_dose_ec, model_for, small

from pcprint import api
from pcprint.slicing import slice_part


def test_the_ceiling_cures_shut_every_layer_whose_mid_height_dose_reaches_ec():
    d = small(gap_mm=2.0)
    m = model_for(d)
    cut = slice_part(api.build(d), m)
    (c,) = cut.cavities
    h = m.layer_height_mm
    cap_layers = round(d.end_cap_mm / h)
    span_layers = round(d.cavity_span_mm / h)
    mid = [k for k in range(1, span_layers + 1) if _cap_dose_ec(m, k, cap_layers) >= 1.0]
    bottom = [k for k in range(1, span_layers + 1) if _cap_dose_ec(m, k, cap_layers) * math.sqrt(m.layer_transmission) >= 1.0]
    assert mid == list(range(1, len(mid) + 1)) and len(mid) > len(bottom)  # the two tests differ here
    assert c.ceiling_cured_mm == pytest.approx(len(mid) * h, rel=1e-12)
    # the layer below the cured ones is open (its mid-height dose is under Ec), with the gap
    # narrowed by the spot at its walls only
    assert _cap_dose_ec(m, len(mid) + 1, cap_layers) < 1.0
    assert not c.cured_shut and c.closed_z_mm == []


@pytest.mark.parametrize("end_cap_mm, length_mm, h", [(1.0, 20.0, 0.05), (0.5, 10.0, 0.1), (1.2, 20.0, 0.1)])
def test_the_closed_form_counts_the_span_and_cap_layers_as_the_slicer_lays_them(end_cap_mm, length_mm, h):
    """Layer j at (j + 1/2) h: the span holds (L - 2 cap) / h layers, the cap above it cap / h
    (on the layer grid), the counts the slicer's walk sees."""
    from pcprint.slicing import fast

    d = api.load("3layer", [f"end_cap_mm={end_cap_mm}", f"length_mm={length_mm}"], mesh=False)
    assert fast._layers(d, h) == (round((length_mm - 2 * end_cap_mm) / h), round(end_cap_mm / h))
