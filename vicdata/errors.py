"""The one base class of errors caused by user input (files, options, configs).

The CLI reports these as one line and exits with status 2; anything else is a bug
and keeps its traceback."""


class VicdataError(ValueError):
    """Invalid user input; the message names the file, field, value and what was expected."""
