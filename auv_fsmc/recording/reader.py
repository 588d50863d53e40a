"""Read an MCAP file or bag directory, including one whose writer was killed.

The file is read sequentially, record by record, with chunk CRCs checked; a file without
its summary (the recorder crashed) is read up to its last complete chunk and reported as
truncated. Errors name the file and what is wrong.
"""
import struct
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from mcap.exceptions import EndOfFile, InvalidMagic, McapError, RecordLengthLimitExceeded
from mcap.records import Channel, Footer, Metadata, Schema
from mcap.records import Message as McapMessage
from mcap.stream_reader import CRCValidationError, StreamReader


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
    truncated: bool = False
    problem: str = ""                    # why reading stopped early

    def topics(self):
        return sorted(self.channels)

    def counts(self):
        out = {t: 0 for t in self.channels}
        for m in self.messages:
            out[m.topic] += 1
        return out

    def find_topic(self, suffix, namespace=None):
        """The topic named `suffix` under `namespace`, or the only topic ending in /suffix."""
        if namespace is not None:
            name = f"{namespace.rstrip('/')}/{suffix}" if namespace.strip("/") else f"/{suffix}"
            return name if name in self.channels else None
        hits = [t for t in self.channels if t == f"/{suffix}" or t.endswith(f"/{suffix}")]
        if len(hits) > 1:
            raise BagReadError(f"{self.path}: several topics end in /{suffix} ({hits}): give a namespace")
        return hits[0] if hits else None

    def params(self):
        """The run's node parameters that the recorder stored, {node: {param: value}}."""
        md = self.metadata.get("auv_fsmc/params")
        return yaml.safe_load(md["yaml"]) if md and "yaml" in md else None


def resolve(path):
    p = Path(path)
    if p.is_dir():
        meta = p / "metadata.yaml"
        if meta.is_file():
            try:
                files = yaml.safe_load(meta.read_text())["rosbag2_bagfile_information"]["relative_file_paths"]
                return p / files[0]
            except (KeyError, IndexError, TypeError, yaml.YAMLError):
                pass
        mcaps = sorted(p.glob("*.mcap"))
        if not mcaps:
            raise BagReadError(f"{p}: a directory with no .mcap file")
        return mcaps[0]
    if not p.exists():
        raise BagReadError(f"{p}: no such file")
    return p


def read_bag(path, topics=None):
    """All messages of the bag (optionally only `topics`), sorted by log time."""
    p = resolve(path)
    schemas, channels, metadata, msgs = {}, {}, {}, []
    by_id = {}
    truncated, problem, footer = False, "", False
    try:
        with open(p, "rb") as f:
            try:
                for rec in StreamReader(f, validate_crcs=True, record_size_limit=1 << 31).records:
                    if isinstance(rec, Schema):
                        schemas[rec.id] = rec
                    elif isinstance(rec, Channel):
                        sch = schemas.get(rec.schema_id)
                        by_id[rec.id] = (rec.topic, sch.name if sch else "")
                        channels.setdefault(rec.topic, (sch.name if sch else "", dict(rec.metadata)))
                    elif isinstance(rec, McapMessage):
                        topic, type_name = by_id.get(rec.channel_id, (None, None))
                        if topic is None:
                            raise BagReadError(f"{p}: message on unknown channel {rec.channel_id}")
                        if topics is None or topic in topics:
                            msgs.append(Recorded(topic, type_name, rec.data, rec.log_time, rec.publish_time,
                                                 rec.sequence))
                    elif isinstance(rec, Metadata):
                        metadata[rec.name] = dict(rec.metadata)
                    elif isinstance(rec, Footer):
                        footer = True
            except InvalidMagic:
                if not msgs and not channels:
                    raise BagReadError(f"{p}: not an MCAP file (bad magic bytes)") from None
                truncated, problem = True, "bad magic at the end"
            except EndOfFile:
                truncated, problem = True, "the file ends inside a record (the writer did not finish it)"
            except CRCValidationError as exc:
                truncated, problem = True, f"a chunk fails its CRC check ({exc})"
            except BagReadError:
                raise
            except (RecordLengthLimitExceeded, McapError, ValueError, KeyError, struct.error, Exception) as exc:
                # a damaged record: struct errors, zstd errors, impossible lengths...
                truncated, problem = True, f"a corrupt record ({type(exc).__name__}: {exc})"
    except OSError as exc:
        raise BagReadError(f"{p}: cannot be read ({exc.strerror or exc})") from None
    if not footer and not truncated:
        truncated, problem = True, "no footer"
    if not channels and truncated:
        raise BagReadError(f"{p}: no readable data ({problem})")
    msgs.sort(key=lambda m: m.log_time)
    return Bag(p, msgs, channels, metadata, truncated, problem)
