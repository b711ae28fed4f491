"""The frequency model (model.md): lumped elements, the ladder network, the response.

Kept light: the submodules (numpy only, never scipy, geometry meshes or matplotlib)
are imported when first used.
"""

from __future__ import annotations

# The default frequency grid, here (not in response.py) so the CLI can show it in --help
# without importing numpy.
DEFAULT_FMIN_HZ = 0.1
DEFAULT_FMAX_HZ = 1.0e6
DEFAULT_POINTS = 421  # 60 per decade over 7 decades
# The grid the CLI accepts (--fmin/--fmax): 1 uHz to 1 GHz spans every design with margin;
# far beyond it the network's terms overflow (w^2 above ~1e154 rad/s) and |T| is not a number.
GRID_FMIN_LIMIT_HZ = 1.0e-6
GRID_FMAX_LIMIT_HZ = 1.0e9


def respond(design, freq_hz=None):
    """Frequency response of one design: see :func:`pcprint.physics.response.respond`."""
    from pcprint.physics.response import respond as _respond

    return _respond(design, freq_hz=freq_hz)


def respond_many(designs, freq_hz=None):
    """Responses of many designs, vectorised: see :func:`pcprint.physics.sweep.respond_many`."""
    from pcprint.physics.sweep import respond_many as _respond_many

    return _respond_many(designs, freq_hz=freq_hz)


def network_elements(design):
    """Per-layer elements and core terms: see :func:`pcprint.physics.elements.network_elements`."""
    from pcprint.physics.elements import network_elements as _ne

    return _ne(design)


__all__ = ["respond", "respond_many", "network_elements"]
