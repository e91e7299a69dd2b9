"""A diagnosis of a whole record, screened for implausible samples first (bearing_twin.analysis.plausibility).

A plausible record is diagnosed as it is. Otherwise only its clean part is: the evidence carries
``plausibility`` (what was excluded, where, what was analysed); a record mostly implausible, or whose
clean part is too short for the detector, gets the verdict 'unclear' with confidence 0, never a
diagnosis.
"""
from dataclasses import replace
import math

import numpy as np

from bearing_twin.analysis.detector import DetectorSettings, diagnose, minimum_duration_s
from bearing_twin.analysis.plausibility import assess


def diagnose_screened(signal, fs_hz, shaft_hz, geometry, settings=DetectorSettings(), speed_signal=None,
                      breaks=()):
    """(Diagnosis or None, Plausibility). None: nothing diagnosable is left (the verdict is 'unclear').

    A Diagnosis of a screened record carries ``details['plausibility']``; ValueError as diagnose.
    """
    p = assess(signal, fs_hz, breaks=breaks, speed=speed_signal)
    if p.ok:
        return diagnose(signal, fs_hz, shaft_hz, geometry, settings, speed_signal=speed_signal), p
    x = np.asarray(signal, dtype=np.float64)[p.clean]
    speed = None if speed_signal is None else np.asarray(speed_signal, dtype=np.float64)[p.clean]
    if speed is not None and speed.size:
        shaft_hz = float(np.mean(speed)) / (2 * math.pi)
    if x.size < 16 or not shaft_hz or shaft_hz <= 0 or \
            x.size / fs_hz < minimum_duration_s(shaft_hz, geometry, settings):
        return None, p
    d = diagnose(x, fs_hz, shaft_hz, geometry, settings, speed_signal=speed)
    details = {**d.details, 'plausibility': p.to_dict()}
    if p.mostly_implausible:
        return replace(d, verdict='unclear', confidence=0.0, details=details), p
    return replace(d, details=details), p


def unclear_result(p, shaft_hz) -> dict:
    """The result of a record that left nothing to diagnose, in the shape of Diagnosis.to_dict()'s head."""
    shaft_hz = float(shaft_hz) if shaft_hz is not None and math.isfinite(shaft_hz) else None
    return {'verdict': 'unclear', 'confidence': 0.0, 'shaft_hz': shaft_hz,
            'evidence': 'no diagnosis: ' + p.describe(), 'plausibility': p.to_dict()}
