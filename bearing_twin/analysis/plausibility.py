"""Plausibility of vibration samples, checked before any diagnosis: the one place these rules live.

A file can pass every format check and still hold samples no accelerometer produced (a .mat, CSV or
WAV file has no checksum; a sensor saturates or its cable breaks). The checks, by the name a user
sees:

- ``non_finite``: NaN or infinite acceleration;
- ``beyond_bound``: ``|a| > ACCEL_BOUND_M_S2`` (1e4 m/s^2, about 1000 g). No bearing-housing
  vibration comes near it: general-purpose IEPE accelerometers of the 100 mV/g class span +-50 g
  (about 490 m/s^2), shock-rated ones +-500 to 1000 g; the CWRU records peak at 114 m/s^2 (measured
  on the 54 drive- and fan-end records), the shipped twin bags at 8 m/s^2;
- ``stuck``: ``STUCK_RUN`` (64) or more consecutive identical samples (a frozen converter or a dead
  channel; the longest run in the CWRU records is 3, in the twin's float32 samples 1);
- ``clipped``: ``CLIP_RUN`` (4) or more consecutive samples at the record's largest or smallest value
  (a saturated input flattens its peaks; a real peak is one sample: 1 in every CWRU record);
- ``time_base``: consecutive sample times more than half a period from 1/fs apart, or not increasing
  (a dropped message, a repeated or reordered block);
- ``speed``: a shaft speed that is not finite or beyond ``SPEED_BOUND_RAD_S`` (1e4 rad/s, 95 000 rpm).

A record is analysed on its longest stretch without excluded samples or time-base breaks (the clean
part); ``Plausibility`` says what was excluded, where. More than ``MAX_EXCLUDED_FRACTION`` of the
samples excluded makes the record mostly implausible: its verdict is 'unclear', never a diagnosis.
On a live stream (``check_block``) a block failing any check yields no verdict at all.
"""
from dataclasses import dataclass, field

import numpy as np

ACCEL_BOUND_M_S2 = 1.0e4
SPEED_BOUND_RAD_S = 1.0e4
STUCK_RUN = 64
CLIP_RUN = 4
TIME_BASE_TOLERANCE = 0.5        # of a sample period
MAX_EXCLUDED_FRACTION = 0.5
CHECKS = ('non_finite', 'beyond_bound', 'stuck', 'clipped', 'time_base', 'speed')


@dataclass
class Plausibility:
    n: int
    fs_hz: float
    clean: slice                                  # the longest stretch the analysis may use
    excluded: list = field(default_factory=list)  # {'check', 'samples', 'first_s', 'last_s'}
    excluded_samples: int = 0                     # samples failing a value check (not time-base breaks)

    @property
    def ok(self) -> bool:
        return not self.excluded

    @property
    def excluded_fraction(self) -> float:
        return self.excluded_samples / self.n if self.n else 1.0

    @property
    def mostly_implausible(self) -> bool:
        return self.excluded_fraction > MAX_EXCLUDED_FRACTION

    def describe(self) -> str:
        parts = [f'{e["check"]}: {e["samples"]} {"breaks" if e["check"] == "time_base" else "samples"} '
                 f'({e["first_s"]:.4g}-{e["last_s"]:.4g} s)' for e in self.excluded]
        kept = (self.clean.stop - self.clean.start) / self.fs_hz
        return (f'excluded {"; ".join(parts)}; analysed the clean part {self.clean.start / self.fs_hz:.4g}-'
                f'{self.clean.stop / self.fs_hz:.4g} s ({kept:.4g} of {self.n / self.fs_hz:.4g} s)')

    def to_dict(self) -> dict:
        return {'excluded': self.excluded, 'excluded_fraction': round(self.excluded_fraction, 6),
                'clean_s': [self.clean.start / self.fs_hz, self.clean.stop / self.fs_hz],
                'record_s': self.n / self.fs_hz, 'mostly_implausible': self.mostly_implausible,
                'summary': self.describe()}


def _runs(x):
    """(start, length, value) of the runs of equal consecutive values of x."""
    if x.size == 0:
        return np.zeros(0, int), np.zeros(0, int)
    change = np.flatnonzero(x[1:] != x[:-1]) + 1
    starts = np.concatenate([[0], change])
    lengths = np.diff(np.concatenate([starts, [x.size]]))
    return starts, lengths


