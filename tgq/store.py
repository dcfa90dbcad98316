"""Persistent store of evaluation studies: Monte Carlo designs, optimiser runs (embedded SQLite).

One file holds any number of studies, one per case (e.g. ``"N+1/2"``). Each finished
design is committed as its own row, so a killed run loses only the designs that were
being evaluated, and rerunning picks up exactly the missing indices.

Schema::

    studies(id, "case", n, seed, parameter_names JSON, settings JSON, created, code_version)
    results(study, "index", params JSON, quality, force_closure, seconds, error)
        PRIMARY KEY (study, "index")

Floats go through JSON with Python's shortest round-trip repr and SQLite REAL is an IEEE
double, so what is read back is bit-for-bit what was written.
"""
from __future__ import annotations

import datetime as _dt
import json
import math
import sqlite3
import time
from dataclasses import dataclass
from typing import Iterable, List, Optional, Sequence

__all__ = ["StoreError", "StoreMismatchError", "StudyInfo", "ResultRow", "StudyStore", "code_version"]


class StoreError(ValueError):
    """The store file cannot be used: not an SQLite database, damaged, or not openable."""


class StoreMismatchError(StoreError):
    """A stored study exists under this case but was made with different settings.

    Resuming it would mix two different experiments in one table, so the store refuses.
    ``field`` names the first setting that differs; ``expected`` is what is stored and
    ``got`` what the caller asked for.
    """

    def __init__(self, case: str, field: str, expected, got):
        self.case, self.field, self.expected, self.got = case, field, expected, got
        super().__init__(
            f"study {case!r}: stored {field} is {expected!r}, this run asks for {got!r}; "
            "use another store file or start afresh (resume=False / --no-resume)"
        )


@dataclass(frozen=True)
class StudyInfo:
    """The stored identity of a study."""

    id: int
    case: str
    n: int
    seed: int
    parameter_names: List[str]
    settings: dict
    created: str
    code_version: str


@dataclass(frozen=True)
class ResultRow:
    """One evaluated design. ``quality`` is NaN when the evaluation failed (see ``error``)."""

    index: int
    params: List[float]
    quality: float
    force_closure: Optional[bool]
    seconds: float
    error: Optional[str]


_SCHEMA = """
CREATE TABLE IF NOT EXISTS studies (
    id INTEGER PRIMARY KEY,
    "case" TEXT NOT NULL UNIQUE,
    n INTEGER NOT NULL,
    seed INTEGER NOT NULL,
    parameter_names TEXT NOT NULL,
    settings TEXT NOT NULL,
    created TEXT NOT NULL,
    code_version TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS results (
    study INTEGER NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
    "index" INTEGER NOT NULL,
    params TEXT NOT NULL,
    quality REAL,
    force_closure INTEGER,
    seconds REAL NOT NULL,
    error TEXT,
    PRIMARY KEY (study, "index")
);
"""


#: seconds a connection waits for another's lock before "database is locked" is raised
_BUSY_TIMEOUT = 30.0


def _retry_locked(step, timeout: float = _BUSY_TIMEOUT):
    """``step()``, retried with growing pauses while SQLite reports the database locked, for
    up to ``timeout`` seconds; any other error, or a lock that outlasts the timeout, raises."""
    deadline = time.monotonic() + timeout
    pause = 0.001
    while True:
        try:
            return step()
        except sqlite3.OperationalError as exc:
            if "locked" not in str(exc) or time.monotonic() + pause > deadline:
                raise
            time.sleep(pause)
            pause = min(2 * pause, 0.1)


