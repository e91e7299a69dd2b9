"""Seeded damage to files, and small clean files of every format the readers take, for the fuzz tests.

The four kinds of damage a disk, a network copy or an editor does: truncation, random byte flips, an
8-byte overwrite (a length or size field when it lands on one), inserted garbage. ``length_fields``
adds hostile values (2^62, 2^32 - 1, ...) written exactly over the length fields of an MCAP file's
records.
"""
import io
import random
import struct
import wave

import numpy as np
import scipy.io

KINDS = ('truncate', 'flip', 'overwrite8', 'insert')
HOSTILE = (1 << 62, (1 << 64) - 1, (1 << 32) - 1, 1 << 31, 0)


def damage(data: bytes, kind: str, rng: random.Random, flips=None, inserted=None) -> bytes:
    b = bytearray(data)
    if kind == 'truncate':
        return bytes(b[:rng.randrange(1, len(b))])
    if kind == 'flip':
        for _ in range(flips if flips is not None else rng.randint(1, 20)):
            b[rng.randrange(len(b))] ^= rng.randrange(1, 256)
    elif kind == 'overwrite8':
        i = rng.randrange(len(b) - 8)
        new = rng.randbytes(8)
        while new == bytes(b[i:i + 8]):
            new = rng.randbytes(8)
        b[i:i + 8] = new
    elif kind == 'insert':
        i = rng.randrange(len(b) + 1)
        b[i:i] = rng.randbytes(inserted if inserted is not None else rng.randint(1, 1000))
    else:
        raise ValueError(kind)
    return bytes(b)


def mcap_record_offsets(data: bytes) -> list:
    """(offset, opcode) of every top-level record of a clean MCAP file."""
    out, pos = [], 8
    while pos + 9 <= len(data) - 8:
        (length,) = struct.unpack_from('<Q', data, pos + 1)
        out.append((pos, data[pos]))
        pos += 9 + length
    return out


def hostile_length(data: bytes, rng: random.Random) -> bytes:
    """A record's length field (or, for a chunk, its uncompressed size) replaced by a hostile value."""
    offsets = mcap_record_offsets(data)
    pos, opcode = offsets[rng.randrange(len(offsets))]
    value = rng.choice(HOSTILE)
    b = bytearray(data)
    field = pos + 1
    if opcode == 0x06 and rng.random() < 0.5:
        field = pos + 9 + 16         # chunk: uncompressed_size after the two times
    b[field:field + 8] = struct.pack('<Q', value)
    return bytes(b)


# ---------------------------------------------------------------- clean files of each format

FS = 12000.0
RPM = 1797.0


def signal(n=12000, seed=0):
    """An outer-race-like record in g: impulses at 107 Hz ringing at 3 kHz, plus noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / FS
    x = 0.05 * rng.standard_normal(n)
    for t0 in np.arange(0.0, t[-1], 1 / 107.4):
        m = t >= t0
        x[m] += np.exp(-(t[m] - t0) * 800) * np.sin(2 * np.pi * 3000 * (t[m] - t0))
    return x


def mat_bytes(x) -> bytes:
    f = io.BytesIO()
    scipy.io.savemat(f, {'X100_DE_time': x.reshape(-1, 1), 'X100RPM': np.array([[RPM]])})
    return f.getvalue()


def mat_struct_bytes(x) -> bytes:
    """The Paderborn data's layout: a struct whose struct array Y names its elements."""
    y = np.zeros((1, 2), dtype=[('Name', 'O'), ('Data', 'O')])
    y[0, 0] = ('force', np.zeros((1, 64)))
    y[0, 1] = ('vibration_1', x.reshape(1, -1))
    f = io.BytesIO()
    scipy.io.savemat(f, {'N15_M07_F10_KA01_1': {'Info': 'rig', 'Y': y}})
    return f.getvalue()


def csv_bytes(x) -> bytes:
    t = np.arange(x.size) / FS
    return ('t,accel_g\n' + ''.join(f'{a:.9f},{b:.6g}\n' for a, b in zip(t, x))).encode()


def semicolon_csv_bytes(x) -> bytes:
    """As a European spreadsheet saves it: byte-order mark, semicolons, decimal commas."""
    t = np.arange(x.size) / FS
    text = 't;accel_g\n' + ''.join(f'{a:.9f};{b:.6g}\n'.replace('.', ',') for a, b in zip(t, x))
    return text.encode('utf-8-sig')


