"""Labelled records from the twin: the analysis judged on bearings whose answer is known by construction.

Each record is a run of the twin (each fault type, several speeds, spall sizes and sensor noise levels,
and healthy runs, on both geometries), in the (name, signal, fs, shaft_hz, geometry, label) form that
``evaluation.evaluate`` takes. The physics comes from bearing_twin.model (numpy/scipy/numba as well).
"""
import itertools
import math

import numpy as np

from bearing_twin.model.config import load_config
from bearing_twin.model.twin import Twin

LOCATIONS = ('outer_race', 'inner_race', 'rolling_element')


def simulated_records(bearings=('6203_paper', '6205'), speeds_rpm=(600.0, 1500.0), lengths_mm=(0.5, 1.0),
                      noise_factors=(1.0, 4.0), duration_s=2.0, settle_s=0.1, seed=0, healthy_runs=1):
    """healthy_runs: healthy runs (each its own seed) per bearing, speed and noise level."""
    cases = []
    for bearing, rpm, noise in itertools.product(bearings, speeds_rpm, noise_factors):
        cases += [(bearing, rpm, noise, None, None)] * healthy_runs
        for loc, length in itertools.product(LOCATIONS, lengths_mm):
            cases.append((bearing, rpm, noise, loc, length))
    for i, (bearing, rpm, noise, loc, length) in enumerate(cases):
        faults = [] if loc is None else [{'location': loc, 'shape': 'parabolic', 'length_mm': length,
                                          'angle_deg': 270.0}]
        cfg = load_config('default', overrides=[
            f'bearing={bearing}', f'operating.speed_setpoint_rpm={rpm}', f'simulation.seed={seed + i}',
            f'sensor.noise_density_m_s2_per_sqrt_hz={5e-4 * noise}', f'faults={faults}'])
        twin = Twin(cfg)
        fs = twin.sample_rate_hz
        twin.advance(int(settle_s * fs))
        out = twin.advance(int(duration_s * fs))
        shaft_hz = float(np.mean(out['speed'])) / (2 * math.pi)
        name = f'{bearing} {rpm:.0f}rpm noise x{noise:g} ' + \
            (f'healthy #{i}' if loc is None else f'{loc} {length:g}mm')
        yield name, out['accel_y'], fs, shaft_hz, cfg.geometry, loc or 'healthy'
