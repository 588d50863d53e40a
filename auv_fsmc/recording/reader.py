"""Read an MCAP file or bag directory, including one whose writer was killed or whose bytes
were damaged, as a stream (bounded memory) or whole.

The file is scanned record by record (MCAP's top-level layout: opcode, length, content);
each chunk is decompressed and its CRC checked on its own, so:
- a chunk that fails its CRC or does not decompress is skipped with a warning, and the
  chunks after it are still read;
- a damaged length field (the scan would land mid-record) is passed over by searching for the
  next record that parses whole (a chunk whose header adds up and whose CRC holds);
- a file without its summary (the recorder was killed) is read up to its last complete
  chunk and reported as truncated.
Schemas and channels come from the summary when the file has one (so messages after a lost
first chunk still have their types), else from the records as they are met. Errors name the
file and what is wrong.
"""
import io
import os
import struct
import zlib
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from mcap.records import Channel, Chunk, Metadata, Schema
from mcap.records import Message as McapMessage
from mcap.stream_reader import ReadDataStream, breakup_chunk

MAGIC = b"\x89MCAP0\r\n"
OP_HEADER, OP_FOOTER, OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK = 0x01, 0x02, 0x03, 0x04, 0x05, 0x06
OP_METADATA, OP_DATA_END = 0x0C, 0x0F
KNOWN_OPS = set(range(0x01, 0x10))
COMPRESSIONS = ("", "zstd", "lz4")


class BagReadError(ValueError):
    """The file cannot be read; the message names it and says why."""


@dataclass
class Recorded:
    topic: str
    type_name: str
    data: bytes
    log_time: int
    publish_time: int
    sequence: int = 0


@dataclass
class Bag:
    path: Path
    messages: list                       # Recorded, in log-time order
    channels: dict                       # topic -> (type_name, metadata dict)
    metadata: dict = field(default_factory=dict)   # name -> dict
    truncated: bool = False              # truncated (not finished by its writer) or damaged: see problem
    problem: str = ""                    # what was wrong, '; '-joined (truncation, skipped chunks)
    skipped: list = field(default_factory=list)    # one line per damaged region passed over
    lost_from: int | None = None         # earliest log time [ns] of a damaged chunk's messages (None: none)

    def topics(self):
        return sorted(self.channels)

    def counts(self):
        out = {t: 0 for t in self.channels}
        for m in self.messages:
            out[m.topic] += 1
        return out

    def find_topic(self, suffix, namespace=None):
        return find_topic(self.path, self.channels, suffix, namespace)

    def params(self):
        return stored_params(self.path, self.metadata)


def topic_is(topic, suffix, namespace=None):
    """`topic` is `suffix` under `namespace` (None: under any namespace)."""
    if namespace is not None:
        return topic == (f"{namespace.rstrip('/')}/{suffix}" if namespace.strip("/") else f"/{suffix}")
    return topic == f"/{suffix}" or topic.endswith(f"/{suffix}")


def find_topic(path, channels, suffix, namespace=None):
    """The topic named `suffix` under `namespace`, or the only topic ending in /suffix."""
    hits = [t for t in channels if topic_is(t, suffix, namespace)]
    if len(hits) > 1:
        raise BagReadError(f"{path}: several topics end in /{suffix} ({hits}): give a namespace")
    return hits[0] if hits else None


def stored_params(path, metadata):
    """The run's node parameters that the recorder stored, {node: {param: value}}, or None."""
    md = metadata.get("auv_fsmc/params")
    if not md or "yaml" not in md:
        return None
    try:
        doc = yaml.safe_load(md["yaml"])
    except yaml.YAMLError as exc:
        raise BagReadError(f"{path}: the auv_fsmc/params record is not valid YAML ({exc})") from None
    if not isinstance(doc, dict):
        raise BagReadError(f"{path}: the auv_fsmc/params record is not a mapping of node names")
    return doc


def _natural(p):
    """bag_2.mcap before bag_10.mcap (rosbag2 numbers its split files)."""
    stem, _, k = p.stem.rpartition("_")
    return (stem, int(k)) if k.isdigit() else (p.stem, -1)


