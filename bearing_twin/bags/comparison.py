"""Replay against recorded data: the twin driven by a recording's speed (and load), side by side.

Both signals go through the same analysis (bearing_twin.analysis.detector.diagnose with the twin's
bearing geometry). Reported per signal: verdict, RMS, kurtosis (Pearson, 3 for a Gaussian), crest factor,
and the fault lines its squared-envelope spectrum shows (the families the detector finds significant);
across the two: how far the found line frequencies agree (%), and the similarity of the two envelope
spectra (cosine similarity of the amplitude spectra resampled to a common grid from 1 Hz to the lower
of the two maximum frequencies; 1 = same shape, scale does not matter), and at the top level the
figures of calibration.features.comparison_figures: RMS difference (dB), kurtosis and crest factor of
both, 1/3-octave band levels from 100 Hz to 0.4 fs and the fraction within +-3 dB, each fault family's
envelope-spectrum line height over its floor and their difference (dB).
"""
from dataclasses import dataclass
from pathlib import Path
import math

import numpy as np

from bearing_twin.analysis.detector import DetectorSettings, diagnose
from bearing_twin.analysis.indicators import FAULT_TYPES
from bearing_twin.analysis.plausibility import assess
from bearing_twin.calibration.features import comparison_figures, statistics
from bearing_twin.bags.reader import bag_metadata, deserialize, open_bag
from bearing_twin.bags.vibration import read_vibration
from bearing_twin.errors import UserError
from bearing_twin.wire.topics import TOPICS

CONSTANT_SPEED_FRACTION = 0.01   # recorded speed within +-1 %: drive the twin at a constant set-point
DRIVE_CHUNK_S = 0.1
TWIN_METADATA = 'bearing_twin_twin'
TOP_LEVEL_FIGURES = ('rms_db_difference', 'kurtosis_recorded', 'kurtosis_twin', 'crest_factor_recorded',
                     'crest_factor_twin', 'band_levels_within_3db_fraction', 'fault_line_db_recorded',
                     'fault_line_db_twin', 'fault_line_db_difference', 'verdict_recorded', 'verdict_twin')


@dataclass
class Side:
    name: str
    signal: np.ndarray
    fs_hz: float
    shaft_hz: float
    diagnosis: object


def lines_shown(diag, settings) -> dict:
    """fault -> found fundamental (Hz) where the envelope spectrum shows that family's line."""
    out = {}
    for fault in FAULT_TYPES:
        ev = diag.indicators[fault]
        if ev['significant']:
            out[fault] = float(ev['found_hz'])
    return out


def recorded_drive(path):
    """(speed profile [(t_s, rad/s)], mean load torque N m or None, twin metadata or None) of a bag."""
    bag = open_bag(path)
    meta = bag_metadata(path, TWIN_METADATA) or None
    series = {}
    for key in ('speed', 'torque', 'friction_torque'):
        try:
            topic = bag.find_topic(TOPICS[key].name)
        except UserError:
            continue
        vals = []
        for raw in bag.messages(topics=[topic]):
            msg = deserialize(bag, raw)
            v = msg.twist.angular.z if key == 'speed' else msg.wrench.torque.z
            vals.append(((raw.log_time_ns - bag.start_ns) / 1e9, v))
        series[key] = vals
    if not series.get('speed'):
        raise UserError(f'{path}: no {TOPICS["speed"].name} messages: compare needs the recorded speed')
    load = None
    if series.get('torque'):
        # steady state: electromagnetic torque = load + bearing friction (Eq. 28)
        load = float(np.mean([v for _, v in series['torque']]))
        if series.get('friction_torque'):
            load -= float(np.mean([v for _, v in series['friction_torque']]))
    return series['speed'], load, meta


