"""How ``omnibench compare`` writes a value, a change and its interval: rates in percent, changes in points.

A rate (a metric its family formats as a percentage: detection and FP rates, MOTA, IDF1, HOTA,
pixel rates ...) is shown as ``85.2 %``, its change as ``-7.1 pp`` (percentage points) and the
paired interval of the change as ``[-9.8, -4.4] pp``; one decimal, two below 0.1 points. Any
other metric is shown with three significant digits (counts as integers) and its change
relative to the baseline, ``+8.9 %``. The *size* of a change, by which the lists are sorted,
is its absolute change for a rate and its relative change otherwise.
"""

from __future__ import annotations

import math

from omnibench.evaluation.family import metric_spec


def is_rate(metric: str) -> bool:
    """True when the metric's family formats it as a percentage."""
    spec = metric_spec(metric)
    return spec is not None and spec.fmt.endswith("%")


def is_count(metric: str) -> bool:
    """True when the metric's family formats it as an integer."""
    spec = metric_spec(metric)
    return spec is not None and spec.fmt == "d"


def value_text(metric: str, value: float) -> str:
    """A value: ``85.2 %`` for a rate, ``1234`` for a count, three significant digits otherwise; empty for NaN."""
    if not math.isfinite(value):
        return ""
    if is_rate(metric):
        return f"{100.0 * value:.1f} %"
    if is_count(metric):
        return f"{value:.0f}"
    return f"{value:.3g}"


def _points(x: float) -> str:
    digits = 2 if 0 < abs(100.0 * x) < 0.1 else 1
    return f"{100.0 * x:+.{digits}f}"


def change_text(metric: str, base: float, value: float) -> str:
    """The change from ``base`` to ``value``: ``-7.1 pp`` for a rate, ``+8.9 %`` relative otherwise."""
    if not (math.isfinite(base) and math.isfinite(value)):
        return "appeared" if math.isfinite(value) else "gone" if math.isfinite(base) else ""
    if is_rate(metric):
        return f"{_points(value - base)} pp"
    if base == 0:
        return f"{value - base:+.3g}"
    return f"{100.0 * (value - base) / abs(base):+.1f} %"


def interval_text(metric: str, low: float, high: float) -> str:
    """The paired interval of a rate's change, ``[-9.8, -4.4] pp``; empty without one."""
    if not (math.isfinite(low) and math.isfinite(high)):
        return ""
    unit = " pp" if is_rate(metric) else ""
    return f"[{_points(low)}, {_points(high)}]{unit}"


def change_size(metric: str, base: float, value: float) -> float:
    """How large a change is (module docstring); infinite when a value appeared or went, 0 when none changed."""
    if not (math.isfinite(base) and math.isfinite(value)):
        return math.inf if math.isfinite(base) != math.isfinite(value) else 0.0
    if is_rate(metric) or base == 0:
        return abs(value - base)
    return abs(value - base) / abs(base)
