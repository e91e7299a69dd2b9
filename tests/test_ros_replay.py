"""analysis_node, unchanged, on real recordings replayed as a bag player would: CWRU drive-end files.

Single-axis vibration (one field, `accel`, besides t_offset) at 12 kHz, speed from a parameter for one
file and from the motor/speed topic for the other; the node must name the damaged race.
"""
import math
from pathlib import Path

import numpy as np
import pytest

from ros_helpers import analysis_spec, diag_values, statuses

pytestmark = [pytest.mark.ros, pytest.mark.slow]

CWRU = Path(__file__).resolve().parents[1].parent / 'shared' / 'data' / 'cwru'
CHUNK_S = 0.1
REPLAY_S = 6.0
FIELDS = (('t_offset', np.float64), ('accel', np.float32))    # what a single-axis recording carries


@pytest.mark.parametrize('name, location, speed_from', [
    ('OR021@6_0.mat', 'outer_race', 'parameter'),
    ('IR021_0.mat', 'inner_race', 'topic'),
])
def test_analysis_node_names_the_race_of_a_replayed_cwru_recording(name, location, speed_from, ros_world):
    if not (CWRU / name).is_file():
        pytest.skip(f'{CWRU / name} not present (../shared/data/cwru beside the repository)')
    from geometry_msgs.msg import TwistStamped
    from bearing_twin.io.recordings import load_signal
    from bearing_twin.wire.messages import ns_to_stamp, pointcloud_message
    rec = load_signal(CWRU / name)
    omega = 2 * math.pi * rec.shaft_hz
    params = {'bearing': '6205', 'vibration_field': 'accel', 'window_s': 1.0}
    if speed_from == 'parameter':
        params['shaft_speed_rad_s'] = omega
    w = ros_world
    diag = w.collect('diagnostics')
    vib = w.publisher('vibration')
    speed = w.publisher('speed')
    nodes = w.start(analysis_spec(**params), name='analysis')
    w.wait_matched(vib)
    w.wait_matched(speed)
    n = int(round(CHUNK_S * rec.fs_hz))
    t0 = 1_700_000_000_000_000_000
    hop_chunks = int(round(0.5 / CHUNK_S))
    for k in range(int(REPLAY_S / CHUNK_S)):
        stamp = t0 + round(k * n * 1e9 / rec.fs_hz)
        x = rec.signal[k * n:(k + 1) * n]
        if speed_from == 'topic':
            msg = TwistStamped()
            msg.header.stamp = ns_to_stamp(stamp)
            msg.twist.angular.z = omega
            speed.publish(msg)
        before = len(statuses(diag, '/bearing'))
        vib.publish(pointcloud_message(stamp, 'cwru_drive_end', FIELDS,
                                       {'t_offset': np.arange(len(x)) / rec.fs_hz, 'accel': x}))
        if (k + 1) % hop_chunks == 0:
            # flow control as a player with a bounded queue would need: one status per hop
            w.wait(lambda before=before: len(statuses(diag, '/bearing')) > before, 20.0,
                   f'the status of hop {k}')
    verdicts = [diag_values(s)['verdict'] for s in statuses(diag, '/bearing')
                if 'verdict' in diag_values(s)]
    assert len(verdicts) >= int((REPLAY_S - 1.0) / 0.5), verdicts
    assert verdicts.count(location) >= 0.8 * len(verdicts), verdicts
    assert set(verdicts) <= {location, 'unclear'}, verdicts
    values = diag_values(statuses(diag, '/bearing')[-1])
    assert float(values['sample_rate_hz']) == pytest.approx(rec.fs_hz)
    # the speed given (parameter or topic) is the file's; the node reports the one the detector used,
    # read from the window's shaft comb where that one stands out (1 s windows: within 0.1 %)
    assert float(values['shaft_speed.given_hz']) == pytest.approx(rec.shaft_hz, rel=1e-5)
    assert float(values['shaft_hz']) == pytest.approx(float(values['shaft_speed.used_hz']), rel=1e-5)
    assert float(values['shaft_hz']) == pytest.approx(rec.shaft_hz, rel=1e-3)
    assert w.stop(nodes) == [0]


