"""Writing MCAP bags laid out as rosbag2 (Jazzy, rosbag2_storage_mcap) writes them.

Profile 'ros2'; one 'ros2msg' schema per type with the full definition text; 'cdr' channels carrying
offered_qos_profiles (string enums, metadata version 9) and topic_type_hash; zstd chunks; a summary
with a Statistics record. ``ros2 bag info/play``, Foxglove and ``rerun`` open the result. Every chunk,
the summary and the data section carry their CRC-32, so every byte of the file is checked on reading
(bearing_twin.bags.integrity).

Each finished chunk goes to the file in one unbuffered write, so a writer killed at any moment leaves
every earlier chunk complete on disk (bearing_twin.bags.reader recovers them). ``flush_interval_s``
bounds how much time a kill can lose when messages arrive slowly.
"""
import functools
import os
import time
from pathlib import Path

from mcap.writer import CompressionType, Writer

from bearing_twin.bags import qos as qos_yaml
from bearing_twin.bags.schemas import definition_text, type_hash
from bearing_twin.errors import UserError

PROFILE = 'ros2'
LIBRARY = 'bearing_twin bags (mcap-python)'
DEFAULT_CHUNK_BYTES = 1 << 20   # rosbag2_storage_mcap's default chunk size is 768 KiB; same order


class _DirectFile:
    """A file object whose write() reaches the OS at once (no user-space buffer to lose on SIGKILL)."""

    def __init__(self, path):
        self._f = open(path, 'wb', buffering=0)

    def write(self, data):
        view = memoryview(data)
        while view:
            n = self._f.write(view)
            view = view[n:]
        return len(data)

    def tell(self):
        return self._f.tell()

    def flush(self):
        pass

    def close(self):
        self._f.close()


@functools.lru_cache(maxsize=None)
def _encoder(type_name):
    from mcap_ros2._dynamic import serialize_dynamic
    return serialize_dynamic(type_name, definition_text(type_name))[type_name]


class BagWriter:
    """One MCAP bag. Use as a context manager: a failure inside the block removes the partial file."""

    def __init__(self, path, chunk_bytes=DEFAULT_CHUNK_BYTES, flush_interval_s=None):
        self.path = Path(path)
        if self.path.is_dir():
            raise UserError(f'{self.path}: is a directory, expected a .mcap file name')
        if not self.path.parent.is_dir():
            raise UserError(f'{self.path.parent}: output directory does not exist')
        try:
            self._file = _DirectFile(self.path)
        except OSError as exc:
            raise UserError(f'{self.path}: cannot write ({exc.strerror})') from None
        self._writer = Writer(self._file, chunk_size=int(chunk_bytes), compression=CompressionType.ZSTD,
                              enable_crcs=True, enable_data_crcs=True)
        self._writer.start(profile=PROFILE, library=LIBRARY)
        self._schemas = {}
        self._channels = {}
        self._types = {}
        self._flush_interval_s = flush_interval_s
        self._last_flush = time.monotonic()
        self._last_log_ns = None
        self.message_count = 0
        self.closed = False

    def add_topic(self, topic: str, type_name: str, qos_profiles=None) -> int:
        """Register a topic (absolute name) of type 'pkg/msg/Type' with the QoS its publishers offered."""
        if topic in self._channels:
            return self._channels[topic]
        if type_name not in self._schemas:
            self._schemas[type_name] = self._writer.register_schema(
                name=type_name, encoding='ros2msg', data=definition_text(type_name).encode('utf-8'))
        metadata = {'offered_qos_profiles': qos_yaml.profiles_to_yaml(qos_profiles or [{}])}
        try:
            metadata['topic_type_hash'] = type_hash(type_name)
        except UserError:
            pass  # an older interface package without .json descriptions: the hash is optional
        self._types[topic] = type_name
        self._channels[topic] = self._writer.register_channel(
            topic=topic, message_encoding='cdr', schema_id=self._schemas[type_name], metadata=metadata)
        return self._channels[topic]

    def write(self, topic: str, data: bytes, log_time_ns: int, publish_time_ns=None):
        """One serialized (CDR) message; log_time drives playback, so it must not go backwards."""
        if self._last_log_ns is not None and log_time_ns < self._last_log_ns:
            log_time_ns = self._last_log_ns  # keep playback order monotonic; publish_time keeps the truth
        self._last_log_ns = log_time_ns
        publish_ns = log_time_ns if publish_time_ns is None else publish_time_ns
        self._writer.add_message(channel_id=self._channels[topic], log_time=int(log_time_ns),
                                 publish_time=int(publish_ns), data=data)
        self.message_count += 1
        if self._flush_interval_s is not None:
            now = time.monotonic()
            if now - self._last_flush >= self._flush_interval_s:
                self._writer.flush()
                self._last_flush = now

    def add_metadata(self, name: str, data: dict):
        """A named string map in the bag (not 'rosbag2': that name makes ros2 bag parse it as its own)."""
        if name == 'rosbag2':
            raise ValueError("metadata name 'rosbag2' is reserved for rosbag2's serialized metadata")
        self._writer.add_metadata(name, {str(k): str(v) for k, v in data.items()})

    def write_message(self, topic: str, msg, log_time_ns: int, publish_time_ns=None):
        """A message object (rclpy, or anything with the fields as attributes), serialized to CDR.

        mcap_ros2's encoder, not rclpy's serialize_message: the latter leaves the CDR alignment padding
        uninitialised, so the same message would give different bytes from run to run; this one
        writes zeros there, and a bag is byte-for-byte reproducible for a given seed.
        """
        self.write(topic, _encoder(self._types[topic])(msg), log_time_ns, publish_time_ns)

    def close(self):
        if not self.closed:
            self.closed = True
            self._writer.finish()
            self._file.close()

    def discard(self):
        if not self.closed:
            self.closed = True
            self._file.close()
        try:
            os.unlink(self.path)
        except FileNotFoundError:
            pass

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            self.close()
        else:
            self.discard()
        return False
