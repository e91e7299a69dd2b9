"""Fitting the twin to recordings of its machine.

The bearing's own response is simulated at the recording's speed (a few times, for the fault's size and
shape); the linear parts between the bearing and the sensor are fitted to the recording's spectra by
filtering that response, not by re-simulating:

1. each record is read (io.recordings) and diagnosed (analysis.detector.diagnose, the entry
   ``analyze`` uses): a record the analysis calls healthy is the healthy reference, any other is
   faulty, of the type given (``--fault``) or of the analysis' verdict;
2. background (background.py) from the healthy record: shaft and supply lines, broadband bands;
3. for a faulty record, over a grid of fault shapes and sizes: simulate the twin's ring acceleration,
   fit the path's modes (path.py) to the record's PSD, add the background, and score how the result
   looks like the record (kurtosis, crest factor, fault-line height, envelope-spectrum similarity,
   residual); the chosen candidate's path then gets its equaliser, fitted to the record's
   1/3-octave band levels (equalizer.py);
   the depth scatters are also scored on the whole record (rare strong impacts), and the best
   candidates' sizes are refined by a bounded scalar minimisation (scipy.optimize.minimize_scalar);
   the candidates of a grid are independent and run side by side in forked worker processes;
4. the background's broadband part is refitted to what the healthy record shows beyond the healthy
   twin seen through the fitted path, and the path refitted with it.

Everything is seeded (the twin's seed 0), so the same records give the same configuration.
"""
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, replace
from fractions import Fraction
from functools import partial
import math
import multiprocessing
import os
import time

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.signal import resample_poly

from bearing_twin.analysis.detector import DetectorSettings, diagnose
from bearing_twin.analysis.evaluation import label_of
from bearing_twin.io.recordings import load_signal
from bearing_twin.calibration import features as F
from bearing_twin.calibration.equalizer import FIT_LIMIT_DB as EQ_LIMIT_DB
from bearing_twin.calibration.equalizer import equalizer_at_limit, fit_equalizer
from bearing_twin.calibration.background import background_psd, fit_background, fit_bands
from bearing_twin.calibration.path import (DAMPING_BOUNDS, KURTOSIS_EXCERPT_S, fit_path, modes_output,
                                           with_path)
from bearing_twin.errors import UserError
from bearing_twin.model.bearing_geometry import (bearing_by_designation, geometry_fields, geometry_only,
                                                 parse_geometry)
from bearing_twin.model.faults import LOCATIONS
from bearing_twin.model.transmission import BackgroundParams, PathParams, SensorPath

MAX_FIT_S = 10.0
SEARCH_S = 4.0                   # the shape/size search runs on this much; the final fit on MAX_FIT_S
PATH_RESOLUTION_HZ = 5.0
FILL_FRACTION = 0.1
MIN_RECORD_S = 1.0
BEARING_STEP_S = 5e-6            # the twin's bearing step, as its default at 50 kHz
SIZE_GRID = 5
SLIPS_RAD = (0.002, 0.02)        # the twin's default random slip per ball and pass, and ten times it
SCATTERS = (0.0, 0.5, 1.0, 2.0, 4.0)   # depth scatter per encounter (faults.py): from identical impacts
                                 # to half of them reaching under a sixteenth of the depth
SEARCH_SHAPES = ('rectangular', 'parabolic')   # a step edge, and the smoothest entry
SIZE_LOWEST_M = 0.01e-3
SIZE_TOP_FRACTION = 0.9          # of the rolling element's diameter
HEALTHY_VERDICT = 'healthy'
LOAD_ZONE_CLOCK = 6.0            # gravity loads the bottom of the bearing
# how much each mismatch weighs in the choice of the fault's size and shape (1 = at its target bound)
KURTOSIS_TOL, CREST_TOL, LINE_TOL_DB, SIMILARITY_TOL, RESIDUAL_TOL_DB = 0.2, 0.2, 3.0, 0.2, 3.0


@dataclass
class Record:
    file: str
    signal: np.ndarray
    fs_hz: float
    shaft_hz: float
    verdict: str
    role: str                       # 'healthy' or 'faulty'
    fault_type: str = None
    diagnosis: object = None


@dataclass
class Calibration:
    data: dict                      # the twin configuration (plain data)
    records: list
    parameters: dict                # name -> value
    uncertainty: dict               # name -> +- factor (1 sigma)
    residual_db: float              # of the fitted path (modes and equaliser)
    figures: dict                   # the calibrated twin against the faulty (else healthy) record
    warnings: list = field(default_factory=list)
    seconds: float = 0.0
    spectra: dict = field(default_factory=dict)
    modes_residual_db: float = None  # of the modes alone, before the equaliser


