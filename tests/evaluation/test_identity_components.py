"""IDTP per connected component of the co-occurrence graph equals the assignment of the whole dense matrix.

``ClearAccumulator`` splits the (object id, track id) co-occurrences into connected components with numpy alone
(:func:`omnibench.evaluation.clear._components`) and assigns each on its own; the optimum is that of the dense
co-occurrence matrix solved at once (known answers, and random graphs against the dense solution).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from omnibench.evaluation.clear import ClearAccumulator, _components


def _dense_idtp(g: np.ndarray, t: np.ndarray) -> int:
    _, gi = np.unique(g, return_inverse=True)
    _, ti = np.unique(t, return_inverse=True)
    co = np.zeros((gi.max() + 1, ti.max() + 1))
    np.add.at(co, (gi, ti), 1.0)
    r, c = linear_sum_assignment(-co)
    return int(co[r, c].sum())


def _idtp(g, t) -> int:
    acc = ClearAccumulator(iou_distances=True)
    acc._pair_gt, acc._pair_tr = [np.asarray(g, np.int64)], [np.asarray(t, np.int64)]
    return acc._identity_tp()


def test_components_of_a_chain_and_a_lone_pair():
    # a-side 0-1-2 chained through b-side 0 and 1; a-side 3 with b-side 2 alone; b-side 3 has no edge
    label = _components(np.array([0, 1, 1, 2, 3]), np.array([0, 0, 1, 1, 2]), 4, 4)
    assert label.tolist() == [0, 0, 0, 3, 0, 0, 3, 7]


def test_known_idtp():
    # object 1 seen 3 times with track 10 and twice with 11; object 2 twice with 11: 3 + 2
    assert _idtp([1, 1, 1, 1, 1, 2, 2], [10, 10, 10, 11, 11, 11, 11]) == 5


@pytest.mark.parametrize("seed", range(40))
def test_idtp_equals_the_dense_assignment(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 400))
    g = rng.integers(0, int(rng.integers(1, 60)), n)
    t = rng.integers(0, int(rng.integers(1, 60)), n) * 7 - 3
    assert _idtp(g, t) == _dense_idtp(g, t)
