"""Faults whose answer is known, in a real machine's healthy vibration: impulse trains of each fault type
added to one-second windows of the CWRU drive end's healthy record (48 kHz, ../shared/data/cwru), read
at its own rate and decimated to 12 kHz, the two rates of the CWRU drive-end data; and the bare windows
stay healthy at both."""
from pathlib import Path

import pytest
from scipy.signal import resample_poly

from bearing_twin.analysis.detector import diagnose
from bearing_twin.analysis.synthetic import impulse_train_signal
from bearing_twin.io.recordings import load_signal
from bearing_twin.model.bearing_geometry import bearing_by_designation

NORMAL = Path(__file__).resolve().parents[1].parent / 'shared' / 'data' / 'cwru' / 'Normal_0.mat'
pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(not NORMAL.is_file(), reason=f'CWRU healthy record not found at {NORMAL}')]

FS, RPM, WINDOWS = 48000.0, 1796.0, 4
G = bearing_by_designation('6205')


@pytest.fixture(scope='module')
def windows():
    x = load_signal(NORMAL, fs=FS, rpm=RPM).signal
    n = int(FS)
    assert x.size >= WINDOWS * n
    return [x[k * n:(k + 1) * n] for k in range(WINDOWS)]


def _both_rates(x):
    return (diagnose(x, FS, RPM / 60, G), diagnose(resample_poly(x, 1, 4), FS / 4, RPM / 60, G))


@pytest.mark.parametrize('fault', ['outer_race', 'inner_race', 'rolling_element'])
def test_a_fault_in_a_real_healthy_background_is_located_at_48_and_12_khz(windows, fault):
    """Impacts of 1 m/s^2 peak ringing a 3.2 kHz resonance (where the CWRU drive end's fault bands
    lie), against the record's 0.7 m/s^2 RMS: located in every window at both rates."""
    for k, bg in enumerate(windows):
        s = impulse_train_signal(FS, 1.0, G, RPM / 60, fault, amplitude=1.0, resonance_hz=3200.0,
                                 noise_rms=0.0, tones=(), seed=k)
        for rate, d in zip(('48 kHz', '12 kHz'), _both_rates(bg + s.signal)):
            assert d.verdict == fault, (k, rate, d.details['evidence'])


def test_the_bare_windows_are_healthy_at_both_rates(windows):
    for k, bg in enumerate(windows):
        assert [d.verdict for d in _both_rates(bg)] == ['healthy', 'healthy'], k
