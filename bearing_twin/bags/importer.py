"""Real measurements (CWRU .mat, CSV, WAV) into a bag with the twin's topics.

The bag holds bearing/vibration with one acceleration field ('accel', m/s^2, float32, plus t_offset) and
motor/speed (TwistStamped, rad/s), in messages of ``chunk_s`` seconds, so ``analyze``, ``compare`` and
the player treat it like a twin bag. Parsing is bearing_twin.io's (one reader per format in the
project); this module adds the units, the speed and the bag. Everything is read and checked before the
output file is created, so bad input leaves nothing behind.
"""
import math
from pathlib import Path

import numpy as np

from bearing_twin.io.recordings import G_M_S2, load_signal, recording_format
from bearing_twin.io.text_table import read_text_table
from bearing_twin.analysis.plausibility import assess
from bearing_twin.bags.twin_bag import absolute
from bearing_twin.bags.writer import BagWriter
from bearing_twin.errors import UserError
from bearing_twin.wire.messages import pointcloud_message
from bearing_twin.wire.topics import TOPICS

FORMATS = ('.mat', '.csv', '.wav')   # '.csv': every text table (recording_format)
IMPORT_FIELDS = (('t_offset', np.float64), ('accel', np.float32))
UNIT_FACTORS = {'g': G_M_S2, 'm/s^2': 1.0}
DEFAULT_CHUNK_S = 0.1


def csv_units_from_name(column: str):
    """'accel_g' -> 'g', 'accel_m_s2' -> 'm/s^2'; None when the name carries no unit."""
    c = column.lower()
    if c.endswith('_g') or c.endswith('[g]') or c.endswith('(g)'):
        return 'g'
    if c.endswith('_m_s2') or 'm/s^2' in c or 'm/s2' in c:
        return 'm/s^2'
    return None


def _csv_speed(path, column):
    """The speed column of a text table, in rad/s (name ending _rpm: rpm; else rad/s)."""
    header, table = read_text_table(path)
    if not header or column not in header:
        named = ', '.join(header or ['none named'])
        raise UserError(f'{path}: no speed column {column!r} (columns: {named})')
    factor = 2 * math.pi / 60 if column.lower().endswith('rpm') else 1.0
    return table[:, header.index(column)] * factor


def _in_m_s2(path, ext, rec, units, scale, notes):
    """(signal in m/s^2, what the file's unit was) of a loaded recording; raises UserError."""
    if ext == '.mat':
        return rec.signal, 'g in file, stored as m/s^2'
    if ext == '.csv':
        unit = units or csv_units_from_name(str(rec.source.get('channel')))
        if unit is None:
            unit = 'g'
            notes.append(f'CSV column {rec.source.get("channel")!r} carries no unit: assuming g '
                         '(give --units m/s^2 otherwise)')
        if unit not in UNIT_FACTORS:
            raise UserError(f'--units {unit!r}: expected one of {", ".join(UNIT_FACTORS)}')
        return rec.signal * UNIT_FACTORS[unit], f'{unit} in file, stored as m/s^2'
    if scale is None:
        raise UserError(f'{path}: WAV samples have no physical unit; give --scale '
                        '(m/s^2 at full scale)')
    if not math.isfinite(scale) or scale <= 0:
        raise UserError(f'--scale {scale}: must be a positive number (m/s^2 at full scale)')
    return rec.signal * float(scale), f'full scale x {scale} m/s^2'


def load_measurement(path, channel=None, fs=None, rpm=None, units=None, scale=None,
                     speed_column=None, notes=None):
    """(signal m/s^2, fs_hz, speed_rad_s per sample, description dict); raises UserError on bad input."""
    path = Path(path)
    ext = recording_format(path) if path.is_file() else path.suffix.lower()
    if ext not in FORMATS:
        raise UserError(f'{path}: cannot import {ext or "a file without extension"!r}; expected one of '
                        + ', '.join(FORMATS) + ' or another text table')
    if units is not None and ext != '.csv':
        raise UserError('--units applies to CSV files only '
                        '(.mat is in g by CWRU convention, WAV uses --scale)')
    if scale is not None and ext != '.wav':
        raise UserError('--scale applies to WAV files only')
    if speed_column is not None and ext != '.csv':
        raise UserError('--speed-column applies to CSV files only')
    notes = notes if notes is not None else []
    rec = load_signal(path, channel=channel, fs=fs, rpm=rpm)
    desc = {'input': str(path), 'channel': str(rec.source.get('channel')), 'fs_hz': rec.fs_hz}
    sig, desc['units'] = _in_m_s2(path, ext, rec, units, scale, notes)
    if speed_column is not None:
        speed = _csv_speed(path, speed_column)
        if speed.size != sig.size:
            raise UserError(f'{path}: speed column has {speed.size} values, signal {sig.size}')
        desc['speed'] = f'column {speed_column}'
    elif rec.shaft_hz:
        speed = np.full(sig.size, 2 * math.pi * rec.shaft_hz)
        desc['speed'] = f'{rec.shaft_hz * 60:.1f} rpm ' + ('(--rpm)' if rpm else '(from the file)')
    else:
        raise UserError(f'{path}: the file states no shaft speed; give --rpm')
    if not np.all(np.isfinite(speed)) or np.any(speed <= 0):
        raise UserError(f'{path}: shaft speed must be positive and finite')
    screened = assess(sig, rec.fs_hz, speed=speed)
    if not screened.ok:     # imported as recorded; the analysis of the bag excludes them again
        notes.append(f'implausible samples in the recording: {screened.describe()}')
    return sig, float(rec.fs_hz), speed, desc


def import_to_bag(path, out, chunk_s=DEFAULT_CHUNK_S, **kw) -> dict:
    notes = []
    sig, fs, speed, desc = load_measurement(path, notes=notes, **kw)
    out = Path(out)
    if out.suffix.lower() != '.mcap':
        raise UserError(f'--out {out}: the bag file name must end in .mcap')
    if out.resolve() == Path(path).resolve():
        raise UserError(f'--out {out}: would overwrite the input')
    if not 1e-3 <= chunk_s <= 10:
        raise UserError(f'--chunk-s {chunk_s}: must be between 0.001 and 10 s')
    n = max(1, int(round(chunk_s * fs)))
    vib, spd = TOPICS['vibration'], TOPICS['speed']
    from geometry_msgs.msg import TwistStamped
    from bearing_twin.wire.messages import ns_to_stamp
    count = 0
    with BagWriter(out) as bag:
        bag.add_topic(absolute(vib.name), vib.type, [vib.qos])
        bag.add_topic(absolute(spd.name), spd.type, [spd.qos])
        bag.add_metadata('bearing_twin_import', {**desc, 'samples': sig.size})
        for i0 in range(0, sig.size, n):
            i1 = min(sig.size, i0 + n)
            stamp = int(round(i0 / fs * 1e9))
            log_time = int(round(i1 / fs * 1e9))
            t_off = np.arange(i1 - i0) / fs
            bag.write_message(absolute(vib.name),
                              pointcloud_message(stamp, 'bearing_housing', IMPORT_FIELDS,
                                                 {'t_offset': t_off, 'accel': sig[i0:i1]}), log_time)
            m = TwistStamped()
            m.header.stamp = ns_to_stamp(stamp)
            m.header.frame_id = 'bearing_housing'
            m.twist.angular.z = float(np.mean(speed[i0:i1]))
            bag.write_message(absolute(spd.name), m, log_time)
            count += 2
    return {'out': str(out), 'messages': count, 'samples': int(sig.size), 'duration_s': sig.size / fs,
            'notes': notes, **desc}
