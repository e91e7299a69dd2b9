"""Logging the twin's messages into a rerun recording: time series as columns, spectrum, verdicts.

Samples arrive in blocks (one PointCloud2 per chunk of the twin); each block becomes rows of a column
sent with ``send_columns``, never a log call per sample. Blocks are gathered until ``batch_s`` of data
time is buffered per entity, which divides the number of calls (each costs about 0.3 ms here) without
delaying the picture by more than that. Every row is placed at its sample's own time,
header.stamp + t_offset, on the timeline TIMELINE. Which samples go at the full rate and which only
decimated: bearing_twin.viz.rates (``flush(final=True)`` at the end sends the recent full-rate window).
"""
from collections import deque

import numpy as np
import rerun as rr

from bearing_twin.viz import entities as E
from bearing_twin.viz.markers import fault_markers
from bearing_twin.viz.rates import Decimator, Rates, factor_for, in_bursts
from bearing_twin.viz.verdicts import ERROR, OK, RERUN_LEVEL, WARN, health_text, verdict_text

DEFAULT_BATCH_S = 0.1
SLOW_BATCH_NS = 1_000_000_000


class _Buffer:
    def __init__(self):
        self.times, self.values, self.rows = [], [], 0

    def add(self, t_ns, values):
        self.times.append(t_ns)
        self.values.append(values)
        self.rows += len(t_ns)

    def span_ns(self):
        return int(self.times[-1][-1] - self.times[0][0]) if self.times else 0