def bag_files(path):
    """The files of a bag, in order: a .mcap file alone, or every file of a bag directory (a
    split bag: `ros2 bag record --max-bag-duration/--max-bag-size`, or the recorder's own split)
    as its metadata.yaml lists them (`relative_file_paths`, else `files`), or, when it has none or
    it is damaged, its .mcap files in the order of their numbers. A listed file that is missing
    is left out here and named by BagStream.missing."""
    p = Path(path)
    if not p.is_dir():
        if not p.exists():
            raise BagReadError(f"{p}: no such file")
        return [p]
    listed = []
    meta = p / "metadata.yaml"
    if meta.is_file():
        try:
            info = yaml.safe_load(meta.read_bytes().decode("utf-8"))["rosbag2_bagfile_information"]
            listed = info.get("relative_file_paths") or [f.get("path") for f in info.get("files") or []]
            listed = [f for f in listed if isinstance(f, str)]
        except (KeyError, IndexError, TypeError, AttributeError, UnicodeDecodeError, yaml.YAMLError):
            listed = []    # a damaged metadata.yaml: the .mcap files beside it are still the bag
    # a listed name is a file of this directory, never a path out of it
    listed = [p / Path(f).name for f in listed if Path(f).name.endswith(".mcap")]
    if any(f.is_file() for f in listed):
        return listed
    mcaps = sorted(p.glob("*.mcap"), key=_natural)
    if not mcaps:
        raise BagReadError(f"{p}: a directory with no .mcap file")
    return mcaps


def resolve(path):
    """The first file of the bag at `path` (see bag_files)."""
    return next(f for f in bag_files(path) if f.is_file())


# -- the record scan -------------------------------------------------------------------------
# What a chunk may claim to hold: a hostile file of a few kilobytes (a zstd chunk of zeros claiming
# 86 MiB) cost 37 CPU-s and 86 MiB to decompress and walk. Real chunks are the writer's chunk_size
# (256 KiB here, rosbag2's 768 KiB cache) and compress ROS messages 2-20x.
MAX_CHUNK = 1 << 30            # bytes uncompressed, whatever the ratio
MAX_RATIO = 1000               # uncompressed / compressed, above MIN_RATIO_CHECK
MIN_RATIO_CHECK = 1 << 20      # a chunk under 1 MiB uncompressed may be all zeros
MAX_METADATA = 16 << 20        # a metadata record (parameters, rosbag2's YAML) is kilobytes


def _chunk_sizes_ok(uncompressed, compressed):
    return uncompressed <= MAX_CHUNK and (uncompressed <= MIN_RATIO_CHECK or uncompressed <= MAX_RATIO * compressed)


def _parse_chunk(content):
    """A chunk record's content -> its records; raises ValueError when it is damaged, or claims
    more uncompressed bytes than a chunk can hold (checked before anything is decompressed, and
    the decompression bounded by the claim)."""
    st = ReadDataStream(io.BytesIO(content))
    try:
        chunk = Chunk.read(st)
    except Exception as exc:
        raise ValueError(f"unreadable chunk header ({type(exc).__name__})") from None
    if chunk.compression not in COMPRESSIONS or st.count != len(content):
        raise ValueError("a chunk header that does not add up")
    if not _chunk_sizes_ok(chunk.uncompressed_size, len(chunk.data)):
        raise ValueError(f"a chunk that claims {chunk.uncompressed_size} bytes from {len(chunk.data)}: "
                         "more than a chunk holds")
    try:
        if chunk.compression == "lz4":       # mcap's lz4 path has no bound: decompress it here, bounded
            import lz4.frame
            data = lz4.frame.LZ4FrameDecompressor().decompress(chunk.data, max_length=chunk.uncompressed_size + 1)
            if len(data) != chunk.uncompressed_size:
                raise ValueError(f"lz4 data of {len(data)}+ bytes, the chunk claims {chunk.uncompressed_size}")
            chunk = Chunk(compression="", data=data, message_end_time=chunk.message_end_time,
                          message_start_time=chunk.message_start_time, uncompressed_crc=chunk.uncompressed_crc,
                          uncompressed_size=chunk.uncompressed_size)
        return breakup_chunk(chunk, validate_crc=True)
    except Exception as exc:   # CRC, zstd/lz4 errors, struct errors in the records
        raise ValueError(f"{type(exc).__name__}: {exc}"[:200]) from None


def _chunk_header_ok(fd, at, length, size):
    """A candidate chunk record at byte `at` whose fixed fields add up to its length and whose
    claim is plausible, read from its first bytes only (a resync never reads a 65 MB 'record'
    that its header already disproves)."""
    head = os.pread(fd, 9 + 32, at)
    if len(head) < 41:
        return False
    _, _, uncompressed, _, clen = struct.unpack_from("<QQQIi", head, 9)
    if not 0 <= clen <= 8:
        return False
    rec = os.pread(fd, 8, at + 9 + 32 + clen)
    if len(rec) < 8:
        return False
    (records_len,) = struct.unpack("<Q", rec)
    return 32 + clen + 8 + records_len == length and _chunk_sizes_ok(uncompressed, records_len)