class StudyStore:
    """A study database file. Use as a context manager or call :meth:`close`.

    Only one process should write (the one that runs the study); any number may read
    concurrently, which WAL mode allows without blocking the writer.
    """

    def __init__(self, path):
        self.path = str(path)
        self._db = None
        try:
            self._open()
        except sqlite3.DatabaseError as exc:
            if self._db is not None:
                self._db.close()
            raise StoreError(f"store: expected a tgq study store (an SQLite file) at {self.path!r}, "
                             f"got one SQLite cannot use ({exc})") from None

    def _open(self) -> None:
        # A generous busy timeout: readers polling progress may briefly hold locks.
        self._db = sqlite3.connect(self.path, timeout=_BUSY_TIMEOUT, isolation_level=None)
        # Switching a new file to WAL takes an exclusive lock, and SQLite answers "database
        # is locked" at once, without waiting out the busy timeout, when two connections
        # would otherwise deadlock on it: `tgq paper`'s optimisation workers opening one
        # fresh store together hit that in about 1 of 40 starts of six openers. Those
        # steps are retried until the same timeout.
        _retry_locked(lambda: self._db.execute("PRAGMA journal_mode=WAL"))
        # NORMAL in WAL mode survives a process crash (only an OS crash may drop the
        # last commits), and keeps one commit per design cheap.
        self._db.execute("PRAGMA synchronous=NORMAL")
        self._db.execute("PRAGMA foreign_keys=ON")
        _retry_locked(lambda: self._db.executescript(_SCHEMA))

    def close(self) -> None:
        """Close the connection; committed rows are already on disk."""
        self._db.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # --- studies -------------------------------------------------------------------

    def get_study(self, case: str) -> Optional[StudyInfo]:
        """The stored study of ``case``, or None."""
        row = self._db.execute(
            'SELECT id, "case", n, seed, parameter_names, settings, created, code_version '
            'FROM studies WHERE "case" = ?',
            (case,),
        ).fetchone()
        if row is None:
            return None
        return StudyInfo(row[0], row[1], row[2], row[3], json.loads(row[4]), json.loads(row[5]),
                         row[6], row[7])

    def open_study(self, case: str, n: int, seed: int, parameter_names: Sequence[str],
                   settings: Optional[dict] = None, code_version: str = "unknown") -> StudyInfo:
        """Create the study of ``case`` or return the stored one if its settings agree.

        Raises :class:`StoreMismatchError` when a study of ``case`` exists with a different
        n, seed, parameter list, settings or code version.
        """
        n, seed = int(n), int(seed)
        if n < 0:
            raise ValueError(f"n: expected a count >= 0, got {n}")
        names = [str(x) for x in parameter_names]
        # Normalise through JSON so tuples vs lists and key order compare equal.
        settings = json.loads(json.dumps(settings or {}, sort_keys=True))
        # The look-up and the insert are one write transaction: two runs opening one new
        # study together would otherwise both find none and the second insert would break
        # the UNIQUE constraint on "case".
        _retry_locked(lambda: self._db.execute("BEGIN IMMEDIATE"))
        try:
            stored = self.get_study(case)
            if stored is None:
                created = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
                self._db.execute(
                    'INSERT INTO studies ("case", n, seed, parameter_names, settings, created, '
                    "code_version) VALUES (?, ?, ?, ?, ?, ?, ?)",
                    (case, n, seed, json.dumps(names), json.dumps(settings, sort_keys=True),
                     created, code_version),
                )
                stored = self.get_study(case)
                self._db.execute("COMMIT")
                return stored
            self._db.execute("COMMIT")
        except BaseException:
            self._db.execute("ROLLBACK")
            raise
        for field, want in (("n", n), ("seed", seed), ("parameter_names", names),
                            ("settings", settings), ("code_version", code_version)):
            have = getattr(stored, field)
            if have != want:
                raise StoreMismatchError(case, field, have, want)
        return stored

    def delete_study(self, case: str) -> None:
        """Remove the study of ``case`` and all its results (no error if absent)."""
        with self._db:
            self._db.execute("BEGIN")
            self._db.execute(
                'DELETE FROM results WHERE study IN (SELECT id FROM studies WHERE "case" = ?)',
                (case,))
            self._db.execute('DELETE FROM studies WHERE "case" = ?', (case,))

    # --- results -------------------------------------------------------------------

    def add_result(self, study: StudyInfo, index: int, params: Sequence[float], quality: float,
                   force_closure: Optional[bool], seconds: float,
                   error: Optional[str] = None) -> bool:
        """Commit one design's result. Returns False if that index was already stored.

        Idempotent: a second insert of the same (study, index) is ignored, so a result
        that arrives twice (e.g. a retried task) can never create a duplicate.
        """
        return self.add_results(study, [(index, params, quality, force_closure, seconds, error)]) == 1

    def add_results(self, study: StudyInfo, rows) -> int:
        """Commit the results of a chunk of designs in one transaction, each row
        ``(index, params, quality, force_closure, seconds, error)`` as for
        :meth:`add_result` (all checked before any is written). Returns how many were new."""
        values = []
        for index, params, quality, force_closure, seconds, error in rows:
            index = int(index)
            if not 0 <= index < study.n:
                raise ValueError(f"index: expected 0 <= index < {study.n}, got {index}")
            if len(params) != len(study.parameter_names):
                raise ValueError(f"params: expected {len(study.parameter_names)} numbers, "
                                 f"got {len(params)}")
            q = None if quality is None or math.isnan(quality) else float(quality)
            fc = None if force_closure is None else int(bool(force_closure))
            values.append((study.id, index, json.dumps([float(x) for x in params]), q, fc, float(seconds), error))
        added = 0
        with self._db:
            self._db.execute("BEGIN")
            for v in values:
                cur = self._db.execute(
                    'INSERT OR IGNORE INTO results (study, "index", params, quality, force_closure, '
                    "seconds, error) VALUES (?, ?, ?, ?, ?, ?, ?)", v)
                added += cur.rowcount
        return added

    def count(self, study: StudyInfo) -> int:
        """Number of designs stored for ``study``."""
        return self._db.execute("SELECT COUNT(*) FROM results WHERE study = ?",
                                (study.id,)).fetchone()[0]

    def done_indices(self, study: StudyInfo) -> List[int]:
        """Indices stored for ``study``, ascending."""
        return [r[0] for r in self._db.execute(
            'SELECT "index" FROM results WHERE study = ? ORDER BY "index"', (study.id,))]

    def missing(self, study: StudyInfo) -> List[int]:
        """Indices in ``range(study.n)`` not yet stored, ascending."""
        done = set(self.done_indices(study))
        return [i for i in range(study.n) if i not in done]

    def results(self, study: StudyInfo) -> List[ResultRow]:
        """All stored results of ``study`` in index order."""
        rows = self._db.execute(
            'SELECT "index", params, quality, force_closure, seconds, error FROM results '
            'WHERE study = ? ORDER BY "index"', (study.id,))
        return [ResultRow(i, json.loads(p), math.nan if q is None else q,
                          None if fc is None else bool(fc), s, e)
                for i, p, q, fc, s, e in rows]

    def studies(self) -> List[StudyInfo]:
        """Every study in the file, by case name."""
        cases: Iterable[str] = [r[0] for r in self._db.execute(
            'SELECT "case" FROM studies ORDER BY "case"')]
        return [self.get_study(c) for c in cases]


def code_version() -> str:
    """The tgq version recorded with each study."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("tgq")
    except PackageNotFoundError:  # running from a source tree
        from ._version import __version__

        return __version__
