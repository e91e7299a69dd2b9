"""The shared message layer: what the twin publishes and what `simulate --out` writes decode back exactly."""
import io

import numpy as np
import pytest

pytest.importorskip('rclpy')

from bearing_twin.wire.messages import (  # noqa: E402
    chunk_messages, clock_message, ns_to_stamp, pointcloud_arrays, spectrum_message, stamp_to_ns)
from bearing_twin.wire.topics import TOPICS, msg_class, qos_profile  # noqa: E402

KEYS = ('accel_x', 'accel_y', 'disp_x', 'disp_y', 'speed', 'speed_setpoint', 'torque_em', 'torque_load',
        'torque_friction', 'current_a', 'current_b', 'current_c', 'power_in', 'power_out')


def fake_chunk(n=1000, fs=50_000.0, t0=2.5, seed=1):
    # A stand-in for Twin.advance() output: the layer only packs arrays, it computes no physics.
    rng = np.random.default_rng(seed)
    out = {k: rng.standard_normal(n) for k in KEYS}
    out['t'] = t0 + np.arange(n) / fs
    return out


def test_every_topic_resolves_to_an_installed_message_class():
    for key, topic in TOPICS.items():
        assert msg_class(topic.type).__name__ == topic.type.rsplit('/', 1)[1], key
        assert qos_profile(key).depth == topic.qos['depth']


def test_chunk_round_trip_keeps_every_sample_and_its_time():
    out = fake_chunk()
    stamp = 2_500_000_000
    msgs = dict(chunk_messages(out, stamp, signals_decimation=10))
    assert set(msgs) == {'vibration', 'speed', 'torque', 'friction_torque', 'signals'}
    for key, msg in msgs.items():
        assert type(msg) is msg_class(TOPICS[key].type)
        assert stamp_to_ns(msg.header.stamp) == stamp
        assert msg.header.frame_id == 'bearing_housing'

    s, vib = pointcloud_arrays(msgs['vibration'])
    assert s == stamp and len(vib['accel_y']) == 1000
    assert vib['t_offset'].dtype == np.float64 and vib['accel_x'].dtype == np.float32
    np.testing.assert_allclose(vib['t_offset'], out['t'] - out['t'][0], rtol=0, atol=1e-12)
    for k in ('accel_x', 'accel_y', 'disp_x', 'disp_y'):
        np.testing.assert_array_equal(vib[k], out[k].astype(np.float32))

    _, sig = pointcloud_arrays(msgs['signals'])
    assert len(sig['current_a']) == 100
    np.testing.assert_array_equal(sig['current_b'], out['current_b'][::10].astype(np.float32))
    np.testing.assert_allclose(sig['t_offset'], (out['t'] - out['t'][0])[::10], atol=1e-12)

    assert msgs['speed'].twist.angular.z == pytest.approx(out['speed'].mean())
    assert msgs['torque'].wrench.torque.z == pytest.approx(out['torque_em'].mean())
    assert msgs['friction_torque'].wrench.torque.z == pytest.approx(out['torque_friction'].mean())


def test_cloud_is_self_describing_for_a_reader_without_the_layer():
    msg = dict(chunk_messages(fake_chunk(n=10), 0))['vibration']
    assert [(f.name, f.offset, f.datatype) for f in msg.fields] == [
        ('t_offset', 0, 8), ('accel_x', 8, 7), ('accel_y', 12, 7), ('disp_x', 16, 7), ('disp_y', 20, 7)]
    assert msg.point_step == 24 and msg.row_step == 240 and len(msg.data) == 240
    assert not msg.is_bigendian and msg.height == 1 and msg.width == 10


def test_decodes_the_same_after_cdr_and_mcap_ros2():
    from mcap.reader import make_reader
    from mcap.writer import Writer
    from mcap_ros2.decoder import DecoderFactory
    from rclpy.serialization import deserialize_message, serialize_message
    from sensor_msgs.msg import PointCloud2

    msg = dict(chunk_messages(fake_chunk(), 7))['vibration']
    _, direct = pointcloud_arrays(msg)
    _, via_cdr = pointcloud_arrays(deserialize_message(serialize_message(msg), PointCloud2))

    from pathlib import Path
    import sys
    share = Path(sys.prefix) / 'share'
    if not (share / 'sensor_msgs' / 'msg' / 'PointCloud2.msg').is_file():
        pytest.skip(f'no .msg definitions under {share} (needed to build the mcap schema)')
    parts = [(share / 'sensor_msgs/msg/PointCloud2.msg').read_text()]
    for dep, path in (('sensor_msgs/PointField', 'sensor_msgs/msg/PointField.msg'),
                      ('std_msgs/Header', 'std_msgs/msg/Header.msg'),
                      ('builtin_interfaces/Time', 'builtin_interfaces/msg/Time.msg')):
        parts += ['=' * 80, f'MSG: {dep}', (share / path).read_text()]
    buf = io.BytesIO()
    w = Writer(buf)
    w.start('ros2', 'test')
    sid = w.register_schema('sensor_msgs/msg/PointCloud2', 'ros2msg', '\n'.join(parts).encode())
    cid = w.register_channel('bearing/vibration', 'cdr', sid)
    w.add_message(cid, log_time=0, data=serialize_message(msg), publish_time=0)
    w.finish()
    buf.seek(0)
    decoded = [m.decoded_message for m in make_reader(buf, decoder_factories=[DecoderFactory()])
               .iter_decoded_messages()]
    stamp, via_mcap = pointcloud_arrays(decoded[0])
    assert stamp == 7
    for k in direct:
        np.testing.assert_array_equal(direct[k], via_cdr[k])
        np.testing.assert_array_equal(direct[k], via_mcap[k])


def test_stamps_spectrum_and_clock():
    for ns in (0, 1, 999_999_999, 1_000_000_000, 1_734_000_123_456_789_012):
        assert stamp_to_ns(ns_to_stamp(ns)) == ns
    assert stamp_to_ns(clock_message(42_000_000_001).clock) == 42_000_000_001
    freq, amp = np.linspace(0, 500, 64), np.abs(np.sin(np.arange(64)))
    stamp, cols = pointcloud_arrays(spectrum_message(5, freq, amp))
    assert stamp == 5
    np.testing.assert_allclose(cols['frequency'], freq, rtol=1e-6)
    np.testing.assert_allclose(cols['amplitude'], amp, rtol=1e-6)
