"""How a coupled run reports a failure to the process that supervises it.

The exchange loop runs in a child process (see driver.run_case). Whatever ends it,
an exception or a hard exit from inside a solver library, the parent must say which
solver failed and where its log is: the child writes that to the file named by
$SEDFLOW_FAILURE_FILE before it goes.
"""
from __future__ import annotations

import json
import os
import sys
import threading
import time
from contextlib import contextmanager

ENV = "SEDFLOW_FAILURE_FILE"


def die_with_parent() -> None:
    """SIGKILL this process when its parent dies, however it dies (Linux
    PR_SET_PDEATHSIG); its solvers then see EOF on their pipes and exit."""
    import ctypes
    import signal
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)


def reserve(path) -> str:
    """The file the supervisor fills with blanks before the run (`reserve_file`), which
    `report` overwrites in place and renames to `path`: on a full disk a new file could
    not be written (the tester's empty failure.json)."""
    return os.path.join(os.path.dirname(path), "." + os.path.basename(path) + ".reserve")


def reserve_file(path, size: int = 8192) -> None:
    with open(reserve(path), "w") as fh:
        fh.write(" " * size)
        fh.flush()
        os.fsync(fh.fileno())


def report(kind: str, message: str) -> None:
    """To the supervisor's failure file if there is one (it tells the user), else stderr."""
    path = os.environ.get(ENV)
    text = json.dumps({"type": kind, "message": message})
    if path:
        try:
            spare = reserve(path)
            if os.path.exists(spare):
                with open(spare, "r+") as fh:
                    fh.write(text)
                    fh.truncate()
                os.replace(spare, path)
            else:
                with open(path, "w") as fh:
                    fh.write(text)
            return
        except OSError:
            pass                    # then stderr, which the user sees too
    print(f"sedflow: {kind}: {message}", file=sys.stderr, flush=True)


class Watchdog:
    """Ends the process (after reporting) when a guarded call overruns its timeout:
    a call stuck inside a C library cannot be interrupted from Python."""

    def __init__(self, timeout: float):
        self.timeout = timeout
        self._cv = threading.Condition()
        self._deadline = None
        self._message = ""
        self._stopped = False
        self._thread = threading.Thread(target=self._watch, daemon=True, name="watchdog")
        self._thread.start()

    @contextmanager
    def guard(self, message: str):
        with self._cv:
            self._deadline, self._message = time.monotonic() + self.timeout, message
            self._cv.notify()
        try:
            yield
        finally:
            with self._cv:
                self._deadline = None

    def stop(self) -> None:
        with self._cv:
            self._stopped = True
            self._cv.notify()

    def _watch(self) -> None:
        with self._cv:
            while not self._stopped:
                if self._deadline is None:
                    self._cv.wait()
                    continue
                left = self._deadline - time.monotonic()
                if left <= 0:
                    report("DEMError", self._message)
                    os._exit(3)
                self._cv.wait(left)
