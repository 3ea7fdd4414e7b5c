"""The ``graspy`` command line: a thin click + rich layer over the :mod:`graspy` API.

Data goes to stdout (JSON with ``--json``, a rich table otherwise); warnings, progress and
errors go to stderr. Every error is one line, ``graspy: error: ...``, with the exit status of
:class:`graspy.ExitCode`.
"""

from __future__ import annotations

import os
import sys
import warnings

import click

from graspy.cli.app import app
from graspy.errors import GraspyError
from graspy.exit_codes import ExitCode

__all__ = ["app", "main", "run"]


def _error(message: str) -> None:
    # One line, and no control character from an input's text can reach the terminal.
    text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in " ".join(str(message).split()))
    if len(text) > 1000:
        # A message quoting a huge input keeps its start (the file) and its end (the reason).
        text = f"{text[:495]} ... {text[-495:]}"
    try:
        sys.stderr.write(f"graspy: error: {text}\n")
        sys.stderr.flush()
    except (OSError, ValueError):
        pass


def run(argv: list[str] | None = None) -> int:
    """Run the command line with `argv` and return the exit status (never raises)."""
    with warnings.catch_warnings():
        if not sys.warnoptions:
            # graspy reports its findings as its own one-line warnings, never through Python's
            # warnings module; what arrives there is numpy's (an overflow in a cast, an empty
            # slice's mean, np.load's notes), whose lines name graspy's source code, not the
            # user's input. `python -W ...` or PYTHONWARNINGS still shows them.
            warnings.simplefilter("ignore")
        return _run(argv)


def _run(argv: list[str] | None) -> int:
    try:
        result = app.main(args=argv, prog_name="graspy", standalone_mode=False)
    except click.exceptions.Exit as exc:
        return int(exc.exit_code)
    except click.exceptions.Abort:
        _error("interrupted")
        return ExitCode.INTERRUPTED
    except KeyboardInterrupt:
        _error("interrupted")
        return ExitCode.INTERRUPTED
    except click.UsageError as exc:
        hint = f" (see '{exc.ctx.command_path} --help')" if exc.ctx is not None else ""
        _error(f"{exc.format_message()}{hint}")
        return ExitCode.INPUT_ERROR
    except click.ClickException as exc:
        _error(exc.format_message())
        return exc.exit_code
    except GraspyError as exc:
        _error(str(exc))
        return ExitCode.INPUT_ERROR
    except BrokenPipeError:
        # The reader went away (`graspy ... | head`); nothing more can be written.
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError):
            pass
        return ExitCode.CHECK_FAILED
    except MemoryError:
        _error("out of memory")
        return ExitCode.INPUT_ERROR
    if isinstance(result, int):
        return result
    return ExitCode.OK


def main() -> None:
    """Console-script entry point."""
    _exit(run())


def _exit(code: int) -> None:
    """Ends the process without tearing the interpreter down, when nothing is left to do.

    Python's finalisation frees every module, function and object one by one: 12-15 ms of a
    0.2 s `graspy plan` on the 2-core benchmark machine, spent after every output is written
    and closed. Here the exit handlers run and the standard streams are flushed as in an
    ordinary exit, then the process ends. A thread still running (not a daemon), a stream that
    cannot be flushed (a reader gone) or an interpreter without CPython's exit-handler hook get
    the ordinary exit instead.
    """
    import atexit
    import threading

    run_exit_handlers = getattr(atexit, "_run_exitfuncs", None)
    others = [t for t in threading.enumerate() if t is not threading.main_thread() and not t.daemon and t.is_alive()]
    if run_exit_handlers is None or others:
        sys.exit(code)
    run_exit_handlers()
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except (OSError, ValueError):
        sys.exit(code)
    os._exit(code)