def parse_fault(text):
    """'outer_race@6:00' -> ('outer_race', angle_deg); clock hours count from 12 at the top, clockwise
    seen from the motor's drive end, so 3:00 is +x (0 deg) and 6:00 is -y (270 deg)."""
    if text is None:
        return None
    kind, _, clock = text.partition('@')
    loc = label_of(kind)
    if loc not in LOCATIONS:
        raise UserError(f'--fault {text!r}: unknown fault type {kind!r} (known: {", ".join(LOCATIONS)})')
    hours = LOAD_ZONE_CLOCK
    if clock:
        h, _, m = clock.partition(':')
        try:
            hours = float(h) + (float(m) / 60 if m else 0.0)
        except ValueError:
            raise UserError(f'--fault {text!r}: the position must be a clock time such as 6:00') from None
        if not 0 <= hours <= 12:
            raise UserError(f'--fault {text!r}: the clock time must lie between 0:00 and 12:00')
    return loc, clock_to_angle_deg(hours)


def clock_to_angle_deg(hours):
    return (90.0 - 30.0 * hours) % 360.0


def load_records(paths, geometry, channel=None, fs=None, rpm=None, fault=None, settings=DetectorSettings()):
    out = []
    for p in paths:
        rec = load_signal(p, channel=channel, fs=fs, rpm=rpm)
        shaft = rec.shaft_hz
        if shaft is None and rec.speed_rad_s is not None:
            shaft = float(np.mean(rec.speed_rad_s)) / (2 * math.pi)
        if not shaft:
            raise UserError(f'{p}: the file has no shaft speed; give --rpm')
        dur = rec.signal.size / rec.fs_hz
        if dur < MIN_RECORD_S:
            raise UserError(f'{p}: {dur:.2f} s is too short: the fit needs at least {MIN_RECORD_S:g} s')
        try:
            d = diagnose(rec.signal, rec.fs_hz, shaft, geometry, settings, speed_signal=rec.speed_rad_s)
        except ValueError as exc:
            raise UserError(f'{p}: {exc}') from None
        role = 'healthy' if d.verdict == HEALTHY_VERDICT else 'faulty'
        ftype = None
        if role == 'faulty':
            ftype = fault[0] if fault else d.verdict
            if ftype not in LOCATIONS:
                raise UserError(f'{p}: the analysis cannot tell the fault ({d.verdict}); give --fault TYPE')
        out.append(Record(str(p), rec.signal, float(rec.fs_hz), float(d.shaft_hz), d.verdict, role, ftype, d))
    healthy = [r for r in out if r.role == 'healthy']
    faulty = [r for r in out if r.role == 'faulty']
    if fault and not faulty:
        raise UserError(f'--fault {fault[0]} given, but the analysis finds no fault lines in '
                        + ', '.join(r.file for r in out)
                        + ' (healthy): a healthy record cannot calibrate a fault')
    if len(healthy) > 1:
        raise UserError('more than one healthy record (' + ', '.join(r.file for r in healthy)
                        + '): give one healthy reference')
    if len(faulty) > 1:
        raise UserError('more than one faulty record (' + ', '.join(r.file for r in faulty)
                        + '): calibrate on one faulty record (and one healthy one)')
    return out


def _resampled(x, fs_from, fs_to):
    if fs_from == fs_to:
        return x
    r = Fraction(fs_to / fs_from).limit_denominator(1000)
    return resample_poly(x, r.numerator, r.denominator)


GEOMETRY_BASE_SET = '6205'   # contact stiffness and clearance of a bearing given by its geometry only


def bearing_spec(text):
    """(configuration entry, BearingGeometry) of --bearing: a designation of
    msg_config/params/bearings.yaml, or 'n,d_mm,D_mm,alpha_deg' for another bearing. A bearing given
    by its geometry (so too a designation the table holds by its geometry only) takes the contact
    stiffness and clearance of GEOMETRY_BASE_SET (no published value for an arbitrary bearing; the
    fitted path's gains carry the level)."""
    text = str(text)
    if ',' in text:
        g, what = parse_geometry(text), f'geometry {text} (n, d mm, D mm, contact angle deg)'
    else:
        g = bearing_by_designation(text)
        if not geometry_only(g.name):
            return g.name, g
        what = f'{g.name} (its geometry)'
    entry = {'set': GEOMETRY_BASE_SET, **geometry_fields(g),
             'description': f'{what}, contact stiffness and clearance of the {GEOMETRY_BASE_SET} set'}
    from bearing_twin.model.config import load_config
    load_config(data={'bearing': entry, 'faults': []})     # refused here, with the reason, if invalid
    return entry, g


