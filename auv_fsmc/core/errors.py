"""Exceptions raised by the core, and the helper that names the closest known name."""
import difflib


class ConfigError(ValueError):
    """A parameter or file is invalid. The message names the parameter, the value and what is allowed."""


def closest(name, known):
    """' (did you mean 'x'?)' for the closest known name, or ''."""
    m = difflib.get_close_matches(str(name), [str(k) for k in known], n=1, cutoff=0.6)
    return f" (did you mean {m[0]!r}?)" if m else ""
