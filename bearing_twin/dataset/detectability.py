"""Detection rate against a parameter (spall size, speed, noise): tables from evaluated segments.

A fault segment counts as detected when the verdict names its fault location; a healthy segment is a
false alarm when the verdict names any fault. Values are grouped by their distinct values, or into
equal-width bins when there are more than ``max_groups`` of them (random draws).
"""
FAULTS = ('outer_race', 'inner_race', 'rolling_element')
VARIABLES = (
    ('spall length (mm)', 'max_spall_length_m', 1e3),
    ('speed set-point (rpm)', 'operating.speed_setpoint_rpm', 1.0),
    ('noise density (m/s^2/sqrt(Hz))', 'sensor.noise_density_m_s2_per_sqrt_hz', 1.0),
    ('angle of the first spall (deg)', 'fault0_angle_rad', 57.29577951308232),   # the load zone matters
)

FAULT_ONLY = ('max_spall_length_m', 'fault0_angle_rad')


def groups(values, max_groups=6):
    """A function value -> group label, and the labels in order."""
    distinct = sorted(set(values))
    if len(distinct) <= max_groups:
        return (lambda v: _fmt(v)), [_fmt(v) for v in distinct]
    lo, hi = distinct[0], distinct[-1]
    width = (hi - lo) / max_groups
    labels = [f'{_fmt(lo + i * width)}-{_fmt(lo + (i + 1) * width)}' for i in range(max_groups)]
    return (lambda v: labels[min(int((v - lo) / width), max_groups - 1)]), labels


def _fmt(v):
    return f'{v:.4g}'


def rate_table(items, column, scale, max_groups=6, healthy=True):
    """items: (row, verdict).

    -> {'groups': [...], 'rows': {group: {fault: [found, n], 'false_alarm': [..]}}}.
    """
    faulty = [(r, v) for r, v in items if r['label'] in FAULTS]
    fault_only = column in FAULT_ONLY
    pool = [r[column] * scale for r, _ in (faulty if fault_only else items) if r.get(column) is not None]
    if not pool:
        return {'groups': [], 'rows': {}}
    key, labels = groups(pool, max_groups)
    table = {g: {f: [0, 0] for f in FAULTS + ('all', 'false_alarm')} for g in labels}
    for r, verdict in items:
        if r.get(column) is None:
            continue
        if r['label'] in FAULTS:
            cell = table[key(r[column] * scale)]
            for f in (r['label'], 'all'):
                cell[f][0] += verdict == r['label']
                cell[f][1] += 1
        elif r['label'] == 'healthy' and healthy and not fault_only:
            cell = table[key(r[column] * scale)]['false_alarm']
            cell[0] += verdict in FAULTS
            cell[1] += 1
    return {'groups': labels, 'rows': table}


def map_2d(items, col_a, scale_a, col_b, scale_b, max_groups=6):
    """Detection rate of all fault segments on a grid of two parameters."""
    faulty = [(r, v) for r, v in items if r['label'] in FAULTS and r.get(col_a) is not None
              and r.get(col_b) is not None]
    if not faulty:
        return {'rows': [], 'columns': [], 'cells': {}}
    ka, la = groups([r[col_a] * scale_a for r, _ in faulty], max_groups)
    kb, lb = groups([r[col_b] * scale_b for r, _ in faulty], max_groups)
    cells = {a: {b: [0, 0] for b in lb} for a in la}
    for r, v in faulty:
        c = cells[ka(r[col_a] * scale_a)][kb(r[col_b] * scale_b)]
        c[0] += v == r['label']
        c[1] += 1
    return {'rows': la, 'columns': lb, 'cells': cells}


def _cell(found, n):
    return f'{found}/{n} {100 * found / n:3.0f}%' if n else '-'


def format_rate_table(title, table):
    lines = [f'detection rate against {title}',
             f'{"":>16s}' + ''.join(f'{c:>16s}' for c in FAULTS + ('all faults', 'healthy: alarm'))]
    for g in table['groups']:
        row = table['rows'][g]
        lines.append(f'{g:>16s}' + ''.join(f'{_cell(*row[f]):>16s}' for f in FAULTS + ('all', 'false_alarm')))
    return '\n'.join(lines)


def format_map(title_a, title_b, m):
    lines = [f'detectability map, all fault types: rows {title_a}, columns {title_b}',
             f'{"":>16s}' + ''.join(f'{c:>14s}' for c in m['columns'])]
    for a in m['rows']:
        lines.append(f'{a:>16s}' + ''.join(f'{_cell(*m["cells"][a][b]):>14s}' for b in m['columns']))
    return '\n'.join(lines)
