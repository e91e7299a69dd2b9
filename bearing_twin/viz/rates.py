"""How much of each series a recording holds: the whole run decimated, the full rate in windows.

A 50 kHz vibration stream is 100 000 rows a second in rerun (2.8 MB/s with the motor signals), so the
recording keeps:
- the whole run, low-pass filtered and decimated to ``Series.decimated_hz`` (``<path>_decimated``);
- the full rate (``<path>``) for ``burst_s`` at the start of every ``period_s`` of data time, and, at the
  end of a recording (a bag's, or the bridge's at shutdown), the last ``recent_s`` of data time.

Anti-alias filter: a linear-phase FIR low-pass (``scipy.signal.firwin``, Kaiser window designed by
``kaiserord`` for ATTENUATION_DB in the stop band), pass band up to PASS_FRACTION of the decimated
Nyquist frequency, stop band from the decimated Nyquist frequency. Each decimated sample is the filter
centred on the input sample whose time it carries (the filter's delay is taken out), so the decimated
trace lies on the full-rate one wherever the signal is inside the pass band.
"""
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
# imported here, not at the first sample: the import takes about a second, which the live bridge
# would spend inside a subscription callback while DDS drops the chunks that arrive meanwhile
from scipy.signal import firwin, kaiserord, upfirdn

ATTENUATION_DB = 60.0
PASS_FRACTION = 0.8


@dataclass(frozen=True)
class Rates:
    period_s: float = 10.0     # full-rate bursts: every period_s of data time ...
    burst_s: float = 0.5       # ... the first burst_s (0: none)
    recent_s: float = 2.0      # full rate for the last recent_s at the end of the recording


FULL_RATE = Rates(period_s=1.0, burst_s=1.0, recent_s=0.0)   # every sample at its full rate


def factor_for(fs_hz: float, target_hz) -> int:
    """Decimation factor that brings fs_hz down to no less than target_hz (1: no decimation)."""
    if not target_hz or fs_hz <= target_hz:
        return 1
    return max(1, int(fs_hz // target_hz))


@lru_cache(maxsize=16)
def fir_taps(factor: int) -> np.ndarray:
    """Odd-length linear-phase low-pass for decimation by ``factor`` (cutoffs relative to fs = 1)."""
    nyq_out = 0.5 / factor
    edge = PASS_FRACTION * nyq_out
    numtaps, beta = kaiserord(ATTENUATION_DB, (nyq_out - edge) / 0.5)
    numtaps |= 1
    return firwin(numtaps, (edge + nyq_out) / 2, window=('kaiser', beta), fs=1.0)


class Decimator:
    """Streaming decimation of one series: blocks of (times ns, values (n, k)) in, decimated rows out.

    The output sample at input index m (a multiple of ``factor`` counted from the stream's first sample)
    is sum_j h[j] x[m - c + j], c = (len(h) - 1) / 2, at the time of sample m: it waits for c samples
    (3.6 ms at 50 kHz). A stream restarts (``reset``) at a gap or a new rate.
    """

    def __init__(self, factor: int, min_new: int = 1):
        self.factor = int(factor)
        self.min_new = int(min_new)   # filter only once this many samples wait (a call costs ~70 us)
        self.h = fir_taps(self.factor) if self.factor > 1 else np.ones(1)
        self.c = (self.h.size - 1) // 2
        # polyphase (scipy.signal.upfirdn computes only every factor-th output): taps delayed by p so
        # that the output centred on the first wanted sample falls on one it computes, at k0
        p = -2 * self.c % self.factor
        self._hp = np.concatenate([np.zeros(p), self.h])
        self._k0 = (2 * self.c + p) // self.factor
        self.reset()

    def reset(self):
        self._t = np.zeros(0, np.int64)
        self._x = None
        self._first = 0          # stream index of self._t[0]
        self._next = None        # stream index of the next output
        self._waiting = 0        # samples added since the last filtering

    def add(self, t_ns, values):
        values = np.asarray(values, dtype=np.float64)
        if values.ndim == 1:
            values = values[:, None]
        if self.factor == 1:
            return np.asarray(t_ns, np.int64), values
        if self._x is None:
            self._x = np.zeros((0, values.shape[1]))
            self._next = -(-self.c // self.factor) * self.factor     # the first output with a full window
        self._t = np.concatenate([self._t, t_ns])
        self._x = np.concatenate([self._x, values])
        self._waiting += len(t_ns)
        if self._waiting < self.min_new:
            return np.zeros(0, np.int64), np.zeros((0, values.shape[1]))
        return self.drain()

    def drain(self):
        """The outputs whose filter window is complete, whatever min_new says."""
        if self._x is None:
            return np.zeros(0, np.int64), np.zeros((0, 1))
        self._waiting = 0
        end = self._first + len(self._t)             # one past the last stream index held
        last = end - 1 - self.c                       # the last output whose window is complete
        if last < self._next:
            return np.zeros(0, np.int64), np.zeros((0, self._x.shape[1]))
        m = np.arange(self._next, last + 1, self.factor)
        s0 = int(m[0]) - self.c - self._first         # the first output's window starts here
        x = self._x[s0:int(m[-1]) + self.c + 1 - self._first]
        y = upfirdn(self._hp, x, down=self.factor, axis=0)[self._k0:self._k0 + m.size]
        t = self._t[m - self._first]
        self._next = int(m[-1]) + self.factor
        keep_from = self._next - self.c - self._first
        self._t, self._x = self._t[keep_from:], self._x[keep_from:]
        self._first += keep_from
        return t, y


def in_bursts(t_ns, origin_ns, rates: Rates) -> np.ndarray:
    """Which samples (times ns) fall in a full-rate burst, counted from ``origin_ns``."""
    if rates.burst_s <= 0:
        return np.zeros(len(t_ns), bool)
    if rates.burst_s >= rates.period_s:
        return np.ones(len(t_ns), bool)
    period, burst = round(rates.period_s * 1e9), round(rates.burst_s * 1e9)
    return (np.asarray(t_ns, np.int64) - origin_ns) % period < burst
