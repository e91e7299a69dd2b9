"""analysis_node: envelope analysis of a vibration stream, verdicts on /diagnostics.

Subscribes to bearing/vibration (one PointCloud2 per block of samples, any field layout) and motor/speed,
keeps the samples of the last max_window_s, and every hop_s of *data time* (the stamps, not the wall
clock) analyses the newest window: the shortest that resolves the bearing's fault lines at the current
speed, unless window_s fixes it. Pacing by data time makes the node give the same verdicts on a live
twin, a twin running faster than real time, and a recording replayed from a bag at any rate.
"""
from collections import deque
import math
import time

import numpy as np
from rclpy.node import Node
from rcl_interfaces.msg import SetParametersResult
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import TwistStamped
from sensor_msgs.msg import PointCloud2

from bearing_twin.analysis.plausibility import check_block, check_speed
from bearing_twin.errors import UserError
from bearing_twin.ros import node_params
from bearing_twin.ros.launch import run_node
from bearing_twin.wire.diagnostics import diagnostic_array
from bearing_twin.wire.messages import pointcloud_arrays, spectrum_message, stamp_to_ns
from bearing_twin.wire.topics import TOPICS, msg_class, qos_profile

LEVELS = {'healthy': DiagnosticStatus.OK, 'unclear': DiagnosticStatus.WARN}
FAULT_LEVEL = DiagnosticStatus.ERROR


