"""The element structure of a MATLAB v5 .mat file, checked before scipy.io.loadmat reads it.

scipy's compiled v5 reader trusts the data-element types: a data element of an undefined type (one
flipped byte) crashes the process (segmentation fault) instead of raising. So every data element is
walked first: its tag's type must be a defined one (miINT8 .. miUTF32), its byte count within its
container, a matrix's class a defined mxCLASS; a compressed element is inflated (at most
MAX_INFLATED_BYTES) and walked too. Files other than v5 (v4, v7.3/HDF5) are left to scipy.
"""
import struct
import zlib

from bearing_twin.errors import UserError

MI_TYPES = {1, 2, 3, 4, 5, 6, 7, 9, 12, 13, 14, 15, 16, 17, 18}   # MAT-file format, Table 1-1
MI_MATRIX, MI_COMPRESSED = 14, 15
MX_CLASSES = range(1, 18)
MAX_INFLATED_BYTES = 1 << 30
HEADER_BYTES = 128


class _Bad(Exception):
    pass


def _elements(data, start, stop, order, depth):
    pos = start
    while pos < stop:
        if stop - pos < 8:
            if any(data[pos:stop]):
                raise _Bad(f'{stop - pos} stray bytes at offset {pos}')
            return
        first, second = struct.unpack_from(order + 'II', data, pos)
        if first >> 16:                                   # small data element: type and size in 4 bytes
            mtype, nbytes, body, size = first & 0xFFFF, first >> 16, pos + 4, 8
            if nbytes > 4:
                raise _Bad(f'small data element of {nbytes} bytes at offset {pos}')
        else:
            mtype, nbytes, body = first, second, pos + 8
            size = 8 + nbytes + (-nbytes % 8 if mtype != MI_COMPRESSED else 0)
        if mtype not in MI_TYPES:
            raise _Bad(f'data element of undefined type {mtype} at offset {pos}')
        if body + nbytes > stop:
            raise _Bad(f'data element at offset {pos} claims {nbytes} bytes beyond its container')
        if mtype == MI_COMPRESSED:
            if depth:
                raise _Bad(f'nested compressed element at offset {pos}')
            try:
                d = zlib.decompressobj()
                inner = d.decompress(bytes(data[body:body + nbytes]), MAX_INFLATED_BYTES)
            except zlib.error:
                raise _Bad(f'compressed element at offset {pos} does not inflate') from None
            if d.unconsumed_tail:
                raise _Bad(f'compressed element at offset {pos} inflates beyond {MAX_INFLATED_BYTES} bytes')
            _elements(inner, 0, len(inner), order, depth + 1)
        elif mtype == MI_MATRIX and nbytes:
            _matrix(data, body, body + nbytes, order, depth + 1)
        pos += size
    if pos > stop and depth:
        raise _Bad('padding beyond its container')


def _matrix(data, start, stop, order, depth):
    if depth > 32:
        raise _Bad('matrices nested more than 32 deep')
    if stop - start >= 16:
        first, nbytes = struct.unpack_from(order + 'II', data, start)
        if first == 6 and nbytes == 8:                    # array flags: class in the low byte
            cls = struct.unpack_from(order + 'I', data, start + 8)[0] & 0xFF
            if cls not in MX_CLASSES:
                raise _Bad(f'matrix of undefined class {cls} at offset {start}')
    _elements(data, start, stop, order, depth)


def check_mat(path):
    with open(path, 'rb') as f:
        data = f.read()
    if len(data) < HEADER_BYTES or data[:4] == b'\x00\x00\x00\x00' or data[:8] == b'\x89HDF\r\n\x1a\n':
        return          # v4 (or not a .mat at all): scipy's pure-Python paths report it
    endian = data[126:128]
    if endian not in (b'IM', b'MI'):
        return          # not v5: scipy says what it is
    order = '<' if endian == b'IM' else '>'
    try:
        _elements(data, HEADER_BYTES, len(data), order, 0)
    except _Bad as exc:
        raise UserError(f'{path}: cannot read as a MATLAB file (damaged: {exc})') from None
