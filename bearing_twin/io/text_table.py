"""Text tables of samples: CSV and the other separators recorders and spreadsheets write."""
import csv

import numpy as np

from bearing_twin.errors import UserError


def read_text_table(path):
    """(column names or None, rows x columns float array) of a text table: comma-separated (CSV), or
    separated by semicolons (decimal commas then read as points, as European spreadsheets write
    them, with a byte-order mark), tabs or blanks (the IMS bearing data's files, numpy.savetxt's
    default); a header line optional. The separator is the first line's. Raises UserError with one
    line."""
    try:
        with open(path, newline='', encoding='utf-8-sig') as f:
            lines = [ln for ln in f.read().splitlines() if ln.strip()]
    except (UnicodeDecodeError, ValueError) as exc:
        raise UserError(f'{path}: not a text table ({type(exc).__name__})') from None
    if not lines:
        raise UserError(f'{path}: empty CSV or text table')
    first = lines[0]
    delimiter = next((d for d in (';', ',', '\t') if d in first), None)
    try:
        if delimiter is None:
            rows = [ln.split() for ln in lines]
        else:
            rows = [r for r in csv.reader(lines, delimiter=delimiter) if any(c.strip() for c in r)]
    except csv.Error as exc:   # a NUL byte, a field over 128 KiB
        raise UserError(f'{path}: not a text table (csv.Error: {exc})') from None
    if delimiter == ';':
        rows = [[c.replace(',', '.') for c in r] for r in rows]
    header = None
    try:
        [float(c) for c in rows[0]]
    except ValueError:
        header = [c.strip() for c in rows[0]]
        rows = rows[1:]
    try:
        table = np.array([[float(c) for c in r] for r in rows], dtype=float)
    except ValueError:
        raise UserError(f'{path}: non-numeric value in the data rows') from None
    if table.ndim != 2 or table.shape[0] == 0:
        raise UserError(f'{path}: rows of unequal length or no data rows')
    if header is not None and len(header) != table.shape[1]:
        raise UserError(f'{path}: the header names {len(header)} columns, the rows hold {table.shape[1]}')
    return header, table
