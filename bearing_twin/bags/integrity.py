"""Integrity of an MCAP file: one pass over every record before anything of it is used.

MCAP protects the uncompressed content of each chunk with a CRC-32 and the summary section with
another; the records between chunks (header, metadata, message indexes) carry none unless the writer
filled in the data-end CRC. The scan checks, in file order:

- every record's length against the bytes left in the file, before the record is sliced;
- every chunk: its compression ('zstd', 'lz4' or none), a claimed uncompressed size of at most
  MAX_CHUNK_BYTES, decompression into at most that many bytes, the exact size, the CRC, and every
  record inside it (lengths within the chunk, messages of known channels);
- the summary CRC, the data-end CRC where it is not 0, and that the summary agrees with what the
  data section holds: the chunk offsets and time ranges of the chunk indexes, the message count per
  channel of the statistics (a count larger than the file can hold is refused before it is used).

``scan(path)`` returns a Scan: ``problems`` lists (byte offset, what failed); with ``keep=True`` the
messages of every valid chunk are kept, which is the recovery mode (a record whose structure is
broken is skipped by searching for the next chunk whose CRC holds).
"""
from dataclasses import dataclass, field
import io
import mmap
import struct
import zlib

import lz4.frame
import zstandard
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import (Channel, ChunkIndex, DataEnd, Footer, Header, Message, Metadata,
                          MetadataIndex, Schema, Statistics)

MAGIC = b'\x89MCAP0\r\n'
# what a damaged record body makes the mcap record parsers raise
UNREADABLE = (McapError, struct.error, UnicodeDecodeError, EOFError, ValueError, KeyError, OverflowError)
MAX_CHUNK_BYTES = 256 << 20     # largest uncompressed chunk accepted (rosbag2 writes 768 KiB, we 1 MiB)
MESSAGE_HEADER_BYTES = 22       # channel id, sequence, log time, publish time
MIN_MESSAGE_RECORD_BYTES = 9 + MESSAGE_HEADER_BYTES
PRIVATE_OPCODES = 0x80          # 0x80-0xFF: application records, skipped as the format allows
KNOWN_OPCODES = {int(v) for k, v in vars(Opcode).items() if not k.startswith('_') and isinstance(v, int)}


class Corrupt(Exception):
    """One record fails a check (message says what, without the offset)."""


@dataclass
class ChunkInfo:
    offset: int
    start_ns: int
    end_ns: int
    messages: int | None = None     # None: the chunk failed, its content is unknown
    problem: str | None = None


@dataclass
class Scan:
    size: int
    finished: bool = False                       # footer and closing magic present
    kept_bytes: int = len(MAGIC)                 # end of the last complete record
    problems: list = field(default_factory=list)  # (offset, what)
    chunks: list = field(default_factory=list)   # ChunkInfo, file order
    schemas: dict = field(default_factory=dict)
    channels: dict = field(default_factory=dict)
    messages: list = field(default_factory=list)  # (Message, chunk offset) of valid chunks (keep=True)
    channel_counts: dict = field(default_factory=dict)  # channel id -> messages in valid chunks
    metadata: dict = field(default_factory=dict)        # name -> string map of the metadata records
    statistics: Statistics | None = None
    summary_valid: bool = False

    @property
    def valid_chunks(self) -> int:
        return sum(1 for c in self.chunks if c.problem is None)

    def first_problem(self) -> str:
        off, what = self.problems[0]
        more = f' (and {len(self.problems) - 1} more problems)' if len(self.problems) > 1 else ''
        return f'at byte {off}: {what}{more}'


def _crc(mm, start, stop, step=16 << 20) -> int:
    crc = 0
    for i in range(start, stop, step):
        crc = zlib.crc32(mm[i:min(stop, i + step)], crc)
    return crc


def _stream(body) -> ReadDataStream:
    return ReadDataStream(io.BytesIO(body))


