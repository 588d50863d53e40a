"""Reading a configuration file (params, vehicle, study) at a cost bounded by what a config can be.

A params or vehicle file is a few kilobytes of YAML. What a hostile or mistaken path can be
instead, and what each gets here (a ConfigError naming the file and the reason, never a
traceback, a hang or gigabytes of memory):
- not a regular file (`/dev/zero`, a FIFO, a directory): refused before reading;
- larger than MAX_BYTES: refused by its size, and read no further than that;
- not UTF-8 (a binary file): refused with the byte offset;
- nested deeper than MAX_DEPTH, or more than MAX_NODES nodes once its aliases are expanded (753
  bytes of nested anchors expand to billions of nodes once walked): refused from the parser's
  events, before a document is built;
- malformed YAML: refused with the parser's message.
"""
from pathlib import Path

import yaml

from .errors import ConfigError

MAX_BYTES = 4 * 1024 * 1024     # 4 MiB: the package's largest config is 12 KiB
MAX_DEPTH = 64
MAX_NODES = 200_000             # nodes of the document with every alias expanded


def read_yaml(path, what="config file"):
    """The YAML document of the file at path, or ConfigError '<what> <path>: <reason>'."""
    path = Path(path)
    where = f"{what} {path}"
    try:
        if not path.is_file():
            raise ConfigError(f"{where}: not a regular file" + ("" if path.exists() else " (no such file)"))
        with open(path, "rb") as f:
            data = f.read(MAX_BYTES + 1)
    except OSError as exc:
        raise ConfigError(f"{where}: cannot be read ({exc.strerror or exc})") from None
    if len(data) > MAX_BYTES:
        raise ConfigError(f"{where}: larger than {MAX_BYTES // (1024 * 1024)} MiB: not a configuration file")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{where}: not UTF-8 text (byte {exc.start}): not a YAML file") from None
    try:
        _check_events(text, where)
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{where}: malformed YAML ({exc})") from None
    except RecursionError:
        raise ConfigError(f"{where}: nested too deep") from None


def _check_events(text, where):
    """Depth and expanded size from the parser's events: each collection's size (its nodes, with
    every alias counted as the size of what it names) is summed as it closes."""
    sizes, stack = {}, [[0, None]]      # anchor -> expanded size; open collections: [size, anchor]
    for ev in yaml.parse(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
        if isinstance(ev, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
            stack.append([1, ev.anchor])
            if len(stack) - 1 > MAX_DEPTH:
                raise ConfigError(f"{where}: nested deeper than {MAX_DEPTH} levels")
        elif isinstance(ev, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
            n, anchor = stack.pop()
            if anchor is not None:
                sizes[anchor] = n
            stack[-1][0] += n
        elif isinstance(ev, yaml.ScalarEvent):
            if ev.anchor is not None:
                sizes[ev.anchor] = 1
            stack[-1][0] += 1
        elif isinstance(ev, yaml.AliasEvent):
            stack[-1][0] += sizes.get(ev.anchor, 1)
        else:
            continue
        if stack[-1][0] > MAX_NODES or sum(n for n, _ in stack) > MAX_NODES:
            raise ConfigError(f"{where}: more than {MAX_NODES} values once its aliases (*name) are expanded")
