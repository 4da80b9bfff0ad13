"""Errors that carry a message meant for the user (the CLI prints it on one line and exits 2)."""


class InputError(Exception):
    """Bad user input: a scene file, a camera, a command-line value. The message is one line."""
