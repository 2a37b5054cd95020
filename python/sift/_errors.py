"""The two kinds of error sift reports, as the command line's exit statuses tell them apart.

InputError is bad input (the command line's exit status 2): it names the field, the offending value and
what would have been allowed, with the very message the command line prints after "sift: error: ".
RuntimeFailure is everything else that is not the user's input (exit status 1).
"""


class InputError(ValueError):
    """Bad input: `field` = `value`, allowed `allowed` (str(err) is the command line's message)."""

    def __init__(self, message, field=None, value=None, allowed=None):
        super().__init__(message)
        self.field = field
        self.value = value
        self.allowed = allowed


class RuntimeFailure(RuntimeError):
    """A failure that is not the input's (I/O, a failed run, a numerical breakdown)."""
