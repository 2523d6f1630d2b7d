"""LIGGGHTS in-process through ctypes on Debian's libliggghts.so (serial only).

Forces: ``fix sedflow_f all property/atom sedflow_f vector yes no no 0. 0. 0.``
holds one 3-vector per atom; Python writes it in place through the pointer from
lammps_extract_fix, and ``fix addforce`` reads it through atom-style variables
``f_sedflow_f[1..3]``. State: lammps_extract_atom arrays copied into numpy.

Errors: LIGGGHTS 3.8's Error::all() ends with MPI_Finalize(); exit(1) and
Error::one() with MPI_Abort(), which would end the whole Python driver. So
libliggghts.so's GOT entries for exit, MPI_Abort and MPI_Finalize are pointed
at ctypes callbacks, and every LIGGGHTS call runs on a worker thread: on an
error the callback parks that thread for good and the caller gets DEMError
(the same way a call that exceeds ``timeout`` does). The failed LIGGGHTS
instance is abandoned (leaked), MPI stays initialised, and a new transport can
be started in the same process (it gets a fresh worker thread).

Serial only: extract_* give this rank's local atoms; with MPI each rank would
see only its own particles.
"""

from __future__ import annotations

import ctypes
import os
import queue
import struct
import threading
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from .base import ADDFORCE_CMD, DEMTransport, ParticleState, sorted_state

_LIB = None
c_dp = ctypes.POINTER(ctypes.c_double)


def _load() -> ctypes.CDLL:
    global _LIB
    if _LIB is None:
        # A singleton MPI start would fork an `orted` daemon that inherits (and keeps)
        # every open file of this process, e.g. the HDF5 record with its lock.
        os.environ.setdefault("OMPI_MCA_ess_singleton_isolated", "1")
        # libliggghts.so needs MPI symbols in the global namespace
        ctypes.CDLL("libmpi.so.40", mode=ctypes.RTLD_GLOBAL)
        lib = ctypes.CDLL("libliggghts.so", mode=ctypes.RTLD_GLOBAL)
        vp, cp = ctypes.c_void_p, ctypes.c_char_p
        lib.lammps_open_no_mpi.argtypes = [ctypes.c_int, ctypes.POINTER(cp), ctypes.POINTER(vp)]
        lib.lammps_open_no_mpi.restype = None
        lib.lammps_close.argtypes = [vp]
        lib.lammps_file.argtypes = [vp, cp]
        lib.lammps_command.argtypes = [vp, cp]
        lib.lammps_command.restype = cp
        lib.lammps_extract_global.argtypes = [vp, cp]
        lib.lammps_extract_global.restype = vp
        lib.lammps_extract_atom.argtypes = [vp, cp]
        lib.lammps_extract_atom.restype = vp
        lib.lammps_extract_fix.argtypes = [vp, cp] + [ctypes.c_int] * 4
        lib.lammps_extract_fix.restype = vp
        _trap_fatal_calls(lib)
        _LIB = lib
    return _LIB


# ---- turning LIGGGHTS's fatal exits into exceptions ---------------------------
class _Fatal(Exception):
    pass


class _Call:
    def __init__(self, fn, args):
        self.fn, self.args = fn, args
        self.done = threading.Event()
        self.result = self.exc = None


class _Worker:
    """One thread that makes every LIGGGHTS call; parked for good on a fatal error."""

    def __init__(self):
        self.q: queue.SimpleQueue = queue.SimpleQueue()
        self.current: _Call | None = None
        self.dead = False
        self.thread = threading.Thread(target=self._loop, name="liggghts", daemon=True)
        self.thread.start()
        _WORKERS[self.thread.ident] = self

    def _loop(self):
        while True:
            c = self.q.get()
            self.current = c
            try:
                c.result = c.fn(*c.args)
            except BaseException as e:  # noqa: BLE001 - handed to the caller
                c.exc = e
            c.done.set()

    def call(self, timeout: float, fn, *args):
        c = _Call(fn, args)
        self.q.put(c)
        if not c.done.wait(timeout):
            self.dead = True  # still busy inside LIGGGHTS: never use it again
            raise TimeoutError
        if c.exc is not None:
            raise c.exc
        return c.result


_WORKERS: dict[int, _Worker] = {}


def _park(what: str):
    """Called (instead of exit/MPI_Abort) on the worker thread: report, never return."""
    w = _WORKERS.get(threading.get_ident())
    if w is None or w.current is None:  # not a LIGGGHTS call of ours: really exit
        os._exit(1)
    w.dead = True
    w.current.exc = _Fatal(what)
    w.current.done.set()
    threading.Event().wait()  # park this thread forever (its LIGGGHTS is unusable)


_EXIT_CB = ctypes.CFUNCTYPE(None, ctypes.c_int)(lambda code: _park(f"LIGGGHTS called exit({code})"))
_ABORT_CB = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_int)(
    lambda comm, code: _park(f"LIGGGHTS called MPI_Abort(..., {code})") or 0)
# keep MPI alive after an error so that a new instance can start in this process
_FINALIZE_CB = ctypes.CFUNCTYPE(ctypes.c_int)(lambda: 0)


