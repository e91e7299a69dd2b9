"""A dataset spec (YAML) → the checked list of runs, each a plain dict any worker can execute.

Everything that can be refused is refused here, before a run starts: unknown keys, malformed axes, an
empty sweep, and every run's scenario (load_config checks it, so an impossible spall, speed or bearing in
any run is named with the run's axis values).
"""
import hashlib
import itertools
import json
import math
import re
from pathlib import Path

from bearing_twin import __version__
from bearing_twin.dataset.axes import GridAxis, RandomAxis, derive_seed, draw_values, parse_axis
from bearing_twin.dataset.scenario import ParamSets, build_scenario, check_axis_key, self_contained
from bearing_twin.errors import UserError
from bearing_twin.model.config import load_config
from bearing_twin.resources import config_dir, load_yaml

TOP_KEYS = ('description', 'seed', 'scenario', 'duration_s', 'segments', 'channels', 'dtype', 'repeats',
            'axes')
SEGMENT_KEYS = ('length_s', 'hop_s', 'skip_s')
CHANNELS = ('accel_x', 'accel_y', 'disp_x', 'disp_y', 'speed', 'speed_setpoint', 'torque_em',
            'torque_load', 'torque_friction', 'current_a', 'current_b', 'current_c', 'power_in',
            'power_out', 'accel_raw_y', 'supply_hz')
DTYPES = ('float64', 'float32')
MAX_RUNS = 1_000_000
FORMAT = 'bearing-twin-dataset/1'
EXPONENT_NUMBER = re.compile(r'^[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+$')


class DatasetSpec:
    """The normalised spec (``resolved``, written beside the output) and its runs."""

    def __init__(self, resolved, runs, fingerprint):
        self.resolved, self.runs, self.fingerprint = resolved, runs, fingerprint

    def __len__(self):
        return len(self.runs)


def spec_names():
    return sorted(p.stem for p in (config_dir() / 'datasets').glob('*.yaml'))


def load_spec(path_or_name, check_runs=True):
    path = Path(path_or_name)
    if path.suffix not in ('.yaml', '.yml'):
        builtin = config_dir() / 'datasets' / f'{path_or_name}.yaml'
        if not builtin.is_file():
            raise UserError(f'{path_or_name}: not a .yaml spec file and not a built-in spec '
                            f'(known: {", ".join(spec_names())})')
        path = builtin
    return parse_spec(load_yaml(path), base_dir=path.parent, where=str(path), check_runs=check_runs)


def _seconds(where, key, v, allow_none=False, lo=0.0, lo_open=True):
    if v is None and allow_none:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
            or v < lo or (lo_open and v == lo) or v > 36000:
        rng = f'{"(" if lo_open else "["}{lo:g}, 36000]'
        raise UserError(f'{where}{key}={v!r}: must be a number of seconds in {rng}')
    return float(v)


