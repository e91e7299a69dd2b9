"""The calibration's fault candidates evaluated side by side in forked workers give what one process
gives, bit for bit and in the order asked."""
import numpy as np

from bearing_twin.calibration.fit import parallel_map, simulate, twin_data


def _short_twin_run(context, length_m):
    fs_hz, duration_s = context
    data = twin_data('6205', 29.9, fs_hz, {'location': 'outer_race', 'shape': 'rectangular',
                                           'length_mm': length_m * 1e3, 'angle_deg': 270.0})
    return simulate(data, duration_s)['accel_y']


def test_workers_change_no_result_and_no_order():
    lengths = [0.2e-3, 0.05e-3, 0.5e-3]
    context = (12000.0, 0.2)
    alone = list(parallel_map(_short_twin_run, lengths, 1, context))
    side_by_side = list(parallel_map(_short_twin_run, lengths, 2, context))
    assert len(side_by_side) == 3
    for a, b in zip(alone, side_by_side):
        assert np.array_equal(a, b)
    # the items differ, so a result in the wrong place would show
    assert not np.array_equal(alone[0], alone[1])


def _pid(context, item):
    import os
    return os.getpid()


def test_candidates_run_in_worker_processes_where_asked():
    import os
    assert set(parallel_map(_pid, range(4), 2, None)).isdisjoint({os.getpid()})
    assert set(parallel_map(_pid, range(4), 1, None)) == {os.getpid()}
