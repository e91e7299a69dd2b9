"""Verdict on a vibration record: healthy, outer_race, inner_race, rolling_element or unclear.

Pipeline (one fixed set of settings for every input):
1. order tracking (angular resampling) when a speed signal is given and the speed varies; otherwise
   the given speed is checked against the record's own shaft comb (shaft_speed), which replaces it
   where the given figure is off;
2. two whitened versions of the signal: cepstrum pre-whitening over the whole band (Randall &
   Antoni 2011), and the linear-prediction residual filtered to the band of largest spectral
   kurtosis (fast kurtogram, Antoni 2007);
3. the squared-envelope spectrum (SES) of each, and the evidence of every fault family in it
   (indicators.family_evidence);
4. the spectrum with the strongest evidence decides: a fault only where one family's fundamental
   and harmonics stand clearly above the floor and above every other family; 'healthy' where no family
   has evidence; 'unclear' in between or where two families compete.
"""
from dataclasses import dataclass, field
import math

import numpy as np

from bearing_twin.model.bearing_geometry import fault_frequencies
from bearing_twin.analysis.envelope import band_squared_envelope_spectra, squared_envelope_spectrum
from bearing_twin.analysis.indicators import FAULT_TYPES, family_evidence
from bearing_twin.analysis.kurtogram import fast_kurtogram
from bearing_twin.analysis.order_tracking import angular_resample
from bearing_twin.analysis.prewhitening import cepstrum_prewhiten, lpc_residual
from bearing_twin.analysis.shaft_speed import refine_shaft_speed
from bearing_twin.analysis.velocity import iso_zone, load_zone_table, velocity_rms_mm_s
from bearing_twin.errors import UserError
from bearing_twin.model.validation import check_int, check_number

VERDICTS = ('healthy', 'outer_race', 'inner_race', 'rolling_element', 'unclear')


@dataclass(frozen=True)
class DetectorSettings:
    n_harmonics: int = 4                  # harmonics of each fault frequency examined
    slip_fraction: float = 0.02           # the fundamental may sit this far from kinematic on the
                                          # side slip moves it (indicators.slip_window; 1-2 %)
    speed_tolerance_fraction: float = 0.01    # ... and this far on the other side (speed error left
                                          # after shaft_speed, contact angle: CWRU's BPFO sits +0.3 %;
                                          # wider, the 2xBSF window catches BPFO + 3 FTF at +1.4 %)
    harmonic_tolerance_fraction: float = 0.004   # search half-width around k x found fundamental
    ambiguity_fraction: float = 0.01      # harmonics this close to another family's line do not count
    floor_half_width_orders: float = 0.5  # local floor: median over +- this many shaft orders
    line_db: float = 10.0                 # a line counts from this height over the floor
    sideband_db: float = 8.0              # a sideband counts from this height
    fault_score: float = 12.0             # score at which a family is a fault
    confidence_scale: float = 30.0        # score giving confidence 1 - 1/e before the margin factor
    healthy_score: float = 4.0            # below this for every family: healthy
    dominance: float = 2.0                # winner's score / runner-up's score needed for a verdict
    band_sum_lowest_hz: float = 1000.0    # the band-sum bands start here: below it shaft, electrical
                                          # and gear harmonics, not resonances rung by impacts
    band_sum_octaves: float = 2.0 / 3.0   # width of each band-sum band (stepped by half of it)
    band_sum_consistent_fraction: float = 0.5   # a band-sum verdict seen in fewer bands than this
                                          # fraction has its confidence scaled down in proportion
    kurtogram_max_level: int = 6
    kurtogram_top_fraction: float = 0.9   # bands above this fraction of Nyquist are not candidates
    max_envelope_orders: float = 30.0     # SES kept up to this many shaft orders
    resolution_bins: float = 4.0          # min(FTF, shaft) must span this many SES bins
    speed_variation_limit: float = 0.005  # (max-min)/mean speed above which order tracking is used
    speed_search_fraction: float = 0.03   # the shaft combs are searched this far around the given speed
                                          # (an induction motor's slip; 0: the given speed is used as is)
    speed_support_fraction: float = 0.5   # the envelope's comb at the spectrum's speed, as a fraction of
                                          # its best, needed to correct it (shaft_speed.refine_shaft_speed)
    velocity_band_hz: tuple = (10.0, 1000.0)
    machine_group: str = 'group2_rigid'   # ISO 20816-3 group of msg_config/params/iso20816.yaml

    def __post_init__(self):
        for name, lo, hi in _SETTING_RANGES:
            check_number('detector.' + name, getattr(self, name), lo, hi)
        for name in ('n_harmonics', 'kurtogram_max_level'):
            check_int('detector.' + name, getattr(self, name), 1, 12)
        lo, hi = (check_number('detector.velocity_band_hz', f, 0.1, 1e5) for f in self.velocity_band_hz)
        if lo >= hi:
            raise UserError(f'detector.velocity_band_hz={self.velocity_band_hz!r}: lower edge must be below '
                            'the upper')
        groups = load_zone_table().get('groups', {})
        if self.machine_group not in groups:
            raise UserError(f'detector.machine_group={self.machine_group!r}: must be one of '
                            f'{", ".join(sorted(groups))}')


