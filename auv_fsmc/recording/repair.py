"""mcap_repair: rewrite a killed or damaged bag into a finished one, like `mcap recover` or
`ros2 bag reindex`.

Reads every message that survives (up to the last complete chunk of a killed recording;
around a chunk that fails its CRC), and writes a new bag directory with them: the same
schemas, channels (QoS and type hashes) and metadata records, a summary with chunk indexes
and statistics, the rosbag2 metadata record and metadata.yaml. The damaged file is left as
it is; the output never overwrites anything.
"""
import argparse
import sys
from pathlib import Path

from .bag_writer import BagError, BagWriter
from .reader import BagReadError, BagStream


def default_out(src):
    """<bag dir>_repaired beside the bag (or -2, -3 ... when taken)."""
    d = src.parent
    for k in range(1, 1000):
        out = d.parent / (f"{d.name}_repaired" if k == 1 else f"{d.name}_repaired-{k}")
        if not out.exists():
            return out
    raise BagError(f"no free output name beside {d}")


def repair(path, out=None):
    """Rewrite the bag at `path` into the new directory `out`; returns (output file, stream)."""
    stream = BagStream(path)
    out = Path(out) if out else default_out(stream.path)
    if out.exists() and any(out.iterdir()):
        raise BagError(f"{out} already holds files: refusing to overwrite (give a new --out)")
    w = BagWriter(out / stream.path.name)
    try:
        for m in stream:
            if m.topic not in w.topics:
                type_name, meta = stream.channels[m.topic]
                enc, data = stream.schemas.get(type_name, ("ros2msg", b""))
                w.add_recorded_topic(m.topic, type_name, enc, data, meta)
            w.write(m.topic, m.data, m.log_time, m.publish_time, m.sequence)
        for topic, (type_name, meta) in stream.channels.items():   # topics with no surviving message
            enc, data = stream.schemas.get(type_name, ("ros2msg", b""))
            w.add_recorded_topic(topic, type_name, enc, data, meta)
        for name, md in stream.metadata.items():
            if name != "rosbag2":
                w.add_metadata(name, md)
    finally:
        w.close()
    if not sum(stream.counts.values()):      # nothing survived: no "repaired" bag of nothing
        import shutil
        shutil.rmtree(w.path.parent, ignore_errors=True)
        raise BagReadError(f"{stream.source}: no message is readable ({stream.problem or 'no messages'}): "
                           "nothing to repair")
    return w.path, stream


def main(argv=None):
    ap = argparse.ArgumentParser(prog="mcap_repair", description=__doc__.split("\n\n")[0])
    ap.add_argument("bag", help="the damaged .mcap file or bag directory")
    ap.add_argument("--out", default=None, help="new bag directory (default: <bag dir>_repaired)")
    a = ap.parse_args(argv)
    try:
        path, st = repair(a.bag, a.out)
    except (BagReadError, BagError) as exc:
        print(f"mcap_repair: error: {exc}", file=sys.stderr)
        return 2
    n = sum(st.counts.values())
    state = f"damaged: {st.problem}" if st.damaged else "it was not damaged"
    print(f"mcap_repair: {n} messages on {len(st.channels)} topics read from {st.path} ({state})")
    print(f"mcap_repair: written {path} with its summary, statistics and {path.parent / 'metadata.yaml'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