class TwinLogger:
    """Writes one twin's data into ``recording`` (a rerun.RecordingStream) at the paths of entities."""

    def __init__(self, recording, batch_s=DEFAULT_BATCH_S, n_harmonics=3, rates=Rates()):
        self.rec = recording
        self.rates = rates
        self._origin_ns = None        # data time of the first sample: the full-rate bursts count from it
        self._decimators = {}         # path -> [Decimator, sample period ns, expected next ns, Series]
        self._recent = {}             # path -> deque of (times, values) at full rate outside the bursts
        self.rates_hz = {}            # path -> sample rate of what it holds (full and decimated)
        self.batch_ns = int(batch_s * 1e9)
        self.n_harmonics = int(n_harmonics)
        self.wall_clock = None        # decided by the first stamp (entities.WALL_CLOCK_FROM_NS)
        self.rows = {}                # entity path -> rows sent (the tests compare with the bag)
        self.spectra = 0
        self.verdicts = 0
        self._buffers = {}
        self._styled = set()

    # ------------------------------------------------------------ time

    def _kind(self, ns):
        if self.wall_clock is None:
            self.wall_clock = int(ns) >= E.WALL_CLOCK_FROM_NS
        return self.wall_clock

    def _time_column(self, t_ns):
        if self._kind(t_ns[0]):
            return rr.TimeColumn(E.TIMELINE, timestamp=t_ns.astype('datetime64[ns]'))
        return rr.TimeColumn(E.TIMELINE, duration=t_ns.astype('timedelta64[ns]'))

    def _set_time(self, ns):
        ns = int(ns)
        if self._kind(ns):
            self.rec.set_time(E.TIMELINE, timestamp=np.datetime64(ns, 'ns'))
        else:
            self.rec.set_time(E.TIMELINE, duration=np.timedelta64(ns, 'ns'))

    # ------------------------------------------------------------ time series

    def _style(self, path, names, colors):
        if path not in self._styled:
            self.rec.log(path, rr.SeriesLines(names=list(names), colors=list(colors)), static=True)
            self._styled.add(path)

    def _add(self, path, t_ns, values, batch_ns=None):
        buf = self._buffers.setdefault(path, _Buffer())
        buf.add(t_ns, values)
        if buf.span_ns() >= (batch_ns or self.batch_ns):
            self._send(path)

    def _send(self, path):
        buf = self._buffers.pop(path, None)
        if buf is None or not buf.rows:
            return
        t = np.concatenate(buf.times)
        v = np.concatenate(buf.values)
        rr.send_columns(path, indexes=[self._time_column(t)], columns=rr.Scalars.columns(scalars=v),
                        recording=self.rec)
        self.rows[path] = self.rows.get(path, 0) + len(t)

    def flush(self, final=False):
        """Send every buffered block; ``final`` (end of a bag, shutdown of the bridge): the recent
        full-rate window too."""
        for state in self._decimators.values():
            self._drain(state[3], state)
        if final:
            for path, blocks in self._recent.items():
                for t, v in blocks:
                    self._add(path, t, v)
            self._recent.clear()
        for path in list(self._buffers):
            self._send(path)

    def _keep_recent(self, path, t, v):
        if self.rates.recent_s <= 0 or not len(t):
            return
        q = self._recent.setdefault(path, deque())
        q.append((t, v))
        horizon = int(t[-1]) - round(self.rates.recent_s * 1e9)
        while q and q[0][0][-1] < horizon:
            q.popleft()
        if q and q[0][0][0] < horizon:
            t0, v0 = q[0]
            keep = t0 >= horizon
            q[0] = (t0[keep], v0[keep])

    def _decimated(self, series, t, v):
        """The whole-run series: the block through the series' decimator (restarted at a gap)."""
        state = self._decimators.get(series.path)
        period = (int(t[-1]) - int(t[0])) / (len(t) - 1) if len(t) > 1 else (state[1] if state else None)
        if period is None or period <= 0:
            return
        if (state is None or abs(period - state[1]) > 1e-6 * state[1]
                or abs(int(t[0]) - state[2]) > period / 2):
            fs = 1e9 / period
            if state is not None:
                self._drain(series, state)
            state = [Decimator(factor_for(fs, series.decimated_hz), min_new=int(self.batch_ns / period)),
                     period, None, series]
            self._decimators[series.path] = state
            rate = fs / state[0].factor
            self.rates_hz[series.decimated_path] = rate
            label = f'{rate / 1e3:g} kHz' if rate >= 1e3 else f'{rate:g} Hz'
            # the decimated lines: the series' colours, paler, so the full-rate lines stand out on them
            self._style(series.decimated_path, [f'{n}, {label}' for n in series.names],
                        [tuple(int(c + (255 - c) * 0.55) for c in col) for col in series.colors])
        state[2] = int(t[-1]) + round(period)
        td, vd = state[0].add(t, v)
        if len(td):
            self._add(series.decimated_path, td, vd, self._batch_for(series))

    def _batch_for(self, series):
        # the slow plots (speed, torques) look 10 s back: a second more of delay is not seen there, and
        # five times fewer sends (about 0.5 ms each) is 1 % of a core less for the live bridge
        return self.batch_ns if series.full_rate else max(self.batch_ns, SLOW_BATCH_NS)

    def _drain(self, series, state):
        td, vd = state[0].drain()
        if len(td):
            self._add(series.decimated_path, td, vd, self._batch_for(series))

    @staticmethod
    def _sample_times(stamp_ns, cols):
        t_off = cols.get('t_offset')
        if t_off is None:
            raise ValueError('cloud without a t_offset field')
        return int(stamp_ns) + np.round(np.asarray(t_off, dtype=np.float64) * 1e9).astype(np.int64)

    def _series(self, series, t_ns, cols):
        if not all(f in cols for f in series.fields) or not len(t_ns):
            return False
        v = np.column_stack([np.asarray(cols[f], dtype=np.float64) for f in series.fields])
        if series.scale != 1.0:
            v = v * series.scale
        if self._origin_ns is None:
            self._origin_ns = int(t_ns[0])
        if len(t_ns) > 1:
            self.rates_hz.setdefault(series.path, 1e9 * (len(t_ns) - 1) / float(t_ns[-1] - t_ns[0]))
        if series.decimated_hz:
            self._decimated(series, t_ns, v)
            if not series.full_rate:
                return True
            full = in_bursts(t_ns, self._origin_ns, self.rates)
            self._keep_recent(series.path, t_ns[~full], v[~full])
            if full.any() and not full[-1]:
                self._break(series.path, int(t_ns[full][-1]) + 1)
            t_ns, v = t_ns[full], v[full]
        self._style(series.path, series.names, series.colors)
        if len(t_ns):
            self._add(series.path, t_ns, v)
        return True

    def _break(self, path, t_ns):
        """End a burst: a Clear just after its last sample, so no line is drawn to the next one."""
        self._set_time(t_ns)
        self.rec.log(path, rr.Clear(recursive=False))

    def vibration(self, stamp_ns, cols):
        """One bearing/vibration cloud: outer-ring acceleration (and displacement where present)."""
        t = self._sample_times(stamp_ns, cols)
        if not self._series(E.ACCEL, t, cols):
            # a recording's own acceleration channels (an imported bag: one field 'accel')
            fields = [k for k in cols if k.startswith('accel')]
            if fields:
                names = [k[len('accel_'):] if k.startswith('accel_') else k for k in fields]
                colors = tuple((E.ACCEL.colors * len(fields))[:len(fields)])
                self._series(E.Series(E.ACCEL.path, tuple(fields), tuple(names), E.ACCEL.unit, colors,
                                      decimated_hz=E.ACCEL.decimated_hz), t, cols)
        self._series(E.DISP, t, cols)

    def signals(self, stamp_ns, cols):
        """One motor/signals cloud: shaft speed, torques and phase currents (instantaneous samples)."""
        t = self._sample_times(stamp_ns, cols)
        for s in E.SIGNALS_SERIES:
            self._series(s, t, cols)

    def speed_mean(self, stamp_ns, rad_s):
        """motor/speed (the chunk mean): the only speed an imported recording has."""
        self._style(E.SPEED_MEAN.path, E.SPEED_MEAN.names, E.SPEED_MEAN.colors)
        self._add(E.SPEED_MEAN.path, np.array([int(stamp_ns)], dtype=np.int64), np.array([[float(rad_s)]]))

    # ------------------------------------------------------------ analysis

    def spectrum(self, stamp_ns, freq, amp, geom=None, shaft_hz=None):
        """The latest envelope spectrum and, given the bearing and the shaft speed, its fault markers."""
        freq = np.asarray(freq, dtype=np.float64)
        amp = np.asarray(amp, dtype=np.float64)
        keep = freq > 0          # the DC bin (mean squared envelope) would flatten every line
        freq, amp = freq[keep], amp[keep]
        if freq.size == 0:
            return
        df = float(np.median(np.diff(freq))) if freq.size > 1 else 1.0
        # the detector's spectrum is of a pre-whitened signal, in no physical unit: shown over its median
        # (the floor), a line reads as how many times the floor it stands (entities.SPECTRUM_UNIT)
        floor = float(np.median(amp))
        if floor > 0:
            amp = amp / floor
        self._set_time(stamp_ns)
        self.rec.log(E.SPECTRUM, rr.BarChart(amp, abscissa=freq, widths=np.full(freq.size, df, np.float32),
                                             color=(31, 119, 180)))
        self.spectra += 1
        if geom is None or not shaft_hz:
            return
        top = float(amp.max()) if amp.size else 1.0
        for fam, lines in fault_markers(geom, shaft_hz, self.n_harmonics).items():
            lines = [f for f in lines if f <= freq[-1]]
            label, color = E.MARKER_FAMILIES[fam]
            self.rec.log(E.marker_path(fam), rr.BarChart(
                np.full(len(lines), top), abscissa=np.array(lines),
                widths=np.full(len(lines), max(df, 0.003 * freq[-1]), np.float32), color=color))

    def status(self, stamp_ns, status):
        """A DiagnosticStatus of the analysis ('.../bearing') or of the twin ('.../twin')."""
        if status.kind == 'twin':
            if status.level == OK:
                return          # the twin says 'running' every second; only problems go to the log
            self._set_time(stamp_ns)
            self.rec.log(E.HEALTH, rr.TextLog(health_text(status),
                                              level=RERUN_LEVEL.get(status.level, 'WARN')))
            return
        self._set_time(stamp_ns)
        self.rec.log(E.VERDICTS, rr.TextLog(verdict_text(status),
                                            level=RERUN_LEVEL.get(status.level, 'WARN')))
        self.verdicts += 1
        conf = status.number('confidence')
        if conf is not None and status.level in (OK, WARN, ERROR) and 'verdict' in status.values:
            self.rec.log(E.CONFIDENCE, rr.Scalars(conf))