# (setting, lowest, highest) allowed: the ranges in which the detector's logic means something
_SETTING_RANGES = (
    ('slip_fraction', 0.0, 0.1), ('speed_tolerance_fraction', 0.0, 0.1),
    ('harmonic_tolerance_fraction', 0.0, 0.05), ('ambiguity_fraction', 0.0, 0.1),
    ('floor_half_width_orders', 0.05, 5.0), ('line_db', 0.0, 60.0), ('sideband_db', 0.0, 60.0),
    ('fault_score', 0.0, 1e4), ('confidence_scale', 1e-3, 1e4), ('healthy_score', 0.0, 1e4),
    ('dominance', 1.0, 100.0), ('band_sum_lowest_hz', 0.0, 1e5), ('band_sum_octaves', 0.05, 4.0),
    ('band_sum_consistent_fraction', 0.0, 1.0), ('kurtogram_top_fraction', 0.1, 1.0),
    ('max_envelope_orders', 1.0, 1000.0), ('resolution_bins', 1.0, 100.0),
    ('speed_variation_limit', 0.0, 1.0), ('speed_search_fraction', 0.0, 0.2),
    ('speed_support_fraction', 0.0, 1.0))


@dataclass
class Diagnosis:
    verdict: str
    confidence: float
    shaft_hz: float
    fault_frequencies_hz: dict
    band_hz: tuple
    spectrum: tuple
    indicators: dict
    velocity_rms_mm_s: float
    iso_zone: str
    scores: dict = field(default_factory=dict)
    details: dict = field(default_factory=dict)

    def to_dict(self):
        return {'verdict': self.verdict, 'confidence': round(float(self.confidence), 4),
                'shaft_hz': float(self.shaft_hz),
                'shaft_speed': self.details.get('speed'),
                'fault_frequencies_hz': {k: float(self.fault_frequencies_hz[k])
                                         for k in ('bpfo', 'bpfi', 'bsf', 'ftf')},
                'band_hz': [float(self.band_hz[0]), float(self.band_hz[1])],
                'indicators': self.indicators,
                'velocity_rms_mm_s': round(float(self.velocity_rms_mm_s), 4),
                'iso_zone': self.iso_zone,
                'details': self.details}


def minimum_duration_s(shaft_hz, geometry, settings=DetectorSettings()):
    """Shortest window (s) whose envelope-spectrum resolution separates the sidebands at that speed.

    The smallest spacing the detector must resolve is min(FTF, shaft frequency) (the rolling-element
    and inner-race sidebands); it must span settings.resolution_bins bins of 1/T.
    """
    if not shaft_hz or shaft_hz <= 0:
        raise ValueError(f'shaft frequency {shaft_hz!r} Hz must be positive')
    ff = fault_frequencies(geometry, shaft_hz)
    return settings.resolution_bins / min(ff['ftf'], shaft_hz)


