"""What lies between the bearing's outer ring and the accelerometer of a real machine, applied to the
twin's sensor output: the transmission path and the machine's own background vibration.

path (configuration section ``path``): the housing, the frame and the sensor mounting as a sum of
structural modes in parallel with a flat part,
    H(f) = direct_gain + sum_k gain_k * R_k(f),
R_k a second-order resonance of unit peak gain at frequency_hz_k with damping_ratio_k (the digital
band-pass of scipy.signal.iirpeak with Q = 1 / (2 damping_ratio), exact at the peak), optionally times
an equaliser E(f) (``path.equalizer``: band_centres_hz, gains_db): the path's smooth remainder at
1/3-octave resolution, what the modes leave of a measured frequency response, as a cascade of one
peaking filter per band (Bristow-Johnson's audio-EQ biquad, bandwidth one third of an octave between
the half-gain points, so that equal gains in neighbouring bands add to a flat response). Applied to
the ring acceleration after the sensor's anti-alias filter, before the background is added.

background (section ``background``): the machine's vibration that does not come from this bearing,
added after the path: lines at multiples of the shaft speed (unbalance, misalignment) and of the supply
frequency (electrical), amplitudes in m/s^2 (peak), and broadband noise as a sum of band-limited noises,
one per band centre (a Butterworth band-pass over the 1/3-octave band around it), each with its RMS
(m/s^2). The band noises are independent Gaussian sequences drawn
by counter-based hashing of (seed, band, sample index), so the output does not depend on chunking.

Without these sections the twin's output is what the sensor section alone makes of the ring.
"""
from collections import OrderedDict
from dataclasses import dataclass
import functools
import math

import numpy as np
from scipy.signal import butter, iirpeak, lfilter, sosfilt, sosfreqz

from bearing_twin.errors import UserError
from bearing_twin.model.validation import check_number

BAND_ORDER = 3         # Butterworth band-pass order per edge: the bands hardly leak into their neighbours
MAX_MODES = 12
MAX_LINES = 20
MAX_BANDS = 40
EQUALIZER_LIMIT_DB = 40.0
EQUALIZER_OCTAVES = 1.0 / 3
_NOISE_STREAM = 0x5EED


@dataclass(frozen=True)
class Mode:
    frequency_hz: float
    damping_ratio: float
    gain: float


@dataclass(frozen=True)
class PathParams:
    direct_gain: float = 1.0
    modes: tuple = ()
    equalizer_centres_hz: tuple = ()
    equalizer_gains_db: tuple = ()

    @classmethod
    def from_config(cls, data):
        if data is None:
            return None
        if not isinstance(data, dict):
            raise UserError('path: expected a mapping with direct_gain and modes')
        extra = set(data) - {'direct_gain', 'modes', 'equalizer', 'description'}
        if extra:
            raise UserError(f'unknown key path.{sorted(extra)[0]} '
                            '(known: description, direct_gain, modes, equalizer)')
        g0 = check_number('path.direct_gain', data.get('direct_gain', 1.0), 0.0, 1e6)
        modes = data.get('modes') or []
        if not isinstance(modes, list) or len(modes) > MAX_MODES:
            raise UserError(f'path.modes: expected a list of at most {MAX_MODES} modes')
        out = []
        for i, m in enumerate(modes):
            where = f'path.modes[{i}]'
            if not isinstance(m, dict) or set(m) - {'frequency_hz', 'damping_ratio', 'gain'} \
                    or len(m) != 3:
                raise UserError(f'{where}: expected frequency_hz, damping_ratio and gain')
            out.append(Mode(check_number(f'{where}.frequency_hz', m['frequency_hz'], 1.0, 1e6),
                            check_number(f'{where}.damping_ratio', m['damping_ratio'], 1e-4, 0.9),
                            check_number(f'{where}.gain', m['gain'], 0.0, 1e6)))
        centres, gains = _equalizer_from_config(data.get('equalizer'))
        return cls(direct_gain=g0, modes=tuple(out), equalizer_centres_hz=centres, equalizer_gains_db=gains)

    def to_config(self):
        out = {'direct_gain': self.direct_gain,
               'modes': [{'frequency_hz': m.frequency_hz, 'damping_ratio': m.damping_ratio, 'gain': m.gain}
                         for m in self.modes]}
        if self.equalizer_centres_hz:
            out['equalizer'] = {'band_centres_hz': list(self.equalizer_centres_hz),
                                'gains_db': list(self.equalizer_gains_db)}
        return out


