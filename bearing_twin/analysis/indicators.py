"""Evidence of each fault type in a squared-envelope spectrum: harmonic families, sidebands, cage lines.

Every line is measured twice: its peak amplitude over the median of the spectrum around it, in dB
(for people), and as a p-value, the probability that a spectrum without cyclostationarity at that
frequency gives a peak as high in the window searched (significance.py: for the decision). The
fundamental is searched within the slip tolerance of its kinematic value (balls slip: 1-2 %, Randall &
Antoni 2011 Sec. 2.1); harmonics and sidebands are then searched tightly around multiples of the
frequency actually found, because a family of true bearing lines keeps its spacing while unrelated
lines do not.

A family's own lines (BPFO, BPFI or 2 x BSF and their harmonics) decide whether it is significant; what
healthy machines show too never does on its own: shaft harmonics and lines another family shares are not
counted at all (nor lines on the multiples of another family's sidebands of orders 1-3 beside its
harmonics, nor a family found on the comb of another rotating part: _subharmonic_comb), and sidebands
(shaft rate around BPFI, FTF around 2 x BSF) and a rolling element's cage lines (FTF x 1..3: the damaged
ball travels with the cage through the load zone, Randall & Antoni 2011 Sec. 2.1) are reported as
support of a family, never as its evidence. Cage modulation is present in healthy bearings too (uneven
rolling elements or cage, several bearings on one shaft), so it cannot tell a fault on its own. Nor can
an electrical line: an induction motor's magnetic pull pulses at twice the supply frequency and
modulates what the sensor sees; where the spectrum shows that line, the multiples of the supply
frequency it gives are another source's lines.
"""
from dataclasses import dataclass, field
import bisect
import math

import numpy as np

from bearing_twin.analysis.significance import (log_exceedance, log_fisher, log_max_of_bins,
                                                median_floor_equivalent_bins, strength)
from bearing_twin.model.bearing_geometry import fault_frequencies, fault_lines

FAULT_TYPES = ('outer_race', 'inner_race', 'rolling_element')
CAGE_HARMONICS = 3   # FTF x 1..3: below the shaft line's neighbourhood, and far from n x FTF = BPFO
SHAFT_LINE_BINS = 2.0   # a shaft harmonic read from the record's comb lies within this many SES bins
# families whose impacts pass through the load zone, which sets their strength (an outer race's spall
# stays put): their sidebands of orders up to SIDEBAND_ORDERS stand near their carrier
LOAD_ZONE_MODULATED = ('inner_race', 'rolling_element')
# Stribeck's load distribution q = q_max (1 - (1 - cos psi) / (2 eps))^1.5 (Harris & Kotzalas 2006,
# Rolling Bearing Analysis 1, ch. 7) modulates each impact's strength, the squared envelope with q^2.
# Its sidebands of order 1..4, each side, re the carrier: -1.1, -4.4, -10.6, -21.3 dB at zero clearance
# (eps = 0.5, a zone of +-90 deg); -0.5, -2.1, -4.8, -8.9 dB where a clearance narrows it to +-60 deg
# (eps = 0.25). Orders within 6 dB (half the carrier's amplitude) somewhere in that range: 1 to 3.
SIDEBAND_ORDERS = 3
SUBHARMONIC_ORDERS = 10   # another source's comb is looked for down to a tenth of a fault frequency
                          # (a bound on the search: a comb lit at nine orders below it is rare)


@dataclass(frozen=True)
class Line:
    found_hz: float
    db: float          # peak over the local median, dB (20 log10 amplitude ratio)
    log_p: float       # ln of the chance of a peak this high in the window searched where the
                       # signal has no cyclostationarity there
    tested: bool = True   # False where the window falls outside the spectrum or on another line

    @staticmethod
    def untested(centre_hz):
        return Line(float(centre_hz), 0.0, 0.0, False)


