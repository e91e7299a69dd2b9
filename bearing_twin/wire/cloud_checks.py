"""The layout of a PointCloud2 checked before its bytes are decoded, whoever sent or recorded it.

A cloud is decoded with one numpy call on its data (bearing_twin.wire.messages.pointcloud_arrays); a
field of an unknown datatype, a field reaching past the point step, overlapping or repeated fields, a
point step of 0 or above MAX_POINT_STEP, or more points than the data holds would make that call fail
or read bytes of one field as another. Such a cloud is refused with one line (UserError) instead.
"""
from bearing_twin.errors import UserError

FIELD_BYTES = {1: 1, 2: 1, 3: 2, 4: 2, 5: 4, 6: 4, 7: 4, 8: 8}   # sensor_msgs/PointField datatypes
MAX_POINT_STEP = 1 << 16
MAX_FIELD_COUNT = 1 << 12


def check_layout(msg, where='PointCloud2'):
    step = int(msg.point_step)
    if not 0 < step <= MAX_POINT_STEP:
        raise UserError(f'{where}: point_step {step} outside 1..{MAX_POINT_STEP}')
    spans, names = [], set()
    for f in msg.fields:
        size = FIELD_BYTES.get(int(f.datatype))
        if size is None:
            raise UserError(f'{where}: field {f.name!r} has unknown datatype {int(f.datatype)}')
        if f.name in names or not f.name:
            raise UserError(f'{where}: field name {f.name!r} empty or repeated')
        names.add(f.name)
        count = int(f.count)
        if not 1 <= count <= MAX_FIELD_COUNT:
            raise UserError(f'{where}: field {f.name!r} has count {count}')
        lo, hi = int(f.offset), int(f.offset) + size * count
        if hi > step:
            raise UserError(f'{where}: field {f.name!r} (bytes {lo}-{hi}) reaches past point_step {step}')
        spans.append((lo, hi, f.name))
    spans.sort()
    for (_, hi, a), (lo, _, b) in zip(spans, spans[1:]):
        if lo < hi:
            raise UserError(f'{where}: fields {a!r} and {b!r} overlap')
    n = int(msg.width) * int(msg.height)
    if n * step > len(msg.data):
        raise UserError(f'{where}: {msg.width} x {msg.height} points of {step} bytes, but only '
                        f'{len(msg.data)} data bytes')