def plain_numbers(obj):
    """YAML 1.1 (PyYAML) reads 1e-3 or 1.89e10 (no sign in the exponent) as text: make them numbers."""
    if isinstance(obj, dict):
        return {k: plain_numbers(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [plain_numbers(v) for v in obj]
    if isinstance(obj, str) and EXPONENT_NUMBER.match(obj):
        return float(obj)
    return obj


def parse_spec(raw, base_dir='.', where='spec', check_runs=True):
    raw = plain_numbers(raw)
    extra = set(raw) - set(TOP_KEYS)
    if extra:
        raise UserError(f'{where}: unknown key {sorted(extra)[0]!r} (known: {", ".join(TOP_KEYS)})')
    seed, repeats = _seed_and_repeats(raw, where)
    duration = _seconds(f'{where}: ', 'duration_s', raw.get('duration_s', 1.0))
    segments = _segments(raw, where)
    channels = _channels(raw, where)
    dtype = raw.get('dtype', 'float64')
    if dtype not in DTYPES:
        raise UserError(f'{where}: dtype={dtype!r} must be one of {", ".join(DTYPES)}')
    scenario, base = _base_scenario(raw, base_dir, where)
    axes = _axes(raw, where)
    grid = [a for a in axes if isinstance(a, GridAxis)]
    rand = [a for a in axes if isinstance(a, RandomAxis)]
    n_runs = math.prod(len(a.values) for a in grid) * repeats
    if n_runs > MAX_RUNS:
        raise UserError(f'{where}: the sweep has {n_runs} runs; at most {MAX_RUNS}')

    resolved = {
        'format': FORMAT, 'bearing_twin_version': __version__,
        'description': str(raw.get('description', '')), 'seed': seed, 'scenario': scenario,
        'base_scenario': base, 'duration_s': duration, 'segments': segments, 'channels': list(channels),
        'dtype': dtype, 'repeats': repeats,
        'axes': {a.key: (a.values if isinstance(a, GridAxis) else a.describe()) for a in axes},
        'runs': n_runs,
    }
    fingerprint = hashlib.sha256(canonical_json(resolved).encode()).hexdigest()
    resolved['fingerprint'] = fingerprint
    runs = expand(resolved, grid, rand) if check_runs else None
    return DatasetSpec(resolved, runs, fingerprint)


def _seed_and_repeats(raw, where):
    seed = raw.get('seed', 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2 ** 63:
        raise UserError(f'{where}: seed={seed!r} must be a whole number >= 0')
    repeats = raw.get('repeats', 1)
    if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 0:
        raise UserError(f'{where}: repeats={repeats!r} must be a whole number >= 1')
    if repeats == 0:
        raise UserError(f'{where}: repeats=0 makes the sweep empty')
    return seed, repeats


def _segments(raw, where):
    seg = raw.get('segments') or {}
    if not isinstance(seg, dict):
        raise UserError(f'{where}: segments must be a mapping with {", ".join(SEGMENT_KEYS)}')
    extra = set(seg) - set(SEGMENT_KEYS)
    if extra:
        raise UserError(f'{where}: unknown key segments.{sorted(extra)[0]} '
                        f'(known: {", ".join(SEGMENT_KEYS)})')
    return {'length_s': _seconds(f'{where}: ', 'segments.length_s', seg.get('length_s'), True),
            'hop_s': _seconds(f'{where}: ', 'segments.hop_s', seg.get('hop_s'), True),
            'skip_s': _seconds(f'{where}: ', 'segments.skip_s', seg.get('skip_s', 0.0), lo_open=False)}


def _channels(raw, where):
    channels = raw.get('channels', ['accel_x', 'accel_y', 'speed'])
    if not isinstance(channels, list) or not channels:
        raise UserError(f'{where}: channels must be a non-empty list (known: {", ".join(CHANNELS)})')
    for c in channels:
        if c not in CHANNELS:
            raise UserError(f'{where}: unknown channel {c!r} (known: {", ".join(CHANNELS)})')
    if len(set(channels)) != len(channels):
        raise UserError(f'{where}: channels lists a channel twice')
    return channels


def _base_scenario(raw, base_dir, where):
    """(the scenario as given, its configuration data): a built-in name or a .yaml path from base_dir."""
    scenario = raw.get('scenario', 'default')
    if not isinstance(scenario, str):
        raise UserError(f'{where}: scenario must be a built-in scenario name or a .yaml path')
    if scenario.endswith(('.yaml', '.yml')):
        scen_path = (Path(base_dir) / scenario).resolve()
        base = load_config(path=scen_path).data
    else:
        base = load_config(scenario=scenario).data
    return scenario, plain_numbers(base)


def _axes(raw, where):
    axes_raw = raw.get('axes') or {}
    if not isinstance(axes_raw, dict):
        raise UserError(f'{where}: axes must be a mapping of axis key to values')
    axes = []
    for key, value in axes_raw.items():
        key = str(key)
        check_axis_key(key)
        axes.append(parse_axis(key, value))
    return axes


def canonical_json(obj):
    return json.dumps(obj, sort_keys=True, separators=(',', ':'), allow_nan=False)


def expand(resolved, grid, rand):
    """Runs in a fixed order: the grid's product (first axis slowest), each point `repeats` times."""
    sets = ParamSets()
    runs = []
    points = itertools.product(*(a.values for a in grid)) if grid else [()]
    index = 0
    for point in points:
        for _ in range(resolved['repeats']):
            runs.append(make_run(resolved, grid, rand, point, index, sets))
            index += 1
    return runs


def make_run(resolved, grid, rand, point, index, sets):
    values = dict(zip((a.key for a in grid), point))
    values.update(draw_values(rand, resolved['seed'], index))
    ordered = {k: values[k] for k in resolved['axes']}     # spec order, whatever the axis kind
    seed = derive_seed(resolved['seed'], index, 'twin')
    label = ', '.join(f'{k}={v!r}' for k, v in ordered.items()) or 'the base scenario'
    try:
        scen = build_scenario(resolved['base_scenario'], ordered, seed, sets)
        cfg = load_config(data=self_contained(scen))
    except UserError as exc:
        raise UserError(f'run {index} ({label}): {exc}') from None
    duration = ordered.get('duration_s', resolved['duration_s'])
    seg = {k: ordered.get(f'segments.{k}', resolved['segments'][k]) for k in ('length_s', 'hop_s', 'skip_s')}
    try:
        duration = _seconds('', 'duration_s', duration)
        for k in seg:
            seg[k] = _seconds('', f'segments.{k}', seg[k], allow_none=k != 'skip_s', lo_open=k != 'skip_s')
        bounds = segment_bounds(duration, seg, cfg.sample_rate_hz)
    except UserError as exc:
        raise UserError(f'run {index} ({label}): {exc}') from None
    run = {'index': index, 'run_id': run_id(index), 'seed': seed, 'values': ordered,
           'param_sets': {k: scen[k].get('set') for k in ('motor', 'bearing', 'structure', 'sensor')},
           'scenario': cfg.data, 'duration_s': duration, 'segments': seg, 'segment_bounds': bounds,
           'channels': resolved['channels'], 'dtype': resolved['dtype'],
           'spec_fingerprint': resolved['fingerprint']}
    run['key'] = hashlib.sha256(canonical_json(run).encode()).hexdigest()
    return run


def run_id(index):
    return f'run_{index:06d}'


def segment_bounds(duration_s, seg, fs):
    """[(start_sample, stop_sample), ...]: segments of length_s every hop_s after skip_s."""
    n_total = int(round(duration_s * fs))
    skip = int(round(seg['skip_s'] * fs))
    length = n_total - skip if seg['length_s'] is None else int(round(seg['length_s'] * fs))
    hop = length if seg['hop_s'] is None else int(round(seg['hop_s'] * fs))
    if length < 1 or skip + length > n_total:
        raise UserError(f'duration_s={duration_s:g} holds no segment of '
                        f'{"the rest" if seg["length_s"] is None else str(seg["length_s"]) + " s"} '
                        f'after skip_s={seg["skip_s"]:g}')
    if hop < 1:
        raise UserError(f'segments.hop_s={seg["hop_s"]}: shorter than one sample')
    return [(a, a + length) for a in range(skip, n_total - length + 1, hop)]


def select(spec, text):
    """'3,5-7' -> the runs with those indices (the --only option)."""
    chosen = set()
    for part in text.split(','):
        part = part.strip()
        try:
            if '-' in part:
                a, b = (int(x) for x in part.split('-', 1))
                chosen.update(range(a, b + 1))
            else:
                chosen.add(int(part))
        except ValueError:
            raise UserError(f'--only {text!r}: expected run indices such as 3,5-7') from None
    bad = sorted(i for i in chosen if not 0 <= i < len(spec.runs))
    if bad:
        raise UserError(f'--only {text!r}: run {bad[0]} does not exist (the sweep has runs '
                        f'0-{len(spec.runs) - 1})')
    return [r for r in spec.runs if r['index'] in chosen]

