"""Progress of the long phases that pycolmap runs in one C++ call: a bar fed
by counting the rows that the call writes into the run's database
(:class:`DatabaseBar`), and an elapsed-time spinner for calls that write
nothing we could count (:func:`spinner`). Both are tqdm bars, shown only when
asked (``show_progress``).

Why a child process counts the rows: pycolmap carries its own SQLite library.
Two SQLite libraries in one process do not see each other's locks (POSIX file
locks belong to the process), so a reader here could read while pycolmap
rewrites the file (we saw "database disk image is malformed"), and closing it
would drop pycolmap's locks. A read-only reader in another process is the case
SQLite's WAL journal is made for: it never blocks the writer and never changes
the file. (pycolmap puts every database it opens in WAL mode; a database that
is not, per its header, is not read while pycolmap writes it: a reader's lock
could then make pycolmap's commit fail.)
"""

from __future__ import annotations

import subprocess
import sys
import threading
from contextlib import contextmanager
from pathlib import Path
from urllib.parse import quote

from tqdm import tqdm

__all__ = ["DatabaseBar", "spinner", "POLL_INTERVAL_S"]

POLL_INTERVAL_S = 0.5

# The child: one count per line read from stdin, -1 when the database cannot be read just then.
_COUNTER = r"""
import sqlite3, sys
uri, sql = sys.argv[1], sys.argv[2]
for _ in sys.stdin:
    try:
        con = sqlite3.connect(uri, uri=True, timeout=1.0)
        try:
            n = int(con.execute(sql).fetchone()[0])
        finally:
            con.close()
    except sqlite3.Error:
        n = -1
    sys.stdout.write(f"{n}\n")
    sys.stdout.flush()
"""


class DatabaseBar:
    """A tqdm bar of the rows a pycolmap call adds to a table of ``database``.

    Use it as a context manager around the call. While the call runs, the
    rows of ``table`` are counted every ``POLL_INTERVAL_S`` seconds (from a
    child process, see the module docstring); the bar shows the rows added
    since it started, never more than ``total``. :meth:`finish` ends it at
    the count found when the call returned: if that differs from ``total``
    (an estimate), the total becomes the count, so the bar ends full and
    true.

    Parameters
    ----------
    database : str or Path
        The database the call writes.
    table : str
        ``keypoints`` (one row per image), ``matches`` or
        ``two_view_geometries`` (one row per pair).
    total : int
        The rows the call is expected to add.
    desc, unit : str
        The bar's label and unit.
    show : bool
        Show the bar; when False nothing is counted or started.

    Attributes
    ----------
    shown : list of (int, int)
        Every ``(n, total)`` the bar showed, in order.
    """

    def __init__(self, database, table: str, total: int, desc: str, unit: str, show: bool):
        if table not in ("keypoints", "matches", "two_view_geometries"):
            raise ValueError(f"table must be keypoints, matches or two_view_geometries, got {table!r}")
        self.database, self.table, self.show = Path(database), table, show
        self.bar = tqdm(total=max(int(total), 0), desc=desc, unit=unit, disable=not show, leave=False)
        self.shown: list[tuple[int, int]] = []
        self._child = None
        self._thread = None
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._start = 0

    def __enter__(self) -> "DatabaseBar":
        if self.show and _in_wal_mode(self.database):
            uri = f"file:{quote(str(self.database.resolve()))}?mode=ro"
            try:
                self._child = subprocess.Popen([sys.executable, "-I", "-c", _COUNTER, uri,
                                                f"SELECT count(*) FROM {self.table}"],
                                               stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
            except OSError:  # no interpreter to start (embedded Python): a bar without counts
                return self
            self._start = max(self._count(), 0)
            self._thread = threading.Thread(target=self._poll, name="radialinit-progress", daemon=True)
            self._thread.start()
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
        if self.show and exc_type is None:
            final = self._count() if self._child is not None else -1
            self.finish(final - self._start if final >= 0 else self.bar.total)  # done: all of it, if unread
        self._close_child()
        self.bar.close()

    def _count(self) -> int:
        """Rows of the table now (-1: not readable, or the child is gone)."""
        try:
            self._child.stdin.write("\n")
            self._child.stdin.flush()
            return int(self._child.stdout.readline() or -1)
        except (OSError, ValueError):
            return -1

    def _poll(self) -> None:
        while not self._stop.wait(POLL_INTERVAL_S):
            n = self._count()
            if n >= 0:
                self.update_to(n - self._start)
            else:
                with self._lock:
                    self.bar.refresh()  # the elapsed time moves on

    def update_to(self, n: int) -> None:
        """Show ``n`` rows added (clipped to the total)."""
        with self._lock:
            self.bar.n = min(max(int(n), 0), self.bar.total)
            self.bar.refresh()
            self.shown.append((self.bar.n, self.bar.total))

    def finish(self, n: int) -> None:
        """End at ``n`` rows added: the total becomes ``n`` if it was another estimate."""
        with self._lock:
            self.bar.total = max(int(n), 0)
        self.update_to(n)

    def _close_child(self) -> None:
        if self._child is None:
            return
        try:
            self._child.stdin.close()  # the child ends at the end of its input
            self._child.wait(timeout=5)
        except (OSError, subprocess.TimeoutExpired):
            self._child.kill()
            self._child.wait()
        self._child.stdout.close()
        self._child = None


def _in_wal_mode(database: Path) -> bool:
    """Whether the SQLite header says WAL (bytes 18 and 19 are 2), read without SQLite."""
    try:
        with open(database, "rb") as f:
            header = f.read(20)
    except OSError:
        return False
    return len(header) == 20 and header[18] == 2 and header[19] == 2


@contextmanager
def spinner(desc: str, show: bool):
    """An elapsed-time line (``desc: 00:12``) while the block runs, refreshed
    every ``POLL_INTERVAL_S`` seconds, for a call that reports nothing."""
    bar = tqdm(total=None, desc=desc, bar_format="{desc}: {elapsed}", disable=not show, leave=False)
    stop = threading.Event()

    def tick():
        while not stop.wait(POLL_INTERVAL_S):
            bar.refresh()

    thread = threading.Thread(target=tick, name="radialinit-spinner", daemon=True)
    if show:
        thread.start()
    try:
        yield bar
    finally:
        stop.set()
        if show:
            thread.join()
        bar.close()
