"""Regression gate: keep a run's metrics as a baseline and fail later runs that are worse.

``omnibench baseline RUN --out FILE`` stores the gated metrics of a finished run
(:class:`~omnibench.gate.baseline.Baseline`); ``omnibench check RUN --baseline FILE``
compares a later run of the same clips with it under tolerance rules
(:mod:`~omnibench.gate.rules`) and exits 1 when a metric got worse by more than its
tolerance (:mod:`~omnibench.gate.check`). See ``docs/gate.md``.
"""

from typing import TYPE_CHECKING

from omnibench._lazy import attach

if TYPE_CHECKING:  # the names attach() offers, for the type checker (tests/foundation/test_lazy_faces.py)
    from omnibench.gate.baseline import Baseline as Baseline
    from omnibench.gate.baseline import GatedValue as GatedValue
    from omnibench.gate.check import GateResult as GateResult
    from omnibench.gate.check import check_run as check_run
    from omnibench.gate.rules import GateRules as GateRules
    from omnibench.gate.rules import Rule as Rule
else:
    __all__, __getattr__, __dir__ = attach(__name__, baseline="Baseline GatedValue", check="check_run GateResult",
                                           rules="GateRules Rule")
