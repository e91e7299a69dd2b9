"""analysis_node on live messages with implausible samples: a WARN naming the check, no verdict from them."""
import math

import numpy as np
import pytest

import corruption as C
from ros_helpers import WARN, RosWorld, analysis_spec, diag_values, statuses

pytestmark = [pytest.mark.ros]

FIELDS = (('t_offset', np.float64), ('accel', np.float32))
CHUNK = 1200                 # 0.1 s at 12 kHz


def test_implausible_messages_give_a_warn_and_no_verdict(tmp_path):
    from geometry_msgs.msg import TwistStamped
    from bearing_twin.wire.messages import ns_to_stamp, pointcloud_message
    x = C.signal(60 * CHUNK) * 9.80665
    omega = 2 * math.pi * C.RPM / 60
    w = RosWorld(tmp_path)
    try:
        diag = w.collect('diagnostics')
        vib = w.publisher('vibration')
        speed = w.publisher('speed')
        nodes = w.start(analysis_spec(bearing='6205', vibration_field='accel', window_s=1.0,
                                      shaft_speed_rad_s=omega), name='analysis')
        w.wait_matched(vib)
        w.wait_matched(speed)
        t0 = 1_700_000_000_000_000_000
        spoil = {12: ('beyond_bound', lambda b: b.__setitem__(7, 1.6e37)),
                 20: ('non_finite', lambda b: b.__setitem__(slice(3, 9), np.nan)),
                 28: ('stuck', lambda b: b.__setitem__(slice(0, 600), 0.0)),
                 36: ('layout', None)}
        bad_stamps, start = [], 0
        for k in range(60):
            stamp = t0 + round(k * CHUNK * 1e9 / C.FS)
            block = x[k * CHUNK:(k + 1) * CHUNK].copy()
            check, edit = spoil.get(k, (None, None))
            if edit is not None:
                edit(block)
            msg = pointcloud_message(stamp, 'housing', FIELDS, {'t_offset': np.arange(CHUNK) / C.FS,
                                                                'accel': block})
            if check == 'layout':
                msg.fields[1].datatype = 42
            before = len(statuses(diag, '/bearing'))
            vib.publish(msg)
            if check is not None:
                bad_stamps.append(stamp)
                start = k + 1           # the window restarts after the spoiled block
                w.wait(lambda before=before: len(statuses(diag, '/bearing')) > before, 20.0,
                       f'the WARN of block {k}')
                st = statuses(diag, '/bearing')[-1]
                assert st.level == WARN and diag_values(st)['plausibility_check'] == check, diag_values(st)
                assert 'implausible input' in st.message and 'verdict' not in diag_values(st)
            elif k >= start and (k - start) % 5 == 4:
                # flow control: the node analyses every hop (5 blocks) after its window (re)starts
                w.wait(lambda before=before: len(statuses(diag, '/bearing')) > before, 20.0,
                       f'the status of block {k}')
        before = len(statuses(diag, '/bearing'))
        nan_speed = TwistStamped()
        nan_speed.header.stamp = ns_to_stamp(t0)
        nan_speed.twist.angular.z = float('nan')
        speed.publish(nan_speed)
        w.wait(lambda: len(statuses(diag, '/bearing')) > before, 20.0, 'the WARN of the speed')
        assert diag_values(statuses(diag, '/bearing')[-1])['plausibility_check'] == 'speed'
        verdicts = [diag_values(s) for s in statuses(diag, '/bearing') if 'verdict' in diag_values(s)]
        assert len(verdicts) >= 3, verdicts
        block_ns = round(CHUNK * 1e9 / C.FS)
        for v in verdicts:      # no window holds a spoiled block
            lo, hi = int(v['window_start_ns']), int(v['window_end_ns'])
            assert all(hi <= s or lo >= s + block_ns for s in bad_stamps), (v, bad_stamps)
        assert {v['verdict'] for v in verdicts} <= {'outer_race', 'unclear'}
        assert w.stop(nodes) == [0]
    finally:
        w.close()