def twin_data(bearing, shaft_hz, fs_hz, fault=None, contact_angle_rad=None, slip_rad=None):
    """The twin at the recording's shaft speed (the set-point raised by the motor's slip) and rate, the
    sensor reduced to its anti-alias filter (noise and lines come from the fitted background); bearing:
    a designation or a configuration entry (bearing_spec)."""
    if isinstance(bearing, dict):
        entry = dict(bearing)
        if contact_angle_rad is not None:
            entry['contact_angle_rad'] = float(contact_angle_rad)
    else:
        entry = str(bearing) if contact_angle_rad is None else \
            {'set': str(bearing), 'contact_angle_rad': float(contact_angle_rad)}
    data = {
        'description': '',
        'bearing': entry,
        'sensor': {'set': 'industrial_iepe', 'noise_density_m_s2_per_sqrt_hz': 0.0, 'unbalance_m_s2': 0.0,
                   'electrical_m_s2': 0.0},
        'operating': {'speed_setpoint_rpm': round(shaft_hz * 60.0, 3), 'load_torque_n_m': 0.0},
        'faults': [fault] if fault else [],
        'simulation': {'sample_rate_hz': float(fs_hz),
                       'bearing_substeps': max(1, math.ceil(1.0 / (fs_hz * BEARING_STEP_S))), 'seed': 0},
    }
    if slip_rad is not None:
        data['simulation']['slip_rad'] = float(slip_rad)
    from bearing_twin.model.config import load_config
    from bearing_twin.model.operating import setpoint_for_shaft_speed
    cfg = setpoint_for_shaft_speed(load_config(data=data), 2 * math.pi * shaft_hz)
    data['operating']['speed_setpoint_rpm'] = round(cfg.speed_setpoint_rad_s * 30 / math.pi, 4)
    return data


def simulate(data, duration_s):
    from bearing_twin.model.config import load_config
    from bearing_twin.model.twin import Twin
    cfg = load_config(data=data)
    out = Twin(cfg).advance(int(round(duration_s * cfg.sample_rate_hz)))
    return {k: out[k] for k in ('accel_x', 'accel_y', 'speed', 'supply_hz')}


def synthesize(sim, path, background, fs_hz, seed=0):
    """What the calibrated twin outputs for this simulation (the twin's own post-sensor code)."""
    sig = {k: v.copy() for k, v in sim.items()}
    return SensorPath(path, background, fs_hz, seed).apply(sig, 0)['accel_y']


def _line_psd(background, f, shaft_hz, supply_hz):
    """The background lines as PSD on the grid f (each line's power in its bin)."""
    p = np.zeros_like(f)
    df = f[1] - f[0]
    for lines, f0 in ((background.shaft_lines_m_s2, shaft_hz), (background.supply_lines_m_s2, supply_hz)):
        for k, a in enumerate(lines, 1):
            i = int(round(k * f0 / df))
            if a > 0 and i < f.size:
                p[i] += a * a / 2 / df
    return p


