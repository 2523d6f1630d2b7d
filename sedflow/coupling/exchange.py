"""File exchange with the OpenFOAM solver: binary arrays written atomically, and a
line handshake over two named pipes (blocking reads with a timeout, no polling loop).

Binary files: two little-endian int64 (MAGIC, ncells), then float64 arrays, each
contiguous, cells in OpenFOAM order, vectors row-major.
"""
from __future__ import annotations

import os
import re
import select
import subprocess
import time
from pathlib import Path

import numpy as np

__all__ = ["LineChannel", "MAGIC", "SolverError", "last_words", "read_arrays", "write_arrays"]

MAGIC = 0x5345444657


class SolverError(RuntimeError):
    """A solver died, hung or produced NaN; the message names it and its log."""


def write_arrays(path: Path, ncells: int, arrays: list[np.ndarray]) -> None:
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as fh:
        fh.write(np.array([MAGIC, ncells], dtype="<i8").tobytes())
        for a in arrays:        # from the array's own buffer (tobytes would copy it)
            fh.write(memoryview(np.ascontiguousarray(a, dtype="<f8")).cast("B"))
    os.replace(tmp, path)   # atomic: the reader never sees half a file


def read_arrays(path: Path, widths: list[int]) -> list[np.ndarray]:
    raw = np.fromfile(path, dtype="<f8")         # one read: the header is two of its words
    magic, n = (int(w) for w in raw[:2].view("<i8")) if raw.size >= 2 else (None, 0)
    if magic != MAGIC:
        raise SolverError(f"{path}: not a sedflow exchange file")
    raw = raw[2:]
    out, pos = [], 0
    for w in widths:
        a = raw[pos:pos + n * w]
        out.append(a.reshape(n, w) if w > 1 else a)
        pos += n * w
    if pos != raw.size:
        raise SolverError(f"{path}: expected {pos} values, found {raw.size}")
    return out


class LineChannel:
    """Read lines from a pipe/FIFO fd with a timeout while watching a process."""

    def __init__(self, fd: int, proc: subprocess.Popen, who: str, log: Path):
        self.fd, self.proc, self.who, self.log = fd, proc, who, log
        self._buf = b""

    def readline(self, timeout: float) -> str:
        deadline = time.monotonic() + timeout
        while b"\n" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0:
                raise SolverError(f"{self.who} did not answer within {timeout:g} s; log: {self.log}")
            # Wake at least once a second to notice a dead process (its pipe may stay open).
            ready, _, _ = select.select([self.fd], [], [], min(left, 1.0))
            if ready:
                chunk = os.read(self.fd, 65536)
                if not chunk:
                    self._dead()
                self._buf += chunk
            elif self.proc.poll() is not None:
                self._dead()
        line, self._buf = self._buf.split(b"\n", 1)
        return line.decode()

    def _dead(self):
        self.proc.poll()
        why = last_words(self.log)
        raise SolverError(f"{self.who} stopped (exit code {self.proc.returncode}"
                          f"{': ' + why if why else ''}); log: {self.log}")


def last_words(log: Path, lines: int = 400) -> str:
    """What an OpenFOAM log says about its end: a floating-point exception (with the last
    Courant number) or fatal error (its first message line) and the last time step begun."""
    try:
        with open(log, "rb") as fh:
            fh.seek(0, os.SEEK_END)
            fh.seek(max(0, fh.tell() - 200 * lines))
            tail = fh.read().decode(errors="replace").splitlines()[-lines:]
    except OSError:
        return ""
    times = [ln.split("=", 1)[1].strip() for ln in tail if ln.startswith("Time = ")]
    when = f" at Time = {times[-1]}" if times else ""
    # a log cut short (a full disk) may end inside a line: only whole ones are read
    courant = [ln.rsplit("max:", 1)[1].strip() for ln in tail if ln.startswith("Courant Number mean:")
               and re.fullmatch(r"[-+0-9.eE]+", ln.rsplit("max:", 1)[-1].strip())]
    co = f", last Courant number {float(courant[-1]):.3g}" if courant else ""
    for i, ln in enumerate(tail):
        if "Floating point exception" in ln or "sigFpe" in ln:
            return (f"floating-point exception{when}{co} (the flow blew up: check the time step "
                    "and the forcing)")
        if "FOAM FATAL" in ln:
            msg = next((m.strip() for m in tail[i + 1:] if m.strip()), "")
            return f"fatal error{when}: {msg}"
    return f"last step begun{when}" if when else ""
