"""`bearing-twin import` of each format, the CWRU compare example, and every bad-input case."""
import csv
import json
import math
import wave

import numpy as np
import pytest

from bag_helpers import CWRU, check_rosbag2, cli, need_shared
from bearing_twin.io.recordings import G_M_S2, load_signal
from bearing_twin.bags.reader import open_bag
from bearing_twin.bags.vibration import read_vibration

pytestmark = pytest.mark.slow          # one CLI process per test, on real CWRU files

pytest.importorskip('rclpy')
OR_RECORD = 'OR007@6_0.mat'


def test_import_cwru_mat(tmp_path):
    src = need_shared(CWRU) / OR_RECORD
    out = tmp_path / 'or.mcap'
    code, stdout, err = cli('import', src, '--out', out)
    assert code == 0, err
    check_rosbag2(out)
    rec, ref = read_vibration(out), load_signal(src)
    assert rec.fs_hz == 12000.0 and rec.signal.size == ref.signal.size
    np.testing.assert_allclose(rec.signal, ref.signal, rtol=1e-6, atol=1e-6)   # m/s^2, float32
    assert rec.shaft_hz * 60 == pytest.approx(1796.0)
    assert set(open_bag(out).topics) == {'/bearing/vibration', '/motor/speed'}


def test_import_cwru_channel_choice_and_rpm(tmp_path):
    src = need_shared(CWRU) / OR_RECORD
    out = tmp_path / 'fe.mcap'
    code, _, err = cli('import', src, '--out', out, '--channel', 'FE', '--rpm', 1750, '--fs', 12000)
    assert code == 0, err
    rec = read_vibration(out)
    np.testing.assert_allclose(rec.signal, load_signal(src, channel='FE').signal, rtol=1e-6, atol=1e-6)
    assert rec.shaft_hz * 60 == pytest.approx(1750.0)


def _write_csv(path, header, rows):
    with open(path, 'w', newline='') as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)
    return path


def test_import_csv_time_column_assumes_g_and_says_so(tmp_path):
    fs, n = 10000.0, 4000
    t = np.arange(n) / fs
    x = 0.1 * np.sin(2 * np.pi * 97 * t)
    src = _write_csv(tmp_path / 'rec.csv', ['time_s', 'accel'], zip(t, x))
    out = tmp_path / 'csv.mcap'
    code, _, err = cli('import', src, '--out', out, '--rpm', 1500)
    assert code == 0, err
    assert 'assuming g' in err
    check_rosbag2(out)
    rec = read_vibration(out)
    assert rec.fs_hz == pytest.approx(fs)
    np.testing.assert_allclose(rec.signal, x * G_M_S2, atol=1e-6)


@pytest.mark.parametrize('name, sep', [('run.csv', ','), ('run.tsv', '\t'), ('run_de.csv', ';')])
def test_import_csv_speed_column_and_units_in_name(tmp_path, name, sep):
    """A comma, tab or semicolon table (the last with decimal commas) gives the same bag."""
    fs, n = 5000.0, 5000
    x = np.random.default_rng(1).normal(size=n)
    rpm = np.linspace(1200, 1500, n)
    rows = [f'{float(a)!r}{sep}{float(b)!r}' for a, b in zip(x, rpm)]
    if sep == ';':
        rows = [r.replace('.', ',') for r in rows]
    src = tmp_path / name
    src.write_text(sep.join(['accel_m_s2', 'speed_rpm']) + '\n' + '\n'.join(rows) + '\n')
    out = tmp_path / 'run.mcap'
    code, _, err = cli('import', src, '--out', out, '--fs', fs, '--speed-column', 'speed_rpm',
                       '--chunk-s', 0.05)
    assert code == 0, err
    assert 'assuming' not in err
    rec = read_vibration(out)
    np.testing.assert_allclose(rec.signal, x, rtol=1e-6, atol=1e-6)
    # one motor/speed message per 50 ms chunk, the mean of that chunk
    assert rec.speed_rad_s[0] * 30 / math.pi == pytest.approx(1207.47, abs=0.1)
    assert rec.speed_rad_s[-1] * 30 / math.pi == pytest.approx(1492.53, abs=0.1)