@dataclass
class FamilyEvidence:
    fault: str
    expected_hz: float                 # kinematic fundamental
    found_hz: float                    # where the fundamental peak was found
    harmonics: list                    # Line per harmonic 1..H
    ambiguous: list                    # per harmonic: True where another family or the shaft has a line
    sidebands: list = field(default_factory=list)   # per harmonic: (lower Line, upper Line)
    electrical_hz: float = 0.0         # supply frequency read from the spectrum (0: none read)
    cage: list = field(default_factory=list)         # rolling element only: Line per FTF x 1..3
    comb_hz: float = 0.0               # spacing of another source's comb the fundamental sits on (0: none)
    log_p_own: float = 0.0             # Fisher over the family's own counted harmonics (ln p)
    log_p_support: float = 0.0         # Fisher over its sidebands and cage lines (ln p)
    n_own: int = 0

    @property
    def log_p_all(self):
        """Own lines and support together: how strongly the family is shown, once its own lines are."""
        lines = [h for h, a in zip(self.harmonics, self.ambiguous) if h.tested and not a]
        lines += self.support_lines()
        return log_fisher(ln.log_p for ln in lines)

    def support_lines(self):
        sidebands = [ln for pair in self.sidebands for ln in pair if ln.tested]
        return sidebands + [ln for ln in self.cage if ln.tested]

    def to_dict(self):
        out = {'expected_hz': self.expected_hz, 'found_hz': self.found_hz,
               'harmonics_db_over_floor': [round(h.db, 2) for h in self.harmonics],
               'harmonics_found_hz': [round(h.found_hz, 3) for h in self.harmonics],
               'harmonics_decades': [round(strength(h.log_p), 2) for h in self.harmonics],
               'harmonics_ambiguous': [bool(a) for a in self.ambiguous],
               'sidebands': [{'harmonic': k, 'lower_db': round(lo.db, 2), 'upper_db': round(hi.db, 2),
                              'decades': round(strength(min(lo.log_p, hi.log_p)), 2)}
                             for k, (lo, hi) in enumerate(self.sidebands, start=1)],
               'own_decades': round(strength(self.log_p_own), 2),
               'support_decades': round(strength(self.log_p_support), 2),
               'lines_counted': self.n_own, 'electrical_hz': round(self.electrical_hz, 3),
               'comb_hz': round(self.comb_hz, 4)}
        if self.cage:
            out['cage_db_over_floor'] = [round(c.db, 2) for c in self.cage]
            out['cage_found_hz'] = [round(c.found_hz, 3) for c in self.cage]
        return out


def measure_line(freq, amp, centre_hz, tol_hz, floor_half_width_hz, top_hz=None):
    """Line: the largest peak within centre +- tol, its height over the local median floor (dB) and
    its p-value (significance.py) for the number of bins searched.

    freq must be evenly spaced (an FFT grid); top_hz (default the spectrum's end) is the highest
    frequency where the floor of this spectrum is level enough to test.
    """
    f0, df, n = float(freq[0]), float(freq[1] - freq[0]), freq.size
    tol = max(tol_hz, 1.01 * df)
    top = float(freq[-1]) if top_hz is None else min(top_hz, float(freq[-1]))
    # Index arithmetic on the even grid instead of a search (np.searchsorted(freq, v) is
    # min(max(ceil((v - f0) / df), 0), n)), inline: this runs hundreds of times per record.
    ceil = math.ceil
    i0 = min(max(ceil((centre_hz - tol - f0) / df - 1e-9), 0), n)
    i1 = min(max(ceil((centre_hz + tol - f0) / df - 1e-9), 0), n)
    if i0 >= n or i1 <= i0 or centre_hz + tol > top or i0 < 1:
        return Line.untested(centre_hz)
    i = _highest_peak(amp, i0, i1)
    if i is None:
        # Only the skirt of a line outside the window: nothing of this family here.
        return Line(centre_hz, 0.0, 0.0)
    w = max(floor_half_width_hz, 10 * df)
    j0 = max(min(max(ceil((centre_hz - w - f0) / df - 1e-9), 0), n), 1)
    j1 = min(max(ceil((centre_hz + w - f0) / df - 1e-9), 0), n)
    seg = amp[j0:j1]
    floor = _median(seg * seg) if seg.size else 0.0
    if not floor > 0:
        return Line.untested(centre_hz)
    power = float(amp[i] * amp[i])
    ratio = power / (floor / math.log(2.0))
    log_p = log_max_of_bins(log_exceedance(ratio, median_floor_equivalent_bins(seg.size)), i1 - i0)
    return Line(float(freq[i]), float(10.0 * math.log10(power / floor)), log_p)


