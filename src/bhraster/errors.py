"""Errors that carry a message meant for the user (the CLI prints it on one line and exits 2)."""


class InputError(Exception):
    """Bad user input: a scene file, a camera, a command-line value. The message is one line."""


class InputWarning(UserWarning):
    """Something in the user's input that is drawn differently from what was written, e.g. mesh
    vertices that are not finite or lie outside 1.01 <= r <= 500; the CLI prints it on one line."""
