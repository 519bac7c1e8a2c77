"""main.py — the `synhand` command: parses arguments and runs one command module."""
from __future__ import annotations

import argparse
import sys

from synhand import __version__
from synhand.cli import (cmd_analyze, cmd_boards, cmd_calibrate, cmd_config, cmd_model, cmd_move, cmd_perturbation,
                         cmd_shell, cmd_sim, cmd_trial)
from synhand.cli.common import fail
from synhand.cli.exitcodes import Exit, for_exception
from synhand.cli.help import HelpFormatter

COMMANDS = [cmd_boards, cmd_config, cmd_move, cmd_model, cmd_trial, cmd_analyze, cmd_calibrate, cmd_perturbation,
            cmd_sim, cmd_shell]


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="synhand", formatter_class=HelpFormatter, allow_abbrev=False,
                                 description="Host CLI of the synhand synergy-controlled prosthetic hand. "
                                             "Exit codes: docs/cli.md.")
    ap.add_argument("--version", action="version", version=f"synhand {__version__}")
    ap.add_argument("-v", "--verbose", action="store_true", help="log the link's warnings and details")
    sub = ap.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for m in COMMANDS:
        m.register(sub)
    return ap


def message(e: BaseException) -> str:
    """What went wrong in words: an OS error as 'path: reason', without its errno."""
    if isinstance(e, OSError) and e.strerror:
        where = " -> ".join(str(f) for f in (e.filename, e.filename2) if f is not None)
        return f"{where}: {e.strerror}" if where else e.strerror
    return str(e) or type(e).__name__


def main(argv=None) -> int:
    ap = build_parser()
    try:
        args = ap.parse_args(argv)
    except SystemExit as e:  # --help, --version, or a usage error argparse has printed
        return int(e.code or 0)
    import logging

    logging.basicConfig(level=logging.INFO if args.verbose else logging.ERROR, format="%(levelname)s %(name)s: %(message)s")
    try:
        code = int(args.func(args))
        sys.stdout.flush()  # a closed pipe shows here, not in the interpreter's exit
        return code
    except KeyboardInterrupt:
        return fail("interrupted", Exit.INTERRUPTED)
    except BrokenPipeError:  # the reader of our output left (synhand config get | head): nothing to say to it
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return Exit.ERROR
    except Exception as e:  # every failure ends in a message and an exit code
        if args.verbose:
            logging.exception("failed")
        return fail(message(e), for_exception(e))


if __name__ == "__main__":
    sys.exit(main())
