"""Split bags (`ros2 bag record --max-bag-duration/--max-bag-size`, and the recorder's own split):
every tool reads every file, in order, and a run in several files gives exactly what it gives in one."""
import yaml
import pytest

rclpy = pytest.importorskip("rclpy", exc_type=ImportError)
from mcap.reader import make_reader  # noqa: E402
from mcap.writer import CompressionType, Writer  # noqa: E402

from auv_fsmc.apps.mission_runner import Mission  # noqa: E402
from auv_fsmc.core.paths import config_dir  # noqa: E402
from auv_fsmc.nodes.runtime import make_executor  # noqa: E402
from auv_fsmc.recording.reader import BagStream, bag_files, read_bag  # noqa: E402
from auv_fsmc.recording.repair import repair  # noqa: E402
from auv_fsmc.recording.replay import Player  # noqa: E402
from auv_fsmc.recording.report import Run  # noqa: E402
from auv_fsmc.recording.rerun import rerun  # noqa: E402
from rosutil import RosContext  # noqa: E402

pytestmark = pytest.mark.ros
RUN_TOPICS = ("/odom", "/cmd_wrench", "/guidance/reference", "/guidance/accel", "/guidance/status",
              "/controller/state", "/clock")


def _record(tmp_path_factory, name, split):
    ctx = RosContext()
    out = tmp_path_factory.mktemp(name) / "bag" / "bag_0.mcap"
    m = Mission(config_dir() / "paper.yaml", None, context=ctx.context, record=out, split=split)
    try:
        m.run(wall_limit=300.0)
        return out.parent
    finally:
        m.destroy()
        ctx.shutdown()


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The paper's mission recorded in one file, split by sim duration (20 s), and by size."""
    return {"one": _record(tmp_path_factory, "one", (0.0, 0)),
            "duration": _record(tmp_path_factory, "dur", (20.0, 0)),
            "size": _record(tmp_path_factory, "size", (0.0, 60_000))}


def _payloads(bag_dir):
    """Per topic, the payloads in order (a message re-sent unchanged in lock-step counted once:
    re-sends follow the wall clock)."""
    out = {t: [] for t in RUN_TOPICS}
    for m in read_bag(bag_dir).messages:
        if m.topic in out and (not out[m.topic] or out[m.topic][-1] != m.data):
            out[m.topic].append(m.data)
    return out