def _decompress(compression: str, data: bytes, size: int) -> bytes:
    if size > MAX_CHUNK_BYTES:
        raise Corrupt(f'chunk claims {size} uncompressed bytes (more than the {MAX_CHUNK_BYTES} accepted)')
    try:
        if compression == 'zstd':
            # a stream reader never allocates more than asked for, whatever the frame header claims
            with zstandard.ZstdDecompressor().stream_reader(io.BytesIO(data)) as r:
                out = r.read(size + 1)
        elif compression == 'lz4':
            out = lz4.frame.LZ4FrameDecompressor().decompress(data, max_length=size + 1)
        elif compression == '':
            out = data
        else:
            raise Corrupt(f'chunk compression {compression[:20]!r} is not zstd, lz4 or none')
    except (zstandard.ZstdError, RuntimeError, ValueError) as exc:
        raise Corrupt(f'chunk does not decompress ({compression}: {str(exc).splitlines()[0][:80]})') from None
    if len(out) != size:
        raise Corrupt(f'chunk decompresses to {"more than " if len(out) > size else ""}'
                      f'{min(len(out), size + 1) - (len(out) > size)} bytes, its header says {size}')
    return out


def _chunk(body, info=None):
    """(ChunkInfo fields, [Schema|Channel|Message]) of a chunk record body; raises Corrupt."""
    s = _stream(body)
    try:
        start_ns, end_ns, size, crc = s.read8(), s.read8(), s.read8(), s.read4()
        clen = s.read4()
        if clen > 64:
            raise Corrupt(f'chunk compression name of {clen} bytes')
        compression = str(s.read(clen), 'utf-8')
        dlen = s.read8()
    except UNREADABLE:
        raise Corrupt('chunk header unreadable') from None
    if info is not None:
        info.start_ns, info.end_ns = start_ns, end_ns
    if dlen != len(body) - s.count:
        raise Corrupt(f'chunk data length {dlen} disagrees with its record length')
    data = _decompress(compression, bytes(body[s.count:]), size)
    if crc != 0 and zlib.crc32(data) != crc:
        raise Corrupt(f'chunk CRC mismatch (stored {crc:#010x}, computed {zlib.crc32(data):#010x})')
    return _chunk_records(data)


def _chunk_records(data):
    records, pos = [], 0
    while pos < len(data):
        if pos + 9 > len(data):
            raise Corrupt('chunk content ends inside a record header')
        opcode = data[pos]
        (length,) = struct.unpack_from('<Q', data, pos + 1)
        if length > len(data) - pos - 9:
            raise Corrupt(f'a record inside the chunk claims {length} bytes, more than the chunk holds')
        body = data[pos + 9:pos + 9 + length]
        try:
            if opcode == Opcode.MESSAGE:
                if length < MESSAGE_HEADER_BYTES:
                    raise Corrupt(f'a message record of {length} bytes')
                records.append(Message.read(_stream(body), length))
            elif opcode == Opcode.SCHEMA:
                records.append(Schema.read(_stream(body)))
            elif opcode == Opcode.CHANNEL:
                records.append(Channel.read(_stream(body)))
            elif opcode not in (Opcode.MESSAGE_INDEX,) and opcode < PRIVATE_OPCODES:
                raise Corrupt(f'record opcode {opcode:#04x} inside a chunk')
        except UNREADABLE:
            raise Corrupt(f'record of opcode {opcode:#04x} inside the chunk unreadable') from None
        pos += 9 + length
    return records


def _resync(mm, pos, size):
    """The offset of the next chunk record after ``pos`` that decodes and passes its CRC, else None."""
    start = pos + 1
    while True:
        i = mm.find(bytes([Opcode.CHUNK]), start, size - 9)
        if i < 0:
            return None
        (length,) = struct.unpack_from('<Q', mm, i + 1)
        if 40 <= length <= size - i - 9:
            try:
                _chunk(mm[i + 9:i + 9 + length])
                return i
            except Corrupt:
                pass
        start = i + 1


def scan(path, keep=False) -> Scan:
    with open(path, 'rb') as f:
        size = f.seek(0, 2)
        if size == 0:
            return Scan(size)
        with mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as mm:
            # slices of an mmap are bytes copies: no view outlives it
            return _Scanner(mm, mm, size, keep).run()


