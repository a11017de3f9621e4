"""Steady state and averages of observed series, as the C++ computes them (ecs/steady_state.cpp, the block
averages of ecs/io/summary.cpp and Simulation::mu_steady_state, ecs/simulation.cpp): the C++ is the
definition, this is its replay on a run's observables. Every sum is taken in the C++ order (sequentially),
so a replay of a run's own series gives summary.json's numbers bit for bit.

- mser5: MSER-5 truncation (White 1997, Simulation 69:323; White, Cobb & Spratt 2000, Simulation 74:45).
- batch_means: contiguous batches (the trailing remainder dropped), the standard error from their spread and
  their lag-1 autocorrelation.
- block_average: summary.json's mean and error of an observable over strain >= run.average_from_strain.
- steady_state: the stopping rule of run.target_mu_err / run.target_mu_rel_err on a mu series (and, for a
  coupled run, on its pore pressure); stop_index: where a run would have stopped.
"""
import math

import numpy as np


def _seqsum(x, axis=-1):
    """Sequential (left to right) sums along `axis`, the C++ loop's rounding (numpy's own sums are pairwise)."""
    x = np.asarray(x, float)
    if x.size == 0:
        return 0.0
    return np.take(np.cumsum(x, axis=axis), -1, axis=axis)


def mser5(x):
    """(start, detected): the first sample of the steady part (5 d*, d* the MSER-5 minimum over the batch means
    of 5 samples, the last two batches left out) and whether it is detected (at least 10 batches, the minimum
    in the first half)."""
    m = len(x) // 5
    if m < 2:
        return 0, False
    z = _seqsum(np.asarray(x[:5 * m], float).reshape(m, 5), axis=1) / 5.0
    s1 = np.cumsum(z[::-1])[::-1]  # suffix sums from the end, as the C++ accumulates them
    s2 = np.cumsum((z * z)[::-1])[::-1]
    k = m - np.arange(m, dtype=float)
    mser = np.maximum(0.0, s2 - s1 * s1 / k) / (k * k)
    d = int(np.argmin(mser[:max(1, m - 2)]))  # the first minimum, as the C++ strict '<'
    return 5 * d, m >= 10 and 2 * d < m


def batch_means(x, batches):
    """dict(mean, err, lag1, batches, per_batch, samples) of `batches` contiguous batches covering all of x
    (batch k holds x[k n / B : (k + 1) n / B], sizes differ by at most one), as ecs/steady_state.cpp: the mean
    over all samples, the standard error of the batch means weighted by their sizes, the lag-1
    autocorrelation of the batch means. Fewer samples than batches: batches = per_batch = 0, NaN statistics."""
    x = np.asarray(x, float)
    n = len(x)
    if batches < 1 or n < batches:
        return dict(mean=math.nan, err=math.nan, lag1=math.nan, batches=0, per_batch=0, samples=0)
    sums, sizes = [], []
    for k in range(batches):
        lo, hi = k * n // batches, (k + 1) * n // batches
        sums.append(float(_seqsum(x[lo:hi])))
        sizes.append(float(hi - lo))
    total = 0.0
    for v in sums:  # the C++ loop's order of the total
        total += v
    z = [sk / nk for sk, nk in zip(sums, sizes)]
    m = total / float(n)
    var = wvar = cov = 0.0
    for k in range(batches):
        d, w = z[k] - m, sizes[k] / float(n)
        var += d * d
        wvar += w * w * d * d
        if k + 1 < batches:
            cov += d * (z[k + 1] - m)
    err = math.sqrt(float(batches) / float(batches - 1) * wvar) if batches > 1 else math.nan
    lag1 = cov / var if var > 0 else 0.0
    return dict(mean=float(m), err=float(err), lag1=float(lag1), batches=int(batches), per_batch=n // batches,
                samples=n)


def lag1_limit(batches):
    """The largest lag-1 autocorrelation of B batch means accepted as uncorrelated: -1/B + 1.645/sqrt(B)."""
    return -1.0 / batches + 1.645 / math.sqrt(batches)


def stopping_batches(blocks):
    """Batches of the stopping rule: run.blocks, at least 20."""
    return blocks if blocks > 20 else 20


