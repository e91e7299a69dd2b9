"""The shaft's rotating unbalance: a force U omega^2 turning with the shaft, what it does to the bearing
and to an outer-race fault's impacts, and both integrators agreeing on it."""
import math

import numpy as np
import pytest
from scipy.signal import butter, hilbert, sosfiltfilt

from bearing_twin.errors import UserError
from bearing_twin.model.bearing_geometry import fault_frequencies
from bearing_twin.model.config import load_config
from bearing_twin.model.reference import fast_run, reference_run, relative_l2
from bearing_twin.model.twin import GRAVITY_M_S2, Twin


def _whirl(rpm, unbalance):
    """The ring's displacement line at the shaft frequency (complex x and y amplitudes, m)."""
    cfg = load_config('healthy', overrides=[f'operating.unbalance_kg_m={unbalance}',
                                            f'operating.speed_setpoint_rpm={rpm}'])
    twin = Twin(cfg)
    fs = cfg.sample_rate_hz
    twin.advance(int(0.1 * fs))                 # the start of the force's transient dies out
    out = twin.advance(int(fs))
    fr = out['speed'].mean() / (2 * math.pi)
    n = int(math.floor(fr) / fr * fs)          # whole revolutions
    t = np.arange(n) / fs
    ref = np.exp(-2j * math.pi * fr * t)
    return tuple(2 * np.mean((out[k][:n] - out[k][:n].mean()) * ref) for k in ('disp_x', 'disp_y'))


def test_the_whirl_grows_with_the_force_u_omega_squared_and_turns_with_the_shaft():
    x1, y1 = _whirl(1500, 5e-4)
    x2, y2 = _whirl(1500, 1e-3)
    x3, y3 = _whirl(3000, 2.5e-4)      # the force of (1500 rpm, 1e-3): U omega^2
    none = _whirl(1500, 0.0)
    # the shaft line stands out of the healthy twin's by orders of magnitude; far below the structure's
    # modes the response is the force's: twice the unbalance twice the whirl, a quarter of it at twice
    # the speed the same whirl
    assert abs(x1) > 100 * abs(none[0]) and abs(y1) > 100 * abs(none[1])
    assert abs(x2) / abs(x1) == pytest.approx(2.0, rel=0.03)
    assert abs(y2) / abs(y1) == pytest.approx(2.0, rel=0.03)
    assert abs(x3) / abs(x2) == pytest.approx(1.0, rel=0.05)
    assert abs(y3) / abs(y2) == pytest.approx(1.0, rel=0.05)
    # forward whirl: the force points along the shaft's angle, y a quarter turn behind x
    assert np.degrees(np.angle(y2 / x2)) == pytest.approx(-90.0, abs=3.0)


def _envelope_lines(unbalance):
    cfg = load_config('cwru_6205', overrides=[f'operating.unbalance_kg_m={unbalance}',
                                              'simulation.sample_rate_hz=20000',
                                              'simulation.bearing_substeps=10'])
    out = Twin(cfg).advance(int(2 * cfg.sample_rate_hz))
    fs = cfg.sample_rate_hz
    fr = out['speed'].mean() / (2 * math.pi)
    bpfo = fault_frequencies(cfg.geometry, fr)['bpfo']
    sos = butter(4, [2000, 8000], 'bandpass', fs=fs, output='sos')
    env = np.abs(hilbert(sosfiltfilt(sos, out['accel_raw_y']))) ** 2
    spec = np.abs(np.fft.rfft((env - env.mean()) * np.hanning(env.size)))
    f = np.fft.rfftfreq(env.size, 1 / fs)

    def at(freq):
        i = int(np.argmin(np.abs(f - freq)))
        return spec[i - 2:i + 3].max()
    static = cfg.structure.shaft_mass_kg * GRAVITY_M_S2
    return at(bpfo), (at(bpfo - fr) + at(bpfo + fr)) / 2, unbalance * (2 * math.pi * fr) ** 2 / static


@pytest.mark.slow
def test_a_rotating_force_modulates_the_outer_race_impacts_at_the_shaft_speed():
    """The spall sits still in the load zone; a force turning with the shaft loads it more once per
    revolution: the envelope's BPFO line gets sidebands at +-fr, which a steady load does not make."""
    carrier0, side0, _ = _envelope_lines(0.0)
    carrier, side, ratio = _envelope_lines(4e-3)
    assert 2 < ratio < 8                               # a force of a few static loads
    assert side / carrier > 4 * side0 / carrier0
    assert side / carrier > 0.2


def test_both_integrators_agree_with_an_unbalance():
    cfg = load_config('default', overrides=['operating.unbalance_kg_m=1e-3'])
    n = 2500                                            # 50 ms at 50 kHz
    fast = fast_run(cfg, n, substeps=8)
    ref = reference_run(cfg, n, n_ref=50)
    assert relative_l2(fast['accel_y'], ref['accel_y']) < 0.01
    assert relative_l2(fast['accel_x'], ref['accel_x']) < 0.01
    without = reference_run(load_config('default'), n, n_ref=50)
    assert relative_l2(without['accel_x'], ref['accel_x']) > 0.05      # the force does show


@pytest.mark.parametrize('value', [-1e-3, 0.5, float('nan')])
def test_an_impossible_unbalance_is_refused(value):
    with pytest.raises(UserError, match='operating.unbalance_kg_m'):
        load_config('default', overrides=[f'operating.unbalance_kg_m={value}'])
