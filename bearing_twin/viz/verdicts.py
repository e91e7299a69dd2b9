"""DiagnosticStatus entries as verdict log lines: which statuses, what level, what text.

The analysis node's status is '<namespace>/bearing', the twin's own '<namespace>/twin'
(bearing_twin.ros.analysis_node, twin_node). The rerun level follows the diagnostic level:
OK -> INFO, WARN -> WARN, ERROR (a fault verdict) -> ERROR, STALE (no data yet) -> DEBUG.
"""
from dataclasses import dataclass, field
import math

from bearing_twin.wire.diagnostics import values_of

OK, WARN, ERROR, STALE = 0, 1, 2, 3
RERUN_LEVEL = {OK: 'INFO', WARN: 'WARN', ERROR: 'ERROR', STALE: 'DEBUG'}
LEVEL_NAME = {OK: 'OK', WARN: 'WARN', ERROR: 'ERROR', STALE: 'STALE'}


@dataclass
class Status:
    level: int
    name: str
    message: str
    values: dict = field(default_factory=dict)

    @property
    def kind(self) -> str:
        """'bearing' (analysis verdict), 'twin' (twin health) or the name's last part."""
        return self.name.rstrip('/').rsplit('/', 1)[-1]

    @property
    def namespace(self) -> str:
        return self.name.rstrip('/').rpartition('/')[0]

    def number(self, key):
        try:
            v = float(self.values.get(key, ''))
        except ValueError:
            return None
        return v if math.isfinite(v) else None


def level_of(raw) -> int:
    """rclpy gives DiagnosticStatus.level as bytes (b'\\x02'), mcap_ros2 as an int."""
    if isinstance(raw, (bytes, bytearray)):
        return raw[0] if raw else OK
    return int(raw)


def status_of(msg) -> Status:
    return Status(level_of(msg.level), str(msg.name), str(msg.message), values_of(msg))


def belongs(status: Status, namespace: str) -> bool:
    """Whether a status comes from the nodes of ``namespace`` ('' or '/': the root namespace)."""
    return status.namespace.rstrip('/') == namespace.rstrip('/')


def verdict_text(s: Status) -> str:
    """One short log line that the verdict panel shows whole: verdict, confidence, shaft speed.

    The fault frequencies stand in the spectrum as its markers; a status without a verdict (the window
    filling, no speed, a refused window) is its message.
    """
    conf = s.number('confidence')
    verdict = s.values.get('verdict')
    if not verdict or conf is None:
        return s.message
    parts = [verdict if verdict in ('healthy', 'unclear') else f'{verdict} fault', f'confidence {conf:.2f}']
    shaft = s.number('shaft_hz')
    if shaft:
        parts.append(f'{shaft * 60:.0f} rpm')
    return ', '.join(parts)


def health_text(s: Status) -> str:
    return f'twin {LEVEL_NAME.get(s.level, s.level)}: {s.message}'
