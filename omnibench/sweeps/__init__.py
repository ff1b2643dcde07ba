"""Parameter sweeps: many configurations of one component, compared by their operating curves (issue 20)."""

from omnibench._lazy import attach

__all__, __getattr__, __dir__ = attach(
    __name__, points="SweepPoint save_points load_points", expand="SweepEntry expand_entry", table="sweep_table",
    results="write_sweep_results sweep_results", pareto="pareto_mask with_fronts front",
    operating_points="rate_at rates_at_levels", sensitivity="sensitivity swept_parameters")