def _parse_exact(cls, content):
    st = ReadDataStream(io.BytesIO(content))
    rec = cls.read(st)
    if st.count != len(content):
        raise ValueError(f"a {cls.__name__} record of the wrong length")
    return rec


def _parse(op, content):
    """One top-level record -> a list of records (a chunk gives its inner ones); ValueError if damaged."""
    if op == OP_CHUNK:
        return _parse_chunk(content)
    try:
        if op == OP_SCHEMA:
            return [_parse_exact(Schema, content)]
        if op == OP_CHANNEL:
            return [_parse_exact(Channel, content)]
        if op == OP_METADATA:
            return [_parse_exact(Metadata, content)]
        if op == OP_MESSAGE:
            return [McapMessage.read(ReadDataStream(io.BytesIO(content)), len(content))]
    except Exception as exc:
        raise ValueError(f"{type(exc).__name__}: {exc}"[:200]) from None
    return []


def _resync(fd, start, size, window=1 << 22):
    """The offset of the next record after `start` that parses whole (a chunk, metadata or the
    data end), or None."""
    base = start
    while base < size - 9:
        buf = os.pread(fd, min(window, size - base), base)
        pos = 0
        while True:
            hits = [i for i in (buf.find(bytes([op]), pos) for op in (OP_CHUNK, OP_METADATA, OP_DATA_END)) if i >= 0]
            if not hits:
                break
            i = min(hits)
            at = base + i
            if at + 9 > size:
                return None
            op, (length,) = buf[i], struct.unpack("<Q", os.pread(fd, 8, at + 1))
            if at + 9 + length <= size:
                if op == OP_DATA_END:
                    if length == 4:
                        return at
                elif op == OP_CHUNK and not _chunk_header_ok(fd, at, length, size):
                    pass
                elif op == OP_METADATA and length > MAX_METADATA:
                    pass
                else:
                    try:
                        _parse(op, os.pread(fd, length, at + 9))
                        return at
                    except ValueError:
                        pass
            pos = i + 1
        base += max(len(buf) - 9, 1)
    return None


def _summary(fd, size):
    """Schemas and channels of the summary section, when the footer and summary are intact."""
    foot = size - len(MAGIC) - 29
    if foot < len(MAGIC):
        return [], []
    tail = os.pread(fd, 29 + len(MAGIC), foot)
    if tail[29:] != MAGIC or tail[0] != OP_FOOTER:
        return [], []
    length, summary_start, _, crc = struct.unpack_from("<QQQI", tail, 1)
    if length != 20 or not (len(MAGIC) < summary_start < foot):
        return [], []
    summary = os.pread(fd, foot - summary_start, summary_start)
    if crc and zlib.crc32(tail[:25], zlib.crc32(summary)) != crc:
        return [], []
    schemas, channels, pos = [], [], 0
    while pos + 9 <= len(summary):
        op = summary[pos]
        (length,) = struct.unpack_from("<Q", summary, pos + 1)
        content = summary[pos + 9:pos + 9 + length]
        pos += 9 + length
        try:
            if op == OP_SCHEMA:
                schemas.append(_parse_exact(Schema, content))
            elif op == OP_CHANNEL:
                channels.append(_parse_exact(Channel, content))
        except Exception:
            return [], []
    return schemas, channels


