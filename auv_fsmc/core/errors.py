"""Exceptions raised by the core, and the helper that names the closest known name."""
import difflib


class ConfigError(ValueError):
    """A parameter or file is invalid. The message names the parameter, the value and what is allowed."""


def closest(name, known):
    """' (did you mean 'x'?)' for the closest known name, or ''."""
    m = difflib.get_close_matches(str(name), [str(k) for k in known], n=1, cutoff=0.6)
    return f" (did you mean {m[0]!r}?)" if m else ""


def check_keys(doc, schema, where):
    """ConfigError naming the first unknown key of the mapping doc (with the closest known one);
    schema: {key: None, or the schema of a sub-mapping}, checked recursively."""
    for key, value in doc.items():
        if key not in schema:
            raise ConfigError(f"{where}: unknown key {key!r}{closest(key, schema)}; known: {sorted(schema)}")
        sub = schema[key]
        if sub is not None:
            if not isinstance(value, dict):
                raise ConfigError(f"{where}.{key} = {value!r} is not allowed: must be a mapping of {sorted(sub)}")
            check_keys(value, sub, f"{where}.{key}")