class _Scanner:
    """One pass over the records of a file: a reader per record kind fills in the Scan and collects
    what the summary section is checked against once the footer is reached."""

    def __init__(self, view, mm, size, keep):
        self.view, self.mm, self.size, self.keep = view, mm, size, keep
        self.sc = Scan(size)
        self.chunk_indexes, self.meta_index, self.metadata = [], [], []    # metadata: (offset, name)
        self.summary_start = None
        self.footer = None
        # each reader takes (record offset, record end, record body); raises Corrupt or UNREADABLE
        self.readers = {
            Opcode.CHUNK: self._read_chunk,
            Opcode.SCHEMA: self._read_schema,
            Opcode.CHANNEL: self._read_channel,
            Opcode.MESSAGE: self._read_message,
            Opcode.HEADER: self._read_header,
            Opcode.METADATA: self._read_metadata,
            Opcode.CHUNK_INDEX: self._read_chunk_index,
            Opcode.METADATA_INDEX: self._read_metadata_index,
            Opcode.STATISTICS: self._read_statistics,
            Opcode.DATA_END: self._read_data_end,
            Opcode.FOOTER: self._read_footer,
        }

    def run(self) -> Scan:
        sc, view, size = self.sc, self.view, self.size
        pos = len(MAGIC)
        finished_file = _looks_finished(self.mm, size)
        # pos + 9 > size: an incomplete record header, the truncated tail; pos None: no chunk to resync at
        while pos is not None and pos + 9 <= size:
            opcode = view[pos]
            (length,) = struct.unpack_from('<Q', view, pos + 1)
            end = pos + 9 + length
            if length > size - pos - 9:
                if not finished_file:
                    break                           # the record being written when the writer stopped
                sc.problems.append((pos, f'record (opcode {opcode:#04x}) claims {length} bytes, '
                                         f'beyond the end of the file ({size} bytes)'))
                pos = _resync(self.mm, pos, size) if self.keep else None
                continue
            problem = self._read_record(opcode, pos, end)
            if problem is not None:
                sc.problems.append((pos, problem))
                if not self.keep:
                    break
                if opcode not in (Opcode.CHUNK, Opcode.DATA_END):
                    # the record's own length may be what is damaged: go on at the next chunk that holds
                    pos = _resync(self.mm, pos, size)
                    continue
            pos = sc.kept_bytes = end
            if self.footer is not None:
                break
        sc.finished = self.footer is not None
        if self.footer is not None:
            _check_summary(sc, view, size, self.footer, self.summary_start, self.chunk_indexes,
                           self.meta_index, self.metadata)
        return sc

    def _read_record(self, opcode, pos, end):
        """What fails in the record at ``pos``, None when it passes."""
        reader = self.readers.get(opcode)
        try:
            if reader is not None:
                reader(pos, end, self.view[pos + 9:end])
            elif opcode not in KNOWN_OPCODES and opcode < PRIVATE_OPCODES:
                raise Corrupt(f'unknown record opcode {opcode:#04x}')
        except Corrupt as exc:
            return str(exc)
        except UNREADABLE as exc:
            return f'record (opcode {opcode:#04x}) unreadable ({type(exc).__name__})'
        return None

    def _read_chunk(self, pos, end, body):
        sc = self.sc
        info = ChunkInfo(pos, 0, 0)
        sc.chunks.append(info)
        try:
            records = _chunk(body, info)
        except Corrupt as exc:
            info.problem = str(exc)
            raise
        for r in records:
            if isinstance(r, Schema):
                sc.schemas[r.id] = r
            elif isinstance(r, Channel):
                sc.channels[r.id] = r
        msgs = [r for r in records if isinstance(r, Message)]
        unknown = next((m.channel_id for m in msgs if m.channel_id not in sc.channels), None)
        if unknown is not None:
            info.problem = f'a message of unknown channel {unknown} in the chunk'
            raise Corrupt(info.problem)
        info.messages = len(msgs)
        for m in msgs:
            sc.channel_counts[m.channel_id] = sc.channel_counts.get(m.channel_id, 0) + 1
        if self.keep:
            sc.messages.extend((m, pos) for m in msgs)

    def _read_schema(self, pos, end, body):
        r = Schema.read(_stream(body))
        self.sc.schemas.setdefault(r.id, r)

    def _read_channel(self, pos, end, body):
        r = Channel.read(_stream(body))
        self.sc.channels.setdefault(r.id, r)

    def _read_message(self, pos, end, body):
        raise Corrupt('a message outside a chunk (this reader expects chunked bags)')

    def _read_header(self, pos, end, body):
        Header.read(_stream(body))

    def _read_metadata(self, pos, end, body):
        r = Metadata.read(_stream(body))
        self.metadata.append((pos, r.name))
        self.sc.metadata[r.name] = dict(r.metadata)

    def _read_chunk_index(self, pos, end, body):
        self.chunk_indexes.append(ChunkIndex.read(_stream(body)))

    def _read_metadata_index(self, pos, end, body):
        self.meta_index.append(MetadataIndex.read(_stream(body)))

    def _read_statistics(self, pos, end, body):
        self.sc.statistics = Statistics.read(_stream(body))

    def _read_data_end(self, pos, end, body):
        data_end = DataEnd.read(_stream(body))
        self.summary_start = end
        if data_end.data_section_crc and _crc(self.view, 0, pos) != data_end.data_section_crc:
            raise Corrupt('data section CRC mismatch (a record between the chunks: header, metadata '
                          'or an index, is damaged)')

    def _read_footer(self, pos, end, body):
        self.footer = Footer.read(_stream(body))
        if len(body) != 20 or end + len(MAGIC) != self.size or bytes(self.view[end:]) != MAGIC:
            raise Corrupt('footer not at the end of the file')


