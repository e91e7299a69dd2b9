"""Localised faults (spalls): location, shape, size, and their depth profile (paper Eqs 46-50).

Angular width: a spall of length s on a raceway of radius r spans s / r (r = the raceway's contact radius,
(D -/+ d)/2 for the inner/outer race); on a rolling element it spans s / (d/2) of the element's
circumference. Depth: at most Eq. (49), h = d/2 - sqrt(d^2/4 - s^2/4), the depth a ball of diameter d can
reach into a gap of length s. Profiles are normalised to u in [0, 1] across the spall:
rectangular 1, triangular 1 - |2u - 1| (Eqs 46-47), parabolic 4u(1 - u) (Eq. 48 with the sign that
removes material; the printed one makes a bump, docs/model.md).

Depth scatter (not in the paper): a real spall's floor and edges are irregular and each ball crosses it
on its own track (axial position, spin), so how deep it drops varies from one encounter to the next.
With depth_scatter s the depth of each (ball, encounter) is h u^s, u uniform in (0, 1], drawn once per
encounter (mean h / (1 + s)); s = 0 gives the paper's identical impacts.
"""
from dataclasses import dataclass, asdict
import math

from bearing_twin.errors import UserError
from bearing_twin.model.validation import check_choice, check_int, check_number, store_numbers

LOCATIONS = ('outer_race', 'inner_race', 'rolling_element')
SHAPES = ('rectangular', 'triangular', 'parabolic')
MAX_DEPTH_SCATTER = 10.0   # u^10: half the encounters reach less than 0.1 % of the depth
# the keys of a fault in a configuration (edge units in the name)
CONFIG_KEYS = ('location', 'shape', 'length_mm', 'angle_deg', 'depth_mm', 'element_index', 'depth_scatter')


def spall_depth_max(length_m, element_diameter_m):
    """Eq. (49): deepest point a rolling element of diameter d reaches in a spall of length s."""
    d, s = element_diameter_m, length_m
    return d / 2 - math.sqrt(d * d / 4 - s * s / 4)


