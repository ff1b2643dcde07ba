"""Parameter sweeps: many configurations of one component, compared by their operating curves (issue 20)."""