def value_masks(x, bound=ACCEL_BOUND_M_S2) -> dict:
    """check name -> boolean mask of the samples of x failing it (non_finite, beyond_bound, stuck,
    clipped)."""
    x = np.asarray(x, dtype=np.float64)
    finite = np.isfinite(x)
    masks = {'non_finite': ~finite, 'beyond_bound': finite & (np.abs(np.where(finite, x, 0.0)) > bound)}
    stuck = np.zeros(x.size, bool)
    clipped = np.zeros(x.size, bool)
    starts, lengths = _runs(x)
    good = finite & ~masks['beyond_bound']
    if good.any():
        hi, lo = x[good].max(), x[good].min()
        for s, n in zip(starts[lengths >= CLIP_RUN], lengths[lengths >= CLIP_RUN]):
            if n >= STUCK_RUN:
                stuck[s:s + n] = True
            elif hi > lo and x[s] in (hi, lo):
                clipped[s:s + n] = True
    masks['stuck'], masks['clipped'] = stuck, clipped
    return masks


def time_base_breaks(t, fs_hz) -> list:
    """[index, step s] where sample index does not follow index-1 by 1/fs (within half a period)."""
    t = np.asarray(t, dtype=np.float64)
    if t.size < 2:
        return []
    step = np.diff(t)
    bad = ~np.isfinite(step) | (np.abs(step - 1.0 / fs_hz) > TIME_BASE_TOLERANCE / fs_hz)
    return [[int(i) + 1, float(step[i])] for i in np.flatnonzero(bad)]


def assess(x, fs_hz, breaks=(), speed=None, bound=ACCEL_BOUND_M_S2) -> Plausibility:
    """What of record ``x`` (m/s^2, at ``fs_hz``) is implausible and which stretch is clean.

    ``breaks``: time-base breaks [(index, step s)] (time_base_breaks); ``speed``: per-sample shaft
    speed (rad/s) where the record has one.
    """
    x = np.asarray(x, dtype=np.float64)
    n = x.size
    masks = value_masks(x, bound)
    if speed is not None:
        s = np.asarray(speed, dtype=np.float64)
        masks['speed'] = ~np.isfinite(s) | (np.abs(np.where(np.isfinite(s), s, 0.0)) > SPEED_BOUND_RAD_S)
    bad = np.zeros(n, bool)
    excluded = []
    for check, m in masks.items():
        if m.any():
            idx = np.flatnonzero(m)
            excluded.append({'check': check, 'samples': int(idx.size), 'first_s': idx[0] / fs_hz,
                             'last_s': idx[-1] / fs_hz})
            bad |= m
    if len(breaks):
        idx = [b[0] for b in breaks]
        excluded.append({'check': 'time_base', 'samples': len(idx), 'first_s': idx[0] / fs_hz,
                         'last_s': idx[-1] / fs_hz, 'largest_step_s': max(abs(b[1]) for b in breaks
                                                                           if np.isfinite(b[1])) if any(
                             np.isfinite(b[1]) for b in breaks) else None})
    # clean stretches: runs of good samples, cut where the time base breaks
    good = ~bad
    cut = np.zeros(n, bool)
    cut[[b[0] for b in breaks if 0 < b[0] < n]] = True
    first = good & (np.concatenate([[True], ~good[:-1]]) | cut)
    best = (0, 0)
    if good.any():
        ids = np.cumsum(first) * good
        lengths = np.bincount(ids)[1:]
        k = int(np.argmax(lengths))
        s0 = int(np.flatnonzero(first)[k])
        best = (s0, s0 + int(lengths[k]))
    return Plausibility(n, float(fs_hz), slice(*best), excluded, int(bad.sum()))


def check_block(x, t_offset=None, fs_hz=None, bound=ACCEL_BOUND_M_S2):
    """(check, what) for the first check a block of live samples fails, else None."""
    for check, m in value_masks(x, bound).items():
        if m.any():
            return check, f'{int(m.sum())} of {m.size} samples'
    if t_offset is not None and fs_hz:
        br = time_base_breaks(t_offset, fs_hz)
        if br:
            return 'time_base', f'{len(br)} uneven steps in t_offset'
    return None


def check_speed(omega_rad_s):
    """(check, what) where a shaft speed is implausible, else None."""
    w = float(omega_rad_s)
    if not np.isfinite(w) or abs(w) > SPEED_BOUND_RAD_S:
        return 'speed', f'{w!r} rad/s'
    return None
