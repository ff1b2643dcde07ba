"""[P] as data: its claims as declared specs, the verdict rules, the readings they are re-decided under.

The claims of Premachandra et al. 2020 ([P]) are declared in :mod:`omnibench.paper.claims`, decided by
one engine (:mod:`omnibench.paper.engine`) with the rules of :mod:`omnibench.paper.verdicts`, and
re-decided under the readings of :mod:`omnibench.paper.readings` (``docs/robustness.md``). Which run
label plays which of [P]'s methods is :class:`~omnibench.paper.roles.MethodRoles`. The package sits
above evaluation: it reads typed evaluation results and knows no runner.
"""

from typing import TYPE_CHECKING

from omnibench._lazy import attach

if TYPE_CHECKING:  # the names attach() offers, for the type checker (tests/foundation/test_lazy_faces.py)
    from omnibench.paper.claims import CLAIMS as CLAIMS
    from omnibench.paper.claims import ClaimSpec as ClaimSpec
    from omnibench.paper.engine import decide as decide
    from omnibench.paper.engine import with_readings as with_readings
    from omnibench.paper.readings import DEFAULT as DEFAULT
    from omnibench.paper.readings import READINGS as READINGS
    from omnibench.paper.readings import Reading as Reading
    from omnibench.paper.readings import reading as reading
    from omnibench.paper.readings import rerun_readings as rerun_readings
    from omnibench.paper.readings import rescoring_readings as rescoring_readings
    from omnibench.paper.roles import MethodRoles as MethodRoles
else:
    __all__, __getattr__, __dir__ = attach(
        __name__, readings="Reading READINGS DEFAULT reading rescoring_readings rerun_readings",
        roles="MethodRoles", claims="CLAIMS ClaimSpec", engine="decide with_readings")
