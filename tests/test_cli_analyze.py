"""`bearing-twin analyze` on every input format, and its error cases (one line, exit 2)."""
import csv
import json
import subprocess
import sys
import wave
from pathlib import Path

import numpy as np
import pytest
import scipy.io

from bearing_twin.analysis.synthetic import impulse_train_signal
from bearing_twin.cli.main import main
from bearing_twin.model.bearing_geometry import bearing_by_designation

FS = 12000.0
SHAFT = 29.95
G = bearing_by_designation('6205')
CWRU = Path(__file__).resolve().parents[1].parent / 'shared' / 'data' / 'cwru'


@pytest.fixture(scope='module')
def outer():
    return impulse_train_signal(FS, 2.0, G, SHAFT, 'outer_race', amplitude=8.0, resonance_hz=3000.0, seed=11)


def _run(capsys, *argv):
    rc = main(['analyze', *map(str, argv)])
    out, err = capsys.readouterr()
    return rc, out, err


def _json(capsys, *argv):
    rc, out, err = _run(capsys, *argv, '--json')
    assert rc == 0, err
    return json.loads(out)


def test_npz_from_simulate(tmp_path, capsys, outer):
    p = tmp_path / 'sim.npz'
    n = outer.signal.size
    np.savez(p, t=np.arange(n) / FS, accel_x=np.zeros(n), accel_y=outer.signal,
             speed=np.full(n, 2 * np.pi * SHAFT), sample_rate_hz=np.array(FS))
    d = _json(capsys, p)
    assert d['verdict'] == 'outer_race'
    assert d['shaft_hz'] == pytest.approx(SHAFT)
    assert d['source']['channel'] == 'accel_y' and d['source']['fs_hz'] == FS
    for key in ('confidence', 'fault_frequencies_hz', 'band_hz', 'indicators', 'velocity_rms_mm_s',
                'iso_zone'):
        assert key in d


def test_csv_with_time_column(tmp_path, capsys, outer):
    p = tmp_path / 'rec.csv'
    with open(p, 'w', newline='') as f:
        w = csv.writer(f)
        w.writerow(['time_s', 'accel_y'])
        for i, v in enumerate(outer.signal):
            w.writerow([f'{i / FS:.9f}', f'{v:.6g}'])
    d = _json(capsys, p, '--rpm', SHAFT * 60)
    assert d['verdict'] == 'outer_race' and d['source']['fs_hz'] == pytest.approx(FS, rel=1e-6)


def test_text_tables_of_other_separators_read_as_csv_does(tmp_path, capsys, outer):
    """Tab-separated columns without a header under a name that is no extension (the IMS bearing
    data's layout, '2004.02.12.10.32.39'), blank-separated .txt, semicolons with decimal commas and a
    byte-order mark (its rate from the time column): the same samples as a CSV, so the same verdict; a
    headerless table's column is chosen by its index."""
    x = np.round(outer.signal, 6)
    noise = np.random.default_rng(3).normal(size=x.size)
    np.savetxt(tmp_path / 'rec.csv', x[:, None], fmt='%.6f', header='accel_y', comments='')
    np.savetxt(tmp_path / '2004.02.12.10.32.39', np.column_stack([noise, x]), fmt='%.6f', delimiter='\t')
    np.savetxt(tmp_path / 'rec.txt', np.column_stack([noise, x]), fmt='%.6f')
    (tmp_path / 'rec_de.csv').write_text('time_s;accel_g\n' + '\n'.join(
        f'{i / FS:.9f};{v:.6f}'.replace('.', ',') for i, v in enumerate(x)), encoding='utf-8-sig')
    ref = _json(capsys, tmp_path / 'rec.csv', '--fs', FS, '--rpm', SHAFT * 60)
    assert ref['verdict'] == 'outer_race'
    for name in ('2004.02.12.10.32.39', 'rec.txt'):
        d = _json(capsys, tmp_path / name, '--fs', FS, '--rpm', SHAFT * 60, '--channel', '1')
        assert {k: v for k, v in d.items() if k != 'source'} == \
            {k: v for k, v in ref.items() if k != 'source'}, name
    d = _json(capsys, tmp_path / 'rec_de.csv', '--rpm', SHAFT * 60)
    assert d['source']['fs_hz'] == pytest.approx(FS, rel=1e-9) and d['source']['channel'] == 'accel_g'
    assert d['verdict'] == ref['verdict'] and d['confidence'] == pytest.approx(ref['confidence'], abs=1e-3)
    rc, _, err = _run(capsys, tmp_path / 'rec.txt', '--fs', FS, '--rpm', SHAFT * 60)
    assert rc == 2 and 'column index' in err and len(err.strip().splitlines()) == 1