def _equalizer_from_config(data):
    if data is None:
        return (), ()
    if not isinstance(data, dict) or set(data) != {'band_centres_hz', 'gains_db'}:
        raise UserError('path.equalizer: expected a mapping with band_centres_hz and gains_db')
    centres, gains = data['band_centres_hz'], data['gains_db']
    if not isinstance(centres, list) or not isinstance(gains, list) or len(centres) != len(gains) \
            or len(centres) > MAX_BANDS:
        raise UserError(f'path.equalizer: band_centres_hz and gains_db must be lists of the same length '
                        f'(at most {MAX_BANDS})')
    c = tuple(check_number(f'path.equalizer.band_centres_hz[{i}]', v, 1.0, 1e6)
              for i, v in enumerate(centres))
    g = tuple(check_number(f'path.equalizer.gains_db[{i}]', v, -EQUALIZER_LIMIT_DB, EQUALIZER_LIMIT_DB)
              for i, v in enumerate(gains))
    return c, g


@dataclass(frozen=True)
class BackgroundParams:
    shaft_lines_m_s2: tuple = ()
    supply_lines_m_s2: tuple = ()
    band_centres_hz: tuple = ()
    band_rms_m_s2: tuple = ()

    @classmethod
    def from_config(cls, data):
        if data is None:
            return None
        if not isinstance(data, dict):
            raise UserError('background: expected a mapping')
        keys = ('shaft_lines_m_s2', 'supply_lines_m_s2', 'band_centres_hz', 'band_rms_m_s2')
        extra = set(data) - set(keys) - {'description'}
        if extra:
            raise UserError(f'unknown key background.{sorted(extra)[0]} (known: {", ".join(keys)})')
        vals = {}
        for k in keys:
            v = data.get(k) or []
            limit = MAX_BANDS if k.startswith('band') else MAX_LINES
            if not isinstance(v, list) or len(v) > limit:
                raise UserError(f'background.{k}: expected a list of at most {limit} numbers')
            lo = 1.0 if k == 'band_centres_hz' else 0.0
            vals[k] = tuple(check_number(f'background.{k}[{i}]', x, lo, 1e6) for i, x in enumerate(v))
        if len(vals['band_centres_hz']) != len(vals['band_rms_m_s2']):
            raise UserError('background: band_centres_hz and band_rms_m_s2 must have the same length')
        return cls(**vals)

    def to_config(self):
        return {k: list(getattr(self, k)) for k in
                ('shaft_lines_m_s2', 'supply_lines_m_s2', 'band_centres_hz', 'band_rms_m_s2')}


# ---- the filters, shared by the twin and by the calibration's frequency-domain model -------------------
def mode_filter(mode, fs_hz):
    """(b, a) of a mode at the output rate; refuses a mode at or above Nyquist."""
    if not mode.frequency_hz < 0.5 * fs_hz * 0.999:
        raise UserError(f'path mode at {mode.frequency_hz:g} Hz: must lie below half the sample rate '
                        f'({0.5 * fs_hz:g} Hz)')
    return iirpeak(mode.frequency_hz, 1.0 / (2.0 * mode.damping_ratio), fs=fs_hz)


def peaking_filter(centre_hz, gain_db, fs_hz):
    """(b, a) of one equaliser band (R. Bristow-Johnson, "Cookbook formulae for audio EQ biquad
    filter coefficients": peaking EQ, bandwidth EQUALIZER_OCTAVES between the half-gain frequencies,
    warped to the digital frequency); refuses a band at or above Nyquist."""
    if not centre_hz < 0.5 * fs_hz * 0.999:
        raise UserError(f'path equalizer band at {centre_hz:g} Hz: must lie below half the sample rate '
                        f'({0.5 * fs_hz:g} Hz)')
    w0 = 2 * math.pi * centre_hz / fs_hz
    alpha = math.sin(w0) * math.sinh(math.log(2) / 2 * EQUALIZER_OCTAVES * w0 / math.sin(w0))
    amp = 10 ** (gain_db / 40)
    b = np.array([1 + alpha * amp, -2 * math.cos(w0), 1 - alpha * amp])
    a = np.array([1 + alpha / amp, -2 * math.cos(w0), 1 - alpha / amp])
    return b / a[0], a / a[0]


