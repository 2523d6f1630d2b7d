"""LIGGGHTS as its own process, driven through its stdin; data through files.

* Commands go to the stdin of ``stdbuf -oL liggghts -log LOG`` (stdbuf: LIGGGHTS
  writes its screen output through C stdio, which is block-buffered on a pipe,
  so without it the handshake line would sit in LIGGGHTS's buffer).
  Every batch ends with ``print "SEDFLOW_SYNC <n> <step> <dt>"``; stdout is read
  until that line (select() with a deadline, never sleeping), any ``ERROR`` line
  or end of stdout raises DEMError.
* Particle data: ``dump sedflow_dump all custom ... workdir/dem_*.bin`` (binary,
  full doubles), written at the end of every advance: its interval is the
  equal-style variable ``step+v_sedflow_dn`` (dump_modify every v_...), so the
  dump lands on the last step of each run even when the user script ended at a
  step that is not a multiple of N. Read by state(), then deleted.
* Forces: three atom-style ``atomfile`` variables, each reading a named pipe
  (FIFO) in workdir. set_forces() queues one block (``count`` then ``id value``
  lines, values as C99 hex floats = exact round trip through atof) per
  component;
  the next batch starts with ``next sedflow_fx sedflow_fy sedflow_fz``, which
  makes LIGGGHTS read exactly that block while Python writes it (non-blocking,
  in the same select loop, so blocks larger than the pipe buffer cannot
  deadlock). ``next`` keeps the variables' indices, so ``fix addforce`` (which
  caches them in init(), skipped by ``run N pre no``) sees the new values;
  redefining the variables would apply stale forces (REFERENCE §6). A FIFO
  never grows on disk, so no roll-over is needed.
"""

from __future__ import annotations

import fcntl
import operator
import os
import select
import subprocess
import time
from pathlib import Path

import numpy as np

from sedflow.mpi import mpirun

from .base import DEMTransport, ParticleState, sorted_state
from .dump import read_binary_dump

# The external force F = a - k v at every DEM step: fix addforce of atom-style variables
# of the atomfile variables a (3 components) and k
FORCE_CMDS = [*(f"variable sedflow_f{c} atom v_sedflow_a{c}-v_sedflow_k*v{c}" for c in "xyz"),
              "fix sedflow_addforce all addforce v_sedflow_fx v_sedflow_fy v_sedflow_fz"]
DUMP_COLUMNS = "id type x y z vx vy vz omegax omegay omegaz radius"
F_SETPIPE_SZ = 1031  # Linux fcntl: enlarge the FIFO buffer (fewer wake-ups)
# atomfile variables read from FIFOs: the force a (3 components) and the drag k
_COMPONENTS = ("sedflow_ax", "sedflow_ay", "sedflow_az", "sedflow_k")


