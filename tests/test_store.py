"""The SQLite study store: persistence, idempotence, refusal to mix studies."""
import math
import sqlite3

import pytest

from tgq.store import StoreMismatchError, StudyStore

NAMES = ["link1", "tension1", "arm1,1"]


def open_default(db, **over):
    kw = dict(case="N+1/2", n=5, seed=7, parameter_names=NAMES, settings={"k": 1},
              code_version="1.0")
    kw.update(over)
    return db.open_study(**kw)


def test_results_survive_reopening_bit_for_bit(tmp_path):
    path = tmp_path / "s.sqlite"
    params = [0.1 + 0.2, 1 / 3, 2.0 ** -40]  # values without short decimal forms
    with StudyStore(path) as db:
        study = open_default(db)
        db.add_result(study, 3, params, math.pi, True, 0.25)
        db.add_result(study, 1, params[::-1], math.nan, None, 0.5, "ValueError: degenerate")
    with StudyStore(path) as db:
        study = open_default(db)
        rows = db.results(study)
        assert [r.index for r in rows] == [1, 3]
        assert rows[1].params == params and rows[1].quality == math.pi
        assert rows[1].force_closure is True and rows[1].error is None
        assert math.isnan(rows[0].quality) and rows[0].error == "ValueError: degenerate"
        assert db.missing(study) == [0, 2, 4]
        assert db.count(study) == 2
        assert db.studies()[0].case == "N+1/2"


def test_store_uses_wal_so_readers_do_not_block(tmp_path):
    path = tmp_path / "s.sqlite"
    with StudyStore(path) as db:
        study = open_default(db)
        db.add_result(study, 0, [1, 2, 3], 1.0, True, 0.0)
        # A second connection (another process polling progress) sees committed rows.
        other = sqlite3.connect(path)
        assert other.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
        assert other.execute("SELECT COUNT(*) FROM results").fetchone()[0] == 1
        other.close()


def test_insert_is_idempotent(tmp_path):
    with StudyStore(tmp_path / "s.sqlite") as db:
        study = open_default(db)
        assert db.add_result(study, 2, [1, 2, 3], 1.5, True, 0.1) is True
        assert db.add_result(study, 2, [9, 9, 9], 7.0, False, 0.2) is False
        rows = db.results(study)
        assert len(rows) == 1 and rows[0].quality == 1.5 and rows[0].params == [1, 2, 3]


def test_a_chunk_is_committed_whole_or_not_at_all(tmp_path):
    with StudyStore(tmp_path / "s.sqlite") as db:
        study = open_default(db)
        db.add_result(study, 1, [1, 2, 3], 1.0, True, 0.1)
        rows = [(0, [1, 2, 3], 2.0, True, 0.1, None), (1, [4, 5, 6], 9.0, False, 0.1, None),
                (4, [7, 8, 9], math.nan, None, 0.2, "ValueError: x")]
        assert db.add_results(study, rows) == 2          # index 1 was stored already
        with pytest.raises(ValueError, match="index"):
            db.add_results(study, [(2, [1, 2, 3], 1.0, True, 0.1, None), (5, [1, 2, 3], 1.0, True, 0.1, None)])
        assert [(r.index, r.quality) for r in db.results(study)][:2] == [(0, 2.0), (1, 1.0)]
        assert db.missing(study) == [2, 3]


@pytest.mark.parametrize("field,value", [
    ("n", 6), ("seed", 8), ("parameter_names", ["link1", "tension1"]),
    ("settings", {"k": 2}), ("code_version", "2.0"),
])
def test_resuming_with_other_settings_is_refused(tmp_path, field, value):
    with StudyStore(tmp_path / "s.sqlite") as db:
        open_default(db)
        with pytest.raises(StoreMismatchError) as err:
            open_default(db, **{field: value})
        assert err.value.field == field and err.value.got == value
        assert isinstance(err.value, ValueError)
        # Same settings (settings dict in another key order) are accepted.
        assert open_default(db, settings={"k": 1}).n == 5


