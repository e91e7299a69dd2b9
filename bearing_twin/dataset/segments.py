"""Reading a dataset back: the manifest's rows and each segment's signal."""
from pathlib import Path

import pyarrow.parquet as pq

from bearing_twin.dataset.store import MANIFEST_FILE
from bearing_twin.errors import UserError
from bearing_twin.model.bearing_geometry import BearingGeometry

GEOMETRY_FIELDS = ('n_elements', 'element_diameter_m', 'pitch_diameter_m', 'contact_angle_rad',
                   'element_type', 'contact_stiffness_n_per_m_pow', 'radial_clearance_m', 'name')


def read_manifest(directory):
    path = Path(directory) / MANIFEST_FILE
    if not path.is_file():
        raise UserError(f'{directory}: no {MANIFEST_FILE} (not a dataset folder, or its sweep never '
                        f'finished a run)')
    try:
        return pq.read_table(path).to_pylist()
    except Exception as exc:
        raise UserError(f'{path}: not a readable Parquet manifest ({exc})') from None


def geometry_of(row):
    return BearingGeometry(**{k: row[f'bearing.{k}'] for k in GEOMETRY_FIELDS
                              if row.get(f'bearing.{k}') is not None})


def segment_signals(directory, rows, channel):
    """(row, signal slice) for each row, reading each run's file once (rows are in run order)."""
    current, data = None, None
    for row in rows:
        if row['signal_file'] != current:
            current = row['signal_file']
            path = Path(directory) / current
            try:
                table = pq.read_table(path, columns=[channel])
            except FileNotFoundError:
                raise UserError(f'{path}: listed in the manifest but missing') from None
            except (KeyError, ValueError) as exc:
                raise UserError(f'{path}: no channel {channel!r} ({exc})') from None
            data = table.column(0).to_numpy()
        yield row, data[row['start_sample']:row['stop_sample']]
