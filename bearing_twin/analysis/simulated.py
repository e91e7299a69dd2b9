"""Labelled records from the twin: the analysis judged on bearings whose answer is known by construction.

Each record is a run of the twin (each fault type, several speeds, spall sizes and sensor noise levels,
and healthy runs, on both geometries), in the (name, signal, fs, shaft_hz, geometry, label) form that
``evaluation.evaluate`` takes. The physics comes from bearing_twin.model (numpy/scipy/numba as well).

``rig_records`` runs the twin with the bearings, speeds and sampling rates of other public test rigs
(OTHER_RIGS), where fault lines fall near shaft harmonics, the supply's line and each other's
sidebands in other ways than on the two geometries above.
"""
import itertools
import json
import math

import numpy as np

from bearing_twin.model.bearing_geometry import bearing_by_designation, geometry_fields, geometry_only
from bearing_twin.model.config import load_config
from bearing_twin.model.twin import Twin

LOCATIONS = ('outer_race', 'inner_race', 'rolling_element')
# name: (bearing: a designation of msg_config/params/bearings.yaml, sampling rate Hz, shaft speed rpm).
# A bearing the table holds by its geometry only is simulated as a ball bearing of that geometry with
# the twin's default contact stiffness and clearance (those of the table's 6203 and 6205): what is
# checked is the analysis, which sees only the geometry, the rate and the speed.
OTHER_RIGS = {
    # MFPT Society fault data (Bechhoefer 2013): race faults at 48828 samples/s, 25 Hz shaft
    'mfpt': ('NICE', 48828.0, 1500.0),
    # Paderborn KAt bearing data (Lessmeier et al. 2016): 6203 at 64 kHz, 1500 and 900 rpm
    'paderborn_1500': ('6203', 64000.0, 1500.0),
    'paderborn_900': ('6203', 64000.0, 900.0),
    # IMS run-to-failure data (Qiu, Lee, Lin & Yu 2006, J. Sound Vib. 289): 2000 rpm, 20 kHz
    'ims': ('ZA-2115', 20000.0, 2000.0),
    # XJTU-SY run-to-failure data (Wang, Lei, Li & Li 2020, IEEE Trans. Reliability 69): 40 Hz (the
    # fastest of its three conditions), 25.6 kHz
    'xjtu_2400': ('UER204', 25600.0, 2400.0),
}


def simulated_records(bearings=('6203_paper', '6205'), speeds_rpm=(600.0, 1500.0), lengths_mm=(0.5, 1.0),
                      noise_factors=(1.0, 4.0), duration_s=2.0, settle_s=0.1, seed=0, healthy_runs=1):
    """healthy_runs: healthy runs (each its own seed) per bearing, speed and noise level."""
    cases = []
    for bearing, rpm, noise in itertools.product(bearings, speeds_rpm, noise_factors):
        cases += [(bearing, rpm, noise, None, None)] * healthy_runs
        for loc, length in itertools.product(LOCATIONS, lengths_mm):
            cases.append((bearing, rpm, noise, loc, length))
    for i, (bearing, rpm, noise, loc, length) in enumerate(cases):
        name = f'{bearing} {rpm:.0f}rpm noise x{noise:g} ' + \
            (f'healthy #{i}' if loc is None else f'{loc} {length:g}mm')
        yield _record(f'bearing={bearing}', rpm, noise, loc, length, seed + i, duration_s, settle_s, name)


def rig_records(rigs=tuple(OTHER_RIGS), lengths_mm=(0.3, 1.0), noise_factors=(1.0, 8.0), duration_s=1.0,
                settle_s=0.1, seed=0, healthy_runs=3):
    """Records of the twin on OTHER_RIGS: per rig and noise level, healthy_runs healthy runs and each
    fault type at each spall length."""
    i = 0
    for rig in rigs:
        bearing, fs, rpm = OTHER_RIGS[rig]
        section = _bearing_section(bearing)
        for noise in noise_factors:
            cases = [(None, None)] * healthy_runs + list(itertools.product(LOCATIONS, lengths_mm))
            for loc, length in cases:
                what = f'healthy #{i}' if loc is None else f'{loc} {length:g}mm'
                name = f'{rig} noise x{noise:g} {what}'
                i += 1
                yield _record(section, rpm, noise, loc, length, seed + i, duration_s, settle_s, name,
                              f'simulation.sample_rate_hz={fs!r}')


def _bearing_section(designation):
    if not geometry_only(designation):
        return f'bearing={designation}'
    # a JSON object is a YAML flow mapping: the override the configuration reads
    return 'bearing=' + json.dumps(geometry_fields(bearing_by_designation(designation)))


def _record(section, rpm, noise, loc, length, seed, duration_s, settle_s, name, *overrides):
    faults = [] if loc is None else [{'location': loc, 'shape': 'parabolic', 'length_mm': length,
                                      'angle_deg': 270.0}]
    cfg = load_config('default', overrides=[
        section, f'operating.speed_setpoint_rpm={rpm}', f'simulation.seed={seed}',
        f'sensor.noise_density_m_s2_per_sqrt_hz={5e-4 * noise}', f'faults={faults}', *overrides])
    twin = Twin(cfg)
    fs = twin.sample_rate_hz
    twin.advance(int(settle_s * fs))
    out = twin.advance(int(duration_s * fs))
    shaft_hz = float(np.mean(out['speed'])) / (2 * math.pi)
    return name, out['accel_y'], fs, shaft_hz, cfg.geometry, loc or 'healthy'