def test_other_cases_are_independent_and_deletion_is_complete(tmp_path):
    with StudyStore(tmp_path / "s.sqlite") as db:
        a = open_default(db)
        b = open_default(db, case="2N/2", n=3, parameter_names=["x"])
        db.add_result(a, 0, [1, 2, 3], 1.0, True, 0.0)
        db.add_result(b, 0, [4], 2.0, True, 0.0)
        db.delete_study("N+1/2")
        assert db.get_study("N+1/2") is None
        assert [r.quality for r in db.results(b)] == [2.0]
        # Re-created fresh, with new settings allowed.
        a2 = open_default(db, n=9)
        assert db.missing(a2) == list(range(9))


def test_bad_rows_are_rejected(tmp_path):
    with StudyStore(tmp_path / "s.sqlite") as db:
        study = open_default(db)
        with pytest.raises(ValueError, match="index"):
            db.add_result(study, 5, [1, 2, 3], 1.0, True, 0.0)
        with pytest.raises(ValueError, match="params"):
            db.add_result(study, 0, [1, 2], 1.0, True, 0.0)
        with pytest.raises(ValueError, match="n"):
            open_default(db, case="x", n=-1)
        assert db.count(study) == 0


def _open_after(path, barrier, errors):
    barrier.wait()
    try:
        with StudyStore(path) as db:
            db.studies()
    except Exception as exc:  # reported to the parent, which asserts there were none
        errors.put(repr(exc))


def test_processes_opening_a_fresh_store_together_all_open_it(tmp_path):
    """`tgq paper`'s optimisation workers open one new store at the same moment. Six
    processes released together by a barrier, 30 times: before the WAL switch was retried,
    47 of 200 such starts had an opener fail with "database is locked"."""
    import multiprocessing

    ctx = multiprocessing.get_context("fork")
    for trial in range(30):
        path = str(tmp_path / f"s{trial}.sqlite")
        barrier, errors = ctx.Barrier(6), ctx.Queue()
        procs = [ctx.Process(target=_open_after, args=(path, barrier, errors)) for _ in range(6)]
        for p in procs:
            p.start()
        for p in procs:
            p.join(60)
        assert all(p.exitcode == 0 for p in procs)
        assert errors.empty(), errors.get()


def _open_study_after(path, barrier, errors):
    barrier.wait()
    try:
        with StudyStore(path) as db:
            open_default(db)
    except Exception as exc:  # reported to the parent, which asserts there were none
        errors.put(repr(exc))


def test_processes_opening_one_new_study_together_share_it(tmp_path):
    """Two `tgq optimize --case C --out SAME` started together both find no study of C and
    both insert one unless the look-up and the insert are one transaction (the second
    then breaks the UNIQUE constraint). Six openers released together by a barrier, 15
    times, on a store whose file already exists so that only the study is new."""
    import multiprocessing

    ctx = multiprocessing.get_context("fork")
    for trial in range(15):
        path = str(tmp_path / f"s{trial}.sqlite")
        StudyStore(path).close()
        barrier, errors = ctx.Barrier(6), ctx.Queue()
        procs = [ctx.Process(target=_open_study_after, args=(path, barrier, errors)) for _ in range(6)]
        for p in procs:
            p.start()
        for p in procs:
            p.join(60)
        assert all(p.exitcode == 0 for p in procs)
        assert errors.empty(), errors.get()
        with StudyStore(path) as db:
            assert len(db.studies()) == 1


def test_only_a_lock_is_retried_and_not_beyond_the_timeout(monkeypatch):
    from tgq import store

    calls = []

    def locked_twice():
        calls.append(1)
        if len(calls) < 3:
            raise sqlite3.OperationalError("database is locked")
        return "done"

    assert store._retry_locked(locked_twice) == "done" and len(calls) == 3

    def other():
        calls.append(1)
        raise sqlite3.OperationalError("no such table: studies")

    calls.clear()
    with pytest.raises(sqlite3.OperationalError, match="no such table"):
        store._retry_locked(other)
    assert len(calls) == 1

    def always_locked():
        raise sqlite3.OperationalError("database is locked")

    with pytest.raises(sqlite3.OperationalError, match="locked"):
        store._retry_locked(always_locked, timeout=0.05)