def test_wav_needs_rpm_and_reads_its_rate(tmp_path, capsys, outer):
    p = tmp_path / 'rec.wav'
    pcm = np.round(outer.signal / np.abs(outer.signal).max() * 30000).astype('<i2')
    with wave.open(str(p), 'wb') as w:
        w.setnchannels(1), w.setsampwidth(2), w.setframerate(int(FS))
        w.writeframes(pcm.tobytes())
    rc, _, err = _run(capsys, p)
    assert rc == 2 and '--rpm' in err and len(err.strip().splitlines()) == 1
    d = _json(capsys, p, '--rpm', SHAFT * 60)
    assert d['verdict'] == 'outer_race' and d['source']['fs_hz'] == FS


def test_wav_of_24_bit_and_float_samples(tmp_path, capsys, outer):
    """A recorder's 24-bit PCM (two channels, the signal on the second) and a 32-bit IEEE-float WAV
    read at full scale +-1, sample for sample, and give the verdict of the 16-bit file."""
    from scipy.io import wavfile
    from bearing_twin.io.recordings import load_signal
    x = outer.signal / np.abs(outer.signal).max() * 0.9
    v = np.round(x * 2 ** 23).astype('<i4')
    frames = np.stack([np.full_like(v, -2 ** 23), v], axis=1).reshape(-1)
    p24 = tmp_path / 'rec24.wav'
    with wave.open(str(p24), 'wb') as w:
        w.setnchannels(2), w.setsampwidth(3), w.setframerate(int(FS))
        w.writeframes(b''.join(int(s).to_bytes(4, 'little', signed=True)[:3] for s in frames))
    rec = load_signal(p24, channel='1', rpm=SHAFT * 60)
    assert np.array_equal(rec.signal, v / 2 ** 23)
    assert np.all(load_signal(p24, channel='0', rpm=SHAFT * 60).signal == -1.0)
    pf = tmp_path / 'recf.wav'
    wavfile.write(pf, int(FS), x.astype(np.float32))
    rec = load_signal(pf, rpm=SHAFT * 60)
    assert rec.fs_hz == FS and np.array_equal(rec.signal, x.astype(np.float32).astype(float))
    for p, extra in ((p24, ['--channel', '1']), (pf, [])):
        assert _json(capsys, p, '--rpm', SHAFT * 60, *extra)['verdict'] == 'outer_race'


def test_mat_in_cwru_layout(tmp_path, capsys, outer):
    p = tmp_path / 'X999.mat'
    scipy.io.savemat(p, {'X999_DE_time': (outer.signal / 9.80665)[:, None],
                         'X999_FE_time': np.zeros((outer.signal.size, 1)),
                         'X999RPM': np.array([[SHAFT * 60]])})
    d = _json(capsys, p, '--fs', FS)
    assert d['verdict'] == 'outer_race' and d['source']['channel'] == 'X999_DE_time'
    rc, out, _ = _run(capsys, p, '--fs', FS)
    assert rc == 0 and 'verdict: outer_race' in out