class FilesTransport(DEMTransport):
    name = "files"

    def __init__(
        self,
        input_script,
        workdir,
        log_path,
        timeout=600.0,
        steps_per_exchange=20,
        setup_each_advance=False,
        executable: str = "liggghts",
        ranks: int = 1,
    ):
        super().__init__(input_script, workdir, log_path, timeout, steps_per_exchange, setup_each_advance)
        self.executable, self.ranks = executable, ranks
        self._proc: subprocess.Popen | None = None
        self._fifos: dict[str, int] = {}  # variable name -> writer fd
        self._pending_forces: dict[int, bytes] | None = None
        self._id_prefix: tuple[np.ndarray, list[str]] | None = None
        self._nsync = 0
        self._count_loop_time = False
        self._dn = self.steps_per_exchange  # current value of v_sedflow_dn
        self._tail: list[str] = []  # last lines of stdout, for error messages
        self.step = -1
        self.dt = float("nan")

    # -- process and handshake -------------------------------------------------
    def _dump_path(self, step: int) -> Path:
        return self.workdir / f"dem_{step}.bin"

    def start(self) -> None:
        for var in _COMPONENTS:
            path = self.workdir / f"{var}.fifo"
            path.unlink(missing_ok=True)
            os.mkfifo(path)
            # O_RDWR: opening never blocks and LIGGGHTS's fopen(path, "r") finds a
            # writer; O_NONBLOCK: writes are driven by the select loop.
            fd = os.open(path, os.O_RDWR | os.O_NONBLOCK)
            try:
                fcntl.fcntl(fd, F_SETPIPE_SZ, 1 << 20)
            except OSError:
                pass  # keep the default size; the select loop copes
            os.write(fd, b"0\n")  # initial set: no atoms listed = zero force
            self._fifos[var] = fd
        for old in self.workdir.glob("dem_*.bin"):
            old.unlink()
        cmd = ["stdbuf", "-oL", self.executable, "-log", str(self.log_path)]
        if self.ranks > 1:
            # mpirun hands stdin to rank 0, which reads the input (and the atomfile FIFOs)
            # and broadcasts it; dumps are gathered into one file (a chunk per rank)
            cmd = [*mpirun(self.ranks), *cmd]
        self._proc = subprocess.Popen(
            cmd,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            cwd=self.workdir,
        )
        os.set_blocking(self._proc.stdin.fileno(), False)
        self._buf = b""
        self._batch([f"include {self.input_script}"], sync_vars=False)
        self._count_loop_time = True
        cmds = [f"variable {v} atomfile {self.workdir / (v + '.fifo')}" for v in _COMPONENTS]
        cmds += [
            *FORCE_CMDS,
            # output only from here on: these do not change the physics
            "variable sedflow_step equal step",
            "variable sedflow_dt equal dt",
            f"variable sedflow_dn equal {self._dn}",
            "variable sedflow_next equal step+v_sedflow_dn",
            f"dump sedflow_dump all custom {self._dn} {self.workdir}/dem_*.bin {DUMP_COLUMNS}",
            "dump_modify sedflow_dump every v_sedflow_next first yes",
            "run 0",
        ]
        self._batch(cmds)

    def _batch(self, cmds: list[str], sync_vars: bool = True) -> None:
        """Send commands + sync marker; wait for the marker (or error/timeout)."""
        if self._proc is None:
            raise self.error("LIGGGHTS is not running (start() not called or closed)")
        writes: dict[int, bytes] = {}
        if self._pending_forces is not None:
            cmds = ["next " + " ".join(_COMPONENTS)] + list(cmds)
            writes.update(self._pending_forces)
            self._pending_forces = None
        self._nsync += 1
        marker = f"SEDFLOW_SYNC {self._nsync}"
        extra = " ${sedflow_step} ${sedflow_dt}" if sync_vars else ""
        text = "\n".join(cmds) + f'\nprint "{marker}{extra}"\n'
        writes[self._proc.stdin.fileno()] = text.encode()
        views = {fd: memoryview(b) for fd, b in writes.items()}
        out = self._proc.stdout.fileno()
        deadline = time.monotonic() + self.timeout
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                self._kill()
                raise self.error(f"no answer within {self.timeout} s to: {cmds[:3]}…")
            wfds = [fd for fd, v in views.items() if len(v)]
            # wake up at least every 5 s to check the process is still alive
            r, w, _ = select.select([out], wfds, [], min(remaining, 5.0))
            for fd in w:
                try:
                    k = os.write(fd, views[fd][: 1 << 16])
                    views[fd] = views[fd][k:]
                except BlockingIOError:
                    pass
                except BrokenPipeError:
                    views[fd] = views[fd][:0]  # dead reader: reported via stdout EOF
            if r:
                data = os.read(out, 1 << 16)
                if not data:
                    self._proc.wait()
                    rc, self._proc = self._proc.returncode, None
                    raise self.error(f"LIGGGHTS exited (code {rc}); last output: {' | '.join(self._tail)}")
                self._buf += data
                *lines, self._buf = self._buf.split(b"\n")
                for raw in lines:
                    if self._line(raw.decode(errors="replace"), marker):
                        return
            elif self._proc.poll() is not None:
                rc, self._proc = self._proc.returncode, None
                raise self.error(f"LIGGGHTS exited (code {rc}); last output: {' | '.join(self._tail)}")

    def _line(self, line: str, marker: str) -> bool:
        """Handle one stdout line; True when it is the awaited marker."""
        self._tail = (self._tail + [line])[-5:]
        if line.startswith("ERROR"):
            self._kill()
            raise self.error(f"LIGGGHTS reported: {line.strip()}")
        if self._count_loop_time and line.startswith("Loop time of "):
            self.compute_seconds += float(line.split()[3])
        if line == marker or line.startswith(marker + " "):
            parts = line.split()
            if len(parts) == 4:
                self.step, self.dt = int(float(parts[2])), float(parts[3])
            return True
        return False

    def _kill(self) -> None:
        if self._proc is not None and self._proc.poll() is None:
            self._proc.kill()
            self._proc.wait()
        self._proc = None

    # -- interface -------------------------------------------------------------
    def state(self) -> ParticleState:
        path = self._dump_path(self.step)
        if not path.exists():
            # no periodic dump at this step (e.g. after command("run 7")): ask for one
            self._batch([f"write_dump all custom {path} {DUMP_COLUMNS}"])
        snaps = read_binary_dump(path)
        path.unlink()
        if len(snaps) != 1 or snaps[0].step != self.step:
            raise self.error(f"{path}: expected one snapshot of step {self.step}")
        d = snaps[0].data
        st = sorted_state(d[:, 0].astype(np.int64), d[:, 1].astype(np.int32), d[:, 2:5], d[:, 5:8],
                          d[:, 8:11], d[:, 11], self.step, self.dt)
        return self.check_state(st)

    def set_forces(self, ids, forces, drag=None) -> None:
        ids, forces, drag = self.check_forces(ids, forces, drag)
        values = np.column_stack([forces, drag])
        # "id " prefixes are reused while the particle set does not change
        if self._id_prefix is None or not np.array_equal(self._id_prefix[0], ids):
            self._id_prefix = (ids.copy(), [f"{i} " for i in ids.tolist()])
        pre = self._id_prefix[1]
        head = f"{len(ids)}\n"
        # float.hex: exact, and ~2x faster to format than repr (shortest decimal);
        # LIGGGHTS parses values with atof(), which reads C99 hex floats exactly.
        self._pending_forces = {
            self._fifos[var]: (head + "\n".join(map(operator.add, pre, map(float.hex, values[:, k].tolist())))
                               + "\n").encode()
            for k, var in enumerate(_COMPONENTS)
        }

    def advance(self, nsteps: int) -> None:
        cmds = []
        self._dump_path(self.step).unlink(missing_ok=True)  # unread snapshot
        if nsteps != self._dn:  # keep the dump on the last step of this run
            self._dn = int(nsteps)
            cmds.append(f"variable sedflow_dn equal {self._dn}")
        cmds.append(self.advance_command(nsteps))
        self._batch(cmds)

    def command(self, cmd: str) -> None:
        self._batch([cmd])

    def close(self) -> None:
        if self._proc is not None:
            try:
                self._proc.stdin.close()  # EOF on stdin: LIGGGHTS ends normally
                self._proc.wait(timeout=min(self.timeout, 30.0))
            except (subprocess.TimeoutExpired, OSError):
                pass
            self._kill()
        for var, fd in self._fifos.items():
            os.close(fd)
            (self.workdir / f"{var}.fifo").unlink(missing_ok=True)
        self._fifos = {}
        self._dump_path(self.step).unlink(missing_ok=True)
