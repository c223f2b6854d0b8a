"""The error a configuration that breaks a rule raises, on its own so that every module that
checks input can raise it without importing ``orelift.config`` (which reads their tables)."""


class ConfigError(ValueError):
    """A configuration that breaks a rule; the message names the field, the value and the rule."""
