"""bench/skeleton.py, the lock-step's floor in `make bench`: it is the three nodes' graph (their topics and
types, every topic once a step) and the recorder records it whole."""
import collections
import sys
from pathlib import Path

from mcap.reader import make_reader

from auv_fsmc.wire.topics import TOPICS

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from bench.skeleton import skeleton_lockstep  # noqa: E402

PER_STEP = ("/clock", "odom", "guidance/reference", "guidance/accel", "guidance/status", "cmd_wrench",
            "controller/state")


def test_the_skeleton_steps_the_nodes_graph_and_records_every_topic_once_a_step(ros, tmp_path):
    steps = 60
    rate = skeleton_lockstep(ros.context, steps, tmp_path / "s" / "s_0.mcap")
    assert rate > 0.0
    counts, types = collections.Counter(), {}
    for f in (tmp_path / "s").glob("*.mcap"):
        with open(f, "rb") as fh:
            for schema, channel, _ in make_reader(fh).iter_messages():
                counts[channel.topic] += 1
                types[channel.topic] = schema.name
    for name in PER_STEP:
        topic = "/" + name.lstrip("/")
        assert types[topic] == TOPICS[name][0], name
        # the last step's wrench and state may still be in flight when the recorder closes
        assert steps - 1 <= counts[topic] <= steps, (name, counts[topic])
