"""The ``evaluation`` section of a config, composed of the parameter models of the metric families (``docs/metrics.md``).

:class:`EvaluationSettings` is :class:`~omnibench.evaluation.params.ScoringParams`
(matching rule, scored frames) joined with the ``Params`` of every built-in family
(:mod:`omnibench.evaluation.families`): a family's parameter is declared once, in its
module, and appears here with the same name, type, default and validation. The keys stay
flat (``evaluation.bootstrap``, not ``evaluation.detection_rate.bootstrap``) because
families share some of them (one ``bootstrap`` serves every interval).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, cast

from pydantic import create_model

from omnibench.evaluation.family import family_classes
from omnibench.evaluation.params import ScoringParams


def _compose() -> type[ScoringParams]:
    bases: list[type] = [ScoringParams]
    for cls in family_classes():
        if cls.Params not in bases and not any(issubclass(b, cls.Params) for b in bases):
            bases.append(cls.Params)
    # create_model types a model made from a tuple of bases as a BaseModel; its first base is ScoringParams
    model = cast("type[ScoringParams]", create_model("EvaluationSettings", __base__=tuple(bases), __module__=__name__))
    model.__doc__ = ("How detections and tracks are scored (``docs/metrics.md``): the matching rule, the scored "
                     "frames and the parameters of every metric family (" +
                     ", ".join(c.__name__ for c in family_classes()) + ").")
    return model


if TYPE_CHECKING:
    from omnibench.evaluation.families.detection_rate import DetectionRateParams
    from omnibench.evaluation.families.lighting import LightingParams
    from omnibench.evaluation.families.timing import TimingParams

    class EvaluationSettings(ScoringParams, DetectionRateParams, LightingParams, TimingParams):
        """What the type checker sees of the composed model: the same bases, in the same order
        (``tests/evaluation/test_settings.py`` keeps them equal)."""

else:
    #: The ``evaluation`` section of a config (see the module docstring).
    EvaluationSettings = _compose()
