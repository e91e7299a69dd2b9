"""Parameter sets of the twin as validated dataclasses (SI units; the unit is in every field name).

The numbers live in msg_config/params/*.yaml with their sources; this module only checks and holds them.
"""
from dataclasses import MISSING, dataclass, fields
import math

from bearing_twin.errors import UserError
from bearing_twin.model.validation import check_int, check_number, store_numbers


def _from_dict(cls, data: dict, prefix: str):
    known = {f.name for f in fields(cls)}
    extra = set(data) - known - {'description', 'source', 'set'}
    if extra:
        raise UserError(f'unknown key {prefix}.{sorted(extra)[0]} (known: {", ".join(sorted(known))})')
    missing = [f.name for f in fields(cls) if f.name not in data and f.default is MISSING]
    if missing:
        raise UserError(f'{prefix}.{missing[0]} is missing (name a parameter set with {prefix}.set, '
                        'or give every entry)')
    return cls(**{k: v for k, v in data.items() if k in known})


@dataclass(frozen=True)
class MotorParams:
    pole_pairs: int
    rated_line_voltage_v: float
    rated_frequency_hz: float
    stator_resistance_ohm: float
    rotor_resistance_ohm: float
    stator_leakage_h: float
    rotor_leakage_h: float
    magnetizing_inductance_h: float
    inertia_kg_m2: float
    loss_torque_n_m: float
    viscous_loss_n_m_s: float
    standstill_speed_rad_s: float
    vf_boost_fraction: float
    ramp_rate_hz_per_s: float

    def __post_init__(self):
        check_int('motor.pole_pairs', self.pole_pairs, 1, 24)
        for name, lo, hi in [('rated_line_voltage_v', 1, 20000), ('rated_frequency_hz', 1, 1000),
                             ('stator_resistance_ohm', 1e-4, 1e4), ('rotor_resistance_ohm', 1e-4, 1e4),
                             ('stator_leakage_h', 1e-6, 10), ('rotor_leakage_h', 1e-6, 10),
                             ('magnetizing_inductance_h', 1e-4, 100), ('inertia_kg_m2', 1e-6, 1e3),
                             ('standstill_speed_rad_s', 1e-4, 10), ('ramp_rate_hz_per_s', 1e-3, 1e4)]:
            check_number('motor.' + name, getattr(self, name), lo, hi, lo_open=True)
        check_number('motor.loss_torque_n_m', self.loss_torque_n_m, 0, 1e3)
        check_number('motor.viscous_loss_n_m_s', self.viscous_loss_n_m_s, 0, 1e2)
        check_number('motor.vf_boost_fraction', self.vf_boost_fraction, 0, 0.5)
        store_numbers(self)

    @classmethod
    def from_dict(cls, data):
        return _from_dict(cls, data, 'motor')


@dataclass(frozen=True)
class StructureParams:
    shaft_mass_kg: float
    shaft_stiffness_n_per_m: float
    shaft_damping_n_s_per_m: float
    pedestal_mass_kg: float
    pedestal_stiffness_n_per_m: float
    pedestal_damping_n_s_per_m: float
    resonator_mass_kg: float
    resonator_stiffness_n_per_m: float
    resonator_damping_n_s_per_m: float

    def __post_init__(self):
        for f in fields(self):
            name = f.name
            if name.endswith('_kg'):
                check_number('structure.' + name, getattr(self, name), 1e-3, 1e4, lo_open=True)
            elif 'stiffness' in name:
                check_number('structure.' + name, getattr(self, name), 1.0, 1e13, lo_open=True)
            else:
                check_number('structure.' + name, getattr(self, name), 0.0, 1e8)
        store_numbers(self)

    @classmethod
    def from_dict(cls, data):
        return _from_dict(cls, data, 'structure')

    @property
    def resonance_hz(self):
        return math.sqrt(self.resonator_stiffness_n_per_m / self.resonator_mass_kg) / (2 * math.pi)


@dataclass(frozen=True)
class SensorParams:
    noise_density_m_s2_per_sqrt_hz: float
    antialias: bool
    antialias_cutoff_fraction: float
    unbalance_m_s2: float
    electrical_m_s2: float

    def __post_init__(self):
        check_number('sensor.noise_density_m_s2_per_sqrt_hz', self.noise_density_m_s2_per_sqrt_hz, 0, 1.0)
        if not isinstance(self.antialias, bool):
            raise UserError(f'sensor.antialias={self.antialias!r}: must be true or false')
        check_number('sensor.antialias_cutoff_fraction', self.antialias_cutoff_fraction, 0.05, 0.49)
        check_number('sensor.unbalance_m_s2', self.unbalance_m_s2, 0, 1e3)
        check_number('sensor.electrical_m_s2', self.electrical_m_s2, 0, 1e3)
        store_numbers(self)

    @classmethod
    def from_dict(cls, data):
        return _from_dict(cls, data, 'sensor')
