"""The analysis node's schedule, run over a recorded vibration stream that carries no verdicts.

Same rules as bearing_twin.ros.analysis_node, so `bearing-twin view` of a bag shows the verdicts a live
analysis node would have published: every ``hop_s`` of data time the newest window is diagnosed; the
window is the shortest that resolves the bearing's lines at the window's mean speed (within
min/max_window_s); a gap in the stamps restarts the window; a block failing a plausibility check
(analysis.plausibility.check_block) gives a WARN naming the check, no verdict, and restarts the
window. The numerics are bearing_twin.analysis.detector's; this module only slices the stream and
formats the result as the node's DiagnosticStatus would read.
"""
from dataclasses import dataclass
import math

import numpy as np

from bearing_twin.analysis.detector import DetectorSettings, diagnose, minimum_duration_s
from bearing_twin.analysis.plausibility import check_block, check_speed
from bearing_twin.model.bearing_geometry import fault_frequencies
from bearing_twin.viz.verdicts import ERROR, OK, STALE, WARN, Status

LEVELS = {'healthy': OK, 'unclear': WARN}   # any fault verdict: ERROR (as the node)


@dataclass
class Result:
    stamp_ns: int
    status: Status
    spectrum: tuple = None        # (frequency Hz, amplitude) or None
    shaft_hz: float = None


def _fmt(v):
    return f'{v:.6g}' if isinstance(v, float) else str(v)


def analyse_blocks(blocks, speeds, geom, bearing_name, status_name='/bearing', hop_s=0.5,
                   min_window_s=0.5, max_window_s=4.0, settings=DetectorSettings()):
    """[Result] for ``blocks`` [(first-sample stamp ns, fs Hz, samples[, t_offset])] and ``speeds``
    [(stamp ns, rad/s)].

    Blocks must be in stamp order, as the bag delivers them.
    """
    out = []
    for stamp, w in speeds:
        bad = check_speed(w)
        if bad is not None:
            out.append(_implausible(stamp, status_name, bad))
    speeds = [(s, w) for s, w in speeds if check_speed(w) is None]
    speed_t = np.array([s for s, _ in speeds], dtype=np.int64)
    speed_v = np.array([w for _, w in speeds], dtype=np.float64)
    window, fs, next_ns, next_analysis = [], None, None, None
    hop_ns = round(hop_s * 1e9)
    for stamp, rate, x, *t_off in blocks:
        bad = check_block(x, t_off[0] if t_off else None, rate) if np.isfinite(rate) and rate > 0 else (
            'time_base', f't_offset gives a sample rate of {rate!r} Hz')
        if bad is not None:
            out.append(_implausible(stamp, status_name, bad))
            window, fs, next_analysis = [], None, None
            continue
        if fs is not None and (abs(rate - fs) > 1e-6 * fs or abs(stamp - next_ns) > 0.5e9 / fs):
            window, next_analysis = [], None      # a gap or a new rate: the window restarts
        fs = rate
        window.append(x)
        next_ns = stamp + round(len(x) * 1e9 / fs)
        while len(window) > 1 and sum(len(b) for b in window[1:]) >= max_window_s * fs:
            window.pop(0)
        if next_analysis is None:
            next_analysis = stamp + hop_ns
        if next_ns >= next_analysis:
            out.append(_analyse(window, fs, next_ns, speed_t, speed_v, geom, bearing_name, status_name,
                                min_window_s, max_window_s, settings))
            next_analysis += hop_ns * max(1, math.ceil((next_ns - next_analysis + 1) / hop_ns))
    out.sort(key=lambda r: r.stamp_ns)
    return out


def _implausible(stamp_ns, status_name, bad):
    check, what = bad
    return Result(stamp_ns, Status(WARN, status_name,
                                   f'implausible input ({check}: {what}); no verdict from it',
                                   {'plausibility_check': check, 'plausibility': what}))


def _analyse(window, fs, end_ns, speed_t, speed_v, geom, bearing_name, status_name, min_w, max_w, settings):
    have = sum(len(b) for b in window)
    start_have = end_ns - round(have * 1e9 / fs)
    inside = (speed_t >= start_have) & (speed_t < end_ns)
    if not inside.any():          # as the node: the latest speed received before the window's end
        before = np.flatnonzero(speed_t < end_ns)
        if before.size:
            inside[before[-1]] = True
    if not inside.any():
        return Result(end_ns, Status(STALE, status_name, 'no shaft speed (motor/speed)'))
    w = speed_v[inside]
    omega = float(w.mean())
    if omega <= 0:
        return Result(end_ns, Status(STALE, status_name, 'shaft at rest'))
    shaft_hz = omega / (2 * math.pi)
    window_s = min(max_w, max(min_w, minimum_duration_s(shaft_hz, geom, settings)))
    n = int(round(window_s * fs))
    if have < n:
        return Result(end_ns, Status(STALE, status_name,
                                     f'filling the window ({have / fs:.2f} of {window_s:.2f} s)',
                                     {'window_s': _fmt(window_s)}))
    x = np.concatenate(window)[-n:]
    start_ns = end_ns - round(n * 1e9 / fs)
    speed_signal = None
    if w.max() - w.min() > 0.01 * abs(omega):
        t = (speed_t[inside] - start_ns) * 1e-9
        speed_signal = np.interp(np.arange(n) / fs, t, w)
    try:
        res = diagnose(x, fs, shaft_hz, geom, settings, speed_signal=speed_signal)
    except ValueError as exc:
        return Result(end_ns, Status(WARN, status_name, f'analysis refused the window: {exc}'))
    level = LEVELS.get(res.verdict, ERROR)
    message = res.verdict if res.verdict in LEVELS else f'{res.verdict} fault'
    # the speed the detector used (read from the record where the given one was off)
    shaft_hz = res.shaft_hz
    values = {'verdict': res.verdict, 'confidence': _fmt(float(res.confidence)), 'shaft_hz': _fmt(shaft_hz),
              'window_s': _fmt(n / fs), 'window_start_ns': str(start_ns), 'window_end_ns': str(end_ns),
              'sample_rate_hz': _fmt(float(fs)), 'bearing': bearing_name}
    values.update({f'{k}_hz': _fmt(float(v)) for k, v in fault_frequencies(geom, shaft_hz).items()
                   if k != 'shaft'})
    return Result(end_ns, Status(level, status_name, f'{message} (confidence {res.confidence:.2f})', values),
                  res.spectrum, shaft_hz)
