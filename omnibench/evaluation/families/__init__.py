"""The built-in metric families, one module each (contract: :mod:`omnibench.evaluation.family`).

Every module of this package is imported when ``registry.metrics`` is first used
(no import list); each registers its family with ``@registry.metrics.register``.
"""

__all__: list[str] = []
