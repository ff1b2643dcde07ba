"""Bootstrap confidence intervals of a ratio over independent units, and over clips of units.

Frames of one object are strongly correlated (an object missed at 30 m is likely missed
in the next frame too), so a clip's intervals resample *units* (objects, or blocks of
frames: :mod:`omnibench.evaluation.units`) with replacement, each carrying its own hit and
total counts, and take the percentile interval of the pooled ratio ``sum(hits) / sum(totals)``
(:func:`ratio_interval`; Efron & Tibshirani's percentile bootstrap).

The units of one clip share its scene (its light, traffic, camera height, background), so
across clips they are not independent either: the same method on two seeds of one scene
gives per-clip false-positive rates whose unit intervals do not overlap. A run's pooled
intervals therefore resample *clips* first and then the units within each drawn clip
(:func:`clustered_ratio_interval`: the two-stage bootstrap of Davison & Hinkley, 1997,
Sec. 3.8, their strategy 2), so that the interval carries the scene-to-scene variance.
It is vectorised: if clip ``c`` is drawn ``m`` times, its ``m`` within-clip resamples of
``n_c`` units add up to weights ``Multinomial(m * n_c, uniform)`` over its units, and only
the weighted sums enter the pooled ratio; those weights are drawn as the counts of
``m * n_c`` uniform unit indices (the same distribution, and several times faster than
``Generator.multinomial`` with many units), for all resamples of a chunk at once.

Seeds are derived from the settings' seed and the cell's name (:func:`cell_rng`), so
results do not depend on evaluation order.
"""

from __future__ import annotations

import math
import zlib
from collections import OrderedDict
from collections.abc import Callable, Mapping
from functools import lru_cache, partial
from statistics import NormalDist
from typing import Any

import numpy as np

#: Largest number of resample x unit entries drawn at once (memory bound).
_CHUNK = 4_000_000

#: A random source, or what makes one when it is first needed (:func:`lazy_cell_rng`): most cells of a run are
#: decided without drawing anything (too few units, every unit alike), and making a generator costs more than
#: such a cell's interval.
RngSource = np.random.Generator | Callable[[], np.random.Generator]


def cell_rng(seed: int, key: str) -> np.random.Generator:
    """Generator seeded by ``seed`` and a stable hash of the cell name ``key``."""
    return np.random.Generator(np.random.PCG64(_seed_sequence(int(seed) & 0xFFFFFFFF, key)))


@lru_cache(maxsize=4096)
def _seed_sequence(seed: int, key: str) -> np.random.SeedSequence:
    """The seed sequence of :func:`cell_rng` (what ``np.random.default_rng([seed, crc32(key)])`` makes its generator
    from), made once per process for each cell name: every method and clip asks for the same cells."""
    return np.random.SeedSequence([seed, zlib.crc32(key.encode("utf-8"))])


def lazy_cell_rng(seed: int, key: str) -> Callable[[], np.random.Generator]:
    """:func:`cell_rng` of ``seed`` and ``key``, made only when called (a :data:`RngSource`); same draws."""
    return partial(cell_rng, seed, key)


def generator(rng: RngSource) -> np.random.Generator:
    """The generator of a :data:`RngSource` (made now if it is a factory)."""
    return rng if isinstance(rng, np.random.Generator) else rng()