def _trap_fatal_calls(lib: ctypes.CDLL) -> None:
    """Point libliggghts.so's GOT slots for exit/MPI_Abort/MPI_Finalize at our
    callbacks (only LIGGGHTS's own calls are affected)."""
    path = next(line.split()[-1] for line in open("/proc/self/maps") if "libliggghts" in line)
    slots, value_of = _elf_got_slots(path, {"exit": _EXIT_CB, "MPI_Abort": _ABORT_CB, "MPI_Finalize": _FINALIZE_CB})
    base = ctypes.cast(lib.lammps_command, ctypes.c_void_p).value - value_of["lammps_command"]
    libc = ctypes.CDLL(None, use_errno=True)
    libc.mprotect.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_int]
    page = os.sysconf("SC_PAGE_SIZE")
    for offset, cb in slots:
        addr = base + offset
        start = addr & ~(page - 1)
        # the GOT is read-only after relocation (RELRO, BIND_NOW)
        if libc.mprotect(start, 2 * page, 0x1 | 0x2) != 0:
            raise OSError(ctypes.get_errno(), "mprotect(GOT) failed")
        ctypes.c_void_p.from_address(addr).value = ctypes.cast(cb, ctypes.c_void_p).value
        libc.mprotect(start, 2 * page, 0x1)