class _Target:
    """One faulty record and what a candidate twin has to look like."""

    def __init__(self, rec, geometry, background, settings, duration_s=MAX_FIT_S):
        self.rec, self.geometry, self.bg, self.settings = rec, geometry, background, settings
        self.fs = rec.fs_hz
        self.duration = min(rec.signal.size / self.fs, duration_s)
        self.x = rec.signal[:int(round(self.duration * self.fs))]
        self.diagnosis = rec.diagnosis if self.duration * self.fs >= rec.signal.size else \
            diagnose(self.x, self.fs, rec.shaft_hz, geometry, settings)
        self.f, self.p = F.psd(self.x, self.fs, resolution_hz=PATH_RESOLUTION_HZ)
        ff = rec.diagnosis.fault_frequencies_hz
        self.line_spacing = float(ff[{'outer_race': 'bpfo', 'inner_race': 'bpfi'}.get(rec.fault_type, 'bsf')])
        if rec.fault_type == 'rolling_element':
            self.line_spacing *= 2
        # the kurtosis to reach is the whole record's (up to MAX_FIT_S), also on the shorter search
        # stretch: a moment does not grow with the length as a maximum does, and rare strong impacts
        # are part of what the record shows
        self.kurtosis = F.statistics(rec.signal[:int(round(MAX_FIT_S * self.fs))])['kurtosis']

    def bg_psd(self, shaft_hz, supply_hz):
        return background_psd(self.bg, self.f, self.fs) + _line_psd(self.bg, self.f, shaft_hz, supply_hz)

    def evaluate(self, sim, background=None, equalize=False):
        """(score, path fit, figures, twin signal, background); equalize: the path's equaliser fitted
        after its modes (for the chosen candidate: the candidates are scored with the modes alone)."""
        bg = self.bg if background is None else background
        f, pa = F.psd(sim['accel_y'], self.fs, resolution_hz=PATH_RESOLUTION_HZ)
        shaft, supply = float(np.mean(sim['speed'])) / (2 * math.pi), float(np.mean(sim['supply_hz']))
        p_bg = background_psd(bg, f, self.fs) + _line_psd(bg, f, shaft, supply)
        bg_var = float(np.sum(background_psd(bg, f, self.fs)) * (f[1] - f[0]))
        pf = fit_path(f, self.p, pa, p_bg, self.fs, min_bin_hz=2 * self.line_spacing,
                      kurtosis=(sim['accel_y'], self.kurtosis, bg_var))
        bg = _fill_background(f, self.p, pa, pf.path, bg, self.fs)
        modes_residual = pf.residual_db
        if equalize:
            p_bg = background_psd(bg, f, self.fs) + _line_psd(bg, f, shaft, supply)
            filled_var = float(np.sum(background_psd(bg, f, self.fs)) * (f[1] - f[0]))
            excerpt = modes_output(pf.path, sim['accel_y'][:int(KURTOSIS_EXCERPT_S * self.fs)], self.fs)
            eq = fit_equalizer(f, self.p, pa, pf.path, p_bg, self.fs,
                               kurtosis=(excerpt, self.kurtosis, filled_var))
            pf = with_path(pf, eq, f, self.p, pa, p_bg, self.fs, min_bin_hz=2 * self.line_spacing)
        y = synthesize(sim, pf.path, bg, self.fs)
        fig = figures(self.x, self.fs, self.diagnosis, y, self.fs, shaft, self.geometry, self.settings)
        fam = self.rec.fault_type
        line = fig['fault_line_db_difference'].get(fam, float('nan'))
        terms = [math.log(fig['kurtosis_twin'] / self.kurtosis) / math.log(1 + KURTOSIS_TOL),
                 math.log(fig['crest_factor_twin'] / fig['crest_factor_recorded']) / math.log(1 + CREST_TOL),
                 (line / LINE_TOL_DB) if math.isfinite(line) else 3.0,
                 (1 - fig['envelope_spectrum_similarity']) / SIMILARITY_TOL,
                 modes_residual / RESIDUAL_TOL_DB]
        return float(sum(t * t for t in terms)), pf, fig, y, bg


def _fill_background(f, p_rec, p_twin, path, bg, fs):
    """Broadband bands raised where the faulty record holds more than the twin through the path and the
    healthy background make: the spall's random part, which the twin's regular impacts do not produce
    (the bands are never lowered below the healthy record's)."""
    from bearing_twin.model.transmission import path_response
    if not bg.band_centres_hz:
        return bg
    modelled = np.abs(path_response(path, f, fs)) ** 2 * p_twin + background_psd(bg, f, fs)
    # errors relative to the record: a band may add a little where nothing is missing to fill a gap
    excess = np.maximum(p_rec - modelled, 0.0)
    centres, rms = fit_bands(f, excess, fs, list(bg.band_centres_hz), p_scale=p_rec, match_total=False)
    # the path already carries the record's power: the fill may add at most FILL_FRACTION of it
    # (+0.4 dB of RMS), so that it fills gaps without drowning the impacts in Gaussian noise
    cap = FILL_FRACTION * float(np.sum(p_rec[(f >= centres[0] * 10 ** -0.05)]) * (f[1] - f[0]))
    added = float(np.sum(rms ** 2))
    if added > cap > 0:
        rms = rms * math.sqrt(cap / added)
    total = np.sqrt(np.asarray(bg.band_rms_m_s2) ** 2 + rms ** 2)
    return BackgroundParams(shaft_lines_m_s2=bg.shaft_lines_m_s2, supply_lines_m_s2=bg.supply_lines_m_s2,
                            band_centres_hz=bg.band_centres_hz, band_rms_m_s2=tuple(float(r) for r in total))


def figures(x_rec, fs_rec, diag_rec, y_twin, fs_twin, shaft_twin_hz, geometry, settings=DetectorSettings()):
    """The recorded-against-twin figures (compare reports the same keys)."""
    try:
        dt = diagnose(y_twin, fs_twin, shaft_twin_hz, geometry, settings)
    except ValueError as exc:
        raise UserError(f'twin signal: {exc}') from None
    return {**F.comparison_figures(x_rec, fs_rec, diag_rec, y_twin, fs_twin, dt, settings.resolution_bins),
            'diagnosis_twin': dt}


