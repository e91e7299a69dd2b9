"""ROS messages of the twin, built from and decoded to numpy blocks of samples.

Fields are filled from bytes (``msg.data = block.tobytes()``), never element by element: assigning a
numpy array to a sequence field costs about 100x more (measured, docs/ros.md). The same functions serve the
twin node and ``bearing-twin simulate --out FILE.mcap``, so a bag written offline equals what the node
publishes.
"""
import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import TwistStamped, WrenchStamped
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import PointCloud2, PointField

from bearing_twin.wire.cloud_checks import check_layout

VIBRATION_FIELDS = (('t_offset', np.float64), ('accel_x', np.float32), ('accel_y', np.float32),
                    ('disp_x', np.float32), ('disp_y', np.float32))
SIGNALS_FIELDS = (('t_offset', np.float64), ('speed', np.float32), ('torque_em', np.float32),
                  ('torque_load', np.float32), ('torque_friction', np.float32),
                  ('current_a', np.float32), ('current_b', np.float32), ('current_c', np.float32))
SPECTRUM_FIELDS = (('frequency', np.float32), ('amplitude', np.float32))

_DATATYPE = {np.dtype(np.float64): PointField.FLOAT64, np.dtype(np.float32): PointField.FLOAT32}
_NUMPY_OF = {PointField.INT8: 'i1', PointField.UINT8: 'u1', PointField.INT16: 'i2',
             PointField.UINT16: 'u2', PointField.INT32: 'i4', PointField.UINT32: 'u4',
             PointField.FLOAT32: 'f4', PointField.FLOAT64: 'f8'}


def ns_to_stamp(ns: int) -> Time:
    ns = int(ns)
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def stamp_to_ns(stamp) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def clock_message(stamp_ns: int) -> Clock:
    return Clock(clock=ns_to_stamp(stamp_ns))


def pointcloud_message(stamp_ns: int, frame_id: str, fields, columns: dict) -> PointCloud2:
    """An unorganised cloud (height 1), one point per sample, little-endian packed records."""
    dtype = np.dtype([(name, np.dtype(t).newbyteorder('<')) for name, t in fields])
    n = len(columns[fields[0][0]])
    block = np.empty(n, dtype=dtype)
    for name, _ in fields:
        block[name] = columns[name]
    msg = PointCloud2()
    msg.header.stamp = ns_to_stamp(stamp_ns)
    msg.header.frame_id = frame_id
    msg.height, msg.width = 1, n
    msg.fields = [PointField(name=name, offset=dtype.fields[name][1],
                             datatype=_DATATYPE[np.dtype(t)], count=1) for name, t in fields]
    msg.is_bigendian = False
    msg.point_step = dtype.itemsize
    msg.row_step = dtype.itemsize * n
    msg.data = block.tobytes()
    msg.is_dense = True
    return msg


def pointcloud_arrays(msg):
    """(stamp_ns, {field: 1-D array}) of a PointCloud2, from rclpy or decoded by mcap_ros2.

    The records are decoded with one numpy call on the message's bytes; the arrays are copies, so
    they stay valid after the message is gone. A malformed layout raises UserError (cloud_checks).
    """
    check_layout(msg)
    order = '>' if msg.is_bigendian else '<'
    fields = sorted(msg.fields, key=lambda f: f.offset)
    dtype = np.dtype({'names': [f.name for f in fields],
                      'formats': [order + _NUMPY_OF[int(f.datatype)] if int(f.count) <= 1 else
                                  (order + _NUMPY_OF[int(f.datatype)], (int(f.count),))
                                  for f in fields],
                      'offsets': [int(f.offset) for f in fields],
                      'itemsize': int(msg.point_step)})
    n = int(msg.width) * int(msg.height)
    records = np.frombuffer(msg.data, dtype=dtype, count=n)
    return stamp_to_ns(msg.header.stamp), {f.name: np.ascontiguousarray(records[f.name]) for f in fields}


def _stamped(cls, stamp_ns, frame_id):
    msg = cls()
    msg.header.stamp = ns_to_stamp(stamp_ns)
    msg.header.frame_id = frame_id
    return msg


def chunk_messages(out: dict, stamp_ns: int, frame_id: str = 'bearing_housing',
                   signals_decimation: int = 10) -> list:
    """The messages the twin publishes for one ``Twin.advance()`` result, as [(topic_key, msg)].

    ``stamp_ns`` is the time of the chunk's first sample; every point carries its offset from it, so
    a reader places each sample in time from the message alone. Speed and torques are chunk means;
    motor/signals keeps every ``signals_decimation``-th sample (instantaneous values, not averaged:
    the phase currents must keep their waveform).
    """
    t = out['t']
    t_offset = t - t[0]
    vib = pointcloud_message(stamp_ns, frame_id, VIBRATION_FIELDS,
                             {'t_offset': t_offset, 'accel_x': out['accel_x'], 'accel_y': out['accel_y'],
                              'disp_x': out['disp_x'], 'disp_y': out['disp_y']})
    speed = _stamped(TwistStamped, stamp_ns, frame_id)
    speed.twist.angular.z = float(np.mean(out['speed']))
    torque = _stamped(WrenchStamped, stamp_ns, frame_id)
    torque.wrench.torque.z = float(np.mean(out['torque_em']))
    friction = _stamped(WrenchStamped, stamp_ns, frame_id)
    friction.wrench.torque.z = float(np.mean(out['torque_friction']))
    step = max(1, int(signals_decimation))
    cols = {name: out[name][::step] for name, _ in SIGNALS_FIELDS if name != 't_offset'}
    cols['t_offset'] = t_offset[::step]
    signals = pointcloud_message(stamp_ns, frame_id, SIGNALS_FIELDS, cols)
    return [('vibration', vib), ('speed', speed), ('torque', torque),
            ('friction_torque', friction), ('signals', signals)]


def spectrum_message(stamp_ns: int, freq, amp, frame_id: str = 'bearing_housing') -> PointCloud2:
    """The latest envelope spectrum as a cloud of (frequency Hz, amplitude) points, for plotting."""
    return pointcloud_message(stamp_ns, frame_id, SPECTRUM_FIELDS,
                              {'frequency': np.asarray(freq), 'amplitude': np.asarray(amp)})
