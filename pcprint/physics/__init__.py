"""The frequency model (docs/model.md): lumped elements, the ladder network, the response.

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
# designs x grid points x layers in one evaluation: measured, 1e7 cells (bench_response's
# 10,000 designs x 200 points x 5 layers) peak at 0.38 GB, so 2e7 stays under a gigabyte.
# A larger batch is refused before anything is allocated.
MAX_BATCH_CELLS = 20_000_000


def check_batch(designs, freq_hz) -> None:
    """Refuse (SpecError, exit 2) a batch of designs x points x layers too large to hold."""
    n_points = DEFAULT_POINTS if freq_hz is None else len(freq_hz)
    n_layers = max((len(d.layers) for d in designs), default=0)
    cells = len(designs) * n_points * max(n_layers, 1)
    if cells > MAX_BATCH_CELLS:
        from pcprint.errors import SpecError

        raise SpecError(
            f"{len(designs)} design(s) x {n_points} points x {n_layers} layers = {cells:,} network cells",
            file="--points",
            expected=f"at most {MAX_BATCH_CELLS:,}: fewer --points, fewer --vary values, or fewer layers",
        )


def respond(design, freq_hz=None):
    """Frequency response of one design: see :func:`pcprint.physics.response.respond`."""
    from pcprint.physics.response import respond as _respond

    check_batch([design], freq_hz)
    return _respond(design, freq_hz=freq_hz)


def respond_many(designs, freq_hz=None):
    """Responses of many designs, vectorised: see :func:`pcprint.physics.sweep.respond_many`."""
    from pcprint.physics.sweep import respond_many as _respond_many

    check_batch(designs, freq_hz)
    return _respond_many(designs, freq_hz=freq_hz)


def network_elements(design):
    """Per-layer elements and core terms: see :func:`pcprint.physics.elements.network_elements`."""
    from pcprint.physics.elements import network_elements as _ne

    return _ne(design)


__all__ = ["respond", "respond_many", "network_elements"]
