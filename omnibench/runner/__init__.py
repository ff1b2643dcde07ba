"""The runner: jobs, cache, executors, progress.

The names below are the package's public face (imported from their modules on first use).
"""

from omnibench._lazy import attach

__all__, __getattr__, __dir__ = attach(__name__, {
    "execute": "run",
    "RunOutcome": "run",
    "Failure": "run",
    "build_plan": "plan",
    "Plan": "plan",
    "make_executor": "executors",
})
