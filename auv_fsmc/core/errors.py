"""Exceptions raised by the core, the helper that names the closest known name, and the checks of a
config file's entries that name what is wrong."""
import difflib
import math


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


def named_entries(items, where, keys, kind):
    """Yield (where[i] (name), entry, name) of a list of mappings with unique non-empty names and only
    the `keys` (a vehicle file's thrusters or fins); ConfigError naming the first bad one."""
    if not isinstance(items, list) or not items:
        raise ConfigError(f"{where} must be a non-empty list of {kind}")
    names = set()
    for i, t in enumerate(items):
        w = f"{where}[{i}]"
        if not isinstance(t, dict):
            raise ConfigError(f"{w} must be a mapping")
        check_keys(t, keys, w)
        name = t.get("name")
        if not isinstance(name, str) or not name or name in names:
            raise ConfigError(f"{w}: name must be a non-empty string, unique (got {name!r})")
        names.add(name)
        yield f"{w} ({name})", t, name


def vector3(v, where, key, unit=False):
    """3 finite floats (a unit vector if `unit`), or a ConfigError naming where[key] and the value."""
    if not (isinstance(v, list) and len(v) == 3 and all(isinstance(a, (int, float)) and not isinstance(a, bool)
                                                       and math.isfinite(a) for a in v)):
        raise ConfigError(f"{where}: {key} = {v!r} must be 3 finite numbers")
    out = tuple(float(a) for a in v)
    n = math.sqrt(sum(a * a for a in out))
    if unit and abs(n - 1.0) > 1e-6:
        raise ConfigError(f"{where}: {key} {list(out)} must be a unit vector (|{key[0]}| = {n:.6g})")
    return out