def test_analysis_parameters_change_at_run_time_or_are_refused_with_reason(ros_world):
    w = ros_world
    nodes = w.start(analysis_spec(), name='analysis')
    results = w.set_parameters('/analysis_node', **{'detector.pfa': 1e-4, 'hop_s': 0.25,
                                                    'detector.supply_hz': [60.0]})
    assert all(r.successful for r in results), results
    for values, reason in (({'hop_s': 0.0}, 'hop_s=0.0'), ({'detector.pfa': 2.0}, 'detector.pfa'),
                           ({'detector.supply_hz': [0.5]}, 'detector.supply_hz'),
                           ({'window_s': 100.0}, 'window_s=100.0'), ({'bearing': '6205'}, 'read-only')):
        (res,) = w.set_parameters('/analysis_node', **values)
        assert not res.successful and reason in res.reason, (values, res.reason)
    *scalars, supply = w.get_parameters('/analysis_node', 'detector.pfa', 'hop_s', 'bearing',
                                        'detector.supply_hz')
    assert scalars == [1e-4, 0.25, '6203_paper'] and list(supply) == [60.0]
    assert w.stop(nodes) == [0]


def test_unknown_bearing_stops_the_node_with_one_fatal_line(ros_world):
    w = ros_world
    nodes = w.start(analysis_spec(bearing='6299'), name='bad')
    w.wait(lambda: nodes.exited(), 60.0, 'the node to exit')
    assert nodes.exited()[0][1] == 2
    log = w.log_text(nodes)
    assert "unknown bearings parameter set '6299'" in log and 'Traceback' not in log, log


@pytest.mark.timeout(300)     # 31 s here under load; the 120 s default would cut it on a busier machine
def test_analysis_node_on_a_bag_replayed_by_the_player(tmp_path, ros_world):
    """The whole path a user takes: `bearing-twin import` a recording, the player, the analysis node."""
    import subprocess
    import sys
    name = 'OR021@6_0.mat'
    if not (CWRU / name).is_file():
        pytest.skip(f'{CWRU / name} not present (../shared/data/cwru beside the repository)')
    bag = tmp_path / 'or021.mcap'
    res = subprocess.run([sys.executable, '-m', 'bearing_twin.cli.main', 'import', str(CWRU / name),
                          '--out', str(bag)], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    w = ros_world
    diag = []
    diag_sub = w.subscribe('diagnostics', diag.append)
    nodes = w.start(analysis_spec(bearing='6205', vibration_field='accel', window_s=1.0), name='analysis')
    # the verdicts of the first seconds are published before the player is done discovering; this
    # side must already see the node's /diagnostics, or they are lost (volatile durability)
    w.wait_matched(diag_sub)
    log = open(tmp_path / 'player.log', 'w')
    play = subprocess.Popen([sys.executable, '-m', 'bearing_twin.ros.player', str(bag), '--rate', '4',
                             '--wait-subscribers', '30'], env=w.env, stdout=log, stderr=subprocess.STDOUT)
    try:
        # spinning meanwhile: the verdicts arrive while the bag plays
        w.wait(lambda: play.poll() is not None, 120.0, 'the player to finish the bag')
    finally:
        if play.poll() is None:
            play.kill()
        play.wait()
        log.close()
    assert play.returncode == 0, (tmp_path / 'player.log').read_text()
    # the last hops of the bag are analysed once the player's last messages are in
    w.wait(lambda: len([s for s in statuses(diag, '/bearing') if 'verdict' in diag_values(s)]) >= 15,
           20.0, 'the verdicts of the whole bag')

    verdicts = [diag_values(s)['verdict'] for s in statuses(diag, '/bearing')
                if 'verdict' in diag_values(s)]
    assert verdicts.count('outer_race') >= 0.8 * len(verdicts), verdicts
    assert set(verdicts) <= {'outer_race', 'unclear'}, verdicts
    assert int(diag_values(statuses(diag, '/bearing')[-1])['gaps']) == 0
    assert w.stop(nodes) == [0]
