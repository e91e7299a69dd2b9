"""Bearing geometry and its kinematic fault frequencies (Howard 1994; paper Eqs 31, 34, 53, 54).

The one implementation of BPFO, BPFI, BSF and FTF in the project: the model, the analysis, the ROS nodes
and the reports all call :func:`fault_frequencies`.
"""
from dataclasses import dataclass
import math
import re

from bearing_twin.errors import UserError
from bearing_twin.model.validation import check_int, check_number as _check, store_numbers

ELEMENT_TYPES = {'ball': 1.5, 'roller': 10.0 / 9.0}  # Hertz contact exponent gamma


@dataclass(frozen=True)
class BearingGeometry:
    n_elements: int
    element_diameter_m: float
    pitch_diameter_m: float
    contact_angle_rad: float = 0.0
    element_type: str = 'ball'
    contact_stiffness_n_per_m_pow: float = 1.89e10
    radial_clearance_m: float = 2.0e-6
    name: str = 'custom'

    def __post_init__(self):
        check = _check
        check_int('bearing.n_elements', self.n_elements, 3, 100)
        check('bearing.element_diameter_m', self.element_diameter_m, 1e-4, 0.5)
        check('bearing.pitch_diameter_m', self.pitch_diameter_m, 1e-3, 5.0)
        check('bearing.contact_angle_rad', self.contact_angle_rad, 0.0, math.radians(60))
        check('bearing.contact_stiffness_n_per_m_pow', self.contact_stiffness_n_per_m_pow, 1e6, 1e13)
        check('bearing.radial_clearance_m', self.radial_clearance_m, 0.0, 1e-3)
        if self.element_type not in ELEMENT_TYPES:
            raise UserError(f'bearing.element_type={self.element_type!r}: must be one of '
                            f'{", ".join(ELEMENT_TYPES)}')
        if self.element_diameter_m >= self.pitch_diameter_m:
            raise UserError(f'bearing.element_diameter_m={self.element_diameter_m}: must be smaller than '
                            f'pitch_diameter_m={self.pitch_diameter_m}')
        if self.n_elements * self.element_diameter_m >= math.pi * self.pitch_diameter_m:
            raise UserError(f'bearing.n_elements={self.n_elements}: {self.n_elements} elements of '
                            f'{self.element_diameter_m} m do not fit on a pitch circle of '
                            f'{self.pitch_diameter_m} m')
        store_numbers(self)
        object.__setattr__(self, 'n_elements', int(self.n_elements))

    @property
    def contact_exponent(self) -> float:
        return ELEMENT_TYPES[self.element_type]

    @property
    def diameter_ratio(self) -> float:
        """r = (d / D) cos(alpha)."""
        return self.element_diameter_m / self.pitch_diameter_m * math.cos(self.contact_angle_rad)

    @property
    def inner_raceway_radius_m(self) -> float:
        return (self.pitch_diameter_m - self.element_diameter_m) / 2

    @property
    def outer_raceway_radius_m(self) -> float:
        return (self.pitch_diameter_m + self.element_diameter_m) / 2

    @property
    def cage_ratio(self) -> float:
        """Cage speed / shaft speed for a fixed outer ring (Eq. 31 with the contact angle)."""
        return 0.5 * (1.0 - self.diameter_ratio)

    @property
    def spin_ratio(self) -> float:
        """Element spin speed relative to the cage / shaft speed (Eq. 34)."""
        r = self.diameter_ratio
        return self.pitch_diameter_m / (2 * self.element_diameter_m) * (1 - r * r)

    def orders(self) -> dict:
        """Fault frequencies as multiples of the shaft frequency."""
        r, n = self.diameter_ratio, self.n_elements
        return {'bpfo': n / 2 * (1 - r), 'bpfi': n / 2 * (1 + r),
                'bsf': self.spin_ratio, 'ftf': 0.5 * (1 - r)}


