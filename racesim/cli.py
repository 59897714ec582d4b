"""The ``racesim`` command line.

Every subcommand lives in its own module under :mod:`racesim.commands`. Errors the project
raises on purpose (:class:`~racesim.core.errors.RacesimError`) print one line on stderr and exit
with code 2 (bad input) or 3 (a solve that did not converge, still saved): :mod:`racesim.core.exit_codes`; nothing else is
caught, so a real bug still shows its traceback.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from collections.abc import Sequence

from racesim import __version__
from racesim.core import exit_codes
from racesim.core.errors import ConfigError, RacesimError, SolveError
from racesim.io.outdir import finish_outputs


def _commands() -> list:
    import racesim.commands as pkg

    mods = []
    for info in sorted(pkgutil.iter_modules(pkg.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        mods.append(importlib.import_module(f"racesim.commands.{info.name}"))
    return mods


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # exit 2 with one line, as argparse does, but say how to get help
        self.print_usage(sys.stderr)
        self.exit(exit_codes.BAD_INPUT, f"{self.prog}: error: {message}\n")

    def parse_known_args(self, args=None, namespace=None):  # argparse's signature
        namespace, extras = super().parse_known_args(args, namespace)
        for action in self._actions:
            # Python 3.11's argparse drops a value of "--" (``--degree=--``) and stores [] without calling the
            # option's type; refuse it as that type would have.
            if action.option_strings and action.nargs is None and action.type is not None:
                if getattr(namespace, action.dest, None) == [] and action.default != []:
                    try:
                        action.type("--")
                    except argparse.ArgumentTypeError as exc:
                        self.error(f"argument {'/'.join(action.option_strings)}: {exc}")
                    self.error(f"argument {'/'.join(action.option_strings)}: expected a value, found '--'")
        return namespace, extras


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="racesim", description="Minimum-lap-time optimal control and simulation of race cars on 3D tracks."
    )
    parser.add_argument("--version", action="version", version=f"racesim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for mod in _commands():
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=getattr(mod, "DESCRIPTION", mod.HELP))
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "_run", None):
        parser.print_help()
        return exit_codes.BAD_INPUT
    try:
        return int(args._run(args) or 0)
    except ConfigError as exc:
        print(f"racesim: error: {exc}", file=sys.stderr)
        return exit_codes.BAD_INPUT
    except SolveError as exc:
        print(f"racesim: solve failed: {exc}", file=sys.stderr)
        return exit_codes.NOT_CONVERGED
    except RacesimError as exc:
        print(f"racesim: error: {exc}", file=sys.stderr)
        return exit_codes.BAD_INPUT
    except KeyboardInterrupt:
        print("racesim: interrupted", file=sys.stderr)
        return exit_codes.INTERRUPTED
    finally:
        finish_outputs()


if __name__ == "__main__":
    sys.exit(main())
