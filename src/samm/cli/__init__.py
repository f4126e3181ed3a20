"""The ``samm`` command line.

One module per group of commands, each adding its commands to the parser
(``add_parsers(subparsers)``) and holding what they print:

- :mod:`.parser`: the top-level parser, which knows each command by name, summary and module
  and imports the module only when the command is parsed (:data:`.parser.COMMANDS`), the
  arguments commands share (the study, ``--pose``, ``--allow-large``, negative numbers such as
  -9.8e-05 taken as values), :func:`build_parser`;
- :mod:`._common`: loading the study, ``--json`` (strict JSON), headers, units, poses and
  actuator values through the mechanism protocol, the checks before a map, the first run's
  notice;
- :mod:`.tables`: the tables whose columns are characteristics, laid out from the registry;
- :mod:`.kinematics`: ``ik``, ``fk``, ``jacobian``, ``force``, ``conditioning``;
- :mod:`.design`: ``evaluate``, ``aspects``, ``map``;
- :mod:`.compare`: ``compare``;
- :mod:`.study`: ``optimize``, ``report``, ``explore``;
- :mod:`.exports`: ``export``, ``datasheet``;
- :mod:`.presets`: ``preset``;
- here: :func:`main`, the exit statuses and Ctrl-C.

Angles are degrees on the command line and in JSON; the library works in radians.
Usage errors exit with status 2 and one line naming the problem.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

from ..errors import ConfigError, NotAvailableError, SammError, SammWarning
from ..io.names import safe_name
from .parser import UsageError, build_parser

__all__ = ["EXIT_ERROR", "EXIT_INTERRUPTED", "EXIT_USAGE", "UsageError", "build_parser", "main",
           "safe_name"]

EXIT_USAGE = 2
EXIT_ERROR = 1
EXIT_INTERRUPTED = 130  # 128 + SIGINT, what a shell reports for a command stopped by Ctrl-C


def _run_command(args) -> int:
    """Run the parsed command; with ``--allow-large``, without the memory limit."""
    if getattr(args, "allow_large", False):
        from .._checks import allowing_large

        with allowing_large():
            return args.run(args)
    return args.run(args)


# ----------------------------------------------------------------------------------------------
_INTERRUPT_GRACE_S = 3.0


def _force_exit_after_interrupt() -> None:  # pragma: no cover - ends the process
    """Exit with 130 if a Ctrl-C's KeyboardInterrupt did not end the command in time.

    Python reports, and drops, an exception raised in a callback from C code; Numba's compiler
    runs such callbacks, so a Ctrl-C during the first compilation would otherwise be lost. Every
    file samm writes is atomic and every run resumable, so ending the process here loses nothing.
    """
    import os
    import time

    time.sleep(_INTERRUPT_GRACE_S)
    sys.stderr.write("samm: interrupted\n")
    sys.stderr.flush()
    os._exit(EXIT_INTERRUPTED)


def _interrupt_guard():
    """A SIGINT handler for the duration of a command: the usual KeyboardInterrupt, and, should
    that be swallowed, an exit with status 130 a few seconds later (see
    :func:`_force_exit_after_interrupt`). Returns the handler it replaced (None when this is not
    the main thread, where signal handlers cannot be set)."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return None
    fired = threading.Event()

    def on_sigint(signum, frame):
        if not fired.is_set():
            fired.set()
            threading.Thread(target=_force_exit_after_interrupt, name="samm-interrupt",
                             daemon=True).start()
        raise KeyboardInterrupt

    return signal.signal(signal.SIGINT, on_sigint)


def _quiet_interrupts(unraisable, *, _report=sys.unraisablehook) -> None:
    """``sys.unraisablehook`` during a command: a KeyboardInterrupt that Python could not raise
    (inside a C callback) prints nothing; the interrupt guard ends the command."""
    if not isinstance(unraisable.exc_value, KeyboardInterrupt):
        _report(unraisable)


def _show_warning(message, category, filename, lineno, file=None, line=None, *,
                  _default=None) -> None:
    """``warnings.showwarning`` during a command: samm's own warnings (:class:`SammWarning`)
    as one line, ``samm: warning: MESSAGE``, without the source line; others as Python shows
    them."""
    if issubclass(category, SammWarning):
        print(f"samm: warning: {message}", file=sys.stderr if file is None else file)
    else:
        _default(message, category, filename, lineno, file, line)


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``samm`` with ``argv`` (default: ``sys.argv[1:]``); return the exit status."""
    import functools
    import signal
    import time
    import warnings

    started = time.perf_counter()  # a command's printed total counts from here (optimize)
    previous = _interrupt_guard()
    hook = sys.unraisablehook
    if previous is not None:
        sys.unraisablehook = _quiet_interrupts
    try:
        with warnings.catch_warnings():
            warnings.showwarning = functools.partial(_show_warning,
                                                     _default=warnings.showwarning)
            warnings.simplefilter("default", SammWarning)  # a note to read, never an error
            return _main(argv, started)
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
            sys.unraisablehook = hook


def _main(argv: Sequence[str] | None, started: float | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        args.started = started
        if not hasattr(args, "run"):
            if args.command is None:
                parser.print_help()
                return EXIT_USAGE
            # a command with sub-actions given none, e.g. 'samm preset'
            raise UsageError(f"samm {args.command}: error: choose an action"
                             f" (see 'samm {args.command} --help')")
        return _run_command(args)
    except UsageError as exc:
        print(exc, file=sys.stderr)
        return EXIT_USAGE
    except (ConfigError, NotAvailableError) as exc:
        print(f"samm: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except SammError as exc:
        print(f"samm: error: {exc}", file=sys.stderr)
        return EXIT_ERROR
    except BrokenPipeError:  # e.g. 'samm preset show harris2010 | head'
        return 0
    except KeyboardInterrupt:  # Ctrl-C: no traceback, the shell's status for SIGINT
        print("samm: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except OSError as exc:  # disk full, read-only or missing folder, ...: one line
        print(f"samm: error: {_os_error_text(exc)}", file=sys.stderr)
        return EXIT_ERROR


def _os_error_text(exc: OSError) -> str:
    """An OSError as one line naming the path and the reason."""
    reason = exc.strerror or str(exc) or type(exc).__name__
    where = exc.filename if exc.filename is not None else None
    return f"{where}: {reason}" if where is not None else reason


