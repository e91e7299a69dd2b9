"""The vibration the model produces carries each fault's signature at the right frequency (paper Sec. 4,
Figs 18-20; docs/model.md on Eq. 50): two speeds, both geometries, through the default (noisy) sensor."""
import math

import numpy as np
import pytest

from bearing_twin.model.bearing_geometry import fault_frequencies
from physics_helpers import line_amplitude, line_db, simulate, squared_envelope_spectrum, strongest_line

pytestmark = pytest.mark.slow          # 16 runs of 4 simulated seconds each

BAND_HZ = (10000.0, 20000.0)       # around the 15 kHz structural resonance
CASES = [(b, rpm) for b in ('6203_paper', '6205') for rpm in (600, 1500)]
# The ball unloads at the spall's entry and strikes at its exit, a time tau apart: the envelope spectrum
# carries a second lobe around 1/tau (the ball's transit time across the spall). For a 1 mm spall on the
# 6203's outer race 1/tau = 441 Hz at 600 rpm, inside 5-500 Hz, where its harmonics of BPFO can top the
# fundamental; from 900 rpm (661 Hz) on it lies above the band the "strongest line" test looks at.
OUTER_CASES = [(b, rpm) for b in ('6203_paper', '6205') for rpm in (900, 1500)]


def _spectrum(bearing, rpm, location):
    faults = '[]' if location is None else \
        f'[{{location: {location}, shape: parabolic, length_mm: 1.0, angle_deg: 270}}]'
    twin, out = simulate('default', 4.0, [f'bearing={bearing}', f'operating.speed_setpoint_rpm={rpm}',
                                          f'faults={faults}'])
    ff = fault_frequencies(twin.geometry, float(np.mean(out['speed'])) / (2 * math.pi))
    freq, spec = squared_envelope_spectrum(out['accel_y'], twin.sample_rate_hz, BAND_HZ)
    _, flat = squared_envelope_spectrum(out['accel_y'], twin.sample_rate_hz, BAND_HZ, 'flattop')
    return freq, spec, flat, ff


@pytest.mark.parametrize('bearing, rpm', OUTER_CASES)
def test_outer_race_spall_peaks_at_bpfo_with_harmonics(bearing, rpm):
    freq, spec, flat, ff = _spectrum(bearing, rpm, 'outer_race')
    top = strongest_line(freq, flat, 5.0, 500.0)
    assert abs(top / ff['bpfo'] - 1) < 0.015
    for k in (2, 3):
        db, found = line_db(freq, spec, k * ff['bpfo'])
        assert db > 15.0, f'{k} x BPFO only {db:.1f} dB over the floor'


@pytest.mark.parametrize('bearing, rpm', CASES)
def test_inner_race_spall_shows_bpfi_and_shaft_sidebands(bearing, rpm):
    freq, spec, flat, ff = _spectrum(bearing, rpm, 'inner_race')
    db, found = line_db(freq, spec, ff['bpfi'])
    assert db > 15.0 and abs(found / ff['bpfi'] - 1) < 0.015
    for side in (ff['bpfi'] - ff['shaft'], ff['bpfi'] + ff['shaft']):
        assert line_db(freq, spec, side)[0] > 10.0
    # BPFI, not the outer-race line, is the inner race's signature
    assert line_amplitude(freq, flat, ff['bpfi']) > line_amplitude(freq, flat, ff['bpfo'])


@pytest.mark.parametrize('bearing, rpm', CASES)
def test_rolling_element_spall_shows_twice_bsf(bearing, rpm):
    freq, spec, flat, ff = _spectrum(bearing, rpm, 'rolling_element')
    db, found = line_db(freq, spec, 2 * ff['bsf'])
    assert db > 15.0 and abs(found / (2 * ff['bsf']) - 1) < 0.015
    # carried around at cage speed: FTF sidebands
    assert max(line_db(freq, spec, 2 * ff['bsf'] + s * ff['ftf'], tol=0.01)[0] for s in (-1, 1)) > 10.0


@pytest.mark.parametrize('bearing, rpm', CASES)
def test_healthy_bearing_has_no_fault_line(bearing, rpm):
    freq, spec, flat, ff = _spectrum(bearing, rpm, None)
    for name, f in (('bpfo', ff['bpfo']), ('bpfi', ff['bpfi']), ('2bsf', 2 * ff['bsf'])):
        assert line_db(freq, spec, f)[0] < 10.0, name
