"""The ``f2f-track`` command line: parse, call one library function, print.

One module per command, each with its parser (``add_parser``) and its runner (``run``); the
benches under ``f2f-track bench``. What they share: :mod:`.common` (option types, the rig),
:mod:`.tables` (tables as data and their one formatter).
"""

from __future__ import annotations

import logging
import sys

from f2f_track.app.cli import (
    bench_accuracy,
    bench_detector,
    bench_servo,
    bench_tracker,
    demo,
    import_dlc,
    replay,
    servo,
    simulate,
    table1,
    track,
)
from f2f_track.app.cli.common import Parser
from f2f_track.errors import F2FError

__all__ = ["main", "build_parser"]

#: ``f2f-track COMMAND``, in the order ``--help`` lists them
COMMANDS = (demo, replay, import_dlc, simulate, table1, track, servo)
#: ``f2f-track bench TARGET``
BENCHES = (bench_tracker, bench_detector, bench_accuracy, bench_servo)


def build_parser() -> Parser:
    from f2f_track import __version__

    ap = Parser(prog="f2f-track", description="Face-to-face diver tracking for underwater robots.")
    ap.add_argument("-v", "--verbose", action="store_true", help="log at DEBUG level")
    ap.add_argument("--version", action="version", version=f"f2f-track {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.add_parser(sub)
    bench = sub.add_parser("bench", help="benchmarks that print figures")
    bench_sub = bench.add_subparsers(dest="target", required=True)
    for target in BENCHES:
        target.add_parser(bench_sub)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(
        level=logging.DEBUG if args.verbose else logging.WARNING, format="%(levelname)s %(name)s: %(message)s"
    )
    if getattr(args, "methods", None) is not None:
        from f2f_track.baselines.methods import METHODS

        args.methods = METHODS if args.methods == "all" else (args.methods,)
    try:
        args.func(args)
    except F2FError as exc:
        print(f"f2f-track: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # every output is written whole or not at all (f2f_track.io.outputs)
        print("f2f-track: interrupted; no output left half-written", file=sys.stderr)
        return 130
    return 0