def tab_table_bytes(x) -> bytes:
    """As the IMS bearing data stores it: no header, tab-separated columns (the signal second)."""
    return ''.join(f'{-a:.6g}\t{a:.6g}\n' for a in x).encode()


def wav_bytes(x) -> bytes:
    f = io.BytesIO()
    with wave.open(f, 'wb') as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(int(FS))
        w.writeframes(np.clip(x / 4 * 32767, -32767, 32767).astype('<i2').tobytes())
    return f.getvalue()


def wav_float_bytes(x) -> bytes:
    from scipy.io import wavfile
    f = io.BytesIO()
    wavfile.write(f, int(FS), (x / 4).astype('<f4'))
    return f.getvalue()


def npz_bytes(x) -> bytes:
    f = io.BytesIO()
    np.savez(f, accel_y=x * 9.80665, sample_rate_hz=np.array(FS),
             speed=np.full(x.size, RPM * 2 * np.pi / 60))
    return f.getvalue()


def small_bag(path, seconds=1.0, per_message=100, chunk_bytes=6000):
    """A bag with the twin's vibration and speed topics, in many small chunks."""
    from geometry_msgs.msg import TwistStamped
    from bearing_twin.bags.twin_bag import absolute
    from bearing_twin.bags.writer import BagWriter
    from bearing_twin.wire.messages import VIBRATION_FIELDS, ns_to_stamp, pointcloud_message
    from bearing_twin.wire.topics import TOPICS
    fs = 10000.0
    n = int(seconds * fs)
    rng = np.random.default_rng(1)
    cols = {name: rng.standard_normal(n).astype(np.float32) for name, _ in VIBRATION_FIELDS[1:]}
    vib, spd = TOPICS['vibration'], TOPICS['speed']
    with BagWriter(path, chunk_bytes=chunk_bytes) as bag:
        bag.add_topic(absolute(vib.name), vib.type, [vib.qos])
        bag.add_topic(absolute(spd.name), spd.type, [spd.qos])
        bag.add_metadata('bearing_twin_test', {'what': 'fuzz source'})
        for i0 in range(0, n, per_message):
            stamp = int(round(i0 / fs * 1e9))
            block = {k: v[i0:i0 + per_message] for k, v in cols.items()}
            block['t_offset'] = np.arange(per_message) / fs
            bag.write_message(absolute(vib.name), pointcloud_message(stamp, 'bearing_housing',
                                                                     VIBRATION_FIELDS, block), stamp)
            m = TwistStamped()
            m.header.stamp = ns_to_stamp(stamp)
            m.twist.angular.z = 157.0
            bag.write_message(absolute(spd.name), m, stamp)
    return path


def rewrite_bag(src, dst, edit):
    """A CRC-valid copy of bag ``src`` whose vibration blocks pass through ``edit(index, cols)``.

    The damage a sensor or its cable does, which no checksum sees. Metadata records are copied.
    """
    from mcap.reader import make_reader
    from bearing_twin.bags.reader import deserialize, open_bag
    from bearing_twin.bags.writer import BagWriter
    from bearing_twin.wire.messages import VIBRATION_FIELDS, pointcloud_arrays, pointcloud_message
    bag = open_bag(src)
    with open(src, 'rb') as f:
        meta = [(m.name, dict(m.metadata)) for m in make_reader(f).iter_metadata()]
    k = 0
    with BagWriter(dst) as w:
        for t, info in bag.topics.items():
            w.add_topic(t, info.type, info.qos_profiles)
        for name, data in meta:
            w.add_metadata(name, data)
        for raw in bag.messages():
            if not raw.topic.endswith('bearing/vibration'):
                w.write(raw.topic, raw.data, raw.log_time_ns, raw.publish_time_ns)
                continue
            stamp, cols = pointcloud_arrays(deserialize(bag, raw))
            edit(k, cols)
            k += 1
            w.write_message(raw.topic, pointcloud_message(stamp, 'bearing_housing', VIBRATION_FIELDS, cols),
                            raw.log_time_ns, raw.publish_time_ns)
    return dst