def _highest_peak(amp, i0, i1):
    """Index of the highest local maximum of amp in [i0, i1) (compared with the bins on either side,
    also outside the window), or None: a window on the flank of a stronger line outside it holds no
    line of its own, however high that flank stands over the floor."""
    # A loop over a list: the windows hold a few to a few tens of bins, where numpy's per-call cost
    # is most of the time (this runs for every line measured).
    v = amp[max(i0 - 1, 0):i1 + 1].tolist()
    if i0 < 1:
        v.insert(0, -math.inf)
    if i1 >= amp.size:
        v.append(-math.inf)
    best, best_i = -math.inf, None
    for k in range(1, i1 - i0 + 1):
        x = v[k]
        if x >= v[k - 1] and x >= v[k + 1] and (best_i is None or x > best):
            best, best_i = x, i0 + k - 1
    return best_i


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


def _search(freq, amp, f0, fault, settings, floor_w, top):
    lo_frac, hi_frac = slip_window(fault, settings)
    return measure_line(freq, amp, f0 * (1 + (hi_frac - lo_frac) / 2), f0 * (hi_frac + lo_frac) / 2,
                        floor_w, top)


def other_lines(lines, ff, shaft_hz, fault, top_hz):
    """The other families' lines, which do not tell this family from them: their harmonics and first
    sidebands (shaft rate for the races: an inner-race spall turns with the shaft, an outer-race
    response is modulated by the rotating load; cage rate for a rolling element). Not the second
    sidebands: with their 1 % windows, five lines per harmonic of each other family would hide a
    third of the spectrum (those on the multiples of a fundamental's higher sidebands where the other
    family's harmonics show: _sideband_multiples)."""
    others = []
    for t in FAULT_TYPES:
        if t != fault:
            base = lines[t]['harmonics'][0]
            side = ff['ftf'] if t == 'rolling_element' else shaft_hz
            for m in range(1, int(top_hz / base) + 2):
                others += [m * base, m * base - side, m * base + side]
    return np.asarray(others)


def family_evidence(freq, amp, geometry, shaft_hz, settings, top_hz=None, speed_error_fraction=None):
    """FamilyEvidence of every fault type in the spectrum (freq, amp); lines above top_hz untested.

    speed_error_fraction: how far shaft_hz may be off (default settings.speed_tolerance_fraction, a
    speed given from outside). A line further than that fraction of its frequency, and than
    SHAFT_LINE_BINS bins, from every shaft harmonic is none of them."""
    ff = fault_frequencies(geometry, shaft_hz)
    if speed_error_fraction is None:
        speed_error_fraction = settings.speed_tolerance_fraction
    df = float(freq[1] - freq[0])
    lines = {t: fault_lines(geometry, shaft_hz, t, settings.n_harmonics) for t in FAULT_TYPES}
    floor_w = settings.floor_half_width_orders * shaft_hz
    supply = _Supply(freq, amp, settings, floor_w, top_hz)
    found, tests, sidebands = {}, {}, {}

    def measure_at(c):
        return measure_line(freq, amp, c, settings.harmonic_tolerance_fraction * c, floor_w, top_hz)

    for fault in FAULT_TYPES:
        first = _search(freq, amp, lines[fault]['harmonics'][0], fault, settings, floor_w, top_hz)
        harmonics = [first] + [measure_at(k * first.found_hz) for k in range(2, settings.n_harmonics + 1)]
        others = other_lines(lines, ff, shaft_hz, fault, harmonics[-1].found_hz * 1.1)
        ambiguous = _ambiguity_test(others, shaft_hz, SHAFT_LINE_BINS * df,
                                    speed_error_fraction, settings.ambiguity_fraction, supply, df)
        # A sideband on another family's line or a shaft harmonic is not tested, nor one of a
        # harmonic outside the spectrum.
        sp = lines[fault]['sideband_spacing']
        sidebands[fault] = [] if sp <= 0 else [
            tuple(Line.untested(h.found_hz + s) if not h.tested or ambiguous(h.found_hz + s) else
                  measure_at(h.found_hz + s) for s in (-sp, sp)) for h in harmonics]
        found[fault], tests[fault] = harmonics, ambiguous
    out = {}
    for fault in FAULT_TYPES:
        harmonics, ambiguous = found[fault], tests[fault]
        # A harmonic that coincides with a line of another family (or a shaft harmonic) cannot tell
        # the two apart (2 x BPFI and 3 x BPFO of a 6205 are 0.8 % apart).
        amb = [ambiguous(h.found_hz) for h in harmonics]
        _sideband_multiples(fault, harmonics, amb, found, ff, settings, df)
        ev = FamilyEvidence(fault, float(lines[fault]['harmonics'][0]), harmonics[0].found_hz, harmonics,
                            amb, sidebands[fault])
        if fault == 'rolling_element':
            ev.cage = _cage_lines(freq, amp, ff['ftf'], floor_w, ambiguous, settings, top_hz)
        own = [h for h, a in zip(harmonics, amb) if h.tested and not a]
        ev.n_own = len(own)
        ev.log_p_own = log_fisher(h.log_p for h in own)
        ev.log_p_support = log_fisher(ln.log_p for ln in ev.support_lines())
        comb = _subharmonic_comb(fault, harmonics[0], ff, settings, df, measure_at)
        if comb:
            _set_aside(ev, comb)
        out[fault] = ev
    for ev in out.values():
        ev.electrical_hz = supply.hz or 0.0    # read (or not) while any family's lines were tested
    return out