def calibrate(paths, bearing, channel=None, fs=None, rpm=None, fault=None, progress=None,
              settings=DetectorSettings(), jobs=None) -> Calibration:
    """jobs: worker processes for the fault candidates (default: the cores this process may use); the
    result does not depend on it."""
    t0 = time.perf_counter()
    tick = progress or (lambda n=1, what='': None)
    entry, geometry = bearing_spec(bearing)
    fault_spec = parse_fault(fault)
    records = load_records(paths, geometry, channel, fs, rpm, fault_spec, settings)
    tick(1, 'records read')
    healthy = next((r for r in records if r.role == 'healthy'), None)
    faulty = next((r for r in records if r.role == 'faulty'), None)
    main = faulty or healthy
    fs_out = main.fs_hz
    warnings = []
    h_sig = _resampled(healthy.signal, healthy.fs_hz, fs_out) if healthy else None
    h_dur = min(h_sig.size / fs_out, MAX_FIT_S) if healthy else 0.0
    if healthy is not None:
        h_sig = h_sig[:int(round(h_dur * fs_out))]
    if healthy is not None:
        bg = fit_background(h_sig, fs_out, healthy.shaft_hz, _supply_hz(healthy.shaft_hz))
    else:
        bg = fit_background(faulty.signal, fs_out, faulty.shaft_hz, _supply_hz(faulty.shaft_hz),
                            broadband=False)
        warnings.append('no healthy record: the broadband background is not fitted (lines only)')
    tick(1, 'background')
    params, unc = {}, {}
    if faulty is None:
        data, path, figs, resid, spectra = _healthy_only(healthy, h_sig, bg, entry, geometry, settings,
                                                         tick)
    else:
        data, path, bg, figs, resid, spectra, fparams, funcs = _fit_fault(
            faulty, healthy, h_sig, bg, entry, geometry, fault_spec, settings, tick, warnings,
            default_jobs() if jobs is None else jobs)
        params.update(fparams)
        unc.update(funcs)
    # a fault fit returns the path fit (with its uncertainty), a healthy record the flat path
    pp = getattr(path, 'path', path)
    unc.update(getattr(path, 'uncertainty', {}))
    data['path'] = pp.to_config()
    data['background'] = bg.to_config()
    params['path.direct_gain'] = pp.direct_gain
    for m in pp.modes:
        for k in ('frequency_hz', 'damping_ratio', 'gain'):
            params[f'path.mode@{m.frequency_hz:.0f}Hz.{k}'] = getattr(m, k)
    if pp.equalizer_centres_hz:
        lo, hi = pp.equalizer_centres_hz[0], pp.equalizer_centres_hz[-1]
        params[f'path.equalizer.gains_db ({lo:.0f}-{hi:.0f} Hz)'] = [round(g, 1)
                                                               for g in pp.equalizer_gains_db]
    pinned = equalizer_at_limit(pp)
    if pinned:
        bands = ', '.join(f'{c:.0f}' for c in pinned)
        warnings.append(f'path equalizer held at +-{EQ_LIMIT_DB:g} dB in the bands at {bands} Hz: the modes '
                        'and the background leave more than that to it there')
    params['background.rms_m_s2'] = float(math.sqrt(sum(r * r for r in bg.band_rms_m_s2)
                                                    + sum(a * a / 2 for a in
                                                          bg.shaft_lines_m_s2 + bg.supply_lines_m_s2)))
    warnings += _quality_warnings(figs, resid, faulty is not None)
    data['description'] = ('calibrated on ' + ', '.join(_name(r.file) for r in records)
                           + f' (bearing {bearing}, {main.shaft_hz * 60:.0f} rpm, {fs_out:g} Hz)')
    return Calibration(data=data, records=[{'file': r.file, 'role': r.role, 'verdict': r.verdict,
                                            'fault': r.fault_type, 'fs_hz': r.fs_hz,
                                            'shaft_rpm': r.shaft_hz * 60} for r in records],
                       parameters=params, uncertainty=unc, residual_db=resid,
                       modes_residual_db=getattr(path, 'modes_residual_db', None),
                       figures={k: v for k, v in figs.items() if k not in ('diagnosis_twin',)},
                       warnings=warnings, seconds=time.perf_counter() - t0, spectra=spectra)


def _name(p):
    from pathlib import Path
    return Path(p).name


def _supply_hz(shaft_hz):
    """The twin's supply frequency near this shaft speed (its motor's pole pairs; slip neglected)."""
    from bearing_twin.model.config import load_config
    return load_config(data={'faults': []}).motor.pole_pairs * shaft_hz