def test_mat_with_structs_as_the_mfpt_and_paderborn_data_store_them(tmp_path, capsys):
    """The MFPT Society's files hold the signal in a struct (bearing.gs in g, its sampling rate in
    bearing.sr, the shaft rate in Hz in bearing.rate);
    the Paderborn bearing data in struct arrays whose elements carry a Name and a Data field. The
    signal is found by its field's name (the only series is taken), the rate read where the struct
    states it; of several series one is chosen with --channel by its name."""
    from bearing_twin.model.bearing_geometry import BearingGeometry
    mfpt = BearingGeometry(8, 0.235 * 0.0254, 1.245 * 0.0254)
    fs = 48828.0
    sig = impulse_train_signal(fs, 1.0, mfpt, 25.0, 'outer_race', amplitude=8.0, resonance_hz=3000.0, seed=3)
    p = tmp_path / 'OuterRaceFault_1.mat'
    scipy.io.savemat(p, {'bearing': {'gs': (sig.signal / 9.80665)[:, None], 'sr': fs, 'rate': 25.0,
                                     'load': 270.0}})
    d = _json(capsys, p, '--geometry', '8,5.969,31.623,0', '--rpm', 1500)
    assert d['source']['channel'] == 'bearing.gs' and d['source']['fs_hz'] == fs
    assert d['verdict'] == 'outer_race'
    d = _json(capsys, p, '--geometry', '8,5.969,31.623,0')    # the shaft rate: bearing.rate, in Hz
    assert d['shaft_speed']['given_hz'] == 25.0 and d['verdict'] == 'outer_race'

    y = np.zeros((1, 2), dtype=[('Name', 'O'), ('Type', 'O'), ('Data', 'O')])
    y[0, 0] = ('phase_current_1', 'Electric', np.zeros((1, sig.signal.size)))
    y[0, 1] = ('vibration_1', 'Mechanic', (sig.signal / 9.80665)[None, :])
    p = tmp_path / 'N15_M07_F10_KA01_1.mat'
    scipy.io.savemat(p, {'N15_M07_F10_KA01_1': {'Info': 'test rig', 'Y': y}})
    rc, _, err = _run(capsys, p, '--fs', fs, '--rpm', 1500)
    assert rc == 2 and 'N15_M07_F10_KA01_1.Y.vibration_1' in err and len(err.strip().splitlines()) == 1
    d = _json(capsys, p, '--fs', fs, '--rpm', 1500, '--channel', 'vibration_1',
              '--geometry', '8,5.969,31.623,0')
    assert d['source']['channel'] == 'N15_M07_F10_KA01_1.Y.vibration_1'
    assert d['verdict'] == 'outer_race'


@pytest.mark.skipif(not CWRU.is_dir(), reason=f'CWRU data not found at {CWRU}')
@pytest.mark.slow
def test_real_cwru_file_rate_and_speed_from_file(capsys):
    d = _json(capsys, CWRU / 'OR021@6_0.mat')
    assert d['verdict'] == 'outer_race'
    # the speed read from the shaft comb agrees with the file's RPM variable
    assert d['source']['fs_hz'] == 12000.0 and d['shaft_hz'] == pytest.approx(1796 / 60, rel=1e-3)
    assert d['shaft_speed']['given_hz'] == pytest.approx(1796 / 60) and d['shaft_speed']['refined']
    d = _json(capsys, CWRU / 'Normal_0.mat')          # 48 kHz, inferred from the shaft lines
    assert d['source']['fs_hz'] == 48000.0 and d['verdict'] == 'healthy'


@pytest.mark.skipif(not CWRU.is_dir(), reason=f'CWRU data not found at {CWRU}')
def test_cwru_file_without_rpm_needs_one(capsys):
    rc, _, err = _run(capsys, CWRU / 'B028_0.mat')
    assert rc == 2 and len(err.strip().splitlines()) == 1
    d = _json(capsys, CWRU / 'B028_0.mat', '--rpm', 1797)
    assert d['verdict'] == 'rolling_element'


