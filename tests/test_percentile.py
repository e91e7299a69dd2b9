"""One percentile rule (nearest rank) for the twin node's histogram, the bridge and the benchmarks."""
import pytest

from bearing_twin.percentile import nearest_rank, percentile
from bearing_twin.ros.twin_node import LagHistogram


def test_nearest_rank_is_a_measured_value():
    values = list(range(1, 101))                  # 1..100
    assert percentile(values, 50) == 50 and percentile(values, 99) == 99 and percentile(values, 100) == 100
    assert percentile([3.0, 1.0, 2.0], 50) == 2.0 and percentile([7.0], 99) == 7.0
    assert percentile(list(range(1, 201)), 99) == 198   # rank ceil(0.99 * 200) = 198
    assert nearest_rank(0, 10) == 1


def test_empty_gives_the_callers_value():
    assert percentile([], 99, 0.0) == 0.0
    assert percentile([], 99) != percentile([], 99)       # nan


@pytest.mark.parametrize('q', [50, 90, 99])
def test_the_node_histogram_agrees_with_the_rule_to_one_bin(q):
    lags = [0.0004 * k % 0.037 for k in range(997)]
    h = LagHistogram()
    for lag in lags:
        h.add(lag)
    exact = percentile(lags, q)
    assert exact <= h.percentile(q) <= exact + LagHistogram.BIN_S
