"""Parameter sweeps: many configurations of one component, compared by their operating curves.

Sweeps are declared in a config's ``sweeps`` section (``docs/sweep_config.md``).

The function ``sensitivity`` is not offered here: it has the name of its module, which would take its place
as this package's attribute once imported; use ``omnibench.sweeps.sensitivity.sensitivity``.
"""

from typing import TYPE_CHECKING

from omnibench._lazy import attach

if TYPE_CHECKING:  # the names attach() offers, for the type checker (tests/foundation/test_lazy_faces.py)
    from omnibench.sweeps.expand import SweepEntry as SweepEntry
    from omnibench.sweeps.expand import expand_entry as expand_entry
    from omnibench.sweeps.operating_points import rate_at as rate_at
    from omnibench.sweeps.operating_points import rates_at_levels as rates_at_levels
    from omnibench.sweeps.pareto import front as front
    from omnibench.sweeps.pareto import pareto_mask as pareto_mask
    from omnibench.sweeps.pareto import with_fronts as with_fronts
    from omnibench.sweeps.points import SweepPoint as SweepPoint
    from omnibench.sweeps.points import load_points as load_points
    from omnibench.sweeps.points import save_points as save_points
    from omnibench.sweeps.results import sweep_results as sweep_results
    from omnibench.sweeps.results import write_sweep_results as write_sweep_results
    from omnibench.sweeps.sensitivity import swept_parameters as swept_parameters
    from omnibench.sweeps.table import sweep_table as sweep_table
else:
    __all__, __getattr__, __dir__ = attach(
        __name__, points="SweepPoint save_points load_points", expand="SweepEntry expand_entry", table="sweep_table",
        results="write_sweep_results sweep_results", pareto="pareto_mask with_fronts front",
        operating_points="rate_at rates_at_levels", sensitivity="swept_parameters")