def _bad(tmp_path, outer):
    n = outer.signal.size
    cases = {}
    cases['missing file'] = ([tmp_path / 'nope.mat'], 'no such file')
    p = tmp_path / 'nochan.npz'
    np.savez(p, t=np.arange(n) / FS, current_a=np.zeros(n), sample_rate_hz=np.array(FS))
    cases['no usable channel'] = ([p, '--rpm', 1800], "no 1-D array 'accel_y'")
    p = tmp_path / 'nofs.csv'
    p.write_text('accel_y\n' + '\n'.join(f'{v:.5g}' for v in outer.signal[:5000]))
    cases['unknown sampling rate'] = ([p, '--rpm', 1800], 'sampling rate')
    good = tmp_path / 'good.mat'
    scipy.io.savemat(good, {'X1_DE_time': outer.signal[:, None]})
    p = tmp_path / 'trunc.mat'
    p.write_bytes(good.read_bytes()[:len(good.read_bytes()) // 2])
    cases['truncated file'] = ([p, '--fs', FS, '--rpm', 1800], 'cannot read')
    p = tmp_path / 'short.npz'
    np.savez(p, accel_y=outer.signal[:1200], sample_rate_hz=np.array(FS))
    cases['too short'] = ([p, '--rpm', 1800], 'shorter than')
    cases['bad geometry'] = ([good, '--fs', FS, '--rpm', 1800, '--geometry', '9,7.9'], 'geometry')
    cases['bad pfa'] = ([good, '--fs', FS, '--rpm', 1800, '--pfa', 0.9], '--pfa=0.9')
    cases['bad supply'] = ([good, '--fs', FS, '--rpm', 1800, '--supply-hz', -50], '--supply-hz=-50')
    (tmp_path / 'x.bin').write_bytes(bytes(range(256)) * 4)
    cases['unknown type'] = ([tmp_path / 'x.bin'], 'unknown file type')
    return cases


@pytest.mark.parametrize('case', ['missing file', 'no usable channel', 'unknown sampling rate',
                                  'truncated file', 'too short', 'bad geometry', 'bad pfa', 'bad supply',
                                  'unknown type'])
def test_bad_input_gives_one_line_and_exit_2(tmp_path, capsys, outer, case):
    argv, text = _bad(tmp_path, outer)[case]
    rc, out, err = _run(capsys, *argv)
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('bearing-twin analyze: error:'), err
    assert text in lines[0]
    assert 'Traceback' not in err


def test_pfa_sets_the_threshold_and_supply_hz_the_electrical_lines_looked_for(tmp_path, capsys):
    """--pfa 1e-6: each family needs -log10(1e-6 / 3) = 6.5 decades; --supply-hz 50 on a record whose
    envelope carries 60 Hz electrical lines, at a speed (1528 rpm) that puts a 6205's 2 x BSF on 120 Hz:
    they are not looked for, with the default they are read and set aside."""
    shaft = 120.0 / (2 * G.orders()['bsf'])
    fault = impulse_train_signal(FS, 2.0, G, shaft, 'outer_race', amplitude=8.0, resonance_hz=3000.0, seed=11)
    n = fault.signal.size
    t = np.arange(n) / FS
    x = fault.signal * (1 + 0.2 * np.cos(2 * np.pi * 120.0 * t))
    p = tmp_path / 'rec.npz'
    np.savez(p, accel_y=x, speed=np.full(n, 2 * np.pi * shaft), sample_rate_hz=np.array(FS))
    d = _json(capsys, p, '--pfa', 1e-6)
    assert d['details']['threshold_decades'] == pytest.approx(-np.log10(1e-6 / 3), abs=1e-3)
    assert d['verdict'] == 'outer_race'
    read = [c['electrical_hz'] for c in d['details']['candidates']]
    assert any(abs(f - 60.0) < 0.1 for f in read)
    d = _json(capsys, p, '--supply-hz', 50)
    assert all(c['electrical_hz'] == 0.0 for c in d['details']['candidates'])
    assert d['verdict'] == 'outer_race'


@pytest.mark.slow
def test_console_script_exit_status(tmp_path):
    r = subprocess.run([sys.executable, '-m', 'bearing_twin', 'analyze', str(tmp_path / 'none.wav')],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and 'Traceback' not in r.stderr and len(r.stderr.strip().splitlines()) == 1