def _elf_got_slots(path: str, wanted: dict):
    """(GOT offset, callback) for every JUMP_SLOT/GLOB_DAT relocation of a wanted
    symbol, and the st_value of lammps_command (to find the load address)."""
    b = open(path, "rb").read()
    (shoff,) = struct.unpack_from("<Q", b, 0x28)
    shentsize, shnum, shstrndx = struct.unpack_from("<HHH", b, 0x3A)
    secs = [struct.unpack_from("<IIQQQQIIQQ", b, shoff + i * shentsize) for i in range(shnum)]

    def cstr(at):
        return b[at : b.index(b"\0", at)].decode()

    by_name = {cstr(secs[shstrndx][4] + sec[0]): sec for sec in secs}
    dynsym, dynstr = by_name[".dynsym"][4], by_name[".dynstr"][4]

    def sym(i):
        st_name, _, _, _, value, _ = struct.unpack_from("<IBBHQQ", b, dynsym + 24 * i)
        return cstr(dynstr + st_name), value

    nsym = by_name[".dynsym"][5] // 24
    value_of = {n: v for n, v in (sym(i) for i in range(nsym)) if n == "lammps_command"}
    slots = []
    for sec in (".rela.plt", ".rela.dyn"):
        if sec in by_name:
            off, size = by_name[sec][4], by_name[sec][5]
            for k in range(size // 24):
                r_off, r_info, _ = struct.unpack_from("<QQq", b, off + 24 * k)
                if r_info & 0xFFFFFFFF in (6, 7):  # R_X86_64_GLOB_DAT, R_X86_64_JUMP_SLOT
                    name = sym(r_info >> 32)[0]
                    if name in wanted:
                        slots.append((r_off, wanted[name]))
    return slots, value_of


_worker: _Worker | None = None


def _get_worker() -> _Worker:
    global _worker
    if _worker is None or _worker.dead:
        _worker = _Worker()
    return _worker


class LibraryTransport(DEMTransport):
    name = "library"

    def __init__(self, input_script, workdir, log_path, timeout=600.0, steps_per_exchange=20,
                 setup_each_advance=False):
        super().__init__(input_script, workdir, log_path, timeout, steps_per_exchange, setup_each_advance)
        self._lib = _load()
        self._h = None
        self._worker: _Worker | None = None

    # LIGGGHTS resolves relative paths (and writes its outputs) against the
    # process cwd; the files transport runs in workdir, so do the same here.
    @contextmanager
    def _in_workdir(self):
        old = os.getcwd()
        os.chdir(self.workdir)
        try:
            yield
        finally:
            os.chdir(old)

    def _call(self, what: str, fn, *args):
        """Run one LIGGGHTS call on the worker thread, in workdir."""
        if self._worker is None or self._worker.dead:
            raise self.error("LIGGGHTS is not running (not started, closed, or failed before)")

        def in_workdir():
            with self._in_workdir():
                return fn(*args)

        cwd = os.getcwd()
        try:
            return self._worker.call(self.timeout, in_workdir)
        except TimeoutError:
            self._h = None
            os.chdir(cwd)  # the stuck call will not get to restore it
            raise self.error(f"no answer within {self.timeout} s to {what!r}") from None
        except _Fatal as e:
            self._h = None
            os.chdir(cwd)  # the parked call will not get to restore it
            raise self.error(f"{e} during {what!r}; last log line: {self._last_error()}") from None

    def _last_error(self) -> str:
        try:
            lines = self.log_path.read_text(errors="replace").splitlines()
        except OSError:
            return "?"
        errs = [ln for ln in lines if ln.startswith("ERROR")]
        return (errs or lines or ["?"])[-1].strip()

    def _cmd(self, cmd: str) -> None:
        if self._h is None:
            raise self.error("LIGGGHTS is not running (not started, closed, or failed before)")
        t0 = time.perf_counter()
        self._call(cmd, self._lib.lammps_command, self._h, cmd.encode())
        if cmd.split()[:1] == ["run"]:
            self.compute_seconds += time.perf_counter() - t0

    def start(self) -> None:
        # "-screen none" would crash insertion (Region::reset_random prints to a NULL screen)
        screen = self.log_path.with_name(self.log_path.name + ".screen")
        args = [b"liggghts", b"-log", str(self.log_path).encode(), b"-screen", str(screen).encode()]
        argv = (ctypes.c_char_p * len(args))(*args)
        h = ctypes.c_void_p()
        self._worker = _get_worker()
        self._call("lammps_open_no_mpi", self._lib.lammps_open_no_mpi, len(args), argv, ctypes.byref(h))
        self._h = h
        self._call(f"input script {self.input_script}", self._lib.lammps_file, self._h,
                   str(self.input_script).encode())
        for c in (
            "fix sedflow_f all property/atom sedflow_f vector yes no no 0. 0. 0.",
            "variable sedflow_fx atom f_sedflow_f[1]",
            "variable sedflow_fy atom f_sedflow_f[2]",
            "variable sedflow_fz atom f_sedflow_f[3]",
            ADDFORCE_CMD,
            "run 0",
        ):
            self._cmd(c)

    # -- raw access to LIGGGHTS's arrays (valid until the next command) ---------
    def _nlocal(self) -> int:
        return ctypes.cast(self._lib.lammps_extract_global(self._h, b"nlocal"), ctypes.POINTER(ctypes.c_int))[0]

    def _atom(self, name: str, n: int, cols: int = 0, ctype=ctypes.c_double) -> np.ndarray:
        p = self._lib.lammps_extract_atom(self._h, name.encode())
        if not p:
            raise self.error(f"lammps_extract_atom({name!r}) returned NULL")
        return self._as_array(p, n, cols, ctype)

    @staticmethod
    def _as_array(p: int, n: int, cols: int, ctype=ctypes.c_double) -> np.ndarray:
        """View (no copy) of a LAMMPS per-atom vector (cols=0) or array (T**,
        rows contiguous as allocated by LAMMPS's memory->create/grow)."""
        if cols:
            rows = ctypes.cast(p, ctypes.POINTER(ctypes.POINTER(ctype)))
            return np.ctypeslib.as_array(rows[0], shape=(n, cols))
        return np.ctypeslib.as_array(ctypes.cast(p, ctypes.POINTER(ctype)), shape=(n,))

    def _local_ids(self, n: int) -> np.ndarray:
        return self._atom("id", n, ctype=ctypes.c_int).astype(np.int64)  # tagint = int32 here

    def _require(self):
        if self._h is None:
            raise self.error("LIGGGHTS is not running (not started, closed, or failed before)")

    def state(self) -> ParticleState:
        self._require()
        n = self._nlocal()
        if n == 0:
            e3, e = np.empty((0, 3)), np.empty(0)
            ids, typ, x, v, om, r = np.empty(0, np.int64), np.empty(0, np.int32), e3, e3, e3, e
        else:
            ids = self._local_ids(n)
            typ = self._atom("type", n, ctype=ctypes.c_int)
            x, v, om = (self._atom(k, n, 3) for k in ("x", "v", "omega"))
            r = self._atom("radius", n)
        step = ctypes.cast(self._lib.lammps_extract_global(self._h, b"ntimestep"), ctypes.POINTER(ctypes.c_int64))[0]
        dt = ctypes.cast(self._lib.lammps_extract_global(self._h, b"dt"), c_dp)[0]
        return self.check_state(sorted_state(ids, typ, x, v, om, r, step, dt))  # copies

    def set_forces(self, ids, forces) -> None:
        ids, forces = self.check_forces(ids, forces)
        self._require()
        n = self._nlocal()
        if n == 0:
            if len(ids):
                raise ValueError("forces given but there are no particles")
            return
        # Local order changes on reneighbouring: map by atom id every time.
        local = self._local_ids(n)
        order = np.argsort(local)
        pos = np.searchsorted(local, ids, sorter=order)
        pos = np.minimum(pos, n - 1)
        idx = order[pos]
        if not np.array_equal(local[idx], ids):
            raise ValueError("set_forces: unknown atom ids " + str(ids[local[idx] != ids][:10].tolist()))
        p = self._lib.lammps_extract_fix(self._h, b"sedflow_f", 1, 2, 0, 0)  # per-atom array
        if not p:
            raise self.error("lammps_extract_fix('sedflow_f') returned NULL")
        f = self._as_array(p, n, 3)
        f[:] = 0.0  # unlisted particles get zero, like the files transport
        f[idx] = forces

    def advance(self, nsteps: int) -> None:
        self._cmd(self.advance_command(nsteps))

    def command(self, cmd: str) -> None:
        self._cmd(cmd)

    def close(self) -> None:
        if self._h is not None:  # after an error the instance is left alone (half torn down)
            h, self._h = self._h, None
            self._call("lammps_close", self._lib.lammps_close, h)
