"""Hostile use of the command line: output paths that cannot be written, pipes closed early,
damaged stores, unreachable schedulers, two runs on one store. Every such run ends with one
line on stderr that names what is wrong and exit status 2 (a closed pipe: quietly, status
141 as for SIGPIPE), never a traceback. Each command runs in a child process, as a user runs it.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

import strict_json

DATA = Path(__file__).parent / "data" / "grasps"
VALID = DATA / "paper" / "N+1_2finger.json"
SMALL = VALID


def tgq(*args, timeout=300):
    p = subprocess.run([sys.executable, "-P", "-m", "tgq.cli", *map(str, args)], capture_output=True, text=True,
                       timeout=timeout, errors="backslashreplace")
    return p.returncode, p.stdout, p.stderr


def assert_one_line(rc, err, *names):
    """Status 2, one line `tgq: error: ...` naming each of ``names``, no traceback."""
    assert rc == 2, (rc, err)
    assert "Traceback" not in err, err
    assert err.startswith("tgq: error: ") and err.endswith("\n") and err.count("\n") == 1, err
    for name in names:
        assert str(name) in err, (name, err)


@pytest.fixture
def unwritable(tmp_path):
    """A directory nobody here may create files in: /sys for root, else a mode-0500 one."""
    if os.geteuid() == 0:
        probe = Path("/sys/tgq-unwritable-probe")
        try:
            probe.mkdir()
        except OSError:
            return Path("/sys")
        probe.rmdir()
        pytest.skip("no directory is unwritable for root here")
    d = tmp_path / "locked"
    d.mkdir(mode=0o500)
    return d


# ----------------------------------------------------------------------------- optimize --out

OPTIMIZE = ("optimize", "--case", "N+1/2", "--params", "tension1", "--evaluations", "10")


def test_optimize_out_an_existing_file(tmp_path):
    f = tmp_path / "taken"
    f.write_text("x")
    rc, _, err = tgq(*OPTIMIZE, "--out", f)
    assert_one_line(rc, err, "--out", f)


def test_optimize_out_under_a_file(tmp_path):
    f = tmp_path / "taken"
    f.write_text("x")
    rc, _, err = tgq(*OPTIMIZE, "--out", f / "run")
    assert_one_line(rc, err, "--out", f / "run", "Not a directory")


def test_optimize_out_unwritable(unwritable):
    rc, _, err = tgq(*OPTIMIZE, "--out", unwritable / "run")
    assert_one_line(rc, err, "--out", unwritable / "run")


@pytest.mark.parametrize("content", [b"not a database at all\n" * 100, b"SQLite format 3\x00" + b"\xff" * 4000])
def test_optimize_on_a_corrupt_store(tmp_path, content):
    (tmp_path / "optimize.sqlite").write_bytes(content)
    rc, _, err = tgq(*OPTIMIZE, "--out", tmp_path)
    assert_one_line(rc, err, "store", tmp_path / "optimize.sqlite")


def test_optimize_dask_with_no_scheduler_fails_fast(tmp_path):
    import socket

    pytest.importorskip("distributed")
    with socket.socket() as s:  # a port that was free a moment ago: nothing listens there
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    started = time.monotonic()
    rc, _, err = tgq(*OPTIMIZE, "--dask", f"tcp://127.0.0.1:{port}", "--out", tmp_path)
    assert_one_line(rc, err, "dask", f"tcp://127.0.0.1:{port}", "scheduler")
    # distributed's own default waits 30 s; the interpreter's start and imports take a few.
    assert time.monotonic() - started < 25


def test_two_optimize_runs_on_one_store(tmp_path):
    """Both share the one study: the second replays what the first stored, neither breaks."""
    cmd = [sys.executable, "-P", "-m", "tgq.cli", *OPTIMIZE, "--out", str(tmp_path)]
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    outs = [p.communicate(timeout=300) for p in procs]
    for p, (out, err) in zip(procs, outs):
        assert p.returncode == 0, err
        assert "Traceback" not in err
    from tgq.store import StudyStore

    with StudyStore(tmp_path / "optimize.sqlite") as db:
        assert len(db.studies()) == 1


# ----------------------------------------------------------------------------- plot -o

def test_plot_without_suffix_prints_the_file_it_writes(tmp_path):
    pytest.importorskip("matplotlib")
    rc, out, err = tgq("plot", SMALL, "-o", tmp_path / "figure")
    assert rc == 0, err
    assert out == f"{tmp_path / 'figure.png'}\n"
    assert (tmp_path / "figure.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not (tmp_path / "figure").exists()


def test_plot_into_a_directory(tmp_path):
    pytest.importorskip("matplotlib")
    d = tmp_path / "figs.png"
    d.mkdir()
    rc, _, err = tgq("plot", SMALL, "-o", d)
    assert_one_line(rc, err, "-o", d, "directory")
    assert list(d.iterdir()) == []


@pytest.mark.parametrize("where", ["under_a_file", "unwritable"])
def test_plot_where_nothing_can_be_written(tmp_path, unwritable, where):
    pytest.importorskip("matplotlib")
    f = tmp_path / "taken"
    f.write_text("x")
    target = f / "fig.png" if where == "under_a_file" else unwritable / "fig.png"
    rc, _, err = tgq("plot", SMALL, "-o", target)
    assert_one_line(rc, err, "-o", target)


# ----------------------------------------------------------------------------- closed pipes

@pytest.mark.parametrize("args", [("quality",) + (SMALL,) * 40, ("quality", "--json") + (SMALL,) * 40,
                                  ("verify", "--timeout", "5", SMALL)])
def test_a_reader_that_closes_the_pipe_stops_the_command_quietly(args):
    p = subprocess.Popen([sys.executable, "-P", "-m", "tgq.cli", *map(str, args)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE)
    p.stdout.close()  # as `| head` does once it has its lines
    err = p.stderr.read().decode()
    assert p.wait(timeout=300) == 141, err
    assert err == ""


# ----------------------------------------------------------------------------- strict JSON

def _subnormal_friction(tmp_path):
    d = json.loads(SMALL.read_text())
    d["contacts"][0]["friction"] = 5e-324
    path = tmp_path / "subnormal.json"
    path.write_text(json.dumps(d))
    return path


def test_float_quality_with_a_subnormal_friction_refers_to_exact(tmp_path):
    # Float cannot resolve a pyramid that thin: one line, status 2, and the way out.
    path = _subnormal_friction(tmp_path)
    rc, out, err = tgq("quality", "--json", path)
    assert rc == 2 and err.count("\n") == 1, (rc, out, err)
    assert f"{path}: contacts[0].friction:" in err and "certified=True or exact" in err, err


@pytest.mark.parametrize("mode", [("--exact",), ("--certified",)])
def test_quality_json_is_strict_with_a_subnormal_friction(tmp_path, mode):
    rc, out, err = tgq("quality", *mode, "--json", _subnormal_friction(tmp_path))
    assert rc == 0, err
    d = strict_json.loads(out)
    facet = d.get("binding_facet")
    if facet is not None:
        assert len(facet["normal"]) == 6
    if "--certified" in mode:
        assert d["float_quality"] is None or d["float_quality"] >= 0


# ----------------------------------------------------------------------------- numbers beyond double

@pytest.mark.parametrize("literal,shown", [("1e309", "1e309"), ("1" + "0" * 399, "(400 characters)")])
def test_a_number_beyond_the_double_range_is_named_where_it_stands(tmp_path, literal, shown):
    text = SMALL.read_text()
    d = json.loads(text)
    d["fingers"][0]["max_tensions"][1] = 987654.5
    path = tmp_path / "overflow.json"
    path.write_text(json.dumps(d, indent=2).replace("987654.5", literal))
    rc, _, err = tgq("quality", path)
    assert_one_line(rc, err, path, "fingers[0].max_tensions[1]: expected a finite number", shown, "line ",
                    "column ")
    assert len(err) < 200 + len(str(path))


# ----------------------------------------------------------------------------- paper -o

def test_paper_out_an_existing_file(tmp_path):
    f = tmp_path / "taken"
    f.write_text("x")
    rc, _, err = tgq("paper", "--quick", "--no-progress", "-o", f)
    assert_one_line(rc, err, "--out", f)
    assert f.read_text() == "x"
