"""[P] as data: its claims as declared specs, the verdict rules, the readings they are re-decided under.

The claims of Premachandra et al. 2020 ([P]) are declared in :mod:`omnibench.paper.claims`, decided by
one engine (:mod:`omnibench.paper.engine`) with the rules of :mod:`omnibench.paper.verdicts`, and
re-decided under the readings of :mod:`omnibench.paper.readings` (``docs/robustness.md``). Which run
label plays which of [P]'s methods is :class:`~omnibench.paper.roles.MethodRoles`. The package sits
above evaluation: it reads typed evaluation results and knows no runner.
"""

from omnibench._lazy import attach

__all__, __getattr__, __dir__ = attach(
    __name__, readings="Reading READINGS DEFAULT reading rescoring_readings rerun_readings",
    roles="MethodRoles", claims="CLAIMS ClaimSpec", engine="decide with_readings")