def _healthy_only(rec, h_sig, bg, bearing, geometry, settings, tick):
    """No fault to see the path by: the path is left flat (gain 1) and the broadband background is what
    the record shows beyond the healthy twin."""
    data = twin_data(bearing, rec.shaft_hz, rec.fs_hz)
    dur = h_sig.size / rec.fs_hz
    sim = simulate(data, dur)
    tick(1, 'healthy twin')
    path = PathParams(direct_gain=1.0, modes=())
    bg = _background_beyond_twin(h_sig, rec.fs_hz, sim, path, bg)
    y = synthesize(sim, path, bg, rec.fs_hz)
    shaft = float(np.mean(sim['speed'])) / (2 * math.pi)
    figs = figures(h_sig, rec.fs_hz, rec.diagnosis, y, rec.fs_hz, shaft, geometry, settings)
    tick(1, 'figures')
    f, ph = F.psd(h_sig, rec.fs_hz)
    _, py = F.psd(y, rec.fs_hz)
    sel = (f >= 100) & (f <= 0.4 * rec.fs_hz)
    resid = float(np.sqrt(np.mean((10 * np.log10(py[sel] / ph[sel])) ** 2)))
    return data, path, figs, resid, {'f': f, 'recorded': ph, 'twin': py}


def _background_beyond_twin(h_sig, fs, sim_healthy, path, bg):
    """Refit the broadband bands to the healthy record's PSD less the healthy twin through the path
    (kept above a tenth of the record, so that the background never vanishes)."""
    f, ph = F.psd(h_sig, fs)
    from bearing_twin.model.transmission import path_response
    _, pa = F.psd(sim_healthy['accel_y'], fs)
    twin_part = np.abs(path_response(path, f, fs)) ** 2 * pa
    from bearing_twin.calibration.background import _lines_removed
    lines = [k * sim_shaft for sim_shaft in [float(np.mean(sim_healthy['speed'])) / (2 * math.pi)]
             for k in range(1, 11)]
    target = _lines_removed(f, np.maximum(ph - twin_part, 0.1 * ph), lines)
    centres, rms = fit_bands(f, target, fs, list(bg.band_centres_hz) or None)
    return BackgroundParams(shaft_lines_m_s2=bg.shaft_lines_m_s2, supply_lines_m_s2=bg.supply_lines_m_s2,
                            band_centres_hz=tuple(float(round(c, 3)) for c in centres),
                            band_rms_m_s2=tuple(float(r) for r in rms))


def _fault_entry(loc, shape, length_m, angle_deg, scatter=0.0):
    out = {'location': loc, 'shape': shape, 'length_mm': round(length_m * 1e3, 5), 'angle_deg': angle_deg}
    if scatter:
        out['depth_scatter'] = float(scatter)
    return out


def effective_contact_angle(geometry, fault_type, expected_hz, found_hz):
    """The contact angle at which the bearing's kinematic fault frequency is the one the record shows
    (rolling elements slip, an axial load sets an angle: the found line sits off the nominal one);
    None where no angle in [0, 40 deg] gives it or the difference is below 0.05 %."""
    rho = found_hz / expected_hz
    if abs(rho - 1) < 5e-4:
        return None
    r = geometry.element_diameter_m / geometry.pitch_diameter_m
    c0 = math.cos(geometry.contact_angle_rad)
    if fault_type == 'outer_race':
        c = (1 - rho * (1 - r * c0)) / r
    elif fault_type == 'inner_race':
        c = (rho * (1 + r * c0) - 1) / r
    else:
        c2 = (1 - rho * (1 - (r * c0) ** 2)) / r ** 2
        c = math.sqrt(c2) if c2 > 0 else 2.0
    if not math.cos(math.radians(40)) <= c <= 1.0:
        return None
    return math.acos(c)


