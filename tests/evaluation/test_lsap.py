"""The assignment solver loaded alone is SciPy's ``linear_sum_assignment``: same function, same assignments."""

from __future__ import annotations

import numpy as np
import scipy.optimize

from omnibench.evaluation import lsap


def test_the_solver_is_scipys_function():
    assert lsap._solver() is scipy.optimize.linear_sum_assignment


def test_same_assignments_as_scipy_on_random_and_tied_costs():
    rng = np.random.default_rng(3)
    for shape in [(1, 1), (3, 5), (6, 2), (8, 8)]:
        for cost in (rng.random(shape), rng.integers(0, 3, shape).astype(float)):
            got = lsap.linear_sum_assignment(cost)
            want = scipy.optimize.linear_sum_assignment(cost)
            assert all(np.array_equal(a, b) for a, b in zip(got, want, strict=True))
    rows, cols = lsap.linear_sum_assignment(np.array([[4.0, 1.0], [2.0, 8.0]]))
    assert rows.tolist() == [0, 1] and cols.tolist() == [1, 0]  # known answer: 1 + 2