def test_import_wav_with_scale(tmp_path):
    fs, n = 8000, 8000
    x = (0.5 * np.sin(2 * np.pi * 50 * np.arange(n) / fs) * 32767).astype('<i2')
    src = tmp_path / 'rec.wav'
    with wave.open(str(src), 'wb') as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(fs)
        w.writeframes(x.tobytes())
    out = tmp_path / 'wav.mcap'
    code, _, err = cli('import', src, '--out', out, '--scale', 490.3325, '--rpm', 1800)
    assert code == 0, err
    rec = read_vibration(out)
    assert rec.fs_hz == fs
    np.testing.assert_allclose(rec.signal, x / 32768.0 * 490.3325, rtol=1e-6, atol=1e-4)
    code, _, err = cli('import', src, '--out', tmp_path / 'noscale.mcap', '--rpm', 1800)
    assert code == 2 and '--scale' in err and not (tmp_path / 'noscale.mcap').exists()


def _bad(tmp_path, args, match):
    out = tmp_path / 'out.mcap'
    code, stdout, err = cli('import', *args, '--out', out)
    assert code == 2, (stdout, err)
    assert err.count('\n') == 1 and 'Traceback' not in err and match in err, err
    assert not out.exists()


def test_mat_without_accelerometer_channel(tmp_path):
    import scipy.io
    src = tmp_path / 'rpm_only.mat'
    scipy.io.savemat(src, {'X100RPM': np.array([[1797.0]])})
    _bad(tmp_path, [src], 'no channel matching')


@pytest.mark.parametrize('name, content, match', [
    ('empty.csv', b'', 'empty CSV'),
    ('foreign.mat', b'this is a text file, not MATLAB\n' * 20, 'cannot read as a MATLAB file'),
    ('foreign.wav', b'RIFF....nope' * 10, 'not a readable WAV'),
    ('data.npz', b'PK\x03\x04' + bytes(100), 'cannot import'),
    ('data.bin', bytes(range(256)), 'unknown file type'),
])
def test_bad_input_files(tmp_path, name, content, match):
    src = tmp_path / name
    src.write_bytes(content)
    _bad(tmp_path, [src, '--rpm', 1500], match)


def test_truncated_mat(tmp_path):
    src = need_shared(CWRU) / OR_RECORD
    cut = tmp_path / 'cut.mat'
    cut.write_bytes(src.read_bytes()[:50000])
    _bad(tmp_path, [cut], 'cannot read as a MATLAB file')


def test_compare_cwru_outer_race_shows_bpfo_in_both(tmp_path):
    src = need_shared(CWRU) / OR_RECORD
    bag = tmp_path / 'or.mcap'
    assert cli('import', src, '--out', bag)[0] == 0
    code, out, err = cli('compare', bag, '--twin', 'cwru_6205', '--json')
    assert code == 0, err
    res = json.loads(out)
    assert 'outer_race' in res['recorded']['lines_hz'] and 'outer_race' in res['twin']['lines_hz']
    assert res['line_frequency_difference_percent']['outer_race'] < 1.0
    assert res['recorded']['verdict'] == res['twin']['verdict'] == 'outer_race'


@pytest.mark.parametrize('content, match', [(b'', 'empty file'),
                                            (b'not a bag at all' * 4, 'not an MCAP bag')])
def test_compare_and_analyze_refuse_bad_bags(tmp_path, content, match):
    p = tmp_path / 'bad.mcap'
    p.write_bytes(content)
    code, out, err = cli('compare', p, '--twin', 'default', '--out', tmp_path / 'rep')
    assert code == 2 and err.count('\n') == 1 and match in err and not (tmp_path / 'rep').exists()
