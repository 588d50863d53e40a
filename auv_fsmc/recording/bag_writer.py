"""An MCAP file in rosbag2's layout (what `ros2 bag record -s mcap` writes).

Profile `ros2`; one schema per type, named `pkg/msg/Type`, encoding `ros2msg`; channels
with message encoding `cdr` and metadata `offered_qos_profiles` and `topic_type_hash`;
zstd-compressed chunks; the `rosbag2` metadata record (`serialized_metadata`, the bag's
metadata YAML, version 9) at open and again at close, and at close, beside the file, the bag
directory's `metadata.yaml`, so `ros2 bag info|play` accept the file and the directory.
An existing recording is never overwritten: opening an existing file, or a bag directory that
already has its metadata.yaml, is refused.

A chunk is written when it reaches `chunk_size` bytes or when `flush()` is called (the
recorder calls it at least every `max_chunk_interval` seconds): after a crash, everything up
to the last written chunk can be read back (see reader.py).
"""
import time
from collections import Counter
from pathlib import Path

import yaml
from mcap.writer import CompressionType, Writer

from . import msgdefs
from .qos_yaml import dump_profiles

LIBRARY = "auv_fsmc mcap recorder"
METADATA_VERSION = 9


class BagError(OSError):
    """The bag cannot be written: the message names the path and the reason."""


class BagWriter:
    def __init__(self, path, chunk_size=256 * 1024, compression="zstd", ros_distro="jazzy", bag_dir=True):
        """path: the .mcap file. With bag_dir, metadata.yaml is written beside it at close."""
        self.path = Path(path)
        self.bag_dir = bag_dir
        if bag_dir and (self.path.parent / "metadata.yaml").exists():
            raise BagError(f"cannot write {self.path}: {self.path.parent} already holds a bag "
                           "(metadata.yaml); refusing to overwrite a recording")
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._f = open(self.path, "xb")   # never truncate an earlier recording
        except FileExistsError:
            raise BagError(f"cannot write {self.path}: the file exists; refusing to overwrite a recording") from None
        except OSError as exc:
            raise BagError(f"cannot write {self.path}: {exc.strerror or exc}") from None
        comp = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}[compression]
        self._w = Writer(self._f, chunk_size=chunk_size, compression=comp)
        self._w.start(profile="ros2", library=LIBRARY)
        self.compression = compression
        self.ros_distro = ros_distro
        self._schemas, self._channels, self._topics = {}, {}, {}
        self.counts = Counter()
        self.t_first, self.t_last = None, None
        self.closed = False
        self.pending = 0            # messages not yet in a written chunk
        self.last_flush = time.monotonic()
        self.extra_metadata = {}
        # as rosbag2's MCAP storage: the rosbag2 record at open (so that a killed recording still
        # says what it is) and again, complete, at close; readers take the last one
        self._write_rosbag2_record()
        self._f.flush()

    def add_topic(self, topic, type_name, qos_profiles=(), qos_yaml=None):
        """Register a topic of ROS type `type_name` ('pkg/msg/Type'); returns its channel id."""
        if topic in self._channels:
            return self._channels[topic]
        if type_name not in self._schemas:
            try:
                text = msgdefs.full_definition(type_name)
            except msgdefs.DefinitionNotFound:
                text = ""  # as rosbag2: the definition is left empty, the data is still recorded
            self._schemas[type_name] = self._w.register_schema(type_name, "ros2msg", text.encode())
        qos_text = qos_yaml if qos_yaml is not None else dump_profiles(qos_profiles)
        cid = self._w.register_channel(topic, "cdr", self._schemas[type_name],
                                       {"offered_qos_profiles": qos_text,
                                        "topic_type_hash": msgdefs.type_hash(type_name)})
        self._channels[topic] = cid
        self._topics[topic] = (type_name, qos_text)
        return cid

    @property
    def topics(self):
        return self._channels

    def add_recorded_topic(self, topic, type_name, schema_encoding, schema_data, channel_metadata):
        """A topic with the schema and channel metadata another file recorded (repair keeps them
        byte for byte)."""
        if topic in self._channels:
            return self._channels[topic]
        if type_name not in self._schemas:
            self._schemas[type_name] = self._w.register_schema(type_name, schema_encoding, bytes(schema_data))
        meta = dict(channel_metadata)
        cid = self._w.register_channel(topic, "cdr", self._schemas[type_name], meta)
        self._channels[topic] = cid
        self._topics[topic] = (type_name, meta.get("offered_qos_profiles", ""))
        return cid

    def write(self, topic, data, log_time_ns, publish_time_ns=None, sequence=0):
        cid = self._channels[topic]
        try:
            self._w.add_message(cid, int(log_time_ns), bytes(data),
                                int(publish_time_ns if publish_time_ns is not None else log_time_ns), sequence)
        except OSError as exc:
            raise BagError(f"cannot write {self.path}: {exc.strerror or exc}") from None
        self.counts[topic] += 1
        self.pending += 1
        self.t_first = log_time_ns if self.t_first is None else min(self.t_first, log_time_ns)
        self.t_last = log_time_ns if self.t_last is None else max(self.t_last, log_time_ns)

    def add_metadata(self, name, data):
        """A metadata record now (so it survives a crash), e.g. the run's parameters."""
        self._w.add_metadata(name, {k: str(v) for k, v in data.items()})

    def flush(self):
        """Write the open chunk now (a crash loses nothing written before)."""
        if self.pending:
            try:
                self._w.flush()
                self._f.flush()
            except OSError as exc:
                raise BagError(f"cannot write {self.path}: {exc.strerror or exc}") from None
            self.pending = 0
        self.last_flush = time.monotonic()

    def metadata(self):
        start = self.t_first or 0
        duration = (self.t_last - self.t_first) if self.t_first is not None else 0
        total = sum(self.counts.values())
        topics = []
        for topic, (type_name, qos_text) in self._topics.items():
            topics.append({"topic_metadata": {"name": topic, "type": type_name, "serialization_format": "cdr",
                                              "offered_qos_profiles": yaml.safe_load(qos_text) or [],
                                              "type_description_hash": msgdefs.type_hash(type_name)},
                           "message_count": self.counts[topic]})
        return {"version": METADATA_VERSION, "storage_identifier": "mcap",
                "duration": {"nanoseconds": duration}, "starting_time": {"nanoseconds_since_epoch": start},
                "message_count": total, "topics_with_message_count": topics,
                "compression_format": "", "compression_mode": "",
                "relative_file_paths": [self.path.name],
                "files": [{"path": self.path.name, "starting_time": {"nanoseconds_since_epoch": start},
                           "duration": {"nanoseconds": duration}, "message_count": total}],
                "custom_data": {k: str(v) for k, v in self.extra_metadata.items()} or None,
                "ros_distro": self.ros_distro}

    def _write_rosbag2_record(self, meta=None):
        meta = meta or self.metadata()
        self._w.add_metadata("rosbag2", {"serialized_metadata": yaml.safe_dump(meta, sort_keys=False),
                                         "ROS_DISTRO": self.ros_distro})

    def close(self):
        if self.closed:
            return
        self.closed = True
        meta = self.metadata()
        try:
            self._write_rosbag2_record(meta)
            self._w.finish()
            self._f.close()
            if self.bag_dir:
                (self.path.parent / "metadata.yaml").write_text(
                    yaml.safe_dump({"rosbag2_bagfile_information": meta}, sort_keys=False))
        except OSError as exc:
            raise BagError(f"cannot finish {self.path}: {exc.strerror or exc}") from None
