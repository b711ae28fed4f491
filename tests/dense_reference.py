"""Two earlier ways of computing the per-stage -3 dB points, kept as references.

* :func:`dense_stage_corners` - the dense way: one network assembled per stage (truncate +
  poles), every stage of the whole chain evaluated for each stage.
* :func:`eigen_stage_corners` - the per-stage eigenvalue way: the whole chain assembled once
  and each inner network's poles taken from its leading blocks, one eigenvalue problem per
  stage (sum of (2i)^3, about 2 N^4), each stage evaluated only as far as it reaches.

Both bracket each stage's first crossing with samples placed from that stage's own poles and
zeros (``response._search``). The response's stage corners (one shared, pole-free search:
``response._stage_corners``) are tested against them (tests/test_hostile_bounds.py) and timed
against them (bench/bench_layers.py)."""

from __future__ import annotations

import math

import numpy as np

from pcprint.physics import network as net_mod
from pcprint.physics import response as resp
from pcprint.physics.elements import network_elements_batch


class _Dense(resp._Mag):
    """Stage ``stage[d]`` of row d, from every stage of the whole chain (a (D, N, S) array)."""

    def __init__(self, net, stage):
        super().__init__(net)
        self.stage = np.asarray(stage, int)

    def take(self, idx):
        idx = np.atleast_1d(np.asarray(idx))
        return _Dense(self.net.take(idx), self.stage[idx])

    def values(self, f):
        _, st = net_mod.transmittance(self.net, f, stages=True)
        return st[np.arange(st.shape[0]), self.stage]


def _corners(one, inner, mag):
    n = one.n_layers
    zer = net_mod.zeros(one)[0]
    rows = [np.concatenate([inner[i], inner[i - 1] if i else [], zer]) for i in range(n)]
    roots = np.full((n, max(r.size for r in rows)), np.nan + 0j)
    for i, r in enumerate(rows):
        roots[i, : r.size] = r
    corner, _, _, _ = resp._search(mag, net_mod.static_stages(one)[0], roots)
    return corner


def dense_network_corners(one) -> np.ndarray:
    """The dense stage corners of a NetworkBatch of one design, (N,) with NaN = none."""
    n = one.n_layers
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        inner = [net_mod.poles(net_mod.truncate(one, i + 1))[0] for i in range(n)]
        return _corners(one, inner, _Dense(one.take([0] * n), np.arange(n)))


def dense_stage_corners(design):
    """The per-stage -3 dB points computed the dense way (a list, None = none)."""
    corner = dense_network_corners(network_elements_batch([design]))
    return [None if not math.isfinite(c) else float(c) for c in corner]


def inner_poles(one) -> list[np.ndarray]:
    """Poles of every inner network of one design: entry i (0-based) equals
    ``poles(truncate(one, i + 1))[0]``. The held matrices of layers 1..i+1 are the rows and
    columns of nodes 0..i (and the core's inner node) of the whole chain's held matrices;
    one eigenvalue problem per inner network, of its own size."""
    flag = bool(np.isfinite(one.K_sc[0]))
    m, b, k = (x[0] for x in net_mod.held_matrices(one.take([0]), flag))
    n = one.n_layers
    out = []
    for i in range(n):
        keep = list(range(i + 1)) + ([n] if flag else [])  # nodes 0..i, then the core's inner node
        ix = np.ix_(keep, keep)
        row = np.full(2 * (i + 1 + (1 if flag else 0)), np.nan + 0j)
        ok, s = net_mod._pencil_poles(m[ix][None], b[ix][None], k[ix][None])
        if ok[0]:
            row[: s.shape[1]] = s[0]
        out.append(row)
    return out


def eigen_network_corners(one) -> np.ndarray:
    """The per-stage eigenvalue stage corners of a NetworkBatch of one design, (N,), NaN = none."""
    n = one.n_layers
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        return _corners(one, inner_poles(one), resp._StageMag(one.take([0] * n), np.arange(n)))


def eigen_stage_corners(design):
    """The per-stage -3 dB points computed the per-stage eigenvalue way (a list, None = none)."""
    corner = eigen_network_corners(network_elements_batch([design]))
    return [None if not math.isfinite(c) else float(c) for c in corner]
