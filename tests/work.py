"""A bound on work, not on time, for tests of input bounds: a loaded machine does the
same work slower, so a wall-clock limit fails at random there (issue 35)."""
import contextlib
import sys


class TooMuchWork(Exception):
    pass


@contextlib.contextmanager
def bounded_work(limit: int):
    """Fails (TooMuchWork) once the code inside has made more than `limit` Python and C
    function calls; yields a function giving the calls so far."""
    calls = 0

    def count(frame, event, arg):
        nonlocal calls
        if event in ("call", "c_call"):
            calls += 1
            if calls > limit:
                sys.setprofile(None)
                raise TooMuchWork(f"more than {limit:,} function calls")
    previous = sys.getprofile()
    sys.setprofile(count)
    try:
        yield lambda: calls
    finally:
        sys.setprofile(previous)
