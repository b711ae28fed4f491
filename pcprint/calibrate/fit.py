"""Weighted least-squares fit of spec values to a measured transmittance (docs/calibration.md).

The residual of point i is ``sqrt(w_i) (model_db(f_i) - measured_db_i)``, the model being
the vectorised network of docs/model.md (:func:`pcprint.physics.network.transmittance` on
:func:`pcprint.physics.elements.network_elements_batch`), with the free values substituted
into the design (:func:`pcprint.calibrate.params.substitute`). scipy's ``least_squares``
(trust-region reflective, bounded) minimises it; scipy.optimize is imported only here.

Every free value that is positive with a positive or zero lower bound is fitted in log
space (theta = ln p): the network's elements are powers of the materials, so the problem is
far better scaled there, and a bound such as 1e-12..1e15 Pa s is a finite box. The
Jacobian is central differences in theta (one batch of 2P designs per evaluation).

Per-specimen offsets (``offsets_by``, for data of unknown absolute scale): each specimen's
dB level is a nuisance parameter profiled out, so r and J are centred per specimen (their
weighted means subtracted) and G specimens take G degrees of freedom.

At the solution: ``cov_theta = s^2 (J^T J)^-1`` with ``s^2 = sum r^2 / (n - P - G)`` (the
residual variance; J and r already carry the weights), from the SVD of J; the standard
error of p is ``|p| sqrt(cov_theta_ii)`` in log space (the delta method), ``sqrt(cov_ii)``
otherwise; the correlation matrix is cov scaled by its diagonal.

Identifiability: the fit is reported as not identifiable when J is numerically singular
(``cond(J) > COND_MAX`` in theta) or two free values correlate beyond ``CORR_MAX`` in
magnitude; then no values or standard errors are reported as if they meant something
(``identifiable: false`` and a reason naming the pair and the value to fix).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from pcprint.calibrate import params as _params
from pcprint.calibrate.params import Free, parse_free  # noqa: F401  (parse_free: part of this module's API)
from pcprint.design import Design
from pcprint.errors import SpecError

from pcprint.calibrate import sensitivity
from pcprint.physics import trust as physics_trust

__lazy_modules__ = [
    "scipy.optimize", "pcprint.physics.elements", "pcprint.physics.network", "pcprint.physics.response",
]
import scipy.optimize as optimize
import pcprint.physics.elements as elements
import pcprint.physics.network as network
import pcprint.physics.response as response

#: |correlation| above which two free values are said to be not separable by the data.
#: Measured (docs/calibration.md section 3): the lamella modulus and the viscosity of the
#: 3-layer part, masses in, on a 20-3000 Hz sweep correlate at 0.979 (300 points spaced
#: evenly in Hz, as a shaker sweep steps) to 0.992 (log-spaced): the data fix their ratio
#: and the masses separate them only a little. At |r| = 0.95 the error of one value given
#: the other is sqrt(1 - r^2) = 0.31 of its own standard error: the data fix a combination
#: of the two, not each, so a reported value would mislead.
CORR_MAX = 0.95
#: condition number of the (weighted, log-space) Jacobian above which it is singular
COND_MAX = 1e8
#: central-difference step in theta = ln p (relative step 1e-4)
JAC_STEP = 1e-4


@dataclass
class FitResult:
    """The outcome of :func:`fit_design` (see :meth:`to_dict` for the JSON keys)."""

    design: Design  # the fitted design (initial design with the fitted values substituted)
    free: list[Free]
    values: dict[str, float]
    stderr: dict[str, float | None]
    correlation: list[list[float | None]] | None
    identifiable: bool
    reason: str | None
    rms_db: float
    initial_rms_db: float
    points: int
    cond: float
    success: bool
    message: str
    nfev: int
    weights: str = "uniform"
    extra: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        pars = []
        for fr in self.free:
            pars.append({
                "path": fr.path,
                "value": self.values[fr.path] if self.identifiable else None,
                "stderr": self.stderr[fr.path] if self.identifiable else None,
                "initial": fr.initial,
                "bounds": [fr.lo, fr.hi],
                "log": fr.log,
                "unit": _params.unit(fr.path),
                "best_value": self.values[fr.path],
                "at_bound": _at_bound(fr, self.values[fr.path]),
            })
        return {
            "parameters": pars,
            "correlation": self.correlation,
            "identifiable": self.identifiable,
            "reason": self.reason,
            "rms_db": self.rms_db,
            "initial_rms_db": self.initial_rms_db,
            "points": self.points,
            "jacobian_cond": self.cond if math.isfinite(self.cond) else None,
            "corr_max": CORR_MAX,
            "cond_max": COND_MAX,
            "converged": self.success,
            "optimizer": {"method": "scipy.optimize.least_squares (trf)", "message": self.message, "nfev": self.nfev},
            "weights": self.weights,
            "trust": self.trust(),
            **self.extra,
        }

    def trust(self) -> dict[str, Any] | None:
        """The fitted design's place in the lumped model's trust region (``pcprint response``'s
        verdict without the corner shifts); None when the fit is not identifiable."""
        if not self.identifiable:
            return None
        a = physics_trust.assess(self.design, effects=False)
        return {"verdict": a["verdict"], "failed": list(a["failed"]), "reference": a["reference"]}


def _at_bound(fr: Free, value: float) -> bool:
    """The fitted value sits on its bound (its standard error then understates the doubt)."""
    tol = 1e-7 * max(abs(fr.lo), abs(fr.hi), 1e-300) if not fr.log else 0.0
    if fr.log:
        return bool(abs(math.log(value / fr.lo)) < 1e-7 or abs(math.log(value / fr.hi)) < 1e-7)
    return bool(abs(value - fr.lo) <= tol or abs(value - fr.hi) <= tol)


def model_db(designs: Sequence[Design], freq_hz: np.ndarray) -> np.ndarray:
    """20 log10 |T| of every design at ``freq_hz`` (any order, repeats allowed): (D, n)."""
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        t = network.transmittance(elements.network_elements_batch(designs), np.asarray(freq_hz, float))
        return 20.0 * np.log10(np.abs(t))


class _Problem:
    def __init__(self, design, free, freq, meas_db, sw, groups=None):
        self.design, self.free, self.freq, self.meas, self.sw = design, free, freq, meas_db, sw
        # groups: (index per point, count of groups) of the per-specimen offsets, or None
        self.groups = groups

    def _centre(self, x: np.ndarray) -> np.ndarray:
        """Per group, subtract the weighted mean (weights sw^2) of ``x / sw`` times sw from
        the weighted rows of ``x`` ((n,) or (n, P)): the offset profiled out."""
        if self.groups is None:
            return x
        idx, g = self.groups
        w = self.sw * self.sw
        num = np.zeros((g,) + x.shape[1:])
        np.add.at(num, idx, (self.sw * x.T).T if x.ndim > 1 else self.sw * x)
        den = np.bincount(idx, weights=w, minlength=g)
        mean = (num.T / den).T
        return x - (self.sw * mean[idx].T).T if x.ndim > 1 else x - self.sw * mean[idx]

    def offsets(self, theta) -> np.ndarray:
        """The fitted dB offset of each group: the weighted mean of measured - model."""
        idx, g = self.groups
        d = self.meas - model_db(self.designs([theta]), self.freq)[0]
        w = self.sw * self.sw
        return np.bincount(idx, weights=w * d, minlength=g) / np.bincount(idx, weights=w, minlength=g)

    def values(self, theta) -> dict[str, float]:
        return {fr.path: (math.exp(t) if fr.log else float(t)) for fr, t in zip(self.free, theta)}

    def designs(self, thetas) -> list[Design]:
        return [_params.substitute(self.design, self.values(th)) for th in thetas]

    def residuals(self, theta) -> np.ndarray:
        r = self.sw * (model_db(self.designs([theta]), self.freq)[0] - self.meas)
        if not np.all(np.isfinite(r)):
            return np.where(np.isfinite(r), r, 1e6)  # an overflowing corner of the box: far off
        return self._centre(r)

    def jacobian(self, theta) -> np.ndarray:
        theta = np.asarray(theta, float)
        P = theta.size
        steps = np.array([JAC_STEP if fr.log else JAC_STEP * max(abs(t), 1e-12) for fr, t in zip(self.free, theta)])
        rows = []
        for j in range(P):
            for s in (1.0, -1.0):
                th = theta.copy()
                th[j] += s * steps[j]
                rows.append(th)
        db = model_db(self.designs(rows), self.freq)
        jac = (db[0::2] - db[1::2]) / (2.0 * steps[:, None])
        return self._centre((self.sw[None, :] * jac).T)


def fit_design(design: Design, free: Sequence[Free], freq_hz, measured_db, weights=None, *,
               weights_label: str | None = None, offsets_by=None) -> FitResult:
    """Fit the ``free`` values of ``design`` to ``measured_db`` at ``freq_hz`` (weighted
    least squares in dB, within each value's bounds). ``weights`` (n,) >= 0, default 1.

    ``offsets_by`` (n,) labels (the specimen of each point): each label's level is a
    nuisance parameter, a dB offset added to the model, profiled out (its best value for
    given model values is the weighted mean of measured - model over its points), so the
    residuals and the Jacobian are centred per label and the degrees of freedom drop by
    the number of labels. For data whose absolute scale is unknown (raw channels)."""
    freq, meas, w, labels, groups = _usable_points(freq_hz, measured_db, weights, offsets_by)
    free = list(free)
    _check_free(free, freq.size, 0 if groups is None else groups[1])
    prob = _Problem(design, free, freq, meas, np.sqrt(w), groups)
    to_t = lambda fr, x: math.log(x) if fr.log else x  # noqa: E731
    lo = np.array([to_t(fr, fr.lo) for fr in free])
    hi = np.array([to_t(fr, fr.hi) for fr in free])
    x0 = np.clip(np.array([to_t(fr, fr.initial) for fr in free]), lo, hi)
    r0 = prob.residuals(x0)
    sol = optimize.least_squares(prob.residuals, x0, jac=prob.jacobian, bounds=(lo, hi), method="trf",
                        x_scale="jac", xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=200)
    theta = sol.x
    r = prob.residuals(theta)
    wsum = float(np.sum(w))
    values = prob.values(theta)
    stats = _Errors(prob.jacobian(theta), float(np.sum(r * r)) / (freq.size - len(free) - len(labels)), free, values,
                    offsets=groups is not None)
    # reported and written as the data fix them: no digits far below the standard error
    values = {fr.path: min(max(_params.rounded_to_error(values[fr.path], stats.stderr[fr.path]), fr.lo), fr.hi)
              for fr in free}
    fitted = _params.substitute(design, values)
    corner = _corner_hz(design, fitted, free, values, stats.cov if stats.reason is None else None)
    extra: dict[str, Any] = {"corner_hz": corner, "offsets": "per-specimen" if groups is not None else "none"}
    if groups is not None:
        extra["offsets_db"] = {str(k): float(v) for k, v in zip(labels, prob.offsets(theta))}
    return FitResult(
        design=fitted, free=free, values=values, stderr=stats.stderr, correlation=stats.corr,
        identifiable=stats.reason is None, reason=stats.reason, rms_db=math.sqrt(float(np.sum(r * r)) / wsum),
        initial_rms_db=math.sqrt(float(np.sum(r0 * r0)) / wsum), points=freq.size, cond=stats.cond,
        success=bool(sol.success), message=str(sol.message), nfev=int(sol.nfev),
        weights=weights_label or ("uniform" if weights is None else "given"), extra=extra,
    )


def _usable_points(freq_hz, measured_db, weights, offsets_by):
    """The points a fit uses (finite, f > 0, weight > 0): ``(freq, meas, w, labels,
    groups)``; ``labels`` the specimens in order of first appearance ([] without
    ``offsets_by``), ``groups`` (each point's specimen index, how many) or None."""
    freq = np.asarray(freq_hz, float).ravel()
    meas = np.asarray(measured_db, float).ravel()
    if freq.shape != meas.shape:
        raise ValueError("freq_hz and measured_db differ in length")
    w = np.ones_like(freq) if weights is None else np.asarray(weights, float).ravel()
    keep = np.isfinite(freq) & np.isfinite(meas) & (freq > 0) & (w > 0)
    if offsets_by is None:
        return freq[keep], meas[keep], w[keep], [], None
    lab = np.asarray(offsets_by).ravel()
    if lab.shape != keep.shape:
        raise ValueError("offsets_by and measured_db differ in length")
    lab = lab[keep]
    labels = list(dict.fromkeys(lab.tolist()))
    index = {x: k for k, x in enumerate(labels)}
    return freq[keep], meas[keep], w[keep], labels, (np.array([index[x] for x in lab.tolist()], dtype=int), len(labels))


def _check_free(free: Sequence[Free], points: int, offsets: int) -> None:
    """Refuse a fit that cannot be made: nothing free, a value freed twice, or no more
    usable points than free values and specimen offsets."""
    P = len(free)
    if not P:
        raise ValueError("nothing to fit")
    if len({fr.path for fr in free}) != P:
        raise SpecError("a value is freed twice", file="--free", expected="each PATH once")
    if points <= P + offsets:
        what = f"{P} free value(s)" + (f" and {offsets} specimen offset(s)" if offsets else "")
        raise SpecError(f"{points} usable point(s) for {what}", file="--free",
                        expected="more measured points than free values" + (" and offsets" if offsets else ""))


class _Errors:
    """What the Jacobian at the fit says of it: the condition number, and when the free
    values are identifiable their covariance (``s2 (J^T J)^-1``), standard errors and
    correlations; else ``reason``, the sentence saying why not (a singular Jacobian, a
    pair correlated beyond ``CORR_MAX``, or one value the model does not feel)."""

    def __init__(self, jac: np.ndarray, s2: float, free: Sequence[Free], values: dict[str, float], *, offsets: bool):
        sv = np.linalg.svd(jac, compute_uv=False) if np.all(np.isfinite(jac)) else np.array([0.0])
        self.cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else math.inf
        self.stderr: dict[str, float | None] = {fr.path: None for fr in free}
        self.corr: list[list[float]] | None = None
        self.cov: np.ndarray | None = None
        self.reason: str | None = None
        if not math.isfinite(self.cond) or self.cond > COND_MAX:
            self.reason = (f"the data do not fix the free values: the Jacobian is singular (condition number "
                           f"{self.cond:.3g} > {COND_MAX:g})")
        else:
            self._covariance(jac, s2, free, values)
        if self.reason is not None and len(free) == 1:
            self.reason = f"{free[0].path} does not change the model at these frequencies (zero sensitivity)"
            if offsets:
                self.reason = (f"{free[0].path} does not change the model's shape at these frequencies (zero "
                               "sensitivity beyond the level the per-specimen offsets absorb)")

    def _covariance(self, jac, s2, free, values) -> None:
        P = len(free)
        _, svals, vt = np.linalg.svd(jac, full_matrices=False)
        self.cov = cov = s2 * (vt.T / svals**2) @ vt
        sd = np.sqrt(np.maximum(np.diag(cov), 0.0))
        with np.errstate(invalid="ignore", divide="ignore"):
            c = cov / np.outer(sd, sd)
        c = np.where(np.isfinite(c), c, 0.0)
        np.fill_diagonal(c, 1.0)
        self.corr = [[float(x) for x in row] for row in c]
        for k, fr in enumerate(free):
            self.stderr[fr.path] = float(abs(values[fr.path]) * sd[k]) if fr.log else float(sd[k])
        off = np.triu(np.abs(c - np.eye(P)), 1)  # each pair once, the first-given value first
        if P > 1 and float(off.max()) > CORR_MAX:
            i, j = np.unravel_index(int(np.argmax(off)), off.shape)
            a, b = free[i].path, free[j].path
            em = {a, b} == {"lamella_material.modulus_pa", "fluid.viscosity_pa_s"}
            # E and mu enter the network as E/mu (exactly so without masses, docs/calibration.md
            # section 3); any other pair (a gap and the viscosity: ~mu/H^3) is a power-law combination
            what = ("their ratio" if c[i, j] > 0 else "their product") if em else "a combination of them"
            self.reason = (f"{a} and {b} correlate at {c[i, j]:+.4f} (|r| > {CORR_MAX:g}): the data fix "
                           f"only {what}; fix one of them (drop --free {b}, or set it with --set {b}=VALUE)")


def _corner_hz(initial: Design, fitted: Design, free, values, cov) -> dict[str, Any]:
    """The -3 dB point of the start and of the fit, and the fit's standard error of it:
    ``f_c sqrt(g^T cov_theta g)`` with g = d ln f_c / d theta from the elasticities (the
    delta method; None when the fit is not identifiable or a corner is missing)."""
    with np.errstate(all="ignore"):
        r0, r1 = response.respond_batch([initial, fitted], np.array([1.0, 10.0]))
    out = {"initial": r0.corner_hz, "fitted": r1.corner_hz, "stderr": None}
    if cov is None or r1.corner_hz is None:
        return out
    e = {r["path"]: r["corner_elasticity"] for r in sensitivity.elasticities(fitted, paths=[fr.path for fr in free]).rows}
    if any(e.get(fr.path) is None for fr in free):
        return out
    g = np.array([e[fr.path] if fr.log else e[fr.path] / values[fr.path] for fr in free])
    out["stderr"] = float(r1.corner_hz * math.sqrt(max(float(g @ cov @ g), 0.0)))
    return out


def fitted_band(result: FitResult, freq_hz, z: float = 1.959964) -> dict[str, np.ndarray]:
    """The fitted model on ``freq_hz`` (dB) with its pointwise 95 % interval from the fit's
    covariance (the delta method: var = g^T cov g, g = d model_dB / d theta by central
    differences in theta = ln p for a positive value, p otherwise), and the start model.
    ``lo``/``hi`` are None when the fit is not identifiable (no covariance)."""
    freq = np.asarray(freq_hz, float)
    free = result.free
    theta = np.array([math.log(result.values[fr.path]) if fr.log else result.values[fr.path] for fr in free])
    start = _params.substitute(result.design, {fr.path: fr.initial for fr in free})
    db = model_db([result.design, start], freq)
    out: dict[str, Any] = {"freq_hz": freq, "fitted_db": db[0], "initial_db": db[1], "lo_db": None, "hi_db": None}
    if not result.identifiable or result.correlation is None:
        return out
    sd = np.array([(result.stderr[fr.path] / abs(result.values[fr.path])) if fr.log else result.stderr[fr.path]
                   for fr in free], float)
    cov = np.asarray(result.correlation, float) * np.outer(sd, sd)
    steps = np.array([JAC_STEP if fr.log else JAC_STEP * max(abs(t), 1e-12) for fr, t in zip(free, theta)])
    designs = []
    for j in range(len(free)):
        for s in (1.0, -1.0):
            th = theta.copy()
            th[j] += s * steps[j]
            designs.append(_params.substitute(result.design, {fr.path: (math.exp(t) if fr.log else float(t))
                                                              for fr, t in zip(free, th)}))
    d = model_db(designs, freq)
    g = (d[0::2] - d[1::2]) / (2.0 * steps[:, None])  # (P, n)
    half = z * np.sqrt(np.maximum(np.einsum("pn,pq,qn->n", g, cov, g), 0.0))
    out["lo_db"], out["hi_db"] = db[0] - half, db[0] + half
    return out
