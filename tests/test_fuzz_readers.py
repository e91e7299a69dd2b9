"""Seeded fuzzing of every reader: damaged .mcap, .mat, CSV, WAV, .npz files and PointCloud2/Twist messages.

Invariants: no exception but UserError (the CLI's one line, exit 2); an .mcap bag (every byte under a
CRC) or an .npz (zip CRC) is refused or read identical to the clean file; with --recover a bag gives a
subset of the clean messages, and says what it dropped; a .mat/CSV/WAV file (no checksum) is refused
or read as finite samples that the analysis screens (analysis.plausibility). BEARING_TWIN_FUZZ_CASES
sets the cases per format (`make fuzz` runs more).
"""
import contextlib
import io
import os
import random
import zlib

import numpy as np
import pytest

import corruption as C
from bearing_twin.io.recordings import load_signal
from bearing_twin.analysis.plausibility import assess
from bearing_twin.bags.reader import open_bag
from bearing_twin.bags.vibration import read_vibration
from bearing_twin.cli.main import main
from bearing_twin.errors import UserError

CASES = int(os.environ.get('BEARING_TWIN_FUZZ_CASES', '300'))


def _one_line(exc):
    text = str(exc)
    assert text and '\n' not in text, repr(text)


def _cli(args):
    """(exit code, stdout, stderr) of the CLI run in this process; any other exception fails the test."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(args)
    return rc, out.getvalue(), err.getvalue()


@pytest.fixture(scope='module')
def bag(tmp_path_factory):
    p = C.small_bag(tmp_path_factory.mktemp('fuzz') / 'clean.mcap')
    b = open_bag(p)
    msgs = {(m.topic, m.log_time_ns, bytes(m.data)) for m in b.messages()}
    return p, p.read_bytes(), msgs, read_vibration(p)


def test_mcap_damaged_copies_are_refused_or_identical(bag, tmp_path):
    path, clean, clean_msgs, clean_rec = bag
    rng = random.Random(1616)
    outcomes = {'refused': 0, 'identical': 0, 'recovered': 0}
    for i in range(CASES):
        data = C.hostile_length(clean, rng) if i % 5 == 4 else C.damage(clean, C.KINDS[i % 4], rng)
        p = tmp_path / 'x.mcap'
        p.write_bytes(data)
        try:
            rec = read_vibration(p)
        except UserError as exc:
            _one_line(exc)
            outcomes['refused'] += 1
        else:
            assert np.array_equal(rec.signal, clean_rec.signal) and rec.fs_hz == clean_rec.fs_hz, i
            assert np.array_equal(rec.speed_rad_s, clean_rec.speed_rad_s), i
            outcomes['identical'] += 1
        try:
            b = open_bag(p, recover=True)
            got = {(m.topic, m.log_time_ns, bytes(m.data)) for m in b.messages()}
        except UserError as exc:
            _one_line(exc)
            continue
        assert got <= clean_msgs, f'case {i}: recovery invented or altered messages'
        if got != clean_msgs:
            assert b.recovery is not None and 'messages' in b.recovery.describe(b.duration_s)
            outcomes['recovered'] += 1
    assert outcomes['refused'] >= CASES * 0.9, outcomes      # every byte is under a CRC
    assert outcomes['recovered'] > 0, outcomes


def test_hostile_sizes_are_refused_before_allocation(bag, tmp_path):
    """Lengths of 2^62, a chunk claiming a huge uncompressed size, statistics claiming billions."""
    import struct
    import resource
    path, clean, _, _ = bag
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    records = C.mcap_record_offsets(clean)
    for pos, opcode in random.Random(5).sample(records, min(len(records), 30)) + records[-6:]:
        for value in C.HOSTILE[:3]:
            fields = [pos + 1] + ([pos + 9 + 16] if opcode == 0x06 else [])
            for field in fields:
                b = bytearray(clean)
                b[field:field + 8] = struct.pack('<Q', value)
                p = tmp_path / 'h.mcap'
                p.write_bytes(bytes(b))
                for recover in (False, True):
                    try:
                        open_bag(p, recover=recover)
                    except UserError as exc:
                        _one_line(exc)
    stats = next(pos for pos, op in C.mcap_record_offsets(clean) if op == 0x0B)
    b = bytearray(clean)
    b[stats + 9 + 8:stats + 9 + 16] = struct.pack('<Q', 3 * 10 ** 9)     # message_count
    p = tmp_path / 's.mcap'
    p.write_bytes(bytes(b))
    with pytest.raises(UserError, match='corrupt MCAP bag'):
        open_bag(p)
    grown_mib = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024
    assert grown_mib < 300, f'peak memory grew by {grown_mib:.0f} MiB'


TEXT = ('.csv', '.39')   # '.39': a file named by date and time, as the IMS data's, typed by its content


def _format_cases(ext, make, extra, checked, tmp_path):
    x = C.signal(4000 if ext in TEXT else 12000)     # text parsing is the slow part
    clean = make(x)
    clean_path = tmp_path / ('clean' + ext)
    clean_path.write_bytes(clean)
    ref = load_signal(clean_path, **extra)
    rng = random.Random(zlib.crc32(ext.encode()))     # str hash() differs per process
    refused = identical = screened = 0
    for i in range(CASES):
        data = C.damage(clean, C.KINDS[i % 4], rng)
        p = tmp_path / ('x' + ext)
        p.write_bytes(data)
        try:
            rec = load_signal(p, **extra)
        except UserError as exc:
            _one_line(exc)
            refused += 1
        else:
            assert np.all(np.isfinite(rec.signal)) and rec.fs_hz > 0
            same = rec.signal.shape == ref.signal.shape and np.array_equal(rec.signal, ref.signal)
            if checked:
                assert same, f'{ext} case {i}: damage passed the checksum'
            identical += same
            screened += not assess(rec.signal, rec.fs_hz).ok
        if i % 3 == 0:
            args = ['analyze', str(p), '--json'] + [f'--{k}={v}' for k, v in extra.items()]
            rc, out, err = _cli(args)
            assert rc in (0, 2) and (rc == 0) == bool(out), (rc, err)
            if rc == 2:
                assert len(err.strip().splitlines()) == 1, err
    return refused, identical, screened


@pytest.mark.parametrize('ext, make, extra, checked', [
    ('.mat', C.mat_bytes, {'fs': C.FS}, False),
    ('.mat', C.mat_struct_bytes, {'channel': 'vibration_1', 'fs': C.FS, 'rpm': C.RPM}, False),
    ('.csv', C.csv_bytes, {'rpm': C.RPM}, False),
    ('.csv', C.semicolon_csv_bytes, {'rpm': C.RPM}, False),
    ('.39', C.tab_table_bytes, {'channel': '1', 'fs': C.FS, 'rpm': C.RPM}, False),
    ('.wav', C.wav_bytes, {'rpm': C.RPM}, False),
    ('.wav', C.wav_float_bytes, {'rpm': C.RPM}, False),
    ('.npz', C.npz_bytes, {}, True),
])
def test_recording_readers(ext, make, extra, checked, tmp_path):
    refused, identical, screened = _format_cases(ext, make, extra, checked, tmp_path)
    print(f'{ext}: {CASES} damaged copies: {refused} refused, {identical} identical, '
          f'{CASES - refused - identical} read with other samples ({screened} of them flagged implausible)')
    if checked:
        assert refused > 0


def _cloud(n=64):
    from bearing_twin.wire.messages import VIBRATION_FIELDS, pointcloud_message
    rng = np.random.default_rng(3)
    cols = {k: rng.standard_normal(n) for k, _ in VIBRATION_FIELDS}
    cols['t_offset'] = np.arange(n) / 1e4
    return pointcloud_message(5, 'bearing_housing', VIBRATION_FIELDS, cols)


def test_pointcloud_wrong_field_types_and_sizes():
    from sensor_msgs.msg import PointField
    from bearing_twin.wire.messages import pointcloud_arrays
    clean = _cloud()
    _, ref = pointcloud_arrays(clean)
    rng = random.Random(2)
    decoded = refused = 0
    for i in range(CASES):
        m = _cloud()
        what = i % 7
        f = m.fields[rng.randrange(len(m.fields))]
        if what == 0:
            f.datatype = rng.choice([0, 9, 42, 255, PointField.INT8, PointField.FLOAT64, PointField.UINT16])
        elif what == 1:
            f.offset = rng.choice([0, 1, 3, m.point_step - 1, m.point_step, 1 << 31])
        elif what == 2:
            f.count = rng.choice([0, 2, 7, 1 << 20])
        elif what == 3:
            m.point_step = rng.choice([1, 7, m.point_step - 1, m.point_step + 8, 1 << 20])
        elif what == 4:
            m.width = rng.choice([0, m.width + 1, 1 << 31, (1 << 32) - 1])
        elif what == 5:
            m.height = rng.choice([0, 2, 1 << 20])
        else:
            m.data = bytes(m.data[:rng.randrange(len(m.data))])
        try:
            stamp, cols = pointcloud_arrays(m)
        except UserError as exc:
            _one_line(exc)
            refused += 1
            continue
        decoded += 1
        n = int(m.width) * int(m.height)
        assert all(len(v) == n for v in cols.values())
        layout = [(g.name, g.offset, g.datatype, g.count) for g in m.fields]
        clean_layout = [(g.name, g.offset, g.datatype, g.count) for g in clean.fields]
        if n == len(ref['t_offset']) and layout == clean_layout and m.point_step == clean.point_step:
            assert all(np.array_equal(cols[k], ref[k]) for k in ref)
    assert refused > CASES / 3 and decoded > 0


def test_serialized_pointcloud_and_twist_damage(capfd):
    """Damaged CDR bytes of the two messages the analysis reads: an error line or a decoded message."""
    from geometry_msgs.msg import TwistStamped
    from rclpy.serialization import serialize_message
    from bearing_twin.analysis.plausibility import check_block, check_speed
    from bearing_twin.bags.reader import Bag, RawMessage, TopicInfo, deserialize
    from bearing_twin.wire.messages import pointcloud_arrays
    twist = TwistStamped()
    twist.twist.angular.z = 157.0
    raws = {'/v': serialize_message(_cloud()), '/s': serialize_message(twist)}
    bag = Bag('fuzz.mcap', {'/v': TopicInfo('/v', 'sensor_msgs/msg/PointCloud2', [], ''),
                            '/s': TopicInfo('/s', 'geometry_msgs/msg/TwistStamped', [], '')}, 0, 0, 0)
    rng = random.Random(4)
    counts = {'refused': 0, 'decoded': 0}
    for i in range(2 * CASES):
        topic = '/v' if i % 2 else '/s'
        data = C.damage(raws[topic], C.KINDS[(i // 2) % 4], rng, inserted=rng.randint(1, 40))
        try:
            msg = deserialize(bag, RawMessage(topic, data, 0, 0))
            if topic == '/v':
                _, cols = pointcloud_arrays(msg)
                check_block(cols.get('accel_y', np.zeros(0)), cols.get('t_offset'), 1e4)
            else:
                check_speed(msg.twist.angular.z)
        except UserError as exc:
            _one_line(exc)
            counts['refused'] += 1
        else:
            counts['decoded'] += 1
    capfd.readouterr()   # rmw's own 'sequence size exceeds remaining buffer' lines
    assert counts['refused'] > 0 and counts['decoded'] > 0, counts


def test_hostile_array_headers_are_refused(tmp_path):
    """An .npy header claiming 2^40 elements and a .mat matrix claiming 2^31 x 2^31: one line each."""
    import struct
    import zipfile
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, {'descr': '<f8', 'fortran_order': False,
                                                  'shape': (2 ** 40,)})
    rate = io.BytesIO()
    np.save(rate, np.array(C.FS))
    p = tmp_path / 'huge.npz'
    with zipfile.ZipFile(p, 'w') as z:      # CRCs valid: only the claimed shape is hostile
        z.writestr('accel_y.npy', header.getvalue() + bytes(800))
        z.writestr('sample_rate_hz.npy', rate.getvalue())
    with pytest.raises(UserError, match='claims shape') as exc:
        load_signal(p, rpm=C.RPM)
    _one_line(exc.value)
    b = bytearray(C.mat_bytes(C.signal()))
    i = b.find(struct.pack('<ii', 12000, 1))
    b[i:i + 8] = struct.pack('<ii', 2 ** 31 - 1, 2 ** 31 - 1)
    p = tmp_path / 'huge.mat'
    p.write_bytes(bytes(b))
    with pytest.raises(UserError, match='cannot read as a MATLAB file') as exc:
        load_signal(p, fs=C.FS)
    _one_line(exc.value)


def test_mat_element_of_undefined_type_is_refused_not_a_crash(tmp_path):
    """scipy's compiled reader segfaults on it (found by `make fuzz`): io.mat_bounds refuses it first."""
    import struct
    b = bytearray(C.mat_bytes(C.signal()))
    i = b.rfind(struct.pack('<II', 9, 8))          # the miDOUBLE tag of the RPM value
    b[i] = 57
    p = tmp_path / 'type57.mat'
    p.write_bytes(bytes(b))
    with pytest.raises(UserError, match='undefined type 57') as exc:
        load_signal(p, fs=C.FS)
    _one_line(exc.value)
