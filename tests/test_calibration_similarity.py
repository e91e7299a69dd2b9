"""The envelope-spectrum similarity compare reports: two records of one process score as alike, a
different fault does not, whatever the random floor and a speed difference below the record's
resolution do to the spectra bin by bin."""
import math

import numpy as np
import pytest

from bearing_twin.analysis.detector import DetectorSettings, diagnose
from bearing_twin.analysis.envelope import squared_envelope_spectrum
from bearing_twin.calibration import features as F
from bearing_twin.calibration.fit import _fault_entry, simulate, synthesize, twin_data
from bearing_twin.model.config import load_config
from bearing_twin.model.transmission import BackgroundParams, Mode, PathParams

FS = 12000.0
SHAFT_HZ = 1796 / 60
PATH = PathParams(direct_gain=2.0, modes=(Mode(2600.0, 0.04, 300.0), Mode(3700.0, 0.06, 150.0)))
BG = BackgroundParams(shaft_lines_m_s2=(0.08, 0.03), supply_lines_m_s2=(),
                      band_centres_hz=(630.957, 1584.893, 3981.072), band_rms_m_s2=(0.1, 0.12, 0.06))
RESOLUTION_BINS = DetectorSettings().resolution_bins


def _diagnosis(location, seed, shaft_hz=SHAFT_HZ, seconds=4.0):
    data = twin_data('6205', shaft_hz, FS, _fault_entry(location, 'parabolic', 0.3e-3, 270.0, 1.0))
    data['simulation']['seed'] = seed
    sim = simulate(data, seconds)
    y = synthesize(sim, PATH, BG, FS)
    return diagnose(y, FS, float(np.mean(sim['speed'])) / (2 * math.pi), load_config(data=data).geometry)


@pytest.fixture(scope='module')
def outer():
    return _diagnosis('outer_race', 0)


def test_two_noise_floors_agree_bin_by_bin_only_to_pi_over_4():
    """The squared envelope of Gaussian noise has an exponential power spectrum in every bin however
    long the record: two independent records' amplitude spectra have a cosine of E[a]^2/E[a^2] = pi/4.
    Averaged over the detector's resolution (here 30 bins) they agree to within a few per cent."""
    rng = np.random.default_rng(3)
    spectra = [squared_envelope_spectrum(rng.standard_normal(int(10 * FS)), FS, (2000.0, 4000.0), 900.0)
               for _ in range(2)]
    (f1, a1), (f2, a2) = spectra
    assert F.spectrum_similarity(f1, a1, f2, a2) == pytest.approx(math.pi / 4, abs=0.02)
    assert F.spectrum_similarity(f1, a1, f2, a2, resolution_hz=3.0) > 0.97


def test_the_same_fault_with_another_seed_and_speed_is_alike_and_another_fault_is_not(outer):
    """The twin against itself with another seed (another floor, other impacts' depths) and 0.05 %
    faster (the 20th BPFO harmonic a bin away): >= 0.95, though bin by bin it is below 0.9; an
    inner-race fault seen through the same path scores far lower (measured 0.97, 0.97, 0.84 and 0.67)."""
    same = _diagnosis('outer_race', 1)
    faster = _diagnosis('outer_race', 2, SHAFT_HZ * 1.0005)
    inner = _diagnosis('inner_race', 1)
    assert outer.verdict == same.verdict == faster.verdict == 'outer_race' and inner.verdict == 'inner_race'
    s_same = F.envelope_similarity(outer, same, RESOLUTION_BINS)
    s_faster = F.envelope_similarity(outer, faster, RESOLUTION_BINS)
    s_inner = F.envelope_similarity(outer, inner, RESOLUTION_BINS)
    raw = F.spectrum_similarity(*outer.spectrum, *same.spectrum)
    print(f'same {s_same:.3f}, faster {s_faster:.3f}, bin by bin {raw:.3f}, inner race {s_inner:.3f}')
    assert s_same >= 0.95 and s_faster >= 0.95
    assert raw < 0.9
    assert s_inner < s_same - 0.2
