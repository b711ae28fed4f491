"""Frequency response of a design and its summary (model.md section 6).

Compute only (no plotting, no files): :func:`respond` returns a :class:`Response`
holding the frequency grid (Hz), the complex transmittance and its derived views, and
the summary numbers, each ``None`` when the crossing it names does not exist.

The -3 dB point follows the bandwidth contract of python-control: a stated reference
(``REFERENCE``: ``|T| = 1``, the locked-fluid limit), a stated drop (``DBDROP``,
-3.0103 dB = 1/sqrt(2)), a bracket on the log grid, then bisection in log frequency to
``CORNER_RTOL``. The refinement is plain numpy on purpose: ``import scipy.optimize``
would add 0.3 s to every ``pcprint build``.

Definitions (where model.md leaves room):

* ``corner_hz``: the lowest grid interval where |T| goes from below 1/sqrt(2) to at or
  above it, refined; None when |T| never rises through it on the grid (including a
  design that already passes at f_min, e.g. very stiff ties on a soft core).
* ``upper_corner_hz``: the first fall back below 1/sqrt(2) above the corner (or above
  f_min when the design already passes there); None when there is none on the grid. A
  lightly damped resonance can lift |T| above the level again after it; the peak is
  still reported.
* ``peak_hz`` / ``peak_db``: the grid maximum refined by golden-section search in log f,
  and also searched around every resonance (a sharp one can peak between grid points);
  ``peak_at_grid_edge`` when the maximum is at an end of the grid (then not refined).
* ``static_db``: the closed form at f = 0 (:func:`pcprint.physics.network.static_transmittance`),
  None when it is 0 (no ties and no matrix).
* ``resonances``: poles of the network with the outer lamella held whose damping ratio
  is below ``RESONANCE_ZETA_MAX`` (0.2), one per conjugate pair, by frequency.

Grid points where |T| is not a finite number (floating-point overflow on an extreme
grid, far outside ``GRID_FMIN_LIMIT_HZ``..``GRID_FMAX_LIMIT_HZ``) are left out of every
search: no crossing or peak is made from them, and a summary number that is not finite
is reported as None, never as inf or NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from pcprint.design import Design
from pcprint.physics import network as _net
from pcprint.physics.elements import Network, NetworkBatch, network_elements_batch

from pcprint.physics import (  # noqa: E402  (re-exported)
    DEFAULT_FMAX_HZ,
    DEFAULT_FMIN_HZ,
    DEFAULT_POINTS,
    GRID_FMAX_LIMIT_HZ,
    GRID_FMIN_LIMIT_HZ,
)
LEVEL = 1.0 / math.sqrt(2.0)
DBDROP = 20.0 * math.log10(LEVEL)  # -3.0103 dB
REFERENCE = "|T| = 1 (locked-fluid limit); -3 dB = 1/sqrt(2)"
CORNER_RTOL = 1e-9  # relative tolerance in frequency of every refined crossing
PEAK_RTOL = 1e-7


def frequency_grid(fmin_hz: float = DEFAULT_FMIN_HZ, fmax_hz: float = DEFAULT_FMAX_HZ, points: int = DEFAULT_POINTS) -> np.ndarray:
    """Log-spaced grid in Hz (the default spans printed and biological designs)."""
    if not (math.isfinite(fmin_hz) and math.isfinite(fmax_hz)) or fmin_hz <= 0 or fmax_hz <= fmin_hz:
        raise ValueError(f"frequency grid needs 0 < fmin < fmax (got {fmin_hz:g}, {fmax_hz:g})")
    if points < 2:
        raise ValueError(f"frequency grid needs at least 2 points (got {points})")
    return np.logspace(math.log10(fmin_hz), math.log10(fmax_hz), int(points))


def _db(mag):
    with np.errstate(divide="ignore"):
        return 20.0 * np.log10(mag)


def _none_if_nan(x) -> float | None:
    """A float, or None for NaN and +-inf (no summary number is ever reported non-finite)."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass
class Response:
    """Frequency response of one design.

    ``freq_hz`` (F,), ``transmittance`` complex (F,) = X_0/X_N; derived views
    ``magnitude``, ``db``, ``phase_deg`` (unwrapped); ``stages`` (N, F) complex per-stage
    transmittances X_{i-1}/X_i (computed on first use). Summary: ``corner_hz``,
    ``upper_corner_hz``, ``static_magnitude``/``static_db``, ``peak_magnitude``/``peak_db``,
    ``peak_hz``, ``resonances`` [{f_n_hz, zeta}] - ``None`` where a crossing does not
    exist."""

    name: str
    freq_hz: np.ndarray
    transmittance: np.ndarray
    corner_hz: float | None
    upper_corner_hz: float | None
    static_magnitude: float
    peak_magnitude: float
    peak_hz: float | None
    peak_at_grid_edge: bool
    resonances: list[dict[str, float]]
    _poles: np.ndarray = field(repr=False)
    _batch: NetworkBatch = field(repr=False)
    _index: int = field(repr=False, default=0)
    _stages: np.ndarray | None = field(repr=False, default=None)
    _network: Network | None = field(repr=False, default=None)

    reference = REFERENCE
    level = LEVEL
    dbdrop = DBDROP

    # ---- derived views ---------------------------------------------------------------
    @property
    def magnitude(self) -> np.ndarray:
        return np.abs(self.transmittance)

    @property
    def db(self) -> np.ndarray:
        return _db(self.magnitude)

    @property
    def phase_deg(self) -> np.ndarray:
        return np.degrees(np.unwrap(np.angle(self.transmittance)))

    @property
    def static_db(self) -> float | None:
        """20 log10 T(0); None when T(0) = 0 (no ties and no matrix: -inf dB) or not finite."""
        return _db_or_none(self.static_magnitude)

    @property
    def peak_db(self) -> float | None:
        """20 log10 of the peak |T|; None when there is no finite peak on the grid."""
        return _db_or_none(self.peak_magnitude)

    @property
    def poles_rad_s(self) -> np.ndarray:
        """Finite poles of the network with the outer lamella held (rad/s), sorted."""
        return _net.finite_poles(self._poles)

    @property
    def network(self) -> Network:
        if self._network is None:
            self._network = Network(self._batch.take([self._index]))
        return self._network

    @property
    def stages(self) -> np.ndarray:
        if self._stages is None:
            _, st = _net.transmittance(self.network.batch, self.freq_hz, stages=True)
            self._stages = st[0]
        return self._stages

    def at(self, freq_hz) -> np.ndarray:
        """T at arbitrary frequencies (the same network, not interpolated)."""
        f = np.atleast_1d(np.asarray(freq_hz, float))
        return _net.transmittance(self.network.batch, f)[0]

    # ---- report ----------------------------------------------------------------------
    def summary(self) -> dict[str, Any]:
        return {
            "corner_hz": self.corner_hz,
            "reference": REFERENCE,
            "dbdrop": DBDROP,
            "static_db": self.static_db,
            "static_magnitude": self.static_magnitude,
            "peak_db": self.peak_db,
            "peak_hz": self.peak_hz,
            "peak_at_grid_edge": self.peak_at_grid_edge,
            "upper_corner_hz": self.upper_corner_hz,
            "resonances": [dict(r) for r in self.resonances],
            "resonance_zeta_max": _net.RESONANCE_ZETA_MAX,
            "corner_rtol": CORNER_RTOL,
            "grid": {
                "fmin_hz": float(self.freq_hz[0]),
                "fmax_hz": float(self.freq_hz[-1]),
                "points": int(self.freq_hz.size),
                "spacing": "log",
            },
        }

    def report_sections(self) -> dict[str, Any]:
        """``response``, ``layers``, ``core``, ``model`` sections of the JSON report."""
        net = self.network
        resp = self.summary()
        resp["stage_corner_hz"] = [_none_if_nan(x) for x in _stage_corners(net.batch)[0]]
        return {
            "response": resp,
            "layers": net.layers(),
            "core": net.core(),
            "model": net.options(),
        }


def _db_or_none(mag: float) -> float | None:
    mag = float(mag)
    return 20.0 * math.log10(mag) if math.isfinite(mag) and mag > 0 else None