def diagnose(signal, fs_hz, shaft_hz, geometry, settings=DetectorSettings(), speed_signal=None):
    """Diagnose one record.

    Parameters: signal (1-D acceleration, m/s^2), fs_hz, shaft_hz (mean shaft frequency; may be None
    when speed_signal is given), geometry (BearingGeometry), settings, speed_signal (optional shaft
    speed at each sample in rad/s, the twin's `speed`: used for order tracking when it varies).
    Raises ValueError when the record is shorter than minimum_duration_s.
    """
    x = np.asarray(signal, dtype=float).ravel()
    if not np.isfinite(fs_hz) or fs_hz <= 0:
        raise ValueError(f'sampling rate {fs_hz!r} Hz must be positive')
    if x.size < 16 or not np.all(np.isfinite(x)):
        raise ValueError('signal must hold at least 16 finite samples')
    details = {'order_tracked': False}
    velocity = velocity_rms_mm_s(x, fs_hz, settings.velocity_band_hz)
    fs_an = fs_hz
    if speed_signal is not None:
        w = np.asarray(speed_signal, dtype=float).ravel()
        if w.shape != x.shape or not np.all(w > 0):
            raise ValueError('speed_signal must have one positive value (rad/s) per sample')
        mean_w = float(np.mean(w))
        shaft_hz = shaft_hz or mean_w / (2 * np.pi)
        if (w.max() - w.min()) / mean_w > settings.speed_variation_limit:
            x, spr, shaft_hz = angular_resample(x, fs_hz, w)
            fs_an = spr * shaft_hz
            details['order_tracked'] = True
    if not shaft_hz or shaft_hz <= 0:
        raise ValueError('shaft frequency unknown: give shaft_hz or speed_signal')
    need = minimum_duration_s(shaft_hz, geometry, settings)
    if x.size / fs_an < need:
        raise ValueError(f'record of {x.size / fs_an:.3f} s is shorter than the {need:.3f} s needed '
                         f'to resolve the sidebands at {shaft_hz * 60:.0f} rpm')
    y = cepstrum_prewhiten(x, fs_an)
    if not details['order_tracked']:
        # Order tracking measured the speed sample by sample; a single given figure may be nominal.
        est = _refine_speed(x, y, fs_an, shaft_hz, settings)
        shaft_hz = est.used_hz
        details['speed'] = est.to_dict()
    ff = fault_frequencies(geometry, shaft_hz)
    max_f = min(settings.max_envelope_orders * shaft_hz, fs_an / 2)

    candidates = []
    candidates.append(('cepstrum_prewhitened_full_band', (0.0, fs_an / 2), y))
    r = lpc_residual(x, fs_an)
    kg = _kurtogram_band(r, fs_an, ff, settings)
    candidates.append(('lpc_residual_kurtogram_band', kg.band_hz, r))
    details['kurtogram'] = {'band_hz': list(kg.band_hz), 'kurtosis': round(kg.kurtosis, 3)}

    best = None
    for name, band, sig in candidates:
        f, a = squared_envelope_spectrum(sig, fs_an, None if band == (0.0, fs_an / 2) else band, max_f)
        ev = family_evidence(f, a, geometry, shaft_hz, settings)
        scores = {t: ev[t].score for t in FAULT_TYPES}
        top = max(scores.values())
        details.setdefault('candidates', []).append(
            {'method': name, 'band_hz': [float(band[0]), float(band[1])],
             'scores': {k: round(v, 2) for k, v in scores.items()}})
        if best is None or top > best[0]:
            best = (top, name, band, f, a, ev, scores, None)
    summed = _band_sum(y, fs_an, ff, geometry, shaft_hz, max_f, settings)
    if summed is not None:
        scores, per_band, bands, spectra, f, evs = summed
        details['candidates'].append({'method': 'cepstrum_prewhitened_band_sum', 'band_hz': [
            float(bands[0][0]), float(bands[-1][1])], 'scores': {k: round(v, 2) for k, v in scores.items()}})
        details['band_sum'] = {'bands_hz': [[round(lo, 1), round(hi, 1)] for lo, hi in bands],
                               'scores': [{k: round(v, 2) for k, v in sc.items()} for sc in per_band]}
        if max(scores.values()) > best[0]:
            # Report the spectrum of the band where the leading family is strongest.
            lead = max(scores, key=scores.get)
            i = int(np.argmax([sc[lead] for sc in per_band]))
            seen = sum(sc[lead] > 0 for sc in per_band) / len(per_band)
            best = (max(scores.values()), 'cepstrum_prewhitened_band_sum', bands[i], f, spectra[i], evs[i],
                    scores, seen)
    _, name, band, f, a, ev, scores, seen = best
    details['method'] = name
    verdict, confidence = _decide(scores, settings)
    if seen is not None and verdict in FAULT_TYPES:
        # A family seen in a few bands only is weaker evidence than one seen across the spectrum.
        confidence = round(confidence * min(1.0, seen / settings.band_sum_consistent_fraction), 4)
        details['band_sum']['fraction_of_bands_with_evidence'] = round(seen, 3)
    indicators = {t: ev[t].to_dict() for t in FAULT_TYPES}
    return Diagnosis(verdict=verdict, confidence=confidence, shaft_hz=float(shaft_hz),
                     fault_frequencies_hz=ff, band_hz=(float(band[0]), float(band[1])), spectrum=(f, a),
                     indicators=indicators, velocity_rms_mm_s=velocity,
                     iso_zone=iso_zone(velocity, settings.machine_group), scores=scores, details=details)


