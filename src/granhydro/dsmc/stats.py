"""One statistics module for every DSMC measurement: blocks, jackknife, replicas.

A DSMC run is a correlated time series.  Every estimate here rests on the same assumption:
blocks (contiguous stretches of one replica, or whole replicas) much longer than the
correlation time are independent samples.  Then

* a *mean* of block values x_b (b = 1..B) has the standard error
  SE = s_x/sqrt(B), s_x^2 = sum (x_b - xbar)^2/(B - 1)  (:func:`block_mean`);
* a *smooth function of totals* f(S), S = sum_b S_b (ratios such as T1/T2 = sum T1/sum T2), is
  estimated from the totals and its error is the delete-one-block jackknife
  SE^2 = (B - 1)/B sum_b (f(S - S_b) - mean)^2 (Efron & Tibshirani, *An Introduction to the
  Bootstrap*, 1993, Eq. 11.5), which removes the O(1/B) bias of a mean of block ratios
  (:func:`jackknife`);
* blocks of several replicas (independent seeds) are pooled: a replica contributes its blocks
  (:func:`pool_replicas`);
* :func:`batch_blocks` cuts a per-sample series into B contiguous block sums;
* a block mean can be sharpened by *control variates* c_b, block values of quantities whose
  expectation is known to be zero (:func:`control_variate_fit`): y_cv = ybar - beta.cbar with beta the
  least-squares slope of y_b on c_b (Glasserman, *Monte Carlo Methods in Financial Engineering*,
  2003, Sec. 4.1.2, Eq. 4.17 for several controls); y_cv is the intercept of the regression
  y_b = y_cv + beta.c_b, so its SE is the intercept's, s_r (1/B + cbar.(Cc^T Cc)^-1 cbar)^(1/2) with s_r
  the residual scatter on B - 1 - p degrees of freedom and Cc the centred controls.  The second term
  matters when the controls are slow (their block mean cbar far from 0 on the scale of their block
  scatter/sqrt(B)); without it the SE would be too small.  The variance drops by the factor 1 - R^2
  (R^2 of the regression); the estimate stays unbiased up to O(1/B) because E[c] = 0 exactly.

For the mean of blocks the jackknife and :func:`block_mean` coincide exactly; the tests check
both against a process of known variance (an AR(1) series, whose variance of the mean is
sigma^2/((1 - phi)^2 n) for long series) and against the scatter of independent seeds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Estimate", "batch_blocks", "block_mean", "jackknife", "pool_replicas", "ar1_mean_variance",
           "ControlVariateFit", "control_variate_fit"]


@dataclass(frozen=True)
class Estimate:
    """A value with its one-standard-error bar and the number of independent blocks behind it."""

    value: float
    error: float
    blocks: int

    def in_se(self, reference: float) -> float:
        """(value - reference)/error, inf for a zero error with a nonzero difference."""
        if self.error > 0:
            return (self.value - reference) / self.error
        return 0.0 if self.value == reference else math.inf


def block_mean(values) -> Estimate:
    """Mean of independent block values and its standard error s/sqrt(B) (nan with one block)."""
    a = np.asarray(values, dtype=float).ravel()
    if a.size == 0:
        return Estimate(math.nan, math.nan, 0)
    if a.size < 2:
        return Estimate(float(a.mean()), math.nan, 1)
    return Estimate(float(a.mean()), float(a.std(ddof=1) / math.sqrt(a.size)), int(a.size))


def jackknife(sums: np.ndarray, func) -> tuple[np.ndarray, np.ndarray]:
    """Estimate func(totals) and its delete-one-block jackknife standard error.

    sums: (n_blocks, m) block sums; func maps an m-vector of totals to an array of estimates.
    Returns (estimates, errors); errors are nan with fewer than two blocks."""
    sums = np.asarray(sums, dtype=float)
    nb = sums.shape[0]
    total = sums.sum(axis=0)
    est = np.asarray(func(total), dtype=float)
    if nb < 2:
        return est, np.full_like(est, np.nan)
    loo = np.array([func(total - sums[b]) for b in range(nb)], dtype=float)
    err = np.sqrt((nb - 1) / nb * ((loo - loo.mean(axis=0)) ** 2).sum(axis=0))
    return est, err


def batch_blocks(series: np.ndarray, n_blocks: int) -> np.ndarray:
    """Block sums of a per-sample series (samples along axis 0) in n_blocks contiguous blocks.

    The blocks differ in length by at most one sample; the number of samples per block is the
    last column (so that ratio estimators divide by the right count)."""
    series = np.asarray(series, dtype=float)
    if series.ndim == 1:
        series = series[:, None]
    n_blocks = max(1, min(int(n_blocks), series.shape[0]))
    parts = np.array_split(series, n_blocks)
    return np.array([np.append(p.sum(axis=0), len(p)) for p in parts])


def pool_replicas(per_replica: list) -> np.ndarray:
    """Stack the block arrays (or block value lists) of independent replicas into one block array."""
    arrs = [np.atleast_1d(np.asarray(r, dtype=float)) for r in per_replica if np.size(r)]
    return np.concatenate(arrs, axis=0) if arrs else np.zeros((0,))


def ar1_mean_variance(phi: float, sigma: float, n: int) -> float:
    """Exact variance of the mean of n stationary AR(1) samples x_t = phi x_(t-1) + sigma e_t.

    Var(x) = sigma^2/(1 - phi^2) and Cov(x_t, x_(t+k)) = Var(x) phi^|k|, so
    Var(mean) = Var(x)/n [1 + 2 sum_(k=1)^(n-1) (1 - k/n) phi^k]
              = Var(x)/n [(1 + phi)/(1 - phi) - 2 phi (1 - phi^n)/(n (1 - phi)^2)]."""
    var = sigma * sigma / (1.0 - phi * phi)
    return var / n * ((1.0 + phi) / (1.0 - phi) - 2.0 * phi * (1.0 - phi ** n) / (n * (1.0 - phi) ** 2))


@dataclass(frozen=True)
class ControlVariateFit:
    """Least-squares control-variate correction of block means (:func:`control_variate_fit`).

    ``beta``: (p, ...) slopes; ``shift``: beta.cbar, to subtract from the plain estimate; ``residuals``:
    (B, ...) block values y_b - beta.c_b (their mean is the corrected estimate of the block-mean kind);
    ``dof_factor``: sqrt((B - 1)/(B - 1 - p) (1 + B cbar.(Cc^T Cc)^-1 cbar)), the factor by which the SE of
    the residual block mean (s_r/sqrt(B) with B - 1 dof) is raised to the intercept's SE;
    ``variance_ratio``: var(residuals)/var(y) (1 - R^2)."""

    beta: np.ndarray
    shift: np.ndarray
    residuals: np.ndarray
    dof_factor: float
    variance_ratio: np.ndarray


def control_variate_fit(values, controls) -> ControlVariateFit:
    """Control-variate correction of the block values ``values`` (B, ...) by ``controls`` (B, p) of mean zero.

    beta = argmin sum_b |(y_b - ybar) - beta.(c_b - cbar)|^2 (Glasserman 2003, Eq. 4.17), one regression per
    trailing element of ``values`` (profiles: one per cell).  Non-finite block values are left uncorrected."""
    y = np.asarray(values, dtype=float)
    c = np.asarray(controls, dtype=float)
    B = y.shape[0]
    p = c.shape[1]
    if not B > p + 2:
        raise ValueError(f"control variates: {B} blocks for {p} controls (need > {p + 2})")
    flat = y.reshape(B, -1)
    good = np.all(np.isfinite(flat), axis=0)
    cc = c - c.mean(axis=0)
    yc = np.where(good, flat - np.where(good, flat, 0.0).mean(axis=0), 0.0)
    beta, *_ = np.linalg.lstsq(cc, yc, rcond=None)  # (p, m)
    beta[:, ~good] = 0.0
    res = flat - c @ beta
    cbar = c.mean(axis=0)
    lever = float(cbar @ np.linalg.pinv(cc.T @ cc) @ cbar)  # cbar.(Cc^T Cc)^-1 cbar
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.var(res, axis=0, ddof=1) / np.var(flat, axis=0, ddof=1)
    tail = y.shape[1:]
    return ControlVariateFit(beta=beta.reshape((p, *tail)), shift=(c.mean(axis=0) @ beta).reshape(tail),
                             residuals=res.reshape(y.shape), dof_factor=math.sqrt((B - 1) / (B - 1 - p) * (1.0 + B * lever)),
                             variance_ratio=ratio.reshape(tail))
