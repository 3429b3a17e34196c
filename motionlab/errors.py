"""Errors that are the user's to fix: the commands print them as one line, no traceback."""


class DataError(Exception):
    """The dataset on disk cannot be used as it is; the message says where and why."""


class ConfigError(ValueError):
    """An option has a value the code cannot use; the message names the option."""
