"""Which method of a run plays which part in [P]'s claims (``docs/robustness.md``, Method roles).

[P]'s claims speak of "the proposed method", "the conventional methods" Con1-Con3 (Table 1,
Fig. 19), "frame subtraction" (Sec. III-A) and the paper's Kalman tracker (Sec. IV). A run names its
methods by config label, so the binding of those parts to labels is data: the ``paper_roles``
section of a config, whose defaults are the built-in components' names. A run of one's own detector
under the label ``proposed`` (or with ``paper_roles: {proposed: mine}``) is judged by the same claims.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field


class MethodRoles(BaseModel):
    """Config labels of the methods [P]'s claims compare (the ``paper_roles`` section of a config).

    Parameters
    ----------
    proposed : str
        The proposed method ([P] Sec. III).
    con1, con2, con3 : str
        The conventional methods of [P] Table 1 and Fig. 19.
    frame_subtraction : str
        The frame-subtraction method of [P] Sec. III-A.
    tracker : str
        The tracker of [P] Sec. IV, run on the proposed detector.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    proposed: str = Field("proposed", description="label of the proposed method ([P] Sec. III)")
    con1: str = Field("con1", description="label of the conventional method Con1 ([P] Table 1)")
    con2: str = Field("con2", description="label of the conventional method Con2 ([P] Table 1)")
    con3: str = Field("con3", description="label of the conventional method Con3 ([P] Table 1)")
    frame_subtraction: str = Field("frame_difference", description="label of the frame-subtraction method "
                                   "([P] Sec. III-A)")
    tracker: str = Field("paper_kalman", description="label of the tracker of [P] Sec. IV (on the proposed method)")

    @property
    def paper_methods(self) -> tuple[str, str, str, str]:
        """The four methods of [P] Table 1 in its claimed false-positive order, fewest first."""
        return (self.proposed, self.con3, self.con2, self.con1)

    @property
    def conventional(self) -> tuple[str, str, str]:
        """Con1, Con2, Con3."""
        return (self.con1, self.con2, self.con3)
