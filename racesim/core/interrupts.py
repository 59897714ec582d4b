"""SIGINT (Ctrl-C) and SIGTERM for long commands (``simulate``, ``fit-track``): stop cleanly, lose nothing.

A :class:`SignalGuard` is installed at the very start of a command (before loading, building and
compiling) and moves through three modes:

- ``raise`` (set-up): a signal raises :class:`KeyboardInterrupt` from the handler (which also
  aborts a blocking wait, e.g. on the C compiler) and again at the next Python-level call (a
  profile hook, as :mod:`racesim.commands.qss` does: a KeyboardInterrupt raised inside a
  CasADi/IPOPT callback could be swallowed as a failed evaluation);
- ``flag`` (the long loop: simulation chunks, IPOPT iterations): a signal only sets
  :attr:`SignalGuard.signum`; the loop polls :meth:`SignalGuard.stopped` and stops at its next
  check, keeping what it has;
- ``defer`` (writing results): a signal is only recorded, so a result set is never cut half-way.

The previous handlers are restored on exit. Off the main thread the guard does nothing (Python
only delivers signals to the main thread).
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from typing import Any

SIGNALS = (signal.SIGINT, signal.SIGTERM)
MODES = ("raise", "flag", "defer")
#: the guards installed (innermost last)
_ACTIVE: list[SignalGuard] = []


@contextlib.contextmanager
def held() -> Iterator[Callable[[], bool]]:
    """Inside, a signal to a guard in ``raise`` mode is only recorded; yields a function that tells whether
    one arrived. For a step that must not be cut half-way and is undone after it, in its own ``try``:
    starting a compiler, whose process must be known before a KeyboardInterrupt can be raised (one
    raised inside ``subprocess.Popen`` after the fork left the compiler running, its pid lost)."""
    guards = [g for g in _ACTIVE if g.mode == "raise"]
    before = [g.signum for g in guards]
    for guard in guards:
        guard.mode = "defer"
    try:
        yield lambda: any(g.signum is not None and g.signum != b for g, b in zip(guards, before))
    finally:
        for guard in guards:
            guard.mode = "raise"


def acknowledge() -> None:
    """Say that a KeyboardInterrupt was caught on purpose, by code that goes on to return what it has
    (a lap solve that keeps its last finished pass): the active guard does not raise it a second time.

    Call it first in the ``except KeyboardInterrupt`` block (calls into this module are the only ones
    the guard's hook lets through). Without a guard it does nothing; another profiler is left alone.
    """
    if sys.getprofile() is SignalGuard._profile:
        sys.setprofile(None)
    for guard in _ACTIVE:
        guard.pending = False


class SignalGuard:
    """SIGINT/SIGTERM handler with the modes of the module docstring (initially ``raise``)."""

    def __init__(self, mode: str = "raise", *, hook: bool = True) -> None:
        self.signum: int | None = None
        self.mode = mode
        #: use the profile hook in ``raise`` mode (off: raise from the handler only, like Python's own
        #: SIGINT handler, for code whose ``except KeyboardInterrupt`` cleans up without calling caught())
        self.hook = hook
        #: a signal arrived in ``raise`` mode and no handler has called :meth:`caught` yet
        self.pending = False
        self._old: dict[int, Any] = {}

    def __enter__(self) -> SignalGuard:
        if threading.current_thread() is threading.main_thread():
            self._old = {s: signal.signal(s, self._handler) for s in SIGNALS}
            _ACTIVE.append(self)
        return self

    def __exit__(self, *exc: object) -> None:
        sys.setprofile(None)
        if self in _ACTIVE:
            _ACTIVE.remove(self)
        for s, h in self._old.items():
            signal.signal(s, h)
        self._old = {}

    def set_mode(self, mode: str) -> None:
        """Switch to ``raise``, ``flag`` or ``defer``.

        Raises KeyboardInterrupt instead while a set-up signal is pending (its first
        KeyboardInterrupt was swallowed, e.g. by CasADi turning it into a RuntimeError).
        """
        if mode not in MODES:
            raise ValueError(f"unknown mode {mode!r}")
        if self.pending:
            raise KeyboardInterrupt
        self.mode = mode
        sys.setprofile(None)

    def stopped(self) -> bool:
        """True once SIGINT or SIGTERM has arrived."""
        return self.signum is not None

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name if self.signum is not None else ""

    def _handler(self, signum: int, frame: Any) -> None:
        self.signum = signum
        if self.mode == "raise":
            if self.hook:
                self.pending = True
                sys.setprofile(self._profile)
            raise KeyboardInterrupt

    def caught(self) -> None:
        """Call first in the ``except KeyboardInterrupt`` of the command: no second raise, then defer."""
        self.pending = False
        self.set_mode("defer")

    @staticmethod
    def _profile(frame: Any, event: str, arg: Any) -> None:
        # not for calls into this module: the command's handler calls caught() and __exit__ without a second raise
        if event in ("call", "c_call") and frame.f_code.co_filename != __file__:
            sys.setprofile(None)
            raise KeyboardInterrupt
