"""The one percentile rule of the figures the nodes and the benchmarks print: nearest rank.

The q-th percentile of n values is the smallest value that at least q % of them do not exceed, the
value of rank ceil(q n / 100) in ascending order (at least rank 1). It is always one of the values
measured (no interpolation), so a p99 lag is a lag that happened.
"""
import math


def nearest_rank(q, n: int) -> int:
    """1-based rank of the q-th percentile among n values (q in [0, 100], n >= 1)."""
    return min(n, max(1, math.ceil(q * n / 100)))


def percentile(values, q, empty=float('nan')):
    """The q-th percentile of ``values`` by nearest rank; ``empty`` where there are none."""
    if len(values) == 0:
        return empty
    return sorted(values)[nearest_rank(q, len(values)) - 1]