class BagStream:
    """The messages of a bag, one at a time, in file order (which is log-time order for the
    package's recordings); after the iteration, `channels`, `metadata`, `truncated`, `problem`,
    `skipped` and `counts` describe the whole file. `topics`: only these are yielded."""

    def __init__(self, path, topics=None):
        listed = bag_files(path)
        self.files = [f for f in listed if f.is_file()]      # read in this order
        self.missing = [f for f in listed if not f.is_file()]
        self.source = Path(path)                 # what was given: a file or a bag directory
        self.path = self.files[0]                # the first file (names outputs, labels reports)
        self.topics = set(topics) if topics is not None else None
        self.channels, self.metadata, self.counts = {}, {}, Counter()
        self.schemas = {}        # type name -> (encoding, schema bytes) as recorded
        self.truncated, self.skipped, self.unknown_channel = False, [], 0
        self.lost_from = None    # earliest log time [ns] in a skipped chunk (its header survives)
        self._ends = []          # how files ended that their writer did not finish

    @property
    def problem(self):
        parts = self._ends + [f"{f.name}, listed in metadata.yaml, is missing" for f in self.missing] + self.skipped
        if self.unknown_channel:
            parts.append(f"{self.unknown_channel} messages on channels with no definition skipped")
        return "; ".join(parts)

    def params(self):
        return stored_params(self.path, self.metadata)

    def find_topic(self, suffix, namespace=None):
        return find_topic(self.path, self.channels, suffix, namespace)

    def __iter__(self):
        for p in self.files:
            try:
                fd = os.open(p, os.O_RDONLY)
            except OSError as exc:
                raise BagReadError(f"{p}: cannot be read ({exc.strerror or exc})") from None
            try:
                size = os.fstat(fd).st_size
                if size < len(MAGIC) or os.pread(fd, len(MAGIC), 0) != MAGIC:
                    raise BagReadError(f"{p}: not an MCAP file (bad magic bytes)")
                yield from self._scan(fd, size, p.name if len(self.files) > 1 else "")
            except OSError as exc:
                raise BagReadError(f"{p}: cannot be read ({exc.strerror or exc})") from None
            finally:
                os.close(fd)
        if not self.channels and self.damaged:
            raise BagReadError(f"{self.source}: no readable data ({self.problem})")

    @property
    def damaged(self):
        return self.truncated or bool(self.skipped) or bool(self.missing)

    def _scan(self, fd, size, name=""):
        """One file's records; channel and schema ids are the file's own (each part of a split
        bag numbers them anew). name: the file's name in what is reported (a split bag)."""
        schemas, by_id = {}, {}
        where = f"{name}: " if name else ""

        def add(rec):
            if isinstance(rec, Schema):
                schemas[rec.id] = rec
                self.schemas.setdefault(rec.name, (rec.encoding, rec.data))
            elif isinstance(rec, Channel):
                sch = schemas.get(rec.schema_id)
                by_id[rec.id] = (rec.topic, sch.name if sch else "")
                self.channels.setdefault(rec.topic, (sch.name if sch else "", dict(rec.metadata)))

        sch, chans = _summary(fd, size)
        for rec in sch + chans:
            add(rec)
        pos, footer = len(MAGIC), False
        while True:
            if pos + 9 > size:
                if pos < size or not footer:
                    self.truncated = True
                    self._ends.append(where + ("the file ends inside a record (the writer did not finish it)"
                                               if pos < size else "no footer (the writer did not finish it)"))
                break
            head = os.pread(fd, 9, pos)
            op, (length,) = head[0], struct.unpack_from("<Q", head, 1)
            if op == OP_FOOTER and length == 20:
                footer = True
                break
            bad = None
            if op not in KNOWN_OPS and op < 0x80:
                bad = f"an unknown record opcode 0x{op:02x}"
            elif pos + 9 + length > size:
                bad = "a record longer than the rest of the file"
            if bad is None:
                content = os.pread(fd, length, pos + 9)
                try:
                    recs = _parse(op, content)
                except ValueError as exc:
                    if op == OP_CHUNK:    # its length is good: skip just this chunk
                        self.skipped.append(f"{where}a damaged chunk at byte {pos} skipped ({exc})")
                        if len(content) >= 8:       # message_start_time leads the chunk record
                            (t0,) = struct.unpack_from("<Q", content, 0)
                            self.lost_from = t0 if self.lost_from is None else min(self.lost_from, t0)
                        pos += 9 + length
                        continue
                    bad = f"a damaged record ({exc})"
            if bad is not None:
                nxt = _resync(fd, pos + 1, size)
                if nxt is None:
                    self.truncated = True
                    self._ends.append(where + ("the file ends inside a record (the writer did not finish it)"
                                               if bad.startswith("a record longer") else
                                               f"{bad} at byte {pos}, and nothing readable after it"))
                    break
                self.skipped.append(f"{where}{bad} at byte {pos}: bytes {pos}-{nxt} skipped")
                pos = nxt
                continue
            pos += 9 + length
            if op == OP_DATA_END:
                continue
            for rec in recs:
                if isinstance(rec, McapMessage):
                    topic, type_name = by_id.get(rec.channel_id, (None, None))
                    if topic is None:
                        self.unknown_channel += 1
                        continue
                    self.counts[topic] += 1
                    if self.topics is None or topic in self.topics:
                        yield Recorded(topic, type_name, rec.data, rec.log_time, rec.publish_time, rec.sequence)
                elif isinstance(rec, Metadata):
                    self.metadata[rec.name] = dict(rec.metadata)
                else:
                    add(rec)


def read_bag(path, topics=None):
    """All messages of the bag (optionally only `topics`), sorted by log time."""
    st = BagStream(path, topics)
    msgs = list(st)
    msgs.sort(key=lambda m: m.log_time)
    return Bag(st.path, msgs, st.channels, st.metadata, st.damaged, st.problem, list(st.skipped), st.lost_from)
