"""What an .rrd holds, read back with rerun.chunk.RrdReader: rows, times and values per entity.

Used by the tests (does the recording hold what the bag held?) and by `bearing-twin view --check`.
Static rows (series styling) are left out; times are integer nanoseconds on the twin's timeline.
"""
from dataclasses import dataclass, field
from pathlib import Path
import warnings

import numpy as np

from bearing_twin.errors import UserError
from bearing_twin.viz.entities import TIMELINE


@dataclass
class Entity:
    path: str
    rows: int = 0
    times: list = field(default_factory=list)        # np.int64 arrays, one per chunk
    columns: dict = field(default_factory=dict)      # component column name -> [arrow arrays]
    clears: list = field(default_factory=list)       # times (ns) of the Clears that break a line

    def time_ns(self) -> np.ndarray:
        return np.sort(np.concatenate(self.times)) if self.times else np.zeros(0, np.int64)

    def values(self, column):
        """Python values of one component column, in time order."""
        out = []
        order = []
        for t, arr in zip(self.times, self.columns.get(column, [])):
            out += arr.to_pylist()
            order += list(t)
        idx = np.argsort(np.array(order, dtype=np.int64), kind='stable')
        return [out[i] for i in idx]


def read_rrd(path, with_values=True) -> dict:
    """entity path (without the leading '/') -> Entity, for the recording (not the blueprint) in ``path``."""
    import pyarrow as pa
    import pyarrow.compute as pc
    from rerun.chunk import RrdReader
    path = Path(path)
    if not path.is_file():
        raise UserError(f'{path}: no such file')
    try:
        with warnings.catch_warnings():
            # a file still being written (or from `rerun --save`) has no footer yet: a full scan reads it
            warnings.filterwarnings('ignore', message='RRD file has no footer')
            chunks = list(RrdReader(str(path)).stream().to_chunks())
    except Exception as exc:   # the reader raises its own types for a damaged file
        raise UserError(f'{path}: not a readable rerun recording ({exc})') from None
    out = {}
    for ch in chunks:
        if ch.is_static or ch.is_empty:
            continue
        rb = ch.to_record_batch()
        if TIMELINE not in rb.schema.names:
            continue
        p = ch.entity_path.lstrip('/')
        e = out.setdefault(p, Entity(p))
        t = np.asarray(pc.cast(rb.column(TIMELINE), pa.int64()).to_numpy(zero_copy_only=False))
        components = [n for n in rb.schema.names if ':' in n]
        if components and all(n.startswith('Clear:') for n in components):
            e.clears += t.tolist()       # not data: where a line stops (the end of a full-rate burst)
            continue
        e.rows += ch.num_rows
        e.times.append(t)
        if with_values:
            for name in rb.schema.names:
                if ':' in name:
                    e.columns.setdefault(name, []).append(rb.column(name))
    return out


def series_names(path) -> dict:
    """entity path -> legend names of its static SeriesLines (the names a plot's legend shows)."""
    from rerun.chunk import RrdReader
    out = {}
    for ch in RrdReader(str(path)).stream().to_chunks():
        if ch.is_static and not ch.is_empty:
            rb = ch.to_record_batch()
            if 'SeriesLines:names' in rb.schema.names:
                out[ch.entity_path.lstrip('/')] = rb.column('SeriesLines:names').to_pylist()[-1]
    return out


def scalars(entity: Entity) -> np.ndarray:
    """(rows, series) array of a Scalars entity, in time order."""
    parts, order = [], []
    for t, arr in zip(entity.times, entity.columns.get('Scalars:scalars', [])):
        flat = np.asarray(arr.flatten().to_numpy(zero_copy_only=False))
        parts.append(flat.reshape(len(t), -1))
        order.append(t)
    if not parts:
        return np.zeros((0, 0))
    v = np.concatenate(parts)
    return v[np.argsort(np.concatenate(order), kind='stable')]


def tensor_values(cell) -> np.ndarray:
    """A BarChart values/abscissa cell as read back ([{'shape', 'names', 'buffer'}]) -> 1-D array."""
    return np.asarray(cell[0]['buffer'], dtype=np.float64)


CONTAINER_KINDS = {1: 'tabs', 2: 'horizontal', 3: 'vertical', 4: 'grid'}


TEXT_LOG_COLUMN_KINDS = {1: 'entitypath', 2: 'loglevel', 3: 'body'}


def blueprint_layout(path) -> dict:
    """The default blueprint stored in an .rrd: {'root': id, 'views': {id: {class, name, contents,
    properties}}, 'containers': {id: {kind, contents, shares}}}; ids are 'view/<uuid>' or
    'container/<uuid>'. ``properties``: {archetype: {field: value}} of the view (TextLogColumns,
    ScalarAxis, ...); a text log's columns come as {'timeline_columns': [name], 'text_log_columns': [kind]}
    with the visible ones only. ``shares``: the column or row shares of a horizontal or vertical container."""
    import uuid
    from rerun.chunk import RrdReader
    reader = RrdReader(str(path))
    stores = reader.blueprints()
    if not stores:
        return {}
    views, containers, root = {}, {}, None
    for ch in reader.stream(store=stores[0]).to_chunks():
        rb = ch.to_record_batch()
        cols = {n: rb.column(n).to_pylist()[-1] for n in rb.schema.names if ':' in n}
        p = ch.entity_path.strip('/')
        if p.startswith('view/'):
            vid, _, sub = p.partition('/')[2].partition('/')
            v = views.setdefault('view/' + vid, {})
            if sub == 'ViewContents':
                v['contents'] = cols.get('ViewContents:query') or []
            elif sub == 'TextLogColumns':
                v.setdefault('properties', {})[sub] = {
                    'timeline_columns': [c['timeline']
                                         for c in cols.get('TextLogColumns:timeline_columns') or []
                                         if c['visible']],
                    'text_log_columns': [TEXT_LOG_COLUMN_KINDS.get(c['kind']) for c in
                                         cols.get('TextLogColumns:text_log_columns') or [] if c['visible']]}
            elif sub:
                v.setdefault('properties', {})[sub] = {k.partition(':')[2]: val for k, val in cols.items()}
            else:
                v['class'] = (cols.get('ViewBlueprint:class_identifier') or [None])[0]
                v['name'] = (cols.get('ViewBlueprint:display_name') or [None])[0]
        elif p.startswith('container/'):
            kind = (cols.get('ContainerBlueprint:container_kind') or [0])[0]
            containers[p] = {'kind': CONTAINER_KINDS.get(kind),
                             'contents': cols.get('ContainerBlueprint:contents') or [],
                             'shares': cols.get('ContainerBlueprint:col_shares')
                             or cols.get('ContainerBlueprint:row_shares')}
        elif p == 'viewport' and cols.get('ViewportBlueprint:root_container'):
            root = 'container/' + str(uuid.UUID(bytes=bytes(cols['ViewportBlueprint:root_container'][0])))
    return {'root': root, 'views': views, 'containers': containers}


def covered(entity_path: str, queries) -> bool:
    """Whether a view's contents (paths, 'path/**') include ``entity_path``."""
    for q in queries:
        q = q.strip('/')
        if q == entity_path or (q.endswith('/**') and (entity_path + '/').startswith(q[:-2])):
            return True
    return False