def band_sum_bands(fs_hz, min_width_hz, settings=DetectorSettings()):
    """Fixed analysis bands of the band sum: band_sum_octaves wide, stepped by half of that, from
    band_sum_lowest_hz to kurtogram_top_fraction x Nyquist; each at least min_width_hz wide.
    Returns a list of (lo_hz, hi_hz), empty where the sampling rate leaves no room."""
    top = settings.kurtogram_top_fraction * fs_hz / 2
    ratio = 2.0 ** settings.band_sum_octaves
    step = 2.0 ** (settings.band_sum_octaves / 2)
    bands, lo = [], settings.band_sum_lowest_hz
    while True:
        hi = max(lo * ratio, lo + min_width_hz)
        if hi > top:
            return bands
        bands.append((lo, hi))
        lo *= step


def _band_sum(y, fs, ff, geometry, shaft_hz, max_f, settings):
    """Evidence of each family summed over fixed bands of the pre-whitened signal (after the
    protrugram, Barszcz & Jablonski 2011: a fault rings every resonance its impacts reach, so its
    family recurs band after band, while a chance line or a discrete leftover does not).
    Returns (summed scores, per-band scores, bands, spectra, freq, per-band evidence) or None."""
    bands = band_sum_bands(fs, _min_band_hz(ff, settings), settings)
    if not bands:
        return None
    f, spectra = band_squared_envelope_spectra(y, fs, bands, max_f)
    evs = [family_evidence(f, a, geometry, shaft_hz, settings) for a in spectra]
    per_band = [{t: ev[t].score for t in FAULT_TYPES} for ev in evs]
    scores = {t: float(sum(sc[t] for sc in per_band)) for t in FAULT_TYPES}
    return scores, per_band, bands, spectra, f, evs


def _refine_speed(x, y, fs, shaft_hz, settings):
    if settings.speed_search_fraction <= 0:
        return refine_shaft_speed(x, fs, shaft_hz, None, 0.0, settings.speed_support_fraction)
    top = settings.kurtogram_top_fraction * fs / 2
    band = (settings.band_sum_lowest_hz, top) if settings.band_sum_lowest_hz < top else None
    max_f = min(31.5 * shaft_hz * (1 + settings.speed_search_fraction), fs / 2)
    envelope = squared_envelope_spectrum(y, fs, band, max_f)
    return refine_shaft_speed(x, fs, shaft_hz, envelope, settings.speed_search_fraction,
                              settings.speed_support_fraction)


def _min_band_hz(ff, settings):
    # The band must pass the fault's modulation: wide enough for a few harmonics of BPFI.
    return settings.n_harmonics * max(ff['bpfi'], 2 * ff['bsf'])


def _kurtogram_band(r, fs, ff, settings):
    return fast_kurtogram(r, fs, settings.kurtogram_max_level, min_band_hz=_min_band_hz(ff, settings),
                          max_hi_hz=settings.kurtogram_top_fraction * fs / 2)


def _decide(scores, settings):
    ranked = sorted(scores.items(), key=lambda kv: -kv[1])
    (f1, s1), (_, s2) = ranked[0], ranked[1]
    if s1 < settings.healthy_score:
        # No family stands out: the confidence says how far below the threshold the best one is.
        return 'healthy', round(1.0 - s1 / settings.healthy_score * 0.5, 4)
    # Confidence grows with the evidence and with its lead over the runner-up: a family that just
    # clears the threshold is a verdict, but not one to act on alone.
    strength = 1.0 - math.exp(-s1 / settings.confidence_scale)
    margin = 1.0 - s2 / s1
    if s1 >= settings.fault_score and s1 >= settings.dominance * s2:
        return f1, round(float(np.clip(strength * margin, 0.0, 1.0)), 4)
    return 'unclear', round(float(np.clip(1.0 - strength * margin, 0.0, 1.0)) * 0.5, 4)