def _sideband_multiples(fault, harmonics, amb, found, ff, settings, df):
    """Mark ambiguous (in amb) the harmonics of fault that sit on k x a sideband of order j of another
    family whose k-th harmonic the spectrum shows (p <= pfa): k >= 2 for j = 1, k >= 1 for j = 2 and
    3 (the higher orders only of a family whose impacts pass through the load zone: an inner race, a
    rolling element, LOAD_ZONE_MODULATED).

    A family's lines form a lattice j f + m s (s: the shaft rate for the races, the cage rate for a
    rolling element); where a fundamental sits on another family's sideband f_o -+ j s (a 6203's 2 x BSF
    is 1 % from BPFI - f_shaft), its k-th harmonic sits on k f_o -+ k j s, the (k j)-th sideband of that
    family's k-th harmonic, which an impact train whose strength changes sharply around the load zone
    carries as strongly as the first. Where that harmonic is there, the line is as likely the other
    family's. The first sideband of a fundamental is another family's line already (other_lines). The
    higher ones: the load zone sets each impact's strength, and with Stribeck's load distribution
    (SIDEBAND_ORDERS) the squared envelope's sidebands of order 1 to 3 stand within 6 dB of their
    carrier for a load zone between +-90 and +-60 deg (an XJTU-SY UER204's BPFI is 0.25 % from
    2 x BSF + 2 FTF, a 6205's BPFO 1.9 % from 2 x BSF - 3 FTF, inside its slip window); an outer race's
    spall stays put, and its shaft sidebands come from a rotating load, sinusoidal. Not where that
    harmonic is absent: a fundamental within a few bins of such a sideband is common (a 1 s record's
    bins are 1 Hz), and the family would lose every line."""
    log_pfa = math.log(settings.pfa)
    for other in FAULT_TYPES:
        if other == fault:
            continue
        side = ff['ftf'] if other == 'rolling_element' else ff['shaft']
        orders = range(1, SIDEBAND_ORDERS + 1) if other in LOAD_ZONE_MODULATED else (1,)
        base = found[other][0].found_hz
        for k in range(1, len(harmonics) + 1):
            carrier = found[other][k - 1]
            if amb[k - 1] or not carrier.tested or carrier.log_p > log_pfa:
                continue
            f = harmonics[k - 1].found_hz
            tol = max(SHAFT_LINE_BINS * df, settings.ambiguity_fraction * f)
            if any(min(abs(f - k * (base - j * side)), abs(f - k * (base + j * side))) <= tol
                   for j in orders if k >= 2 or j >= 2):
                amb[k - 1] = True