@pytest.mark.parametrize("kind", ["duration", "size"])
def test_the_recorders_split_gives_complete_files_and_the_same_run(runs, kind):
    one, split = runs["one"], runs[kind]
    files = bag_files(split)
    assert len(files) >= 3, files
    meta = yaml.safe_load((split / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["relative_file_paths"] == [f.name for f in files] == [f"bag_{k}.mcap" for k in range(len(files))]
    total = 0
    for f, entry in zip(files, meta["files"]):
        with open(f, "rb") as fh:            # a complete MCAP file: summary, statistics, footer
            summary = make_reader(fh).get_summary()
        assert summary is not None and summary.statistics.message_count == entry["message_count"] > 0
        total += entry["message_count"]
    assert total == meta["message_count"]
    if kind == "duration":        # each file spans at most 20 s of log time
        assert all(e["duration"]["nanoseconds"] < 20e9 for e in meta["files"])
    # the same messages as the run in one file, in the same order (lock-step runs are reproducible;
    # after the last step the runner stops on the wall clock, which may let a step more in)
    pa, pb = _payloads(one), _payloads(split)
    for t in RUN_TOPICS:
        k = min(len(pa[t]), len(pb[t]))
        assert pa[t][:k] == pb[t][:k] and k >= max(len(pa[t]), len(pb[t])) - 2 and k > 900, t
    # and the same report, metrics and re-run
    a, b = Run.read(one), Run.read(split)
    assert not b.truncated and b.metrics == a.metrics
    assert a.metrics["outcome"] == "complete" if "outcome" in a.metrics else True
    ra, rb = rerun(read_bag(one)), rerun(read_bag(split))
    assert rb["steps"] == ra["steps"] > 900 and rb["max"] == ra["max"] < 1e-9


def _rosbag2_layout(src_dir, out_dir, parts=3):
    """The run in `parts` files written with the mcap library alone, as rosbag2 lays a split bag
    out (each file its own schemas and channels, ids from 1; metadata.yaml listing them)."""
    msgs = read_bag(src_dir)
    st = BagStream(src_dir)
    list(st)
    out_dir.mkdir()
    n = len(msgs.messages)
    names = []
    for k in range(parts):
        name = f"rosbag2_split_{k}.mcap"
        names.append(name)
        with open(out_dir / name, "wb") as fh:
            w = Writer(fh, compression=CompressionType.ZSTD)
            w.start(profile="ros2", library="rosbag2-like")
            chans = {}
            for m in msgs.messages[k * n // parts:(k + 1) * n // parts]:
                if m.topic not in chans:
                    enc, data = st.schemas[m.type_name]
                    sid = w.register_schema(m.type_name, enc, data)
                    chans[m.topic] = w.register_channel(m.topic, "cdr", sid, st.channels[m.topic][1])
                w.add_message(chans[m.topic], m.log_time, m.data, m.publish_time)
            w.finish()
    # rosbag2's metadata.yaml of the whole bag, with the file list of the split
    info = yaml.safe_load((src_dir / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    info["relative_file_paths"] = names
    info["files"] = [{"path": nm, "starting_time": {"nanoseconds_since_epoch": 0}, "duration": {"nanoseconds": 0},
                      "message_count": len(msgs.messages[k * n // parts:(k + 1) * n // parts])}
                     for k, nm in enumerate(names)]
    (out_dir / "metadata.yaml").write_text(yaml.safe_dump({"rosbag2_bagfile_information": info}))
    return out_dir


@pytest.fixture(scope="module")
def foreign_split(runs, tmp_path_factory):
    return _rosbag2_layout(runs["one"], tmp_path_factory.mktemp("foreign") / "bag")


def test_a_rosbag2_split_bag_is_read_whole(runs, foreign_split):
    one = runs["one"]
    assert [f.name for f in bag_files(foreign_split)] == [f"rosbag2_split_{k}.mcap" for k in range(3)]
    assert _payloads(foreign_split) == _payloads(one)        # the same bag, re-laid
    st = BagStream(foreign_split)
    n = sum(1 for _ in st)
    assert n == len(read_bag(one).messages) and not st.damaged
    # the independent reader agrees on the count
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore
    with AnyReader([foreign_split], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as r:
        assert r.message_count == n
    a, b = Run.read(one), Run.read(foreign_split)
    assert b.metrics == a.metrics
    assert rerun(read_bag(foreign_split), read_bag(one).params()["fsmc_controller"])["steps"] == \
        rerun(read_bag(one))["steps"]


def test_repair_and_replay_take_every_file(runs, foreign_split, tmp_path):
    n = len(read_bag(foreign_split).messages)
    out, st = repair(foreign_split, tmp_path / "repaired")
    assert sum(st.counts.values()) == n and len(read_bag(out.parent).messages) == n
    ctx = RosContext()
    try:
        node = rclpy.create_node("player", context=ctx.context)
        ex = make_executor("single", context=ctx.context)
        ex.add_node(node)
        player = Player(node, foreign_split, rate=1e6)
        sent = player.play(ex)
        assert sent == sum(1 for m in read_bag(foreign_split).messages if m.topic in player.pubs)
        assert player.total == sent and sent > 0.9 * n
        ex.shutdown()
        node.destroy_node()
    finally:
        ctx.shutdown()


def test_without_metadata_the_files_go_by_their_numbers(tmp_path):
    for k in (0, 1, 2, 10, 11):
        (tmp_path / f"bag_{k}.mcap").write_bytes(b"")
    assert [f.name for f in bag_files(tmp_path)] == [f"bag_{k}.mcap" for k in (0, 1, 2, 10, 11)]
    (tmp_path / "metadata.yaml").write_text("not: [valid")      # damaged: the numbers still order them
    assert [f.name for f in bag_files(tmp_path)][-1] == "bag_11.mcap"


def test_a_listed_file_that_is_missing_is_said(runs, tmp_path):
    import shutil
    d = tmp_path / "bag"
    shutil.copytree(runs["duration"], d)
    (d / "bag_1.mcap").unlink()
    st = BagStream(d)
    list(st)
    assert st.damaged and "bag_1.mcap, listed in metadata.yaml, is missing" in st.problem