class AnalysisNode(Node):

    def __init__(self, **kwargs):
        super().__init__('analysis_node', **kwargs)
        from bearing_twin.model.bearing_geometry import bearing_by_designation

        self._s = node_params.declare_analysis_parameters(self)
        self._geometry = bearing_by_designation(self._s.bearing)
        self._status_name = self._s.status_name or f'{self.get_namespace().rstrip("/")}/bearing'
        self.create_subscription(PointCloud2, TOPICS['vibration'].name, self._on_vibration,
                                 qos_profile('vibration'))
        self.create_subscription(TwistStamped, TOPICS['speed'].name, self._on_speed, qos_profile('speed'))
        self._diag = self.create_publisher(DiagnosticArray, TOPICS['diagnostics'].name,
                                           qos_profile('diagnostics'))
        self._spectrum = self.create_publisher(msg_class(TOPICS['envelope_spectrum'].type),
                                               TOPICS['envelope_spectrum'].name,
                                               qos_profile('envelope_spectrum'))
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._blocks = deque()        # (first-sample stamp ns, samples)
        self._speeds = deque()        # (stamp ns, rad/s)
        self._fs = None
        self._next_ns = None          # expected stamp of the next block
        self._next_analysis_ns = None
        self._gaps = 0
        self._updates = 0
        self._warned_field = False
        self.get_logger().info(f'bearing {self._s.bearing}, field {self._s.vibration_field}, '
                               f'hop {self._s.hop_s:g} s, window '
                               f'{"auto" if not self._s.window_s else f"{self._s.window_s:g} s"}')

    # ------------------------------------------------------------ parameters

    def _on_set_parameters(self, params):
        changes = {}
        detector = {}
        try:
            for p in params:
                if p.name.startswith('detector.'):
                    detector[p.name[len('detector.'):]] = p.value
                elif p.name in ('window_s', 'hop_s', 'shaft_speed_rad_s'):
                    lo, hi = {'window_s': (0.0, self._s.max_window_s), 'hop_s': (0.01, 60.0),
                              'shaft_speed_rad_s': (0.0, 1e4)}[p.name]
                    changes[p.name] = node_params.finite(p.name, p.value, lo, hi)
            if detector:
                current = {n: p.value for n, p in self.get_parameters_by_prefix('detector').items()}
                changes['detector'] = node_params.detector_settings({**current, **detector})
        except UserError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        for k, v in changes.items():
            setattr(self._s, k, v)
        return SetParametersResult(successful=True)

    # ------------------------------------------------------------ input

    def _on_speed(self, msg):
        bad = check_speed(msg.twist.angular.z)
        if bad is not None:
            self._implausible(*bad)
            return
        self._speeds.append((stamp_to_ns(msg.header.stamp), float(msg.twist.angular.z)))

    def _implausible(self, check, what):
        """A message failing a plausibility check: WARN naming it; no verdict from that message."""
        self._publish(DiagnosticStatus.WARN, f'implausible input ({check}: {what}); no verdict from it',
                      {'plausibility_check': check, 'plausibility': what})

    def _on_vibration(self, msg):
        try:
            stamp, cols = pointcloud_arrays(msg)
        except UserError as exc:
            self._implausible('layout', str(exc))
            self._restart('a malformed vibration message')
            return
        x = cols.get(self._s.vibration_field)
        if x is None:
            if not self._warned_field:
                self.get_logger().error(f'vibration has no field {self._s.vibration_field!r} '
                                        f'(fields: {", ".join(cols)}); set vibration_field')
                self._warned_field = True
            return
        fs = self._s.sample_rate_hz or self._rate_from(cols.get('t_offset'))
        if not fs:
            return
        bad = check_block(x, cols.get('t_offset'), fs) if np.isfinite(fs) and fs > 0 else (
            'time_base', f't_offset gives a sample rate of {fs!r} Hz')
        if bad is not None:
            # the samples are not used; the next block cannot continue the window across them
            self._next_ns = stamp          # the WARN carries this message's stamp
            self._implausible(*bad)
            self._restart(f'implausible vibration samples ({bad[0]})')
            self._next_ns = None
            return
        if self._fs is not None and abs(fs - self._fs) > 1e-6 * self._fs:
            self._restart(f'sample rate changed from {self._fs:g} to {fs:g} Hz')
        if self._next_ns is not None and abs(stamp - self._next_ns) > 0.5e9 / fs:
            self._gaps += 1
            self._restart(f'gap in the vibration stamps ({(stamp - self._next_ns) * 1e-9:+.6f} s)')
        self._fs = fs
        self._blocks.append((stamp, x.astype(np.float64)))
        self._next_ns = stamp + round(len(x) * 1e9 / fs)
        keep_ns = self._s.max_window_s * 1e9
        while self._blocks and self._next_ns - (self._blocks[0][0] + len(self._blocks[0][1]) * 1e9 / fs) \
                > keep_ns:
            self._blocks.popleft()
        while self._speeds and self._speeds[0][0] < self._next_ns - keep_ns - 1e9:
            self._speeds.popleft()
        if self._next_analysis_ns is None:
            self._next_analysis_ns = stamp + round(self._s.hop_s * 1e9)
        if self._next_ns >= self._next_analysis_ns:
            self._analyse()
            hop_ns = round(self._s.hop_s * 1e9)
            # one analysis per hop; a backlog (a bag replayed fast) is not worked off twice
            self._next_analysis_ns += hop_ns * max(1, math.ceil(
                (self._next_ns - self._next_analysis_ns + 1) / hop_ns))

    def _rate_from(self, t_offset):
        if t_offset is None or len(t_offset) < 2:
            if not self._warned_field:
                self.get_logger().error('vibration has no t_offset field: set sample_rate_hz')
                self._warned_field = True
            return None
        with np.errstate(all='ignore'):
            return (len(t_offset) - 1) / np.float64(t_offset[-1] - t_offset[0])

    def _restart(self, why):
        self.get_logger().warning(f'{why}: window restarted')
        self._blocks.clear()
        self._next_analysis_ns = None

    # ------------------------------------------------------------ analysis

    def _shaft(self, start_ns, end_ns):
        """Shaft speed over the window (rad/s) and, where it varies, a per-sample speed signal."""
        if self._s.shaft_speed_rad_s > 0:
            return self._s.shaft_speed_rad_s, None
        inside = [(t, w) for t, w in self._speeds if start_ns <= t < end_ns]
        if not inside:
            inside = list(self._speeds)[-1:]
        if not inside:
            return None, None
        speeds = [w for _, w in inside]
        mean = sum(speeds) / len(speeds)
        return mean, inside if max(speeds) - min(speeds) > 0.01 * abs(mean) else None

    def _window_s(self, shaft_hz):
        if self._s.window_s:
            return self._s.window_s
        from bearing_twin.analysis.detector import minimum_duration_s
        need = minimum_duration_s(shaft_hz, self._geometry, self._s.detector)
        return min(self._s.max_window_s, max(self._s.min_window_s, need))

    def _analyse(self):
        from bearing_twin.analysis.detector import diagnose
        from bearing_twin.model.bearing_geometry import fault_frequencies

        fs, end_ns = self._fs, self._next_ns
        have = sum(len(b) for _, b in self._blocks)
        omega, varying = self._shaft(end_ns - have * 1e9 / fs, end_ns)
        if omega is None or omega <= 0:
            self._publish(DiagnosticStatus.STALE, 'no shaft speed (motor/speed or shaft_speed_rad_s)', {})
            return
        shaft_hz = omega / (2 * math.pi)
        window_s = self._window_s(shaft_hz)
        n = int(round(window_s * fs))
        if have < n:
            self._publish(DiagnosticStatus.STALE, f'filling the window ({have / fs:.2f} of {window_s:.2f} s)',
                          {'window_s': window_s})
            return
        x = np.concatenate([b for _, b in self._blocks])[-n:]
        start_ns = end_ns - round(n * 1e9 / fs)
        speed_signal = None
        if varying is not None:
            t = np.array([(s - start_ns) * 1e-9 for s, _ in varying])
            speed_signal = np.interp(np.arange(n) / fs, t, [w for _, w in varying])
        t0 = time.perf_counter()
        try:
            res = diagnose(x, fs, shaft_hz, self._geometry, self._s.detector, speed_signal=speed_signal)
        except (UserError, ValueError) as exc:
            self._publish(DiagnosticStatus.WARN, f'analysis refused the window: {exc}', {})
            return
        elapsed = time.perf_counter() - t0
        self._updates += 1
        evidence = res.to_dict()
        level = LEVELS.get(res.verdict, FAULT_LEVEL)
        message = 'healthy' if res.verdict == 'healthy' else (
            'unclear' if res.verdict == 'unclear' else f'{res.verdict} fault')
        # res.shaft_hz: the speed the detector used (read from the record where the given one was off)
        values = {'verdict': res.verdict, 'confidence': res.confidence, 'shaft_hz': res.shaft_hz,
                  'window_s': n / fs, 'window_start_ns': start_ns, 'window_end_ns': end_ns,
                  'sample_rate_hz': fs, 'analysis_time_ms': elapsed * 1e3, 'updates': self._updates,
                  'gaps': self._gaps, 'bearing': self._s.bearing,
                  'band_hz': list(res.band_hz) if res.band_hz is not None else None}
        values.update({f'{k}_hz': v for k, v in fault_frequencies(self._geometry, res.shaft_hz).items()
                       if k != 'shaft'})
        evidence.pop('fault_frequencies_hz', None)      # already above as bpfo_hz, ...
        for k, v in _flatten(evidence).items():
            values.setdefault(k, v)
        self._publish(level, f'{message} (confidence {res.confidence:.2f})', values)
        if self._s.publish_spectrum and res.spectrum is not None:
            freq, amp = res.spectrum
            self._spectrum.publish(spectrum_message(end_ns, freq, amp))

    def _publish(self, level, message, values):
        self._diag.publish(diagnostic_array(self._next_ns or 0, level, self._status_name, message,
                                            self._s.bearing, values))


def _flatten(d, prefix=''):
    out = {}
    for k, v in d.items():
        key = f'{prefix}{k}'
        if isinstance(v, dict):
            out.update(_flatten(v, key + '.'))
        else:
            out[key] = v
    return out


def main(args=None):
    return run_node(AnalysisNode, args, 'analysis_node')


if __name__ == '__main__':
    raise SystemExit(main())
