"""The runner: jobs, cache, executors, progress (the run directory itself is omnibench.rundir)."""

from typing import TYPE_CHECKING

from omnibench._lazy import attach

if TYPE_CHECKING:  # the names attach() offers, for the type checker (tests/foundation/test_lazy_faces.py)
    from omnibench.runner.executors import make_executor as make_executor
    from omnibench.runner.plan import Plan as Plan
    from omnibench.runner.plan import build_plan as build_plan
    from omnibench.runner.run import Failure as Failure
    from omnibench.runner.run import RunOutcome as RunOutcome
    from omnibench.runner.run import execute as execute
else:
    __all__, __getattr__, __dir__ = attach(__name__, run="execute RunOutcome Failure", plan="build_plan Plan",
                                           executors="make_executor")
