"""SIGTERM and SIGHUP (what batch schedulers and cluster managers send before killing a
job) handled like Ctrl-C: the render loop stops, the partial image (and a final
checkpoint) is written, and the process exits with 128 + the signal's number.

    with mltcl.stop_on_signals() as caught:
        result = mltcl.render(scene, spp=4096, return_result=True)
    if caught.signal: ...          # "SIGTERM" / "SIGHUP"; result.interrupted is True

Python runs signal handlers in the main thread only, between bytecodes: the render loop
waits on its device threads with a timeout, so a signal is seen within a fraction of a
second. Within the block Ctrl-C (SIGINT) is handled here too, so that a signal arriving in
a :func:`critical` section (a merge of a unit into the film, a chain launch and its
bookkeeping, a checkpoint) is raised only when the section ends: the state written to
the image and the checkpoint is always consistent.
"""
from __future__ import annotations

import signal
import threading
from contextlib import contextmanager
from typing import Optional

#: the signals handled like Ctrl-C (SIGHUP does not exist on Windows)
STOP_SIGNALS = tuple(getattr(signal, n) for n in ("SIGTERM", "SIGHUP") if hasattr(signal, n))


class Stopped(KeyboardInterrupt):
    """Raised in the main thread when a stop signal arrives (a KeyboardInterrupt, so every
    place that handles Ctrl-C handles it the same way)."""

    def __init__(self, signum: int):
        self.signum = int(signum)
        self.signal = signal.Signals(signum).name
        super().__init__(self.signal)


class Caught:
    """What :func:`stop_on_signals` saw: ``signal`` is the first stop signal's name (None
    if none came), ``exit_code`` the conventional 128 + its number (130 for Ctrl-C)."""

    def __init__(self):
        self.signal: Optional[str] = None
        self.signum: Optional[int] = None

    @property
    def exit_code(self) -> int:
        return 128 + (self.signum if self.signum is not None else int(signal.SIGINT))


_pending: list = []          # a signal that came inside a critical section
_depth = [0]                 # nesting of critical sections (main thread only)


def _raise(signum: int):
    if signum == signal.SIGINT:
        raise KeyboardInterrupt
    raise Stopped(signum)


@contextmanager
def critical():
    """A section a stop signal must not split (when stop_on_signals is active): the
    signal is raised when the outermost section ends."""
    main = threading.current_thread() is threading.main_thread()
    if main:
        _depth[0] += 1
    try:
        yield
    finally:
        if main:
            _depth[0] -= 1
            if _depth[0] == 0 and _pending:
                _raise(_pending.pop())


@contextmanager
def stop_on_signals():
    """Within the block, SIGTERM and SIGHUP raise :class:`Stopped` (a KeyboardInterrupt)
    in the main thread; the previous handlers are restored afterwards. Outside the main
    thread (where Python cannot install handlers) the block runs unchanged."""
    caught = Caught()
    if threading.current_thread() is not threading.main_thread():
        yield caught
        return

    def handler(signum, frame):
        if caught.signum is not None:
            # a second SIGTERM / SIGHUP while the lanes finish and the image is written: keep
            # going; a second Ctrl-C: stop waiting for the units in flight
            if signum == signal.SIGINT and _depth[0] == 0:
                raise KeyboardInterrupt
            return
        caught.signum = int(signum)
        if signum != signal.SIGINT:
            caught.signal = signal.Signals(signum).name
        if _depth[0] > 0:
            _pending[:] = [signum]
            return
        _raise(signum)

    previous = {s: signal.signal(s, handler) for s in STOP_SIGNALS + (signal.SIGINT,)}
    try:
        yield caught
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
