"""The parameters of the MCAP recorder node (`mcap_recorder`), declared like the core nodes'
(core/params.py), and the README's parameter tables of every node:
`python -m auv_fsmc.recording.recorder_params` prints them (a test keeps the README in sync)."""
from ..core.params import Spec, _pos, markdown_tables

RECORDER = (
    Spec("output", "", "the .mcap file to write (its directory becomes a rosbag2 bag directory); "
         "empty: runs/<time>/bag/bag_0.mcap"),
    Spec("topics", [], "topics to record, each 'name' (typed from the package's topic table) or "
         "'name:pkg/msg/Type', subscribed at once; empty: every topic discovered", items="str"),
    Spec("exclude", ["/rosout", "/parameter_events"], "topics never recorded", items="str"),
    Spec("chunk_size", 262144, "bytes of messages per zstd chunk", lo=1024, hi=1 << 30),
    _pos("max_chunk_interval", 1.0, "longest wall time a message waits in memory before its chunk is written "
         "(what a crash can lose) [s]", hi=3600.0),
    _pos("discovery_period", 0.5, "how often new topics are looked for [s]", hi=3600.0),
    Spec("max_bag_duration", 0.0, "split the bag into NAME_1.mcap, NAME_2.mcap, ... when a file spans this much "
         "log time [s], as ros2 bag record --max-bag-duration; 0: never", lo=0.0, hi=1e9),
    Spec("max_bag_size", 0, "split the bag when a file has this many bytes on disk (it may exceed them by one "
         "chunk), as ros2 bag record --max-bag-size; 0: never, else at least 4096", lo=0, hi=1 << 50),
)

EXTRA = {"mcap_recorder": RECORDER}


def all_tables():
    return markdown_tables(EXTRA)


if __name__ == "__main__":
    print(all_tables())
