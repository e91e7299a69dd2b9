"""The vibration (and shaft speed) of a bag as an analysis Recording, whoever wrote the bag.

A twin bag carries accel_x/accel_y/disp_x/disp_y on bearing/vibration; an imported recording carries one
acceleration field. Samples are placed by header.stamp + t_offset, so the sampling rate comes from the
data, and a dropped message shows up as a gap (reported in ``source['gaps']``) instead of silently
shortening the record. The sample times are kept as time-base breaks (analysis.plausibility), so
the analysis uses a stretch without one.
"""
import numpy as np

from bearing_twin.io.recordings import Recording
from bearing_twin.analysis.plausibility import time_base_breaks
from bearing_twin.bags.reader import bag_metadata, deserialize, open_bag
from bearing_twin.errors import UserError
from bearing_twin.wire.messages import pointcloud_arrays, stamp_to_ns
from bearing_twin.wire.topics import TOPICS

DEFAULT_AXIS = 'accel_y'


def read_vibration(path, channel=None, recover=False) -> Recording:
    bag = open_bag(path, recover=recover)
    vib_topic = bag.find_topic(TOPICS['vibration'].name)
    if bag.topics[vib_topic].type != TOPICS['vibration'].type:
        raise UserError(f'{path}: topic {vib_topic} has type {bag.topics[vib_topic].type}, expected '
                        f'{TOPICS["vibration"].type}')
    try:
        speed_topic = bag.find_topic(TOPICS['speed'].name)
    except UserError:
        speed_topic = None
    stamps, blocks, name, fs = [], [], None, None
    speed_t, speed_v = [], []
    wanted = [vib_topic] + ([speed_topic] if speed_topic else [])
    for raw in bag.messages(topics=wanted):
        msg = deserialize(bag, raw)
        if raw.topic == speed_topic:
            speed_t.append(stamp_to_ns(msg.header.stamp))
            speed_v.append(msg.twist.angular.z)
            continue
        stamp, cols = pointcloud_arrays(msg)
        if name is None:
            name = vibration_axis(path, cols, channel)
        if name not in cols:
            raise UserError(f'{path}: a {vib_topic} message lacks field {name!r}')
        if 't_offset' not in cols:
            raise UserError(f'{path}: {vib_topic} messages have no t_offset field')
        if fs is None and cols['t_offset'].size >= 2:
            fs = _rate(cols['t_offset'])
            if not (np.isfinite(fs) and fs > 0):
                raise UserError(f'{path}: the t_offset of the first {vib_topic} message gives no '
                                'sampling rate')
        if cols[name].size == 0:
            continue
        stamps.append(stamp)
        blocks.append((cols['t_offset'], cols[name]))
    if not blocks or fs is None:
        raise UserError(f'{path}: topic {vib_topic} has no vibration samples')
    signal = np.concatenate([b[1] for b in blocks]).astype(np.float64)
    gaps = _gaps(stamps, blocks, fs)
    t = np.concatenate([(s - stamps[0]) / 1e9 + b[0] for s, b in zip(stamps, blocks)])
    speed = shaft_hz = None
    if speed_v:
        st = (np.asarray(speed_t, dtype=np.int64) - stamps[0]) / 1e9
        order = np.argsort(st)
        speed = np.interp(t, st[order], np.asarray(speed_v)[order])
        shaft_hz = float(np.mean(speed_v)) / (2 * np.pi)
    source = {'file': str(path), 'channel': name, 'topic': vib_topic, 'fs_hz': fs,
              'duration_s': signal.size / fs, 'gaps': gaps, 'speed_topic': speed_topic,
              'time_base_breaks': time_base_breaks(t, fs)}
    meta = (bag_metadata(path, 'bearing_twin_twin') if bag.recovery is None else
            bag.recovered_metadata.get('bearing_twin_twin', {}))
    if meta.get('bearing_n_elements'):
        # a twin bag names the bearing it simulated (BearingGeometry field names, SI units)
        source['bearing'] = {k[len('bearing_'):]: (v if k == 'bearing_name' else
                                                   int(v) if k == 'bearing_n_elements' else float(v))
                             for k, v in meta.items() if k.startswith('bearing_')}
    if bag.recovery is not None:
        source['recovery'] = bag.recovery.describe(bag.duration_s)
    return Recording(signal, fs, shaft_hz, source, speed_rad_s=speed)


def vibration_axis(path, cols, channel):
    """The vibration field to analyse: ``channel``, else accel_y, else the one accel* or only field."""
    axes = [k for k in cols if k != 't_offset']
    if channel is not None:
        if channel not in axes:
            raise UserError(f'{path}: no vibration field {channel!r} (fields: {", ".join(axes)})')
        return channel
    accel = [k for k in axes if k.startswith('accel')]
    if DEFAULT_AXIS in accel:
        return DEFAULT_AXIS
    if len(accel) == 1:
        return accel[0]
    if len(axes) == 1:
        return axes[0]
    raise UserError(f'{path}: several vibration fields ({", ".join(axes)}); choose one with --channel')


def _rate(t_offset):
    """Sampling rate from the offsets; a whole number of Hz within 1 ppm is taken as exact."""
    with np.errstate(all='ignore'):
        fs = (t_offset.size - 1) / np.float64(t_offset[-1] - t_offset[0])
    if not np.isfinite(fs):
        return fs
    whole = round(fs)
    return float(whole) if abs(fs - whole) < 1e-6 * fs else fs


def _gaps(stamps, blocks, fs):
    """Number of message boundaries where the next block does not start one sample period later."""
    n = 0
    for i in range(1, len(stamps)):
        expected = stamps[i - 1] + (blocks[i - 1][0][-1] + 1.0 / fs) * 1e9
        if abs(stamps[i] - expected) > 0.5e9 / fs:
            n += 1
    return n
