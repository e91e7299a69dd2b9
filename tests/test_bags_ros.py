"""Recorder and player as separate processes over real DDS (Fast DDS, localhost, own domain per test).

Timing tolerance (stated in docs/bags.md): the recorded log times, scaled by the playback rate and
aligned on their median offset, match the original within 100 ms for 90 % of the messages and 250 ms for
all (a 2-core machine shared with other work stalls a process for 10-100 ms now and then, several times
in one replay while the whole suite runs: 42 ms at the 90th percentile once; the player catches up after
a stall, so only the messages inside it are late; a player that ignored the log times would be seconds
off).
"""
import os
import signal
import time

import numpy as np
import pytest

from bag_helpers import check_rosbag2, clean_shm, finish, ros_env, start, wait_for_text
from bearing_twin.bags.reader import deserialize, open_bag
from bearing_twin.bags.twin_bag import write_twin_bag
from bearing_twin.errors import UserError
from bearing_twin.model.config import load_config
from bearing_twin.model.twin import Twin

pytest.importorskip('rclpy')
pytestmark = [pytest.mark.ros, pytest.mark.slow]
TWIN_TOPICS = ['/bearing/vibration', '/motor/speed', '/motor/torque', '/bearing/friction_torque',
               '/motor/signals']


@pytest.fixture(scope='module')
def source_bag(tmp_path_factory):
    p = tmp_path_factory.mktemp('src') / 'twin.mcap'
    # 3 s (1.5 s of playback at 2x): one VM stall of ~60 ms then delays 4 % of the messages, not the 12 %
    # it did of a 1 s bag, so the 90 % tolerance judges the player rather than the machine
    write_twin_bag(Twin(load_config(scenario='default')), SOURCE_S, p)
    return p


SOURCE_S = 3.0
PER_TOPIC = int(SOURCE_S * 50)      # one message per 20 ms chunk


def same_payload(original: bytes, recorded: bytes) -> bool:
    # DDS pads a serialized sample to a multiple of 4 bytes; rosbag2 records those bytes too
    return (recorded[:len(original)] == original and len(recorded) - len(original) < 4
            and not any(recorded[len(original):]))


def test_record_play_round_trip(tmp_path, source_bag):
    env = ros_env(tmp_path)
    out = tmp_path / 'rec.mcap'
    rec = start('recorder', '-o', out, *TWIN_TOPICS, '/clock', env=env, log=tmp_path / 'rec.log')
    try:
        play = start('player', source_bag, '--rate', 2, '--clock', '--wait-subscribers', 20,
                     env=env, log=tmp_path / 'play.log')
        assert finish(play, 60) == 0, (tmp_path / 'play.log').read_text()
        wait_for_text(tmp_path / 'play.log', f'published {5 * PER_TOPIC} messages')
        rec.send_signal(signal.SIGINT)
        assert finish(rec, 30) == 0
    finally:
        if rec.poll() is None:
            rec.kill()
    log = (tmp_path / 'rec.log').read_text()
    assert 'wrote' in log, log
    check_rosbag2(out)
    a, b = open_bag(source_bag), open_bag(out)
    for topic in TWIN_TOPICS:
        ma, mb = list(a.messages([topic])), list(b.messages([topic]))
        assert len(mb) == len(ma) == PER_TOPIC, topic
        assert all(same_payload(x.data, y.data) for x, y in zip(ma, mb)), topic
        assert deserialize(a, ma[7]) == deserialize(b, mb[7])
        ta = (np.array([m.log_time_ns for m in ma]) - ma[0].log_time_ns) / 1e9 / 2.0
        tb = (np.array([m.log_time_ns for m in mb]) - mb[0].log_time_ns) / 1e9
        d = tb - ta
        err = np.abs(d - np.median(d))   # a late first message must not shift every other one
        p90 = np.percentile(err, 90)
        assert p90 < 0.100 and err.max() < 0.250, (topic, p90, err.max())
        # the player offered the QoS stored in the source bag; the recorder stored what was offered
        # (discovery carries reliability and durability, not the history depth)
        for k in ('reliability', 'durability'):
            assert b.topics[topic].qos_profiles[0][k] == a.topics[topic].qos_profiles[0][k]
    clock = [deserialize(b, m).clock for m in b.messages(['/clock'])]
    ns = [c.sec * 1_000_000_000 + c.nanosec for c in clock]
    assert len(ns) > 20 and all(x <= y for x, y in zip(ns, ns[1:]))
    assert ns[-1] == a.end_ns


def test_sigterm_finalises_and_sigkill_leaves_recoverable_chunks(tmp_path, source_bag):
    env = ros_env(tmp_path)
    killed, termed = tmp_path / 'killed.mcap', tmp_path / 'termed.mcap'
    r1 = start('recorder', '-o', killed, '/bearing/vibration', '--flush-interval-s', 0.2,
               env=env, log=tmp_path / 'r1.log')
    r2 = start('recorder', '-o', termed, '/bearing/vibration', env=env, log=tmp_path / 'r2.log')
    play = start('player', source_bag, '--loop', '--topics', '/bearing/vibration', '--wait-subscribers', 20,
                 env=env, log=tmp_path / 'play.log')
    try:
        deadline = time.monotonic() + 30
        while killed.stat().st_size < 200_000 if killed.exists() else True:
            assert time.monotonic() < deadline and r1.poll() is None, (tmp_path / 'r1.log').read_text()
            time.sleep(0.05)
        os.kill(r1.pid, signal.SIGKILL)
        r2.send_signal(signal.SIGTERM)
        assert finish(r1, 10) == -signal.SIGKILL
        assert finish(r2, 30) == 0, (tmp_path / 'r2.log').read_text()
    finally:
        for p in (r1, r2, play):
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
                finish(p, 20)
        clean_shm()
    check_rosbag2(termed)
    assert open_bag(termed).message_count > 0
    with pytest.raises(UserError, match='truncated'):
        open_bag(killed)
    bag = open_bag(killed, recover=True)
    src = [m.data for m in open_bag(source_bag).messages(['/bearing/vibration'])]
    got = list(bag.messages())
    assert len(got) >= 5 and bag.recovery.complete_chunks >= 1
    assert all(any(same_payload(s, m.data) for s in src) for m in got)
    assert 'bytes' in bag.recovery.describe(bag.duration_s)


def test_player_refuses_bad_bag_in_one_line(tmp_path):
    p = tmp_path / 'bad.mcap'
    p.write_bytes(b'not an mcap file at all')
    env = ros_env(tmp_path)
    proc = start('player', p, env=env, log=tmp_path / 'play.log')
    assert finish(proc, 30) == 2
    text = (tmp_path / 'play.log').read_text()
    assert text.count('\n') == 1 and 'not an MCAP bag' in text and 'Traceback' not in text