def block_average(strain, x, from_strain, blocks):
    """(mean, err, samples): summary.json's average of an observable, its batch means over the rows with
    strain >= from_strain in min(blocks, samples) batches. No sample: (nan, nan, 0)."""
    strain, x = np.asarray(strain, float), np.asarray(x, float)
    v = x[strain >= from_strain]
    if len(v) == 0:
        return math.nan, math.nan, 0
    b = batch_means(v, min(blocks, len(v)))
    return b["mean"], b["err"], len(v)


def steady_state(mu, batches=20, target=0.0, rel=0.0, strain=None, pore_pressure=None, T_y=None):
    """The run's stopping rule on the series mu (Simulation::mu_steady_state).

    The window starts at the MSER-5 truncation; it has converged when the truncation is detected, the window
    holds at least 5 samples per batch, its batch means pass the lag-1 check and their standard error is at
    most max(target, rel |mean|). With `strain`, the leading rows at strain <= 0 (the row before the first
    shear step) are left out, as the run does. With `pore_pressure` and `T_y` (a coupled run), the window
    starts after the later of the transients of mu and of p / T_y, and the rule also waits for the window's
    mean p / T_y to be within max(0.02, 2 err) of zero.

    Returns dict(start (index into mu), detected, mean, err, lag1, batches, per_batch, uncorrelated,
    converged) and, with strain, transient_strain (strain[start], NaN if not detected) and window
    (strain[start], strain[-1]).
    """
    mu = np.asarray(mu, float)
    skip = 0
    if strain is not None:
        strain = np.asarray(strain, float)
        while skip < len(mu) and skip < len(strain) and strain[skip] <= 0:
            skip += 1
    start, detected = mser5(mu[skip:])
    start += skip
    w = batch_means(mu[start:], batches)
    uncorrelated = w["batches"] > 1 and w["lag1"] <= lag1_limit(batches)

    def reached():
        return (detected and uncorrelated and w["per_batch"] >= 5
                and w["err"] <= max(target, rel * abs(w["mean"])))

    converged = reached()
    if (pore_pressure is not None and T_y is not None and detected and len(pore_pressure) == len(mu)
            and len(T_y) == len(mu)):
        p, ty = np.asarray(pore_pressure, float)[skip:], np.asarray(T_y, float)[skip:]
        ratio = np.where(ty != 0, p / np.where(ty != 0, ty, 1.0), 0.0)
        tstart, tdetected = mser5(ratio)
        if not tdetected:
            converged = False
        elif skip + tstart > start:
            start = skip + tstart
            w = batch_means(mu[start:], batches)
            uncorrelated = w["lag1"] <= lag1_limit(batches)
            converged = reached()
        pw = batch_means(ratio[start - skip:], batches)
        converged = converged and abs(pw["mean"]) <= max(0.02, 2 * pw["err"])
    out = dict(start=int(start), detected=bool(detected), uncorrelated=bool(uncorrelated),
               converged=bool(converged), **w)
    if strain is not None and start < len(strain):
        out["transient_strain"] = float(strain[start]) if detected else math.nan
        out["window"] = (float(strain[start]), float(strain[-1]))
    return out


def stop_index(mu, batches=20, target=0.0, rel=0.0, first=1, every=1, **kw):
    """The first prefix length n (from `first`, every `every` rows) at which steady_state(mu[:n], ...) has
    converged: the number of rows a run with that rule records before it stops (None if it never does).
    Keyword arguments strain, pore_pressure, T_y are cut to the same prefix."""
    for n in range(first, len(mu) + 1, every):
        cut = {k: (None if v is None else v[:n]) for k, v in kw.items()}
        if steady_state(mu[:n], batches, target, rel, **cut)["converged"]:
            return n
    return None


def run_steady_state(run):
    """steady_state of a Run's mu series with the scene's own rule (run.blocks, run.target_mu_err,
    run.target_mu_rel_err, fluid.coupling): what summary.json reports as transient_strain, window_strain,
    mu_err_reached and mu_batch_lag1."""
    obs = run.observables(["strain", "mu", "pore_pressure", "T_y"])
    coupled = bool(run.setting("fluid.coupling", False)) and "pore_pressure" in obs
    return steady_state(obs["mu"], stopping_batches(int(run.setting("run.blocks", 10))),
                        float(run.setting("run.target_mu_err", 0.0) or 0.0),
                        float(run.setting("run.target_mu_rel_err", 0.0) or 0.0), strain=obs["strain"],
                        pore_pressure=obs.get("pore_pressure") if coupled else None,
                        T_y=obs.get("T_y") if coupled else None)