def equalizer_sos(path, fs_hz):
    """Second-order sections of the path's equaliser (None where it has none)."""
    if not path.equalizer_centres_hz:
        return None
    return np.array([np.concatenate(peaking_filter(c, g, fs_hz))
                     for c, g in zip(path.equalizer_centres_hz, path.equalizer_gains_db)])


def biquad_response(b, a, z, z2):
    """A second-order section's complex response at z = exp(-2j pi f / fs), z2 = z * z."""
    return (b[0] + b[1] * z + b[2] * z2) / (a[0] + a[1] * z + a[2] * z2)


def path_response(path, freq_hz, fs_hz, z=None, mode_responses=None):
    """Complex H at freq_hz (what the twin's filtering does, not an analog approximation); z, where
    given, is exp(-2j pi f / fs) at those frequencies (precomputed by a caller evaluating it often).
    mode_responses: a cache (a dict or ModeCache) the caller keeps between calls with the same z, of
    each mode's unit-gain response by (frequency, damping): a fit evaluates paths that differ in one
    mode at a time."""
    if z is None:
        z = np.exp(-2j * math.pi * np.asarray(freq_hz, float) / fs_hz)
    z2 = z * z
    h = np.full(z.shape, path.direct_gain, dtype=complex)
    for m in path.modes:
        key = (m.frequency_hz, m.damping_ratio)
        r = None if mode_responses is None else mode_responses.get(key)
        if r is None:
            r = biquad_response(*mode_filter(m, fs_hz), z, z2)
            if mode_responses is not None:
                mode_responses[key] = r
        h += m.gain * r
    for c, g in zip(path.equalizer_centres_hz, path.equalizer_gains_db):
        h *= biquad_response(*peaking_filter(c, g, fs_hz), z, z2)
    return h


class ModeCache:
    """The most recent `size` of a per-mode quantity by (frequency, damping): what path_response and a
    fit's time-domain model reuse between evaluations that change one mode at a time."""

    def __init__(self, size=64):
        self.size = size
        self._d = OrderedDict()

    def get(self, key):
        v = self._d.get(key)
        if v is not None:
            self._d.move_to_end(key)
        return v

    def __setitem__(self, key, value):
        self._d[key] = value
        if len(self._d) > self.size:
            self._d.popitem(last=False)


def band_filter(centre_hz, fs_hz):
    """Second-order sections of the band's Butterworth band-pass (BAND_ORDER x 2 poles) between the
    1/3-octave edges centre x 10^(+-1/20), the upper edge kept below Nyquist; refuses a band whose
    lower edge is not below it."""
    lo = centre_hz * 10 ** -0.05
    hi = min(centre_hz * 10 ** 0.05, 0.499 * fs_hz)
    if not lo < 0.99 * hi:
        raise UserError(f'background band at {centre_hz:g} Hz: its lower edge ({lo:g} Hz) must lie below '
                        f'half the sample rate ({0.5 * fs_hz:g} Hz)')
    return butter(BAND_ORDER, [lo, hi], btype='bandpass', fs=fs_hz, output='sos')


def band_power_gain(sos, n=65536):
    """Output variance of the band filter per unit input variance (Parseval over 0..Nyquist)."""
    return float(np.mean(np.abs(sosfreqz(sos, worN=n)[1]) ** 2))


@functools.lru_cache(maxsize=1024)
def band_unit_gain(centre_hz, fs_hz):
    """band_power_gain of the band at centre_hz, computed once per band and rate (a calibration builds
    the same background for every candidate it simulates)."""
    return band_power_gain(band_filter(centre_hz, fs_hz))


def band_psd_shape(centre_hz, freq_hz, fs_hz):
    """One-sided PSD ((m/s^2)^2/Hz) of one background band of unit RMS, at freq_hz."""
    sos = band_filter(centre_hz, fs_hz)
    h2 = np.abs(sosfreqz(sos, worN=np.asarray(freq_hz, float), fs=fs_hz)[1]) ** 2
    return h2 / band_unit_gain(centre_hz, fs_hz) * 2.0 / fs_hz


