"""Evidence of each fault type in a squared-envelope spectrum: harmonic families and sidebands.

Each line is measured as its peak amplitude over the median of the spectrum around it (the local
floor), in dB (20 log10 of the amplitude ratio). The fundamental is searched within the slip
tolerance of its kinematic value (balls slip: 1-2 %, Randall & Antoni 2011 Sec. 2.1); harmonics and
sidebands are then searched tightly around multiples of the frequency actually found, because a
family of true bearing lines keeps its spacing while unrelated lines do not.

A rolling element has a second signature besides 2 x BSF: the damaged ball travels with the cage,
in and out of the load zone, so its impacts are amplitude-modulated at the cage frequency and the
envelope spectrum carries FTF and its first harmonics even where the 2 x BSF lines are lost in the
noise (Randall & Antoni 2011 Sec. 2.1). An ideal race fault does not give these lines: every ball
meets an outer-race spall alike (n x FTF = BPFO, not FTF), and an inner-race spall is modulated by the
shaft, not the cage.
"""
from dataclasses import dataclass, field
import math

import numpy as np

from bearing_twin.model.bearing_geometry import fault_frequencies, fault_lines

FAULT_TYPES = ('outer_race', 'inner_race', 'rolling_element')


@dataclass
class FamilyEvidence:
    fault: str
    expected_hz: float                 # kinematic fundamental
    found_hz: float                    # where the fundamental peak was found
    harmonics_db: list                 # dB over the local floor, harmonic 1..H
    harmonics_found_hz: list
    ambiguous: list                    # per harmonic: True where another family has a line there
    sidebands: list = field(default_factory=list)   # per harmonic: {'spacing_hz', 'lower_db', 'upper_db'}
    cage_db: list = field(default_factory=list)     # rolling element only: FTF harmonics 1..3, dB
    cage_found_hz: list = field(default_factory=list)
    score: float = 0.0

    def to_dict(self):
        return {'expected_hz': self.expected_hz, 'found_hz': self.found_hz,
                'harmonics_db_over_floor': [round(float(v), 2) for v in self.harmonics_db],
                'harmonics_found_hz': [round(float(v), 3) for v in self.harmonics_found_hz],
                'harmonics_ambiguous': [bool(a) for a in self.ambiguous],
                'sidebands': [{k: (round(float(v), 2) if isinstance(v, float) else v) for k, v in s.items()}
                              for s in self.sidebands],
                **({'cage_db_over_floor': [round(float(v), 2) for v in self.cage_db],
                    'cage_found_hz': [round(float(v), 3) for v in self.cage_found_hz]}
                   if self.cage_db else {}),
                'score': round(float(self.score), 3)}


def line_db(freq, amp, centre_hz, tol_hz, floor_half_width_hz):
    """Largest peak within centre +- tol and its height over the local median floor.

    freq must be evenly spaced (an FFT grid). Returns (found_hz, db); (centre, 0.0) where the window
    falls outside the spectrum.
    """
    f0, df, n = float(freq[0]), float(freq[1] - freq[0]), freq.size
    tol = max(tol_hz, 1.01 * df)
    # Index arithmetic on the even grid instead of a search: this runs hundreds of times per record.
    i0, i1 = _first_at_or_above(centre_hz - tol, f0, df, n), _first_at_or_above(centre_hz + tol, f0, df, n)
    if i0 >= n or i1 <= i0 or centre_hz + tol > freq[-1]:
        return centre_hz, 0.0
    i = i0 + int(np.argmax(amp[i0:i1]))
    w = max(floor_half_width_hz, 10 * df)
    j0 = max(_first_at_or_above(centre_hz - w, f0, df, n), 1)
    j1 = _first_at_or_above(centre_hz + w, f0, df, n)
    seg = amp[j0:j1]
    if seg.size == 0:
        return float(freq[i]), 0.0
    floor = _median(seg)
    if not floor > 0:
        return float(freq[i]), 0.0
    return float(freq[i]), float(20.0 * math.log10(amp[i] / floor))


def _first_at_or_above(v, f0, df, n):
    """np.searchsorted(freq, v) for freq = f0 + df * arange(n)."""
    return min(max(math.ceil((v - f0) / df - 1e-9), 0), n)


def _median(a):
    k = a.size // 2
    p = np.partition(a, (k - 1, k) if a.size % 2 == 0 else k)
    return float(0.5 * (p[k - 1] + p[k])) if a.size % 2 == 0 else float(p[k])


def slip_window(fault, settings):
    """(fraction below, fraction above) the kinematic fundamental where the fault's line may sit.

    Slip makes the cage and the balls turn slower than rolling kinematics says, never faster
    (Randall & Antoni 2011 Sec. 2.1): BPFO = n f_cage and 2 x BSF fall, BPFI = n (f_shaft - f_cage)
    rises. The other side only has to cover the error of the measured speed.
    """
    slip, speed = settings.slip_fraction, settings.speed_tolerance_fraction
    return (speed, slip) if fault == 'inner_race' else (slip, speed)