def _fit_fault(rec, healthy, h_sig, bg, bearing, geometry, fault_spec, settings, tick, warnings, jobs=1):
    loc = rec.fault_type
    angle = fault_spec[1] if fault_spec else clock_to_angle_deg(LOAD_ZONE_CLOCK)
    ev = rec.diagnosis.indicators[loc]
    alpha = effective_contact_angle(geometry, loc, ev['expected_hz'], ev['found_hz'])
    if alpha is not None:
        geometry = replace(geometry, contact_angle_rad=alpha)
        rec = replace(rec, diagnosis=diagnose(rec.signal, rec.fs_hz, rec.shaft_hz, geometry, settings))
    target = _Target(rec, geometry, bg, settings)
    search = _Target(rec, geometry, bg, settings, SEARCH_S)
    lo, hi = SIZE_LOWEST_M, SIZE_TOP_FRACTION * geometry.element_diameter_m
    grid = np.geomspace(lo, hi, SIZE_GRID)
    cache = {}
    context = (bearing, rec.shaft_hz, rec.fs_hz, loc, angle, alpha, search, target)

    def key_of(shape, slip, length, scatter=0.0, tgt=search):
        return (shape, slip, round(float(length), 9), scatter, tgt is search)

    def evaluate_all(candidates):
        """Each (shape, slip, length[, scatter[, stretch]]) not evaluated yet, side by side."""
        todo = {}
        for c in candidates:
            k = key_of(*c)
            if k not in cache:
                todo[k] = k[:2] + (float(c[2]),) + k[3:]     # the length as given, not as rounded
        # the generator first: zip exhausts it, so that its worker pool is shut down here
        for v, k in zip(parallel_map(_candidate, todo.values(), jobs, context), todo):
            cache[k] = v
            tick(1, f'{k[0]} {k[2] * 1e3:.3f} mm slip {k[1]:g} scatter {k[3]:g}')

    def score(*candidate):
        evaluate_all([candidate])
        return cache[key_of(*candidate)]

    evaluate_all([(s, sl, L) for s in SEARCH_SHAPES for sl in SLIPS_RAD for L in grid])
    results = {(s, sl, L): score(s, sl, L)[0][0] for s in SEARCH_SHAPES for sl in SLIPS_RAD for L in grid}
    shape, slip, length = min(results, key=results.get)
    rivals = _shapes_not_told_apart(results, shape)
    # how irregular the impacts are, at the best shape and slip, each scatter with its best size
    # (irregular impacts of one spall are weaker on average)
    evaluate_all([(shape, slip, L, sc) for sc in SCATTERS for L in grid])
    by_size = {sc: {L: score(shape, slip, L, sc)[0][0] for L in grid} for sc in SCATTERS}
    # irregular impacts show in rare strong ones, which a few seconds may not hold (nor the twin's
    # few seconds): each scatter, at its best size on the search stretch, is also scored on the whole
    # record; the scatter the search picks and the one the whole record picks each get their size
    # refined, and the whole record decides between them
    best_size = {sc: min(v, key=v.get) for sc, v in by_size.items()}
    evaluate_all([(shape, slip, best_size[sc], sc, target) for sc in SCATTERS])
    whole = {sc: score(shape, slip, best_size[sc], sc, target)[0][0] for sc in SCATTERS}
    finalists = {}
    on_search = {sc: v[best_size[sc]] for sc, v in by_size.items()}
    for sc in sorted({most_regular(on_search), most_regular(whole)}):
        length = best_size[sc]
        finalists[(sc, length)] = whole[sc]
        i = int(np.flatnonzero(grid == length)[0])
        a, b = math.log(grid[max(0, i - 1)]), math.log(grid[min(grid.size - 1, i + 1)])
        opt = minimize_scalar(lambda u, sc=sc: score(shape, slip, math.exp(u), sc)[0][0], bounds=(a, b),
                              method='bounded', options={'xatol': 0.05, 'maxiter': 6})
        if opt.fun < by_size[sc][length]:
            refined = math.exp(opt.x)
            finalists[(sc, refined)] = score(shape, slip, refined, sc, target)[0][0]
    scatter, length = _inside_the_bounds(finalists, lo, hi)
    if _at_bound(length, lo, hi):
        raise UserError(f'{_name(rec.file)}: the {loc} spall size hit its bound ({length * 1e3:.3f} mm; '
                        f'allowed {lo * 1e3:g}-{hi * 1e3:.3g} mm): '
                        'the record does not look like such a spall '
                        'of this bearing')
    (j, _, _, _, _), data, sim = score(shape, slip, length, scatter, target)
    _, pf, fig, y, bg = target.evaluate(sim, equalize=True)
    for f0, zeta in pf.damping_at_bound:
        sharp = zeta < math.sqrt(DAMPING_BOUNDS[0] * DAMPING_BOUNDS[1])
        warnings.append(f'path mode at {f0:.0f} Hz held at damping {zeta:.3g}, the '
                        f'{"lowest" if sharp else "highest"} the fit allows: the record\'s resonance is '
                        f'{"sharper" if sharp else "broader"}')
    # size uncertainty: the span of evaluated sizes (this shape, slip and scatter) whose search score
    # lies within 1 (one target tolerance) of the best
    sizes = sorted((L, v[0][0]) for (s, sl, L, sc, srch), v in cache.items()
                   if s == shape and sl == slip and sc == scatter and srch)
    j_min = min(v for _, v in sizes)
    ok = [L for L, v in sizes if v <= j_min + 1.0]
    size_factor = math.sqrt(max(ok) / min(ok)) if len(ok) > 1 else None
    spectra = {'bins_hz': pf.bins_hz, 'recorded_db': pf.recorded_db, 'model_db': pf.model_db}
    params = {'faults.0.length_mm': length * 1e3, 'faults.0.shape': shape, 'faults.0.angle_deg': angle,
              'faults.0.depth_scatter': scatter, 'simulation.slip_rad': slip, 'fault_score': j}
    if rivals:
        params['faults.0.shape (not told apart from)'] = rivals
    if alpha is not None:
        params['bearing.contact_angle_deg (effective)'] = math.degrees(alpha)
    unc = {'faults.0.length_mm': size_factor}
    return data, pf, bg, fig, pf.residual_db, spectra, params, unc


