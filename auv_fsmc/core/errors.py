"""Exceptions raised by the core."""


class ConfigError(ValueError):
    """A parameter or file is invalid. The message names the parameter, the value and what is allowed."""