def gaussian(seed, stream, idx):
    """Standard normal values indexed by sample (splitmix64 of (seed, stream, idx), Box-Muller)."""
    with np.errstate(over='ignore'):
        base = (np.uint64(seed) * np.uint64(0x9E3779B97F4A7C15)
                + np.uint64(stream) * np.uint64(0xD1B54A32D192ED03))
        u = [_splitmix(base + idx.astype(np.uint64) * np.uint64(2) + np.uint64(j)) for j in (0, 1)]
    u1 = (u[0] >> np.uint64(11)).astype(float) * 2.0 ** -53
    u2 = (u[1] >> np.uint64(11)).astype(float) * 2.0 ** -53
    return np.sqrt(-2.0 * np.log(1.0 - u1)) * np.cos(2 * math.pi * u2)


def _splitmix(z):
    z = z + np.uint64(0x9E3779B97F4A7C15)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


class SensorPath:
    """Streaming application of path and background to the twin's accel_x / accel_y (state kept between
    chunks, so the result does not depend on how the samples are chunked)."""

    def __init__(self, path, background, fs_hz, seed):
        self.path = path
        self.background = background
        self.fs = float(fs_hz)
        self.seed = int(seed)
        self._modes = [(m.gain, *mode_filter(m, fs_hz)) for m in (path.modes if path else ())]
        self._mode_zi = [[np.zeros(2), np.zeros(2)] for _ in self._modes]
        self._eq = equalizer_sos(path, fs_hz) if path else None
        self._eq_zi = None if self._eq is None else [np.zeros((self._eq.shape[0], 2)) for _ in range(2)]
        bands = []
        if background:
            for c, rms in zip(background.band_centres_hz, background.band_rms_m_s2):
                bands.append((rms / math.sqrt(band_unit_gain(c, fs_hz)), band_filter(c, fs_hz)))
        self._bands = bands
        self._band_zi = [[np.zeros((s.shape[0], 2)), np.zeros((s.shape[0], 2))] for _, s in bands]
        self._shaft_angle = 0.0
        self._supply_angle = 0.0

    @classmethod
    def from_config(cls, cfg, seed):
        if cfg.path is None and cfg.background is None:
            return None
        return cls(cfg.path, cfg.background, cfg.sample_rate_hz, seed)

    def apply(self, sig, sample0):
        """Replace sig['accel_x'] and sig['accel_y'] by what the machine's sensor sees."""
        n = sig['accel_y'].size
        if n == 0:
            return sig
        for key, ch in (('accel_x', 0), ('accel_y', 1)):
            x = sig[key]
            if self.path is not None:
                y = self.path.direct_gain * x
                for (g, b, a), zi in zip(self._modes, self._mode_zi):
                    out, zi[ch] = lfilter(b, a, x, zi=zi[ch])
                    y = y + g * out
                if self._eq is not None:
                    y, self._eq_zi[ch] = sosfilt(self._eq, y, zi=self._eq_zi[ch])
                x = y
            sig[key] = x
        if self.background is not None:
            self._add_background(sig, sample0, n)
        return sig

    def _add_background(self, sig, sample0, n):
        bg = self.background
        shaft = _angles(self._shaft_angle, sig['speed'], self.fs)
        supply = _angles(self._supply_angle, 2 * math.pi * sig['supply_hz'], self.fs)
        self._shaft_angle, self._supply_angle = shaft[-1], supply[-1]
        lx, ly = np.zeros(n), np.zeros(n)
        for lines, ang, phase0 in ((bg.shaft_lines_m_s2, shaft, 0.3), (bg.supply_lines_m_s2, supply, 0.7)):
            for k, amp in enumerate(lines, start=1):
                if amp > 0:
                    ph = k * ang + phase0 * k
                    lx += amp * np.cos(ph)
                    ly += amp * np.sin(ph)
        idx = sample0 + np.arange(n, dtype=np.int64)
        for i, ((scale, sos), zi) in enumerate(zip(self._bands, self._band_zi)):
            for ch, acc in ((0, lx), (1, ly)):
                w = gaussian(self.seed, _NOISE_STREAM + 2 * i + ch, idx) * scale
                out, zi[ch] = sosfilt(sos, w, zi=zi[ch])
                acc += out
        sig['accel_x'] = sig['accel_x'] + lx
        sig['accel_y'] = sig['accel_y'] + ly


def _angles(start, rate_rad_s, fs):
    """start + running integral of rate (rectangle rule at the output rate), sequential so that it does
    not depend on chunking."""
    out = np.empty(rate_rad_s.size)
    a = start
    dt = 1.0 / fs
    for i, w in enumerate(rate_rad_s.tolist()):
        a += w * dt
        out[i] = a
    return out