def set_aside_combs(evidences, df, settings):
    """Where one spectrum's family sits on another source's comb (FamilyEvidence.comb_hz), the same
    family in the other spectra (of evidences: {fault: FamilyEvidence} each, one record's) is set aside
    where its fundamental is a multiple (>= 2) of that comb's spacing: the comb is the source's in every
    band, although a weak band may not show its lower lines above the noise."""
    combs = {(t, ev[t].comb_hz) for ev in evidences for t in FAULT_TYPES if ev[t].comb_hz > 0}
    for t, g in combs:
        for ev in evidences:
            e = ev[t]
            f = e.found_hz
            j = round(f / g)
            if e.comb_hz == 0 and j >= 2 and abs(f - j * g) <= max(SHAFT_LINE_BINS * df,
                                                                 settings.harmonic_tolerance_fraction * f):
                _set_aside(e, g)


def _set_aside(ev, comb_hz):
    ev.ambiguous = [True] * len(ev.ambiguous)
    ev.comb_hz = comb_hz
    ev.n_own, ev.log_p_own = 0, 0.0


def _subharmonic_comb(fault, first, ff, settings, df, measure_at):
    """The spacing g = f / j (j = 2 .. SUBHARMONIC_ORDERS) of a comb whose j-th line the family's
    (significant) fundamental f is: every tested line of 1 .. j - 1 times g significant (p <= pfa) and
    their median p-value at most f's; 0.0 where there is none.

    Nothing in a race fault repeats at a half, a third ... of its rate. Another periodic source (a
    second shaft, a belt, a fan, a cage that knocks once per turn) modulates the vibration with the
    lines of a whole comb, falling with the order where the modulation is smooth over its period; where
    one of its harmonics falls in a family's slip window, its multiples fall on the family's harmonics:
    a whole family found on another source's lines, whose lower lines are as strong. The median, not
    each line: a nearly flat comb has a line or two under f by chance. A fault's own lines below its
    rate (the CWRU outer races have one at BPFO / 2) are products of it, weaker than it. Not looked
    for: g on a multiple of the shaft rate (those lines are set aside already) and, for a rolling
    element, of the cage or spin rate, which its own lattice holds (FTF harmonics, BSF)."""
    f, log_pfa = first.found_hz, math.log(settings.pfa)
    if not first.tested or first.log_p > log_pfa:
        return 0.0
    own = [ff['shaft']] + ([ff['ftf'], ff['bsf']] if fault == 'rolling_element' else [])
    for j in range(2, SUBHARMONIC_ORDERS + 1):
        g = f / j
        tol = max(SHAFT_LINE_BINS * df, settings.ambiguity_fraction * g)
        if any(abs(g - round(g / r) * r) <= tol for r in own if round(g / r) >= 1):
            continue
        tested = []
        for i in range(1, j):
            ln = measure_at(i * g)
            if ln.tested and ln.log_p > log_pfa:
                break       # a line of the comb is missing: not this comb (most stop at the first)
            if ln.tested:
                tested.append(ln.log_p)
        else:
            if tested and float(np.median(tested)) <= first.log_p:
                return g
    return 0.0


def electrical_supply_hz(freq, amp, settings, floor_w, top_hz=None):
    """The supply frequency whose electrical line the envelope spectrum shows, or 0.0.

    An induction motor's magnetic pull pulses at twice the supply frequency, and that line is the
    strongest of its comb 2 k f_supply. It is searched within settings.supply_tolerance_fraction of its
    nominal place for each supply of settings.supply_hz, and counts where its p-value is at most
    settings.pfa, the level at which a record is flagged (a line that weak could tip a fault family over
    its own threshold); of several supplies, the most significant. The frequency is read from it. Only
    the comb's first line decides, so that a fault's harmonic near a multiple of the supply (a 6205's
    3 x BPFI is 479 Hz at 1772 rpm) does not make itself an electrical line."""
    best, best_lp = 0.0, math.log(settings.pfa)
    df = float(freq[1] - freq[0])
    for f_supply in settings.supply_hz:
        c = 2.0 * f_supply
        tol = settings.supply_tolerance_fraction * c
        ln = measure_line(freq, amp, c, tol, floor_w, top_hz)
        # The window is at least a bin wide either side, so it can hold the peak bin of a line up
        # to a bin and a half away (the MFPT rig's 118.9 Hz BPFI beside 2 x 60 Hz in a 1 s record):
        # where the line lies, read between its two highest bins, decides.
        if (ln.tested and ln.log_p <= best_lp
                and abs(_line_frequency(freq, amp, ln.found_hz) - c) <= tol + 0.25 * df):
            best, best_lp = ln.found_hz / 2.0, ln.log_p
    return best


