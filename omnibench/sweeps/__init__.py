"""Parameter sweeps: many configurations of one component, compared by their operating curves (issue 20)."""

from omnibench._lazy import attach

__all__, __getattr__, __dir__ = attach(__name__, points="SweepPoint save_points load_points",
                                       expand="SweepEntry expand_entry")
