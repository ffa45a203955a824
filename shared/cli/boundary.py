"""The exit codes of every command, and no traceback for anything a user can type.

0 success; 1 the command ran and no model passed (or a service failed while running);
2 bad input or environment: one line, `error: ...`, on stderr. An unexpected exception is
also one line (exit 2); ATTRACTOR_DEBUG=1 re-raises it, with its traceback (an on/off
variable: `values.on_off`, checked before the command runs).
"""

from __future__ import annotations

import argparse
import signal
import sys
from collections.abc import Callable, Sequence

from shared.switches import debugging

EXIT_OK, EXIT_NO_MODEL, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130
EXIT_FAILED = 1  # a failure at run time (services; the learning commands' 1 is no model)


def run_handler(handler: Callable[[argparse.Namespace], int | None], args) -> int:
    """`handler(args)`'s exit code; any error it raises becomes one line and exit 2."""
    previous = _interrupt_on_sigterm()
    try:
        return int(handler(args) or EXIT_OK)
    except KeyboardInterrupt:
        # Temporary files are removed by the `finally` of whoever made them.
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except (ValueError, OSError, MemoryError, RecursionError) as error:
        if debugging():
            raise
        return fail(describe(error))
    except Exception as error:  # a bug: still one line for the user
        if debugging():
            raise
        return fail(f"unexpected {describe(error)} (ATTRACTOR_DEBUG=1 shows where)")
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def parse_and_run(
    parser: argparse.ArgumentParser,
    handler: Callable[[argparse.Namespace], int | None],
    argv: Sequence[str] | None = None,
) -> int:
    """`handler` on `parser`'s reading of `argv`, inside `run_handler`: what `attractor` and
    each `python -m services.NAME` do. --help, or a parse error, exits before any work."""
    try:
        debugging()
    except ValueError as error:
        return fail(str(error))
    try:
        args = parser.parse_args(argv)
    except SystemExit as done:  # --help, or a parse error already printed as one line
        return int(done.code or 0)
    return run_handler(handler, args)


def describe(error: BaseException) -> str:
    """One line for an error: an OSError's file and reason, else the first line."""
    if isinstance(error, OSError) and error.strerror:
        where = f"{error.filename}: " if error.filename else ""
        return f"{where}{error.strerror}"
    if type(error).__name__ == "ValidationError" and hasattr(error, "errors"):
        from shared.ds.options import describe as describe_validation  # pydantic's, one line

        text = describe_validation(error, error.title).replace("Value error, ", "")
        return f"{error.title}: {text}"
    if isinstance(error, MemoryError):
        return "out of memory (a smaller --steps, --mesh or data set?)"
    lines = str(error).strip().splitlines()
    name = type(error).__name__
    if not lines:
        return name
    return lines[0] if isinstance(error, ValueError) else f"{name}: {lines[0]}"


def fail(message: str, code: int = EXIT_BAD_INPUT) -> int:
    """Print `error: message` (one line) and return `code`: 2 for bad input, 1 for a
    failure at run time (a data folder another process holds, say)."""
    print(f"error: {message}", file=sys.stderr)
    return code


def _interrupt_on_sigterm():
    """SIGTERM as Ctrl-C, so `finally` blocks run; services replace this with their own
    handler (run_service) while they run."""

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    try:
        return signal.signal(signal.SIGTERM, interrupt)
    except ValueError:  # not the main thread (an embedding program): leave signals alone
        return None
