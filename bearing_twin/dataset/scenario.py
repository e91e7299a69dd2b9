"""One run's scenario: the base scenario with the run's axis values applied, in load_config's data form.

Parameter sets are inlined once per name (reading YAML costs ~1 ms a file, and a sweep validates every
run before it starts), so the scenario handed to load_config reads no file and is self-contained: it is
what each run's signal file stores and what regenerates the run without the dataset code.
"""
import copy
from dataclasses import fields

from bearing_twin.errors import UserError
from bearing_twin.model.bearing_geometry import BearingGeometry
from bearing_twin.model.config import OPERATING, PARAM_KINDS, SIMULATION
from bearing_twin.model.faults import CONFIG_KEYS
from bearing_twin.model.params import MotorParams, SensorParams, StructureParams
from bearing_twin.resources import load_param_set

NO_FAULT = 'none'
SECTION_FIELDS = {
    'motor': {f.name for f in fields(MotorParams)},
    'bearing': {f.name for f in fields(BearingGeometry)} - {'name'},
    'structure': {f.name for f in fields(StructureParams)},
    'sensor': {f.name for f in fields(SensorParams)},
    'operating': set(OPERATING),
    'simulation': set(SIMULATION) - {'seed'},   # the seed comes from the spec seed and the run index
}


class ParamSets:
    """msg_config/params sets, each read once."""

    def __init__(self):
        self._cache = {}

    def get(self, kind, value):
        if isinstance(value, int) and not isinstance(value, bool):
            value = str(value)          # a bearing designation such as 6205 read as a YAML number
        if isinstance(value, str):
            return {'set': value, **self._load(kind, value)}
        if isinstance(value, dict):
            base = value.get('set')
            merged = {'set': base, **self._load(kind, str(base))} if base else {}
            merged.update(value)
            return merged
        raise UserError(f'{kind}: expected a parameter-set name or a mapping, got {value!r}')

    def _load(self, kind, name):
        if (kind, name) not in self._cache:
            self._cache[kind, name] = load_param_set(PARAM_KINDS[kind], name)
        return copy.deepcopy(self._cache[kind, name])


def fault_slot(key):
    """'fault.length_mm' -> (0, 'length_mm'); 'faults.2.angle_deg' -> (2, 'angle_deg'); else None."""
    parts = key.split('.')
    if len(parts) == 2 and parts[0] == 'fault':
        return 0, parts[1]
    if len(parts) == 3 and parts[0] == 'faults' and parts[1].isdigit():
        return int(parts[1]), parts[2]
    return None


def check_axis_key(key):
    """Refuse a key no run could use, naming the keys that exist."""
    if key in ('duration_s', 'segments.length_s', 'segments.hop_s', 'segments.skip_s', 'faults'):
        return
    if key in PARAM_KINDS:
        return
    slot = fault_slot(key)
    if slot is not None:
        if slot[1] not in CONFIG_KEYS:
            raise UserError(f'axes.{key}: unknown fault key {slot[1]!r} (known: {", ".join(CONFIG_KEYS)})')
        return
    section, _, name = key.partition('.')
    if section == 'simulation' and name == 'seed':
        raise UserError('axes.simulation.seed: run seeds derive from the spec seed and the run index; '
                        'set the top-level seed instead')
    if section in SECTION_FIELDS and name:
        if name not in SECTION_FIELDS[section]:
            raise UserError(f'axes.{key}: unknown key {name!r} of {section} '
                            f'(known: {", ".join(sorted(SECTION_FIELDS[section]))})')
        return
    raise UserError(f'axes.{key}: unknown axis (known: duration_s, segments.length_s|hop_s|skip_s, '
                    f'faults, fault.<{"|".join(CONFIG_KEYS)}>, faults.N.<key>, motor, bearing, structure, '
                    f'sensor (a parameter-set name), <section>.<key> for motor, bearing, structure, '
                    f'sensor, operating, simulation)')


def build_scenario(base, values, seed, sets):
    """base (resolved scenario data) + {axis key: value} -> load_config data for one run."""
    data = copy.deepcopy(base)
    for kind in PARAM_KINDS:
        if kind in values:
            data[kind] = sets.get(kind, values[kind])
    for key, v in values.items():
        section, _, name = key.partition('.')
        if section in SECTION_FIELDS and name:
            data[section][name] = v
    if 'faults' in values:
        faults = values['faults']
        if not isinstance(faults, list):
            raise UserError(f'axes.faults: each value is a list of faults, got {faults!r}')
        data['faults'] = copy.deepcopy(faults)
    slots = [dict(f) for f in data.get('faults') or []]
    for key in sorted((k for k in values if fault_slot(k)), key=fault_slot):
        i, name = fault_slot(key)
        if i > len(slots):
            raise UserError(f'axes.{key}: fault slot {i} needs slot {len(slots)} first')
        if i == len(slots):
            slots.append({})
        slots[i][name] = values[key]
    data['faults'] = [f for f in slots if f.get('location') != NO_FAULT]
    data['simulation']['seed'] = seed
    return data


def self_contained(data):
    """Parameter sections without their 'set' name (load_config would reread the file by that name)."""
    out = copy.deepcopy(data)
    for kind in PARAM_KINDS:
        section = out[kind]
        name = section.pop('set', None)
        if kind == 'bearing':
            section.setdefault('name', name or 'custom')
    return out
