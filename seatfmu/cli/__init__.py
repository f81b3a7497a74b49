"""Command line: ``seatfmu sweep``, ``random``, ``study``, ``crosscheck``, ``verify``, ``exposure``,
``fit``, ``optimize``, ``body``, ``ssp``, ``fmu``, ``params``.

Every run writes its tables (CSV), ``summary.json``, PNG plots, the
``parameters.ssv`` used and, last, ``manifest.json`` (the checksum of every
file: a directory without it holds no complete result) to ``--out DIR``, and
prints a summary table. Before computing anything a command checks every
argument, the parameters (the FMU itself judges them, and its warnings are
shown) and that ``--out`` can take the result, and says how much work it will
do; an absurd amount is refused unless ``--max-runs`` (``--max-duration``)
allows it. A wrong argument ends with one line ``seatfmu: error: ...`` on
stderr and exit status 2; a run that fails, with one such line and status 1;
Ctrl-C with status 130 and SIGTERM with 143, the worker processes stopped and
the finished points kept for ``--resume`` (sweep, study, fit, optimize).

One module a command (its ``NAME``, ``HELP``, ``add_arguments`` and a
``run(args)`` that calls the library); the options several commands share
are declared once (seatfmu.cli.options), their values checked once
(seatfmu.cli.values, seatfmu.cli.seat); :func:`main` is the one place that
maps errors to exit statuses and handles signals.
"""

from __future__ import annotations

import os
import signal
import sys

# the one error base (seatfmu.errors): main() maps every error to its exit status
from ..errors import EXIT_FAILED, EXIT_UNUSABLE, RunError, SeatfmuError, UsageError  # noqa: F401
from ..lab.frequencies import parse_frequencies  # noqa: F401  (its old import path)
from . import (body, crosscheck, exposure, fit, fmu, optimize, params, random, ssp, study, sweep,  # noqa: F401
               verify)
from .options import Parser
from .seat import parse_overrides  # noqa: F401  (its old import path)
from .values import CREATED

EXIT_USAGE = EXIT_UNUSABLE
EXIT_INTERRUPTED = 130  # 128 + SIGINT
EXIT_TERMINATED = 143  # 128 + SIGTERM
EXIT_BROKEN_PIPE = 141  # 128 + SIGPIPE, as a shell reports a command whose reader went away

# in the order `seatfmu --help` lists them
COMMANDS = (sweep, random, study, crosscheck, fit, verify, exposure, ssp, optimize, body, params, fmu)


class Terminated(BaseException):
    """SIGTERM, raised in the main thread like KeyboardInterrupt for SIGINT."""


def build_parser() -> Parser:
    from .. import __version__

    parser = Parser(prog="seatfmu", description="Driver seat-suspension FMU: laboratory tests")
    parser.add_argument("--version", action="version", version=f"seatfmu {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for command in COMMANDS:
        p = sub.add_parser(command.NAME, help=command.HELP, description=getattr(command, "DESCRIPTION", None))
        command.add_arguments(p)
        p.set_defaults(func=command.run)
    return parser


def _on_sigterm(signum, frame):
    raise Terminated()


def main(argv: list[str] | None = None) -> int:
    """Run one command; every failure ends with one line ``seatfmu: error: ...``
    on stderr (SEATFMU_DEBUG=1 adds the traceback of an unexpected one)."""
    previous = signal.signal(signal.SIGTERM, _on_sigterm) if _main_thread() else None
    CREATED.clear()
    code = args = None
    try:
        args = build_parser().parse_args(argv)
        code = args.func(args)
        return code
    except SeatfmuError as exc:  # the library's and the arguments': each knows its exit status
        return _fail(exc, exc.exit_status)
    except KeyboardInterrupt:
        return _fail(f"interrupted{_kept(args)}", EXIT_INTERRUPTED)
    except Terminated:
        return _fail(f"terminated{_kept(args)}", EXIT_TERMINATED)
    except BrokenPipeError:  # the reader stopped reading (seatfmu params | head): nothing to report
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_BROKEN_PIPE
    except MemoryError:
        return _fail("out of memory: give a shorter record or fewer runs", EXIT_FAILED)
    except OSError as exc:  # e.g. the disk filled up while writing: the previous result is untouched
        return _fail(f"{exc.filename + ': ' if getattr(exc, 'filename', None) else ''}{exc.strerror or exc}",
                     EXIT_FAILED)
    except Exception as exc:  # a worker process died, or a bug: one line, the traceback on request
        from concurrent.futures.process import BrokenProcessPool

        if os.environ.get("SEATFMU_DEBUG"):
            import traceback

            traceback.print_exc()
        if isinstance(exc, BrokenProcessPool):
            return _fail(f"a worker process died ({exc})", EXIT_FAILED)
        return _fail(f"{type(exc).__name__}: {exc} (SEATFMU_DEBUG=1 shows where)", EXIT_FAILED)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
        from .. import results
        from ..fmu import watchdog

        results.release_all()  # a run that failed before writing leaves no lock behind
        watchdog.set_step_timeout(None)  # --step-timeout was this command's
        if code is None:
            for path in CREATED:  # made by this command and left empty: remove it again
                try:
                    path.rmdir()
                except OSError:
                    pass


def _kept(args) -> str:
    """What an interrupted command keeps: finished points for --resume where it takes --resume."""
    if args is not None and hasattr(args, "resume"):
        return " (finished points are kept: rerun with --resume to continue)"
    return " (no result written)" if args is not None and hasattr(args, "out") else ""


def _fail(message, code: int) -> int:
    text = " ".join(str(message).split()) or "failed"  # one line, whatever the message holds
    print(f"seatfmu: error: {text}", file=sys.stderr)
    return code


def _main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()
