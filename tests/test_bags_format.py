"""The bag format itself: definition text, QoS metadata, writer/reader round trip, bad files."""
import subprocess
import sys

import pytest

from bag_helpers import check_rosbag2
from bearing_twin.bags import qos
from bearing_twin.bags.reader import open_bag, deserialize
from bearing_twin.bags.schemas import SEPARATOR, definition_text, type_hash
from bearing_twin.bags.writer import BagWriter
from bearing_twin.errors import UserError

pytest.importorskip('rclpy')
from rclpy.serialization import serialize_message  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402


def test_pointcloud2_definition_has_rosbag2_layout():
    text = definition_text('sensor_msgs/msg/PointCloud2')
    parts = text.split('\n' + SEPARATOR + '\n')
    # own text, then dependencies depth first in sorted order (rosbag2 MessageDefinitionCache)
    assert [p.splitlines()[0] for p in parts[1:]] == [
        'MSG: sensor_msgs/PointField', 'MSG: std_msgs/Header', 'MSG: builtin_interfaces/Time']
    assert parts[0].rstrip().endswith('bool is_dense        # True if there are no invalid points')
    assert 2400 < len(text) < 2800
    assert len(SEPARATOR) == 80 and set(SEPARATOR) == {'='}
    assert type_hash('sensor_msgs/msg/PointCloud2').startswith('RIHS01_')


def test_unknown_type_is_a_user_error():
    with pytest.raises(UserError, match='no Nope.msg'):
        definition_text('sensor_msgs/msg/Nope')


def test_qos_yaml_round_trip_and_integer_enums():
    text = qos.profiles_to_yaml([{'reliability': 'best_effort', 'depth': 5}])
    assert 'reliability: best_effort' in text and 'sec: 9223372036' in text
    back = qos.profiles_from_yaml(text)
    assert back[0]['reliability'] == 'best_effort' and back[0]['depth'] == 5
    old = qos.profiles_from_yaml('- {history: 1, depth: 3, reliability: 2, durability: 1, liveliness: 1}')
    assert old[0]['reliability'] == 'best_effort' and old[0]['durability'] == 'transient_local'
    with pytest.raises(UserError):
        qos.full_profile({'reliability': 'sometimes'})


def _write(path, n=200, chunk_bytes=300):
    with BagWriter(path, chunk_bytes=chunk_bytes) as w:
        w.add_topic('/x', 'std_msgs/msg/Float64', [{'depth': 7}])
        for i in range(n):
            w.write('/x', serialize_message(Float64(data=float(i))), 10_000_000 * i)


def test_round_trip_and_rosbag2_checker(tmp_path):
    p = tmp_path / 'a.mcap'
    _write(p)
    check_rosbag2(p)
    bag = open_bag(p)
    assert bag.message_count == 200 and bag.topics['/x'].message_count == 200
    assert bag.topics['/x'].qos_profiles[0]['depth'] == 7
    assert bag.topics['/x'].type_hash == type_hash('std_msgs/msg/Float64')
    msgs = list(bag.messages())
    assert [deserialize(bag, m).data for m in msgs] == [float(i) for i in range(200)]
    assert abs(bag.duration_s - 1.99) < 1e-9


def test_truncated_bag_is_refused_then_recovered(tmp_path):
    p = tmp_path / 'a.mcap'
    _write(p)
    data = p.read_bytes()
    cut = tmp_path / 'cut.mcap'
    cut.write_bytes(data[:len(data) // 3])
    with pytest.raises(UserError, match='truncated MCAP bag.*recoverable: [0-9]+ messages'):
        open_bag(cut)
    bag = open_bag(cut, recover=True)
    got = [deserialize(bag, m).data for m in bag.messages()]
    assert 0 < len(got) < 200
    assert got == [float(i) for i in range(len(got))]   # a prefix, nothing invented or reordered
    assert bag.recovery.lost_bytes > 0 and bag.recovery.complete_chunks > 0


@pytest.mark.parametrize('content, match', [(b'', 'empty file'),
                                            (b'PK\x03\x04 not a bag' * 10, 'not an MCAP'),
                                            (b'\x89MCAP0\r\n', 'truncated')])
def test_bad_files(tmp_path, content, match):
    p = tmp_path / 'bad.mcap'
    p.write_bytes(content)
    with pytest.raises(UserError, match=match):
        open_bag(p)


def test_writer_killed_leaves_complete_chunks(tmp_path):
    """A writer SIGKILLed mid-stream: every chunk written before the kill is recovered intact."""
    p = tmp_path / 'k.mcap'
    code = (
        'import os, signal, sys\n'
        'from rclpy.serialization import serialize_message\n'
        'from std_msgs.msg import Float64\n'
        'from bearing_twin.bags.writer import BagWriter\n'
        f'w = BagWriter({str(p)!r}, chunk_bytes=2000)\n'
        "w.add_topic('/x', 'std_msgs/msg/Float64')\n"
        'for i in range(1000):\n'
        "    w.write('/x', serialize_message(Float64(data=float(i))), i * 1000)\n"
        'os.kill(os.getpid(), signal.SIGKILL)\n')
    r = subprocess.run([sys.executable, '-c', code], timeout=60)
    assert r.returncode == -9
    bag = open_bag(p, recover=True)
    got = [deserialize(bag, m).data for m in bag.messages()]
    assert 900 <= len(got) < 1000 and got == [float(i) for i in range(len(got))]
    assert 'lost' in bag.recovery.describe(bag.duration_s)