def _line_frequency(freq, amp, peak_hz):
    """A line's frequency between the bins of an unwindowed spectrum: its peak bin moved towards the
    higher neighbour by that neighbour's share of the two (exact for a sinusoid, whose bins fall
    off as |sinc|)."""
    f0, df = float(freq[0]), float(freq[1] - freq[0])
    i = int(round((peak_hz - f0) / df))
    if i < 1 or i + 1 >= amp.size:
        return peak_hz
    j = i + 1 if amp[i + 1] >= amp[i - 1] else i - 1
    return peak_hz + (j - i) * df * float(amp[j] / (amp[i] + amp[j]))


class _Supply:
    """The supply frequency of electrical_supply_hz, read the first time a line falls near one of the
    nominal supplies' multiples (most lines do not: the search is not made for them)."""

    def __init__(self, freq, amp, settings, floor_w, top_hz):
        self._args = (freq, amp, settings, floor_w, top_hz)
        self._nominal, self._frac = settings.supply_hz, settings.supply_tolerance_fraction
        self.hz = None

    def near(self, f, min_hz, df):
        """The supply read, where f could be one of its multiples: within its tolerance plus
        max(min_hz, m df / 2) of the m-th multiple of a nominal supply; else 0.0."""
        for f0 in self._nominal:
            m = max(1, round(f / f0))
            if abs(f - m * f0) <= self._frac * f + max(min_hz, 0.5 * m * df):
                if self.hz is None:
                    self.hz = electrical_supply_hz(*self._args)
                return self.hz
        return 0.0


def _ambiguity_test(others, shaft_hz, shaft_abs_hz, shaft_frac, other_frac, supply=None, df=0.0):
    """f -> True where f is within max(shaft_abs_hz, shaft_frac f) of a shaft harmonic, within
    other_frac f of one of the lines in others, or within max(shaft_abs_hz, m df / 2) of the m-th
    multiple of the supply frequency where supply (a _Supply) reads one (its line at twice it is read
    to half a bin: the m-th multiple to m quarter bins) (this runs for every line tested: a bisection,
    not an array comparison)."""
    ref = sorted(float(v) for v in others)

    def ambiguous(f):
        m = max(1, round(f / shaft_hz))
        if abs(f - m * shaft_hz) <= max(shaft_abs_hz, shaft_frac * f):
            return True
        if supply is not None:
            fe = supply.near(f, shaft_abs_hz, df)
            if fe > 0:
                m = max(1, round(f / fe))
                if abs(f - m * fe) <= max(shaft_abs_hz, 0.5 * m * df):
                    return True
        i = bisect.bisect_left(ref, f * (1.0 - other_frac))
        return i < len(ref) and ref[i] <= f * (1.0 + other_frac)
    return ambiguous


def _cage_lines(freq, amp, ftf, floor_w, ambiguous, settings, top_hz):
    """FTF (searched on its slip side, like 2 x BSF) and its harmonics 2..3 around multiples of the
    FTF found; a harmonic on another family's or a shaft line is not tested."""
    first = _search(freq, amp, ftf, 'rolling_element', settings, floor_w, top_hz)
    out = [first]
    for k in range(2, CAGE_HARMONICS + 1):
        c = k * first.found_hz
        out.append(Line.untested(c) if ambiguous(c) else
                   measure_line(freq, amp, c, settings.harmonic_tolerance_fraction * c, floor_w, top_hz))
    return out


