"""The runner: jobs, cache, executors, progress (the run directory itself is omnibench.rundir)."""

from omnibench._lazy import attach

__all__, __getattr__, __dir__ = attach(__name__, run="execute RunOutcome Failure", plan="build_plan Plan",
                                       executors="make_executor")