def ratio_interval(hits: np.ndarray, totals: np.ndarray, *, resamples: int, confidence: float,
                   rng: RngSource) -> tuple[float, float]:
    """Percentile bootstrap interval of ``sum(hits) / sum(totals)`` resampling units.

    Parameters
    ----------
    hits, totals : ndarray
        Per-unit counts (``hits <= totals``).
    resamples : int
        Bootstrap resamples; 0 gives ``(nan, nan)``.
    confidence : float
        Confidence level, e.g. 0.95.
    rng : Generator or callable
        Random source (see :func:`cell_rng`), or its factory (:data:`RngSource`).

    Returns
    -------
    tuple of float
        ``(low, high)``; ``(nan, nan)`` without units or resamples.
    """
    packed = _packed(np.asarray(hits), np.asarray(totals))
    hits = np.asarray(hits, dtype=float)
    totals = np.asarray(totals, dtype=float)
    n = len(hits)
    if n == 0 or resamples <= 0 or totals.sum() == 0:
        return math.nan, math.nan
    draw = generator(rng)
    if packed is not None:
        # both sums in one: whole numbers, exact whatever the order, so the same as the two float sums
        both = _unit_sums(draw, n, resamples, packed)
        return _percentile(_ratios((both & _LOW).astype(float), (both >> _SHIFT).astype(float)), confidence)
    per_chunk = max(1, _CHUNK // n)
    ratios = []
    done = 0
    while done < resamples:
        b = min(per_chunk, resamples - done)
        idx = draw.integers(0, n, size=(b, n))
        ratios.append(_ratios(hits[idx].sum(axis=1), totals[idx].sum(axis=1)))
        done += b
    return _percentile(np.concatenate(ratios), confidence)


#: Bits of the low half of a :func:`_packed` pair of counts, and its mask.
_SHIFT = 31
_LOW = (1 << _SHIFT) - 1


def _packed(hits: np.ndarray, totals: np.ndarray) -> np.ndarray | None:
    """``totals * 2**31 + hits`` as int64 when both are non-negative whole numbers whose sums over as many draws as
    there are units stay below ``2**31`` (each half of a sum of packed values is then the sum of its half); else None."""
    n = len(hits)
    if not n or hits.shape != totals.shape or hits.ndim != 1 or int(hits.min()) < 0 or int(totals.min()) < 0:
        return None
    if max(float(hits.max()), float(totals.max())) * n >= 2.0 ** _SHIFT:
        return None
    whole = all(a.dtype.kind in "iub" or (a.dtype.kind == "f" and np.array_equal(a, np.round(a))) for a in (hits, totals))
    if not whole:
        return None
    packed: np.ndarray = (totals.astype(np.int64) << _SHIFT) | hits.astype(np.int64)
    return packed


@lru_cache(maxsize=1024)
def expansion(clusters: int, confidence: float) -> float:
    """Factor by which the clustered interval's arms are widened: ``sqrt(C / (C - 1)) * t_(C-1) / z``.

    The percentile bootstrap of ``C`` clusters has the spread of the plug-in variance, smaller
    than the unbiased one by ``(C - 1) / C``, and normal tails where the mean of ``C`` clusters
    has Student tails with ``C - 1`` degrees of freedom. Hesterberg's *expanded percentile
    interval* (Hesterberg, 2015, "What teachers should know about the bootstrap", The American
    Statistician 69) corrects both by reading the bootstrap quantiles at the level whose normal quantile is
    ``sqrt(C / (C - 1)) * t_(C-1, 1-alpha/2)``; the same factor applied to the arms about the
    estimate (as here) needs no extreme quantiles and so stays stable with a few hundred
    resamples. 1.0 when ``clusters`` is below 2. At 95 %: 1.58 for 5 clusters, 1.22 for 10,
    1.10 for 20. Each ``(clusters, confidence)`` is computed once per process (a run asks for it in
    every cell).

    Parameters
    ----------
    clusters : int
        Number of clusters ``C``.
    confidence : float
        Confidence level.
    """
    if clusters < 2:
        return 1.0
    q = 0.5 + confidence / 2.0
    # Student's t quantile as scipy.special's inverse t distribution, the value scipy.stats.t.ppf returns,
    # without importing scipy.stats (about a second)
    from scipy.special import stdtrit

    return math.sqrt(clusters / (clusters - 1.0)) * float(stdtrit(clusters - 1, q)) / NormalDist().inv_cdf(q)


def clustered_ratio_interval(hits: np.ndarray, totals: np.ndarray, clusters: np.ndarray, *, resamples: int,
                             confidence: float, rng: RngSource,
                             expand: bool = True) -> tuple[float, float]:
    """Two-stage bootstrap interval of ``sum(hits) / sum(totals)``: clusters, then units within them.

    Every resample draws as many clusters as there are, with replacement, and within every
    drawn cluster as many of its units as it has, with replacement (module docstring); the
    interval is the percentile interval of the pooled ratio over the resamples, its arms
    about the estimate widened by :func:`expansion` (``expand``), clipped to ``[0, 1]``
    when the ratios are rates (``hits <= totals``).

    Parameters
    ----------
    hits, totals : ndarray
        Per-unit counts (``hits <= totals``).
    clusters : ndarray
        Cluster (clip) label of every unit; any sortable labels.
    resamples : int
        Bootstrap resamples; 0 gives ``(nan, nan)``.
    confidence : float
        Confidence level, e.g. 0.95.
    rng : Generator or callable
        Random source (see :func:`cell_rng`) or its factory; clusters are visited in sorted label order, so
        the result does not depend on the order of the units.
    expand : bool
        Apply the small-sample expansion (:func:`expansion`); False gives the plain percentile interval.

    Returns
    -------
    tuple of float
        ``(low, high)``; ``(nan, nan)`` without units or resamples.
    """
    hits = np.asarray(hits, dtype=float)
    totals = np.asarray(totals, dtype=float)
    if len(hits) == 0 or resamples <= 0 or totals.sum() == 0:
        return math.nan, math.nan
    sums = clustered_sums(np.column_stack([hits, totals]), clusters, resamples=resamples, rng=generator(rng))
    low, high = _percentile(_ratios(sums[:, 0], sums[:, 1]), confidence)
    if not expand:
        return low, high
    estimate = hits.sum() / totals.sum()
    factor = expansion(len(np.unique(np.asarray(clusters))), confidence)
    low, high = estimate - factor * (estimate - low), estimate + factor * (high - estimate)
    if (hits <= totals).all() and (hits >= 0).all():
        low, high = max(0.0, low), min(1.0, high)
    return float(low), float(high)


def clustered_sums(columns: np.ndarray, clusters: np.ndarray, *, resamples: int,
                   rng: np.random.Generator) -> np.ndarray:
    """Sums of ``columns`` over two-stage resamples: clusters, then units within each drawn cluster.

    The resampling of :func:`clustered_ratio_interval` (module docstring), applied to every
    column at once: each resample's weights are the same for all columns, so the columns may
    hold the counts of two runs on the same units (a paired bootstrap,
    :mod:`omnibench.evaluation.paired`). One cluster label for every unit gives the plain
    bootstrap of the units.

    Parameters
    ----------
    columns : ndarray
        ``(units, k)`` values per unit.
    clusters : ndarray
        Cluster (clip) label of every unit; clusters are visited in sorted label order.
    resamples : int
        Number of resamples (at least 1).
    rng : Generator
        Random source (:func:`cell_rng`).

    Returns
    -------
    ndarray
        ``(resamples, k)``: the weighted column sums of every resample.
    """
    values = np.asarray(columns, dtype=float)
    _, code = np.unique(np.asarray(clusters), return_inverse=True)
    code = code.reshape(-1)
    order = np.argsort(code, kind="stable")
    sizes = np.bincount(code)
    n_clusters = len(sizes)
    # counts (whole numbers whose sums stay exact in float64: a resample draws at most n_clusters * units values)
    # take the faster sum below
    whole = bool(np.array_equal(values, np.round(values))
                 and float(np.abs(values).max(initial=0.0)) * len(values) * n_clusters < 2.0 ** 52)
    if whole:
        # sums of whole numbers are exact in any order: how often each resample drew each unit, times the units'
        # values, equals the drawn values summed one by one
        return _whole_sums(rng, sizes, resamples, values[order])
    parts = np.split(values[order], np.cumsum(sizes)[:-1])
    k = values.shape[1]
    per_chunk = max(1, _CHUNK // int(sizes.max()))
    cluster_p = np.full(n_clusters, 1.0 / n_clusters)
    chunks = []
    done = 0
    while done < resamples:
        b = min(per_chunk, resamples - done)
        drawn = rng.multinomial(n_clusters, cluster_p, size=b)          # (b, C): times each cluster is drawn
        sums = np.zeros((b, k))
        for c, n_c in enumerate(sizes.tolist()):
            # resample r draws drawn[r, c] * n_c of the clip's units: the counts of these uniform draws
            # are its Multinomial(drawn[r, c] * n_c, uniform) weights; only their weighted sums are kept
            draws = drawn[:, c] * n_c
            unit = rng.integers(0, n_c, size=int(draws.sum()))
            owner = np.repeat(np.arange(b), draws)
            for j in range(k):
                sums[:, j] += np.bincount(owner, weights=parts[c][unit, j], minlength=b)
        chunks.append(sums)
        done += b
    return np.concatenate(chunks)


#: The most bytes of two-stage draw counts :func:`_whole_sums` keeps for reuse in a process, and the most of one cell.
DRAW_MEMO_BYTES = 64 * 2**20
DRAW_MEMO_CELL_BYTES = 4 * 2**20
_draw_memo: OrderedDict[tuple[object, ...], tuple[list[np.ndarray], Mapping[str, Any]]] = OrderedDict()
_draw_memo_bytes = [0]


def _memo_get(key: tuple[object, ...], rng: np.random.Generator) -> list[np.ndarray] | None:
    """The draw counts kept under ``key``, the generator set to the state their draws left it in; None if none."""
    hit = _draw_memo.get(key)
    if hit is None:
        return None
    _draw_memo.move_to_end(key)
    rng.bit_generator.state = hit[1]
    return hit[0]


def _memo_put(key: tuple[object, ...], rng: np.random.Generator, counts: list[np.ndarray]) -> None:
    """Keep the draw counts of a cell (its chunks, each in the smallest unsigned type) with the generator's state
    after their draws, when they fit :data:`DRAW_MEMO_CELL_BYTES`; the oldest go beyond :data:`DRAW_MEMO_BYTES`."""
    small = [c.astype(np.min_scalar_type(int(c.max(initial=0)))) for c in counts]
    size = sum(c.nbytes for c in small)
    if size > DRAW_MEMO_CELL_BYTES:
        return
    _draw_memo[key] = (small, rng.bit_generator.state)
    _draw_memo_bytes[0] += size
    while _draw_memo_bytes[0] > DRAW_MEMO_BYTES and len(_draw_memo) > 1:
        _, (old, _) = _draw_memo.popitem(last=False)
        _draw_memo_bytes[0] -= sum(c.nbytes for c in old)


def _state_key(rng: np.random.Generator, *shape: object) -> tuple[object, ...]:
    """A memo key of draws from ``rng``'s present state whose counts have ``shape``."""
    return (type(rng.bit_generator).__name__, repr(rng.bit_generator.state), *shape)


def _unit_sums(rng: np.random.Generator, n: int, resamples: int, packed: np.ndarray) -> np.ndarray:
    """``packed[idx].sum(axis=1)`` of :func:`ratio_interval`'s resamples of ``n`` units drawn from ``rng``, as how
    often each resample drew each unit times ``packed`` (whole numbers: exact in any order); the counts of a cell
    are kept for reuse as :func:`_whole_sums` keeps its own."""
    key = _state_key(rng, "units", n, int(resamples))
    kept = _memo_get(key, rng)
    if kept is not None:
        return np.concatenate([times @ packed for times in kept])
    per_chunk = max(1, _CHUNK // n)
    counts, sums = [], []
    done = 0
    while done < resamples:
        b = min(per_chunk, resamples - done)
        idx = rng.integers(0, n, size=(b, n))
        times = np.bincount((idx + (np.arange(b) * n)[:, None]).reshape(-1), minlength=b * n).reshape(b, n)
        sums.append(times @ packed)
        counts.append(times)
        done += b
    _memo_put(key, rng, counts)
    return np.concatenate(sums)


def _whole_sums(rng: np.random.Generator, sizes: np.ndarray, resamples: int, values: np.ndarray) -> np.ndarray:
    """The two-stage sums of :func:`clustered_sums` for whole-number ``values`` (units in cluster order, clusters of
    ``sizes`` units): how often each resample drew each unit, times the units' values (sums of whole numbers are
    exact in any order, so these equal the drawn values summed one by one); ``rng`` is left where the draws leave it.

    The draws depend only on the generator's state, the cluster sizes and ``resamples``, and a run asks for the same
    cells (the same seeds) of the same objects for every method: the draw counts of a cell (up to
    :data:`DRAW_MEMO_CELL_BYTES`) are kept for reuse in the process (the last :data:`DRAW_MEMO_BYTES`), and a
    repeated request sets the generator to the state the draws left it in, so that everything after is the same as
    when they are drawn again.
    """
    key = _state_key(rng, "clusters", tuple(sizes.tolist()), int(resamples))
    kept = _memo_get(key, rng)
    if kept is not None:
        return np.concatenate([times @ values for times in kept])
    n_clusters, n = len(sizes), int(sizes.sum())
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(int).tolist()
    per_chunk = max(1, _CHUNK // int(sizes.max()))
    cluster_p = np.full(n_clusters, 1.0 / n_clusters)
    chunks, counts = [], []
    done = 0
    while done < resamples:
        b = min(per_chunk, resamples - done)
        drawn = rng.multinomial(n_clusters, cluster_p, size=b)          # (b, C): times each cluster is drawn
        times = np.empty((b, n), dtype=np.int64)
        for c, n_c in enumerate(sizes.tolist()):
            # resample r draws drawn[r, c] * n_c of the clip's units: the counts of these uniform draws
            # are its Multinomial(drawn[r, c] * n_c, uniform) weights
            draws = drawn[:, c] * n_c
            unit = rng.integers(0, n_c, size=int(draws.sum()))
            part = np.bincount(np.repeat(np.arange(b) * n_c, draws) + unit, minlength=b * n_c)
            times[:, starts[c]:starts[c] + n_c] = part.reshape(b, n_c)
        chunks.append(times @ values)
        counts.append(times)
        done += b
    _memo_put(key, rng, counts)
    return np.concatenate(chunks)


def _ratios(num: np.ndarray, den: np.ndarray) -> np.ndarray:
    """``num / den`` where ``den > 0``, NaN elsewhere (no division by zero is made)."""
    positive = den > 0
    return np.where(positive, num / np.where(positive, den, 1.0), np.nan)


def _percentile(ratios: np.ndarray, confidence: float) -> tuple[float, float]:
    """The ``alpha`` and ``1 - alpha`` quantiles of the finite ``ratios`` (``alpha = (1 - confidence) / 2``).

    ``np.nanquantile``'s default (linear) method computed for these two quantiles of one array: the
    same index arithmetic and interpolation in float64, so the same values (NaN without any ratio).
    """
    alpha = (1.0 - confidence) / 2.0
    values = np.sort(ratios[~np.isnan(ratios)])
    n = len(values)
    if n == 0:
        return math.nan, math.nan
    return _quantile_of_sorted(values, alpha), _quantile_of_sorted(values, 1.0 - alpha)


def _quantile_of_sorted(values: np.ndarray, q: float) -> float:
    """Quantile ``q`` of sorted finite ``values`` by linear interpolation between neighbours, as NumPy takes it."""
    n = len(values)
    at = (n - 1) * q
    if at >= n - 1:
        return float(values[-1])
    if at < 0:
        return float(values[0])
    below = math.floor(at)
    gamma = at - below
    low, high = float(values[below]), float(values[below + 1])
    diff = high - low
    return high - diff * (1.0 - gamma) if gamma >= 0.5 else low + diff * gamma