def _stage_corners(net: NetworkBatch) -> np.ndarray:
    """Each stage's own K/(2 pi B) scale: (K_pc or K_L of the layer inside) / (2 pi B_i).
    A reading aid only (the -3 dB point is from the full network)."""
    inner_k = np.concatenate([net.K_pc[:, None], net.K_L[:, :-1]], axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return inner_k / (2.0 * math.pi * net.B)


# --------------------------------------------------------------------------------------
# Crossings and peaks, vectorised over designs
# --------------------------------------------------------------------------------------
def _mag_at(net: NetworkBatch, f: np.ndarray) -> np.ndarray:
    return np.abs(_net.transmittance(net, f[:, None])[:, 0])


def _bisect(net: NetworkBatch, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Refine a level crossing bracketed by [lo, hi] (per design) in log frequency.

    Keeps the side whose sign of ``|T| - LEVEL`` matches ``lo``'s, so rising and falling
    crossings use the same loop."""
    lo = lo.copy()
    hi = hi.copy()
    sign_lo = _mag_at(net, lo) >= LEVEL
    width = float(np.max(np.log(hi / lo)))
    n_iter = max(1, int(math.ceil(math.log2(width / math.log1p(CORNER_RTOL)))) + 1) if width > 0 else 0
    for _ in range(n_iter):
        mid = np.sqrt(lo) * np.sqrt(hi)  # not sqrt(lo * hi): that overflows above 1e154 Hz
        same = (_mag_at(net, mid) >= LEVEL) == sign_lo
        lo = np.where(same, mid, lo)
        hi = np.where(same, hi, mid)
    return np.sqrt(lo) * np.sqrt(hi)


_GOLD = (math.sqrt(5.0) - 1.0) / 2.0


def _golden_max(net: NetworkBatch, lo: np.ndarray, hi: np.ndarray):
    """Maximise |T| on [lo, hi] (per design) by golden-section search in log frequency."""
    a, b = np.log(lo), np.log(hi)
    c = b - _GOLD * (b - a)
    d = a + _GOLD * (b - a)
    fc, fd = _mag_at(net, np.exp(c)), _mag_at(net, np.exp(d))
    width = float(np.max(b - a))
    n_iter = int(math.ceil(math.log(max(width, 1e-300) / PEAK_RTOL) / -math.log(_GOLD))) if width > PEAK_RTOL else 0
    for _ in range(max(n_iter, 0)):
        left = fc > fd  # the maximum is in [a, d]
        b = np.where(left, d, b)
        a = np.where(left, a, c)
        new_c = b - _GOLD * (b - a)
        new_d = a + _GOLD * (b - a)
        # reuse the surviving interior point, evaluate the other
        c_next = np.where(left, new_c, d)
        d_next = np.where(left, c, new_d)
        f_eval = np.exp(np.where(left, c_next, d_next))
        m_eval = _mag_at(net, f_eval)
        fc_next = np.where(left, m_eval, fd)
        fd_next = np.where(left, fc, m_eval)
        c, d, fc, fd = c_next, d_next, fc_next, fd_next
    x = np.where(fc > fd, c, d)
    return np.exp(x), np.maximum(fc, fd)


def _summaries(net: NetworkBatch, f: np.ndarray, t: np.ndarray):
    """Corner, upper corner, peak for every design of a batch (arrays, NaN = none).

    Non-finite |T| (overflow) is masked: it is neither below nor above the level, so no
    crossing is bracketed by it, and it is never the peak."""
    D, F = t.shape
    mag = np.abs(t)
    finite = np.isfinite(mag)
    below = finite & (mag < LEVEL)
    above = finite & (mag >= LEVEL)
    rise = below[:, :-1] & above[:, 1:]
    fall = above[:, :-1] & below[:, 1:]
    has_rise = rise.any(axis=1)
    k_rise = np.argmax(rise, axis=1)
    # upper corner: first fall after the corner (or from f_min when already passing)
    start = np.where(has_rise, k_rise + 1, 0)
    cols = np.arange(F - 1)[None, :]
    fall_after = fall & (cols >= start[:, None])
    passing = has_rise | above[:, 0]
    has_fall = fall_after.any(axis=1) & passing
    k_fall = np.argmax(fall_after, axis=1)

    corner = np.full(D, np.nan)
    upper = np.full(D, np.nan)
    idx = np.nonzero(has_rise)[0]
    if idx.size:
        corner[idx] = _bisect(net.take(idx), f[k_rise[idx]], f[k_rise[idx] + 1])
    idx = np.nonzero(has_fall)[0]
    if idx.size:
        upper[idx] = _bisect(net.take(idx), f[k_fall[idx]], f[k_fall[idx] + 1])

    any_finite = finite.any(axis=1)
    k_peak = np.argmax(np.where(finite, mag, -np.inf), axis=1)
    # a neighbour that is not finite ends the grid for the peak too (no refinement into it)
    left_ok = (k_peak > 0) & finite[np.arange(D), np.maximum(k_peak - 1, 0)]
    right_ok = (k_peak < F - 1) & finite[np.arange(D), np.minimum(k_peak + 1, F - 1)]
    edge = ~(left_ok & right_ok)
    peak_f = np.where(any_finite, f[k_peak], np.nan).astype(float)
    peak_m = np.where(any_finite, mag[np.arange(D), k_peak], np.nan)
    idx = np.nonzero(~edge & any_finite)[0]
    if idx.size:
        pf, pm = _golden_max(net.take(idx), f[k_peak[idx] - 1], f[k_peak[idx] + 1])
        better = np.isfinite(pm) & (pm > peak_m[idx])
        peak_f[idx] = np.where(better, pf, peak_f[idx])
        peak_m[idx] = np.where(better, pm, peak_m[idx])
    return corner, upper, peak_f, peak_m, edge


def _refine_peaks_at_resonances(net: NetworkBatch, f, peak_f, peak_m, res) -> None:
    """A lightly damped resonance can peak between grid points: search around every
    resonance inside the grid too (one vectorised golden-section search for all)."""
    rows, lo, hi = [], [], []
    for i, rs in enumerate(res):
        for r in rs:
            fn, z = r["f_n_hz"], max(r["zeta"], 1e-6)
            if f[0] < fn < f[-1]:
                rows.append(i)
                lo.append(max(fn * (1.0 - 4.0 * z), f[0]))
                hi.append(min(fn * (1.0 + 4.0 * z), f[-1]))
    if not rows:
        return
    rows_a = np.array(rows)
    pf, pm = _golden_max(net.take(rows_a), np.array(lo), np.array(hi))
    for i, x, m in zip(rows, pf, pm):
        if math.isfinite(m) and not m <= peak_m[i]:  # also replaces a NaN peak (none on the grid)
            peak_f[i], peak_m[i] = x, m


def _evaluate(net: NetworkBatch, f: np.ndarray, names: Sequence[str]) -> list[Response]:
    # an extreme grid (API callers; the CLI keeps to the grid limits) can overflow: the
    # non-finite values are masked in the summary, so no warnings on stderr either
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        t = _net.transmittance(net, f)
        static = _net.static_transmittance(net)
        corner, upper, peak_f, peak_m, edge = _summaries(net, f, t)
        pole_arr = _net.poles(net)
        res = _net.resonances_batch(pole_arr)
        _refine_peaks_at_resonances(net, f, peak_f, peak_m, res)
    out = []
    for i in range(net.n_designs):
        out.append(
            Response(
                name=names[i],
                freq_hz=f,
                transmittance=t[i],
                corner_hz=_none_if_nan(corner[i]),
                upper_corner_hz=_none_if_nan(upper[i]),
                static_magnitude=float(static[i]),
                peak_magnitude=float(peak_m[i]),
                peak_hz=_none_if_nan(peak_f[i]) if math.isfinite(peak_m[i]) else None,
                peak_at_grid_edge=bool(edge[i]),
                _poles=pole_arr[i],
                resonances=res[i],
                _batch=net,
                _index=i,
            )
        )
    return out


def _grid(freq_hz) -> np.ndarray:
    if freq_hz is None:
        return frequency_grid()
    f = np.asarray(freq_hz, float).ravel()
    if f.size < 2 or not np.all(np.isfinite(f)) or np.any(f <= 0) or np.any(np.diff(f) <= 0):
        raise ValueError("freq_hz must be at least 2 finite, positive, increasing frequencies")
    return f


def respond(design: Design, freq_hz=None) -> Response:
    """Frequency response of one design (model.md sections 2-6)."""
    return respond_batch([design], freq_hz)[0]


def respond_batch(designs: Sequence[Design], freq_hz=None) -> list[Response]:
    """Responses of many designs, vectorised over designs (grouped by layer count)."""
    f = _grid(freq_hz)
    designs = list(designs)
    out: list[Response | None] = [None] * len(designs)
    groups: dict[int, list[int]] = {}
    for i, d in enumerate(designs):
        groups.setdefault(len(d.layers), []).append(i)
    for idx in groups.values():
        net = network_elements_batch([designs[i] for i in idx])
        for i, r in zip(idx, _evaluate(net, f, [designs[i].name for i in idx])):
            out[i] = r
    return out  # type: ignore[return-value]