def family_evidence(freq, amp, geometry, shaft_hz, settings):
    """FamilyEvidence of every fault type in the spectrum (freq, amp)."""
    ff = fault_frequencies(geometry, shaft_hz)
    lines = {t: fault_lines(geometry, shaft_hz, t, settings.n_harmonics) for t in FAULT_TYPES}
    out = {}
    for fault in FAULT_TYPES:
        spec = lines[fault]
        f0 = spec['harmonics'][0]
        floor_w = settings.floor_half_width_orders * shaft_hz
        lo_frac, hi_frac = slip_window(fault, settings)
        found, db1 = line_db(freq, amp, f0 * (1 + (hi_frac - lo_frac) / 2), f0 * (hi_frac + lo_frac) / 2,
                             floor_w)
        dbs, founds, amb, sbs = [db1], [found], [], []
        for k in range(2, settings.n_harmonics + 1):
            c = k * found
            fk, dbk = line_db(freq, amp, c, settings.harmonic_tolerance_fraction * c, floor_w)
            dbs.append(dbk)
            founds.append(fk)
        top = founds[-1] * 1.1
        others = [m * shaft_hz for m in range(1, int(top / shaft_hz) + 2)]
        for t in FAULT_TYPES:
            if t != fault:
                # Another family's lines: its harmonics and their first sidebands (shaft rate for
                # the races: an inner-race spall turns with the shaft, an outer-race response is
                # modulated by the rotating load; cage rate for a rolling element).
                base = lines[t]['harmonics'][0]
                side = ff['ftf'] if t == 'rolling_element' else shaft_hz
                for m in range(1, int(top / base) + 2):
                    others += [m * base, m * base - side, m * base + side]
        others = np.asarray(others)

        def ambiguous(f, others=others):
            return bool(np.any(np.abs(f - others) <= settings.ambiguity_fraction * f))

        for k, fk in enumerate(founds, start=1):
            # A harmonic that coincides with a line of another family (or a shaft harmonic) cannot
            # tell the two apart: 2 x BPFI and 3 x BPFO of a 6205 are 0.8 % apart. Its sidebands
            # then cannot either.
            near = ambiguous(fk)
            amb.append(near)
            sp = spec['sideband_spacing']
            if sp > 0 and not near:
                tol = settings.harmonic_tolerance_fraction * fk
                _, lo = (None, 0.0) if ambiguous(fk - sp) else line_db(freq, amp, fk - sp, tol, floor_w)
                _, hi = (None, 0.0) if ambiguous(fk + sp) else line_db(freq, amp, fk + sp, tol, floor_w)
                sbs.append({'harmonic': k, 'spacing_hz': float(sp), 'lower_db': lo, 'upper_db': hi,
                            'found': bool(max(lo, hi) >= settings.sideband_db)})
        ev = FamilyEvidence(fault, float(f0), float(found), dbs, founds, amb, sbs)
        if fault == 'rolling_element':
            ev.cage_db, ev.cage_found_hz = _cage_lines(freq, amp, ff['ftf'], floor_w, ambiguous, settings)
        ev.score = family_score(ev, settings)
        out[fault] = ev
    return out


CAGE_HARMONICS = 3   # FTF x 1..3: below the shaft line's neighbourhood, and far from n x FTF = BPFO


def _cage_lines(freq, amp, ftf, floor_w, ambiguous, settings):
    """dB over the floor of FTF (searched on its slip side, like 2 x BSF) and its harmonics 2..3
    around multiples of the FTF found; 0 dB for a harmonic on another family's or a shaft line."""
    lo_frac, hi_frac = slip_window('rolling_element', settings)
    found, db1 = line_db(freq, amp, ftf * (1 + (hi_frac - lo_frac) / 2), ftf * (hi_frac + lo_frac) / 2,
                         floor_w)
    dbs, founds = [db1], [found]
    for k in range(2, CAGE_HARMONICS + 1):
        fk, dbk = line_db(freq, amp, k * found, settings.harmonic_tolerance_fraction * k * found, floor_w)
        dbs.append(0.0 if ambiguous(fk) else dbk)
        founds.append(fk)
    return dbs, founds


def _harmonic_score(ev, settings):
    thr = settings.line_db
    if ev.harmonics_db[0] < thr:
        return 0.0
    s = 0.0
    for db, amb in zip(ev.harmonics_db, ev.ambiguous):
        if not amb:
            s += max(0.0, db - thr)
    for sb in ev.sidebands:  # only those of unambiguous harmonics are measured
        s += 0.5 * max(0.0, max(sb['lower_db'], sb['upper_db']) - settings.sideband_db)
    return s


def family_score(ev, settings):
    """Evidence score: dB above the line threshold summed over harmonics no other family explains,
    plus half of that for sidebands found; zero unless the fundamental itself stands out. A rolling
    element adds its cage-modulation lines, scored the same way (zero unless FTF itself stands out)."""
    s = _harmonic_score(ev, settings)
    if ev.cage_db and ev.cage_db[0] >= settings.line_db:
        s += sum(max(0.0, db - settings.line_db) for db in ev.cage_db)
    return s
