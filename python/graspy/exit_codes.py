"""The exit statuses of the ``graspy`` command, in one place."""

from enum import IntEnum


class ExitCode(IntEnum):
    """Exit status of every graspy command."""

    #: Success.
    OK = 0
    #: The command ran, but a requested check failed (e.g. no grasp reached ``--min-epsilon``).
    CHECK_FAILED = 1
    #: Usage, configuration or input error (missing or malformed file, bad option value).
    INPUT_ERROR = 2
    #: Interrupted by Ctrl-C (128 + SIGINT).
    INTERRUPTED = 130


def describe() -> str:
    """The exit codes as a help-text paragraph."""
    return "Exit status: 0 ok; 1 a requested check failed; 2 usage or input error; 130 interrupted."
