"""Regression gate: keep a run's metrics as a baseline and fail later runs that are worse.

``omnibench baseline RUN --out FILE`` stores the gated metrics of a finished run
(:class:`~omnibench.gate.baseline.Baseline`); ``omnibench check RUN --baseline FILE``
compares a later run of the same clips with it under tolerance rules
(:mod:`~omnibench.gate.rules`) and exits 1 when a metric got worse by more than its
tolerance (:mod:`~omnibench.gate.check`). See ``docs/gate.md``.
"""

from omnibench._lazy import attach

__all__, __getattr__, __dir__ = attach(__name__, baseline="Baseline GatedValue", check="check_run GateResult",
                                       rules="GateRules Rule")