def fault_frequencies(geometry: BearingGeometry, shaft_hz: float) -> dict:
    """BPFO, BPFI, BSF, FTF in Hz at shaft frequency ``shaft_hz``, plus the shaft frequency itself.

    A rolling-element spall strikes both races once per spin revolution: its line is at 2 x BSF,
    with sidebands at +- FTF; an inner-race spall has sidebands at +- shaft frequency.
    """
    o = geometry.orders()
    out = {k: v * shaft_hz for k, v in o.items()}
    out['shaft'] = shaft_hz
    return out


def fault_lines(geometry: BearingGeometry, shaft_hz: float, fault: str, n_harmonics: int = 3) -> dict:
    """Expected lines of one fault type: harmonics and the sidebands that type produces.

    Returns {'harmonics': [f1, f2, ...], 'sideband_spacing': df or 0.0}.
    """
    f = fault_frequencies(geometry, shaft_hz)
    if fault == 'outer_race':
        base, side = f['bpfo'], 0.0
    elif fault == 'inner_race':
        base, side = f['bpfi'], f['shaft']
    elif fault == 'rolling_element':
        base, side = 2 * f['bsf'], f['ftf']
    else:
        raise ValueError(f'unknown fault type {fault!r}')
    return {'harmonics': [base * k for k in range(1, n_harmonics + 1)], 'sideband_spacing': side}


def parse_geometry(text: str) -> BearingGeometry:
    """'n,d,D,alpha' with d and D in mm and alpha in degrees (the command-line form)."""
    parts = text.split(',')
    if len(parts) != 4:
        raise UserError(f'--geometry {text!r}: expected n,d_mm,D_mm,alpha_deg')
    try:
        n = int(parts[0])
        d, D, a = (float(p) for p in parts[1:])
    except ValueError:
        raise UserError(f'--geometry {text!r}: expected n,d_mm,D_mm,alpha_deg as numbers') from None
    return BearingGeometry(n_elements=n, element_diameter_m=d * 1e-3, pitch_diameter_m=D * 1e-3,
                           contact_angle_rad=math.radians(a), name=f'geometry {text}')


def bearing_by_designation(name: str) -> BearingGeometry:
    """The table's bearing of that designation; a full one ('6205-2RS JEM SKF', 'SKF 6203-2Z') is read
    as the basic designation it holds: seals, shields, cage and clearance suffixes and the maker's
    name leave the rolling elements and raceways of the table's entry."""
    from bearing_twin.resources import config_dir, load_param_set, load_yaml
    name = str(name).strip()
    known = load_yaml(config_dir() / 'params' / 'bearings.yaml').get('sets', {})
    if name not in known:
        # A word of the name, or a part of it between hyphens, compared without hyphens and case:
        # 'Rexnord ZA-2115' and 'za2115' are ZA-2115, 'drive end (6205-2RS JEM SKF)' is 6205.
        by_key = {_compact(k): k for k in known}
        words = re.split(r'[\s/(),;]+', name) + re.split(r'[\s/(),;-]+', name)
        basic = {by_key[_compact(w)] for w in words if _compact(w) in by_key}
        if len(basic) == 1:
            name = basic.pop()
    p = load_param_set('bearings', name)
    fields = {k: p[k] for k in BearingGeometry.__dataclass_fields__ if k in p}
    fields['name'] = name
    return BearingGeometry(**fields)


def geometry_fields(g: BearingGeometry) -> dict:
    """The configuration keys of a bearing's geometry alone (its rolling elements and contact angle),
    for a `bearing:` entry whose stiffness and clearance come from another set."""
    return {'n_elements': g.n_elements, 'element_diameter_m': g.element_diameter_m,
            'pitch_diameter_m': g.pitch_diameter_m, 'contact_angle_rad': g.contact_angle_rad}


def geometry_only(name: str) -> bool:
    """True for a table entry that holds a bearing's geometry without the contact stiffness and
    clearance the twin needs (bearings of other test rigs, for the analysis)."""
    from bearing_twin.resources import load_param_set
    return bool(load_param_set('bearings', name).get('geometry_only', False))


def _compact(text):
    return str(text).replace('-', '').upper()
