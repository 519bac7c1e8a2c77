"""cmd_ui.py — `ui`: the operator console, a local web app (synhand.ui; NiceGUI, imported here only)."""
from __future__ import annotations

import argparse
import sys

from synhand.cli.common import EXIT_OK, EXIT_USAGE, CliError, add_port_args
from synhand.cli.help import parser
from synhand.paths import default_runs_dir


def _listen(text: str):
    from synhand.ui.access import ListenError, parse_listen

    try:
        return parse_listen(text)
    except ListenError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def register(sub) -> None:
    from synhand.cli.cmd_model import add_model_arg

    p = parser(sub, "ui",
               description="Starts the console in the browser: diagnosis (joints, faults, boards, config), "
                           "eigengrasp sliders with the predicted grasp class and the skeletal hand, trials and "
                           "batches (the same runner and recording as `synhand trial run`), live signals and the "
                           "replay of recordings. Prints its address. On an address other than loopback it "
                           "prints a token that the page asks for. One tab controls the hand; the others are "
                           "read-only. Ctrl-C stops it (a running trial is stopped safely first).")
    p.add_argument("--listen", type=_listen, default=None, metavar="[HOST:]PORT",
                   help="address to serve on (default 127.0.0.1:8080; a bare port keeps 127.0.0.1); an address "
                        "other than loopback requires the token printed at start")
    add_model_arg(p)
    p.add_argument("--runs", default=str(default_runs_dir()), metavar="DIR",
                   help="where trial recordings go and replays come from (default: $SYNHAND_RUNS, else ./runs; "
                        "now %(default)s)")
    add_port_args(p)
    p.set_defaults(func=cmd_ui)


def cmd_ui(args) -> int:
    from synhand.cli.cmd_model import load_or_learn
    from synhand.ui.access import TokenGate, parse_listen

    listen = args.listen or parse_listen(None)
    try:
        import nicegui  # noqa: F401  (only this command needs it)
    except ImportError:
        raise CliError("the console needs NiceGUI: pip install 'synhand[ui]'", EXIT_USAGE) from None
    from synhand.ui.page import serve
    from synhand.ui.remote import RemoteConsole

    syn = load_or_learn(args.model)
    gate = TokenGate(required=not listen.loopback)
    # The hand (boards, trials, the simulated boards) in a process of its own, this one serves the
    # page: they share no interpreter, so the page never holds up the control loop.
    console = RemoteConsole(args.port, sim_seed=args.sim_seed, synergy=syn, runs_dir=args.runs, gate=gate).start()
    # The web server keeps the default priority: the hand process asks for a higher one (nice
    # -10) where the system grants it. Lowered below the browser's on the same machine, the web
    # server went without the CPU for long enough that its pages lost their connection.
    print(f"synhand ui: {listen.url}", flush=True)
    if gate.required:
        print(f"synhand ui: token {gate.token} (the page asks for it; {listen.url}?token={gate.token})", flush=True)
    if console.open_error:
        print(f"synhand ui: no boards yet ({console.open_error}); retrying", file=sys.stderr, flush=True)
    try:
        serve(console, listen)
    finally:
        console.close()
    return EXIT_OK
