"""Vibration velocity RMS (ISO 20816-3 measurement band 10-1000 Hz) and its evaluation zone."""
import functools

import numpy as np
import scipy.fft

from bearing_twin.errors import UserError
from bearing_twin.resources import load_yaml, config_dir


def velocity_rms_mm_s(accel_m_s2, fs_hz, band_hz=(10.0, 1000.0)):
    """RMS of the velocity in band_hz, in mm/s, from an acceleration in m/s^2.

    Integration in the frequency domain (V = A / (j 2 pi f)) over the band only, so that the
    integration constant and drift below 10 Hz do not enter (Parseval on the one-sided spectrum).
    """
    a = np.asarray(accel_m_s2, dtype=float)
    n = a.size
    A = scipy.fft.rfft(a - a.mean())
    f = scipy.fft.rfftfreq(n, 1.0 / fs_hz)
    m = (f >= band_hz[0]) & (f <= min(band_hz[1], fs_hz / 2))
    if not m.any():
        return 0.0
    v = A[m] / (2j * np.pi * f[m])
    # One-sided: bins strictly between DC and Nyquist carry twice their power.
    weight = np.where((f[m] > 0) & (f[m] < fs_hz / 2), 2.0, 1.0)
    ms = np.sum(weight * np.abs(v) ** 2) / n ** 2
    return float(np.sqrt(ms) * 1e3)


@functools.lru_cache(maxsize=1)
def load_zone_table():
    # Read once per process: diagnose() runs every second in the analysis node. Treat as read-only.
    return load_yaml(config_dir() / 'params' / 'iso20816.yaml')


def iso_zone(v_rms_mm_s, machine_group='group2_rigid', table=None):
    """ISO 20816-3 zone 'A'..'D' of a velocity RMS for a machine group of the table."""
    table = table or load_zone_table()
    groups = table.get('groups', {})
    if machine_group not in groups:
        raise UserError(f'unknown ISO 20816-3 machine group {machine_group!r}; known: '
                        + ', '.join(sorted(groups)))
    g = groups[machine_group]
    for zone, key in (('A', 'zone_a_b_mm_s'), ('B', 'zone_b_c_mm_s'), ('C', 'zone_c_d_mm_s')):
        if v_rms_mm_s <= float(g[key]):
            return zone
    return 'D'