def _inside_the_bounds(finalists, lo, hi):
    """The best (scatter, length) of finalists {(scatter, length m): whole-record score}; where that
    length sits at a size bound and a length inside them scores within 1 (one target tolerance: the
    record does not tell them apart), the inside one: a spall at the bound is no more likely, and
    the bound is where the twin stops being a spall of this bearing."""
    best = min(finalists, key=finalists.get)
    inside = {k: v for k, v in finalists.items()
              if not _at_bound(k[1], lo, hi) and v <= finalists[best] + 1.0}
    return min(inside, key=inside.get) if _at_bound(best[1], lo, hi) and inside else best


def _at_bound(length, lo, hi):
    """Whether a spall length lies within 5 % of a size bound."""
    return length <= lo * 1.05 or length >= hi / 1.05


def _shapes_not_told_apart(results, shape):
    """The other shapes whose best candidate of the first search stage scores within one target
    tolerance (1) of the best: the record does not tell them apart, and their size differs (a
    parabolic spall's smooth entry excites less than a step edge of the same length), so a size
    prediction depends on the shape taken. results: {(shape, slip, length m): score}."""
    best = min(results.values())
    out = []
    for other in SEARCH_SHAPES:
        if other == shape:
            continue
        key = min((k for k in results if k[0] == other), key=results.get)
        if results[key] <= best + 1.0:
            out.append(f'{other} {key[2] * 1e3:.3g} mm, score {results[key]:.2f} against {best:.2f}')
    return '; '.join(out)


def _candidate(context, candidate):
    """One fault candidate (shape, slip, length, scatter, on the search stretch or the whole record):
    the twin simulated with it and scored against the record."""
    bearing, shaft_hz, fs_hz, loc, angle, alpha, search, target = context
    shape, slip, length, scatter, on_search = candidate
    tgt = search if on_search else target
    data = twin_data(bearing, shaft_hz, fs_hz, _fault_entry(loc, shape, length, angle, scatter), alpha, slip)
    sim = simulate(data, tgt.duration)
    return tgt.evaluate(sim), data, sim


def default_jobs():
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


_WORKER_CONTEXT = None      # a forked worker's copy of the context its calls share


def _set_worker_context(context):
    global _WORKER_CONTEXT
    _WORKER_CONTEXT = context


def _in_worker(fn, item):
    return fn(_WORKER_CONTEXT, item)


def parallel_map(fn, items, jobs, context):
    """fn(context, i) for i in items, in order, in up to `jobs` forked worker processes where the
    platform forks (the context is inherited by the fork, not pickled per call). Each result depends
    on its item alone (the twin is seeded), so neither the number of workers nor the order in which
    they finish changes any result."""
    items = list(items)
    if jobs <= 1 or len(items) <= 1 or 'fork' not in multiprocessing.get_all_start_methods():
        for i in items:
            yield fn(context, i)
        return
    fork = multiprocessing.get_context('fork')
    with ProcessPoolExecutor(max_workers=min(jobs, len(items)), mp_context=fork,
                             initializer=_set_worker_context, initargs=(context,)) as pool:
        yield from pool.map(partial(_in_worker, fn), items)


def most_regular(score_by_scatter):
    """The smallest depth scatter whose score lies within 1 (one target tolerance) of the best: closer
    scores do not tell the scatters apart (a long deep spall unloads its balls whatever the scatter),
    and then the paper's regular impacts, or the least irregular ones, are kept."""
    best = min(score_by_scatter.values())
    return min(sc for sc, v in score_by_scatter.items() if v <= best + 1.0)


def _quality_warnings(fig, resid, faulty):
    w = []
    if resid > RESIDUAL_TOL_DB:
        w.append(f'spectral residual {resid:.1f} dB RMS over the fitted bins: the fit is poor')
    if abs(fig['rms_db_difference']) > 1.0:
        w.append(f'RMS differs by {fig["rms_db_difference"]:+.1f} dB')
    if faulty and abs(fig['kurtosis_twin'] / fig['kurtosis_recorded'] - 1) > KURTOSIS_TOL:
        w.append(f'kurtosis {fig["kurtosis_twin"]:.1f} against {fig["kurtosis_recorded"]:.1f} recorded')
    if fig['band_levels_within_3db_fraction'] < 0.8:
        w.append(f'{fig["band_levels_within_3db_fraction"] * 100:.0f} % of the 1/3-octave bands within 3 dB')
    if faulty and fig['envelope_spectrum_similarity'] < 0.8:
        w.append(f'envelope-spectrum similarity {fig["envelope_spectrum_similarity"]:.2f}')
    if not fig['verdicts_agree']:
        w.append(f'verdicts differ: recorded {fig["verdict_recorded"]}, twin {fig["verdict_twin"]}')
    return w