def _looks_finished(mm, size):
    return size >= 2 * len(MAGIC) and mm[size - len(MAGIC):] == MAGIC


def _check_summary(sc, view, size, footer, summary_start, chunk_indexes, meta_index, metadata):
    crc_end = size - len(MAGIC) - 4
    if summary_start is None or footer.summary_start not in (0, summary_start):
        sc.problems.append((size - len(MAGIC) - 29, 'footer points to no summary after the data end'))
        return
    if footer.summary_crc and _crc(view, summary_start, crc_end) != footer.summary_crc:
        sc.problems.append((summary_start, 'summary CRC mismatch'))
        return
    sc.summary_valid = True
    _check_chunk_indexes(sc, summary_start, chunk_indexes)
    if sc.statistics is not None:     # after the chunk indexes: a time range they refute fails the chunk
        _check_statistics(sc, size, summary_start)
    names = {(m.offset, m.name) for m in meta_index}
    if meta_index and names != set(metadata):
        sc.problems.append((summary_start, 'the metadata index disagrees with the metadata records'))


def _check_chunk_indexes(sc, summary_start, chunk_indexes):
    scanned = {c.offset: c for c in sc.chunks}
    for ci in chunk_indexes:
        c = scanned.get(ci.chunk_start_offset)
        if c is None:
            sc.problems.append((ci.chunk_start_offset, 'the summary indexes a chunk that is not there'))
        elif c.problem is None and (c.start_ns, c.end_ns) != (ci.message_start_time, ci.message_end_time):
            c.problem = 'chunk time range disagrees with the summary'
            sc.problems.append((c.offset, c.problem))
    if chunk_indexes and len(chunk_indexes) != len(sc.chunks):
        sc.problems.append((summary_start, f'the summary indexes {len(chunk_indexes)} chunks, the data '
                                           f'section holds {len(sc.chunks)}'))


def _check_statistics(sc, size, summary_start):
    st = sc.statistics
    capacity = size // MIN_MESSAGE_RECORD_BYTES + sum(
        MAX_CHUNK_BYTES // MIN_MESSAGE_RECORD_BYTES for _ in sc.chunks)
    if st.message_count > capacity:
        sc.problems.append((summary_start, f'statistics claim {st.message_count} messages, more than '
                                           'the file can hold'))
    elif not any(c.problem for c in sc.chunks):
        total = sum(c.messages or 0 for c in sc.chunks)
        if (st.message_count != total or st.chunk_count != len(sc.chunks)
                or {k: v for k, v in st.channel_message_counts.items() if v} != sc.channel_counts):
            sc.problems.append((summary_start, f'statistics say {st.message_count} messages in '
                                               f'{st.chunk_count} chunks, the chunks hold {total} in '
                                               f'{len(sc.chunks)}'))
