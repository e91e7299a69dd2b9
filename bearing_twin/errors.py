"""Errors that the command line reports as one readable line (no traceback)."""


class UserError(ValueError):
    """Bad input from the user: a parameter out of range, a missing or foreign file.

    A ValueError, so that a library caller catches it as the usual exception for a bad argument.
    """
