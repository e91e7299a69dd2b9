"""Sizes an .npz archive claims, checked before numpy allocates an array for them.

numpy allocates each array from the shape in its .npy header before reading the data, so a header
claiming 2^40 elements asks for terabytes. An array is refused unless its bytes fit in what its zip
member holds: at most the member's stored size times MAX_DEFLATE_RATIO (deflate cannot compress
more than about 1032:1), and no member may claim more stored bytes than the archive has.
"""
import os
import zipfile

import numpy as np

from bearing_twin.errors import UserError

MAX_DEFLATE_RATIO = 1032


def check_npz(path):
    size = os.path.getsize(path)
    try:
        with zipfile.ZipFile(path) as z:
            for info in z.infolist():
                if not info.filename.endswith('.npy'):
                    continue
                if info.compress_size > size:
                    raise UserError(f'{path}: member {info.filename!r} claims {info.compress_size} bytes, '
                                    f'more than the {size}-byte archive')
                with z.open(info) as f:
                    version = np.lib.format.read_magic(f)
                    read = (np.lib.format.read_array_header_1_0 if version == (1, 0) else
                            np.lib.format.read_array_header_2_0)
                    shape, _fortran, dtype = read(f)
                nbytes = int(np.prod(shape, dtype=object)) * dtype.itemsize
                limit = min(info.file_size, max(1, info.compress_size) * MAX_DEFLATE_RATIO)
                if nbytes > limit:
                    raise UserError(f'{path}: array {info.filename[:-4]!r} claims shape {shape} '
                                    f'({nbytes} bytes), more than its {info.compress_size} stored bytes hold')
    except (zipfile.BadZipFile, ValueError, OSError, EOFError, NotImplementedError) as exc:
        raise UserError(f'{path}: cannot read as .npz ({type(exc).__name__}: {str(exc)[:120]})') from None
