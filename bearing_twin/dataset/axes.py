"""Values of one sweep axis: fixed, a list, a range (grid axes), or a random draw (drawn per run).

Grid forms:   3.0 | [a, b, c] | {from: a, to: b, num: n [, scale: log]} | {from: a, to: b, step: s}
Random forms: {uniform: [lo, hi]} | {log_uniform: [lo, hi]} | {integers: [lo, hi]} | {choice: [a, b]}
Random draws use Python's `random.Random` seeded from the spec seed and the run index (derive_seed), so
a run's values do not depend on any other run.
"""
import hashlib
import math
import random

from bearing_twin.errors import UserError

RANDOM_FORMS = ('uniform', 'log_uniform', 'integers', 'choice')
MAX_SEED = 2 ** 31 - 1


def derive_seed(spec_seed, run_index, purpose):
    """A seed in [0, 2^31 - 2] from (spec seed, run index, purpose): stable across machines and Pythons."""
    text = f'bearing-twin dataset|{spec_seed}|{run_index}|{purpose}'.encode()
    return int.from_bytes(hashlib.sha256(text).digest()[:8], 'big') % MAX_SEED


class GridAxis:
    def __init__(self, key, values):
        self.key, self.values = key, list(values)


class RandomAxis:
    def __init__(self, key, form, args):
        self.key, self.form, self.args = key, form, args

    def draw(self, rng):
        if self.form == 'uniform':
            return rng.uniform(*self.args)
        if self.form == 'log_uniform':
            return math.exp(rng.uniform(math.log(self.args[0]), math.log(self.args[1])))
        if self.form == 'integers':
            return rng.randint(*self.args)
        return self.args[rng.randrange(len(self.args))]

    def describe(self):
        return {self.form: list(self.args)}


def _number(key, what, v):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise UserError(f'axes.{key}: {what} must be a finite number, got {v!r}')
    return v


def parse_axis(key, value):
    """A GridAxis or a RandomAxis; refuses empty lists and malformed ranges with the reason."""
    if isinstance(value, list):
        if not value:
            raise UserError(f'axes.{key}: an empty list of values makes the sweep empty')
        return GridAxis(key, value)
    if not isinstance(value, dict):
        return GridAxis(key, [value])
    forms = [f for f in RANDOM_FORMS if f in value]
    if forms:
        if len(value) != 1:
            raise UserError(f'axes.{key}: a random draw is one of {", ".join(RANDOM_FORMS)} alone, '
                            f'got keys {sorted(value)}')
        return _random_axis(key, forms[0], value[forms[0]])
    if 'from' in value or 'to' in value:
        return GridAxis(key, _range_values(key, value))
    if key == 'faults' or key.split('.')[0] in ('motor', 'bearing', 'structure', 'sensor'):
        return GridAxis(key, [value])     # an inline mapping is one value of this axis
    raise UserError(f'axes.{key}: expected a value, a list, {{from, to, num|step}} or one of '
                    f'{", ".join("{" + f + ": ...}" for f in RANDOM_FORMS)}; got {value!r}')


def _random_axis(key, form, args):
    if not isinstance(args, list) or not args:
        raise UserError(f'axes.{key}: {form} needs a non-empty list, got {args!r}')
    if form == 'choice':
        return RandomAxis(key, form, list(args))
    if len(args) != 2:
        raise UserError(f'axes.{key}: {form} needs [low, high], got {args!r}')
    lo, hi = (_number(key, form, a) for a in args)
    if (hi < lo) if form == 'integers' else (hi <= lo):
        raise UserError(f'axes.{key}: {form} [{lo}, {hi}] needs low < high')
    if form == 'log_uniform' and lo <= 0:
        raise UserError(f'axes.{key}: log_uniform [{lo}, {hi}] needs low > 0')
    if form == 'integers' and not (float(lo).is_integer() and float(hi).is_integer()):
        raise UserError(f'axes.{key}: integers [{lo}, {hi}] needs whole numbers')
    if form == 'integers':
        lo, hi = int(lo), int(hi)
    return RandomAxis(key, form, [lo, hi])


def _range_values(key, spec):
    extra = set(spec) - {'from', 'to', 'num', 'step', 'scale'}
    if extra:
        raise UserError(f'axes.{key}: unknown range key {sorted(extra)[0]!r} '
                        '(known: from, to, num, step, scale)')
    if 'from' not in spec or 'to' not in spec:
        raise UserError(f'axes.{key}: a range needs both from and to')
    a, b = _number(key, 'from', spec['from']), _number(key, 'to', spec['to'])
    scale = spec.get('scale', 'linear')
    if scale not in ('linear', 'log'):
        raise UserError(f'axes.{key}: scale {scale!r} must be linear or log')
    if ('num' in spec) == ('step' in spec):
        raise UserError(f'axes.{key}: a range needs exactly one of num and step')
    if 'num' in spec:
        n = spec['num']
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise UserError(f'axes.{key}: num must be a whole number >= 0, got {n!r}')
        if n == 0:
            raise UserError(f'axes.{key}: num 0 makes the sweep empty')
        if scale == 'log':
            if a <= 0 or b <= 0:
                raise UserError(f'axes.{key}: a log range needs from and to > 0')
            la, lb = math.log(a), math.log(b)
            return [a] if n == 1 else [math.exp(la + (lb - la) * i / (n - 1)) for i in range(n)]
        return [a] if n == 1 else [a + (b - a) * i / (n - 1) for i in range(n)]
    if scale == 'log':
        raise UserError(f'axes.{key}: scale log needs num, not step')
    s = _number(key, 'step', spec['step'])
    if s == 0 or (b - a) / s < 0:
        raise UserError(f'axes.{key}: step {s} does not lead from {a} to {b}: the sweep is empty')
    count = int(math.floor((b - a) / s + 1e-9)) + 1
    if count > 100000:
        raise UserError(f'axes.{key}: {count} values in the range; at most 100000')
    return [a + i * s for i in range(count)]


def draw_values(random_axes, spec_seed, run_index):
    rng = random.Random(derive_seed(spec_seed, run_index, 'draws'))
    return {ax.key: ax.draw(rng) for ax in random_axes}