def run_twin(cfg, duration_s, speed_profile, load_n_m, meta, seed=None):
    from bearing_twin.model.operating import setpoint_for_shaft_speed
    from bearing_twin.model.twin import Twin
    speeds = np.array([v for _, v in speed_profile])
    times = np.array([t for t, _ in speed_profile])
    mean = float(speeds.mean())
    constant = np.ptp(speeds) <= CONSTANT_SPEED_FRACTION * mean
    how = {}
    if meta and 'load_torque_n_m' in meta:
        load_n_m = float(meta['load_torque_n_m'])   # a twin bag states its load exactly
    own_setpoint = bool(meta and 'speed_setpoint_rad_s' in meta)
    if constant and not own_setpoint:
        # a recording states its shaft speed: the set-point that gives it at this load (the motor slips)
        cfg = setpoint_for_shaft_speed(cfg, mean, None if load_n_m is None else max(0.0, load_n_m))
    twin = Twin(cfg, seed=seed)
    if load_n_m is not None:
        twin.set_load_torque(max(0.0, load_n_m))
        how['load_torque_n_m'] = max(0.0, load_n_m)
    if constant:
        setpoint = float(meta['speed_setpoint_rad_s']) if own_setpoint else cfg.speed_setpoint_rad_s
        twin.set_speed_setpoint(setpoint)
        how['speed'] = (f'constant set-point {setpoint * 60 / (2 * math.pi):.1f} rpm' if own_setpoint else
                        f'constant {mean * 60 / (2 * math.pi):.1f} rpm (set-point '
                        f'{setpoint * 60 / (2 * math.pi):.1f} rpm)')
    else:
        how['speed'] = f'following the recorded speed ({speeds.min() * 30 / math.pi:.0f}-' \
                       f'{speeds.max() * 30 / math.pi:.0f} rpm)'
    fs = twin.sample_rate_hz
    total = int(round(duration_s * fs))
    per = max(1, int(round(DRIVE_CHUNK_S * fs)))
    parts, speed_parts, done = [], [], 0
    while done < total:
        if not constant:
            twin.set_speed_setpoint(float(np.interp(done / fs, times, speeds)))
        out = twin.advance(min(per, total - done))
        parts.append(out['accel_y'])
        speed_parts.append(out['speed'])
        done += out['accel_y'].size
    return twin, np.concatenate(parts), np.concatenate(speed_parts), how


def compare(recorded_path, cfg, out_dir=None, settings=DetectorSettings(), max_duration_s=10.0):
    rec = read_vibration(recorded_path)
    if not rec.shaft_hz:
        raise UserError(f'{recorded_path}: no {TOPICS["speed"].name} in the bag: '
                        'compare needs the recorded speed')
    screened = assess(rec.signal, rec.fs_hz, breaks=rec.source.get('time_base_breaks', ()),
                      speed=rec.speed_rad_s)
    if not screened.ok:
        # the twin is driven by the whole recording: a partly implausible one is not compared
        raise UserError(f'{recorded_path}: implausible recorded samples, not compared: '
                        f'{screened.describe()}')
    profile, load, meta = recorded_drive(recorded_path)
    if load is not None and not math.isfinite(load):
        raise UserError(f'{recorded_path}: the recorded torques are not finite')
    duration = min(rec.signal.size / rec.fs_hz, max_duration_s)
    seed = int(meta['seed']) if meta and meta.get('seed', '').lstrip('-').isdigit() else None
    twin, sig, speed, how = run_twin(cfg, duration, profile, load, meta, seed=seed)
    geometry = twin.geometry
    sides = []
    recorded = rec.signal[:int(round(duration * rec.fs_hz))]
    for name, x, fs, shaft in (('recorded', recorded, rec.fs_hz, rec.shaft_hz),
                               ('twin', sig, twin.sample_rate_hz, float(np.mean(speed)) / (2 * math.pi))):
        try:
            d = diagnose(x, fs, shaft, geometry, settings)
        except ValueError as exc:
            raise UserError(f'{name} signal: {exc}') from None
        sides.append(Side(name, x, fs, d.shaft_hz, d))
    r, t = sides
    lines = {'recorded': lines_shown(r.diagnosis, settings), 'twin': lines_shown(t.diagnosis, settings)}
    agreement = {f: 100.0 * abs(lines['twin'][f] - lines['recorded'][f]) / lines['recorded'][f]
                 for f in FAULT_TYPES if f in lines['twin'] and f in lines['recorded']}
    result = {
        'recorded': {'file': str(recorded_path), 'fs_hz': r.fs_hz, 'shaft_hz': r.shaft_hz,
                     'duration_s': r.signal.size / r.fs_hz, 'verdict': r.diagnosis.verdict,
                     'lines_hz': lines['recorded'], **statistics(r.signal)},
        'twin': {'config': twin.config.get('description', '') if isinstance(twin.config, dict) else '',
                 'fs_hz': t.fs_hz, 'shaft_hz': t.shaft_hz, 'duration_s': t.signal.size / t.fs_hz,
                 'verdict': t.diagnosis.verdict, 'lines_hz': lines['twin'], 'drive': how,
                 **statistics(t.signal)},
        'fault_frequencies_hz': {k: float(v) for k, v in t.diagnosis.fault_frequencies_hz.items()},
        'line_frequency_difference_percent': agreement,
        'verdicts_agree': r.diagnosis.verdict == t.diagnosis.verdict,
    }
    figs = comparison_figures(r.signal, r.fs_hz, r.diagnosis, t.signal, t.fs_hz, t.diagnosis,
                              settings.resolution_bins)
    result['envelope_spectrum_similarity'] = figs['envelope_spectrum_similarity']
    result.update({k: figs[k] for k in TOP_LEVEL_FIGURES})
    result['band_levels'] = figs['bands']
    if out_dir is not None:
        from bearing_twin.bags.compare_report import write_report
        result['files'] = write_report(Path(out_dir), result, sides)
    return result