@dataclass(frozen=True)
class Fault:
    location: str = 'outer_race'
    shape: str = 'parabolic'
    length_m: float = 1e-3
    angle_rad: float = -math.pi / 2
    depth_m: float = None
    element_index: int = 0
    depth_scatter: float = 0.0   # depth fraction u^scatter per encounter (kernels.pass_depth_factor)

    def __post_init__(self):
        check_choice('fault.location', self.location, LOCATIONS)
        check_choice('fault.shape', self.shape, SHAPES)
        check_number('fault.length_m', self.length_m, 0.0, 0.1, lo_open=True)
        check_number('fault.angle_rad', self.angle_rad, -100.0, 100.0)
        if self.depth_m is not None:
            check_number('fault.depth_m', self.depth_m, 0.0, 0.01, lo_open=True)
        check_int('fault.element_index', self.element_index, 0, 99)
        check_number('fault.depth_scatter', self.depth_scatter, 0.0, MAX_DEPTH_SCATTER)
        store_numbers(self)
        object.__setattr__(self, 'element_index', int(self.element_index))

    def validate_for(self, geometry):
        """Refuse what does not fit this bearing: a spall no ball can span, a depth past Eq. (49)."""
        d = geometry.element_diameter_m
        if self.length_m >= d:
            raise UserError(f'fault.length_m={self.length_m}: a spall must be shorter than the rolling '
                            f'element ({d} m); allowed (0, {d})')
        if self.location == 'rolling_element' and self.element_index >= geometry.n_elements:
            raise UserError(f'fault.element_index={self.element_index}: must be in [0, '
                            f'{geometry.n_elements - 1}]')
        hmax = spall_depth_max(self.length_m, d)
        if self.depth_m is not None and self.depth_m > hmax * (1 + 1e-9):
            raise UserError(f'fault.depth_m={self.depth_m}: a {d} m element reaches at most {hmax:.6g} m '
                            f'into a {self.length_m} m spall (Eq. 49); allowed (0, {hmax:.6g}]')
        return self

    def depth(self, geometry):
        return spall_depth_max(self.length_m, geometry.element_diameter_m) \
            if self.depth_m is None else self.depth_m

    def angular_width(self, geometry):
        if self.location == 'outer_race':
            return self.length_m / geometry.outer_raceway_radius_m
        if self.location == 'inner_race':
            return self.length_m / geometry.inner_raceway_radius_m
        return self.length_m / (geometry.element_diameter_m / 2)

    def to_dict(self):
        return asdict(self)

    @classmethod
    def from_config(cls, item, index=0):
        """From a YAML mapping with edge units: length_mm, angle_deg, depth_mm (optional)."""
        where = f'faults[{index}]'
        if not isinstance(item, dict):
            raise UserError(f'{where}: expected a mapping with location, shape, length_mm, angle_deg')
        extra = set(item) - set(CONFIG_KEYS)
        if extra:
            raise UserError(f'unknown key {where}.{sorted(extra)[0]} '
                            f'(known: {", ".join(sorted(CONFIG_KEYS))})')
        try:
            length = check_number(f'{where}.length_mm', item.get('length_mm', 1.0), 0, 100, lo_open=True)
            angle = check_number(f'{where}.angle_deg', item.get('angle_deg', 270.0), -3600, 3600)
            depth = item.get('depth_mm')
            depth = None if depth is None else check_number(f'{where}.depth_mm', depth, 0, 10,
                                                            lo_open=True) * 1e-3
            return cls(location=item.get('location', 'outer_race'), shape=item.get('shape', 'parabolic'),
                       length_m=length * 1e-3, angle_rad=math.radians(angle), depth_m=depth,
                       element_index=item.get('element_index', 0),
                       depth_scatter=item.get('depth_scatter', 0.0))
        except UserError as exc:
            raise UserError(f'{where}: {exc}') from None

    @classmethod
    def parse(cls, text: str, index: int = 0):
        """One fault string -> Fault, the form of a scenario's ``faults:`` entry with edge units in the key:
        ``'outer_race'``, ``'inner_race triangular length_mm=0.5 angle_deg=90'``,
        ``'rolling_element parabolic length_mm=1 element_index=2'``. Not checked against a bearing yet
        (the twin does that)."""
        tokens = str(text).replace(',', ' ').split()
        if not tokens:
            raise UserError(f'faults[{index}]: empty fault string')
        item = {}
        for tok in tokens:
            if '=' in tok:
                key, _, value = tok.partition('=')
                if key in ('location', 'shape'):
                    item[key] = value
                    continue
                try:
                    item[key] = int(value) if key == 'element_index' else float(value)
                except ValueError:
                    raise UserError(f'faults[{index}]: {key}={value!r} is not a number') from None
            elif tok in LOCATIONS:
                item['location'] = tok
            elif tok in SHAPES:
                item['shape'] = tok
            else:
                raise UserError(f'faults[{index}]: {tok!r} is neither a location ({", ".join(LOCATIONS)}), '
                                f'a shape ({", ".join(SHAPES)}) nor key=value')
        return cls.from_config(item, index)

    def __str__(self):
        """The fault string that :meth:`parse` reads back."""
        c = self.to_config()
        extra = ''.join(f' {k}={c[k]:g}' for k in ('depth_mm', 'element_index', 'depth_scatter') if k in c)
        return (f'{c["location"]} {c["shape"]} length_mm={c["length_mm"]:g} '
                f'angle_deg={c["angle_deg"]:g}{extra}')

    def to_config(self):
        out = {'location': self.location, 'shape': self.shape, 'length_mm': self.length_m * 1e3,
               'angle_deg': math.degrees(self.angle_rad)}
        if self.depth_m is not None:
            out['depth_mm'] = self.depth_m * 1e3
        if self.location == 'rolling_element':
            out['element_index'] = self.element_index
        if self.depth_scatter:
            out['depth_scatter'] = self.depth_scatter
        return out
