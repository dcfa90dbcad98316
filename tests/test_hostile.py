"""Hostile input: every file gets an answer or a one-line typed error, never a crash or a hang.

`tgq quality FILE` runs in a child process here, so a segfault is a failed test, not a dead
test run. The fixed cases are inputs that break a reader without limits (200,000 nested
brackets overflow a recursive parser's stack, a binary file raises a decoding traceback,
cone_edges = 2^31 - 1 takes forever); the fuzz test mutates
the repository's valid grasp files structurally (types, shapes, NaN/inf, huge and tiny
magnitudes, nesting, keys, encodings, truncation) and runs thousands of them.

Fuzz size and seed: TGQ_FUZZ_CASES (default 3000) and TGQ_FUZZ_SEED (default 0, so CI is
deterministic); for a larger random search run for example
    TGQ_FUZZ_CASES=50000 TGQ_FUZZ_SEED=$RANDOM python3 -P -m pytest -q tests/test_hostile.py -k fuzz
Failing cases are kept in TGQ_FUZZ_KEEP (a directory) when it is set.
"""
from __future__ import annotations

import copy
import json
import math
import os
import random
import re
import resource
import select
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

import tgq

DATA = Path(__file__).parent / "data" / "grasps"
SEEDS = sorted(DATA.glob("*.json")) + sorted((DATA / "paper").glob("*2finger.json"))
VALID = DATA / "paper" / "N+1_2finger.json"
TIME_LIMIT = 10.0  # CPU seconds per file for an answer or an error: the valid seed files take well under one
ONE_LINE = re.compile(r"^tgq: error: (?P<path>.+?): (?P<msg>.+)\n$")
# An InvalidInput message: field path, what was expected, what arrived.
INVALID = re.compile(r"^.+?: expected .+, got .+$")


def _children_cpu_seconds():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_cli(*args, timeout=120):
    """Runs `tgq quality ARGS`; the last value is the CPU seconds it used.

    CPU time, not wall time: on a loaded CI machine the wall time of the same
    run varies threefold (the interpreter's start alone took 7 s at load 14),
    so a wall-clock bound would test the machine; the CPU time is the work
    tgq did. The timeout only stops a hang."""
    before = _children_cpu_seconds()
    p = subprocess.run([sys.executable, "-P", "-m", "tgq.cli", "quality", *map(os.fsdecode, args)],
                       capture_output=True, text=True, timeout=timeout, errors="backslashreplace")
    return p.returncode, p.stdout, p.stderr, _children_cpu_seconds() - before


def assert_one_line_error(path, rc, err, *, field=None, contains=()):
    assert rc == 2, (rc, err)
    m = ONE_LINE.match(err)
    assert m, err
    assert m["path"] == os.fsencode(path).decode("utf-8", "backslashreplace"), err
    assert "Traceback" not in err
    if field is not None:
        assert m["msg"].startswith(field + ": expected "), err
    for s in contains:
        assert s in m["msg"], err
    return m["msg"]


def grasp():
    return json.loads(VALID.read_text())


# ----------------------------------------------------------------------------- nesting


@pytest.mark.parametrize("fmt", ["json", "toml"])
def test_200000_nested_brackets_are_refused_not_a_segfault(tmp_path, fmt):
    path = tmp_path / f"deep.{fmt}"
    body = "[" * 200_000 + "]" * 200_000
    path.write_text(body if fmt == "json" else f"a = {body}\n")
    rc, _, err, seconds = run_cli(path)
    assert_one_line_error(path, rc, err, field="file", contains=["nested at most 64 deep"])
    assert seconds < TIME_LIMIT


@pytest.mark.parametrize("fmt", ["json", "toml"])
def test_nested_tables_are_refused_too(tmp_path, fmt):
    path = tmp_path / f"deep.{fmt}"
    n = 100_000
    path.write_text('{"a": ' * n + "1" + "}" * n if fmt == "json" else "a = " + "{b = " * n + "1" + "}" * n + "\n")
    rc, _, err, _ = run_cli(path)
    assert_one_line_error(path, rc, err, field="file", contains=["nested at most 64 deep"])


@pytest.mark.parametrize("fmt", ["json", "toml"])
def test_nesting_limit_is_64_levels(fmt):
    # 64 levels pass the nesting check (and fail on content), 65 do not.
    def text(depth):
        inner = "[" * (depth - 1) + "]" * (depth - 1)
        return '{"x": %s}' % inner if fmt == "json" else f"x = {inner}\n"

    with pytest.raises(tgq.InvalidInputError) as ok:
        tgq.parse_grasp(text(64), fmt)
    assert "nested" not in str(ok.value) and "x" in str(ok.value)
    with pytest.raises(tgq.InvalidInputError, match="nested at most 64 deep"):
        tgq.parse_grasp(text(65), fmt)


@pytest.mark.parametrize("fmt", ["json", "toml"])
def test_brackets_in_strings_and_comments_do_not_count(fmt):
    d = grasp()
    name = "[" * 100 + "{" * 100 + '"\\' + "'" * 3
    d["fingers"][0]["name"] = name
    d["contacts"][0]["finger"] = name
    text = json.dumps(d) if fmt == "json" else "# " + "[" * 100 + "\n" + to_toml(d)
    g = tgq.parse_grasp(text, fmt)
    assert g.fingers[0].name == name


def test_toml_multiline_strings_do_not_count():
    # Content ending in one or two quotes right before the closing three (TOML 1.0).
    text = 'x = """\n' + "[" * 70 + '\\"""""\n' + "y = '''" + "[" * 70 + "'''''\n" + to_toml(grasp())
    with pytest.raises(tgq.InvalidInputError) as e:
        tgq.parse_grasp(text, "toml")
    # The strings are skipped: the first complaint is the unknown key, not the nesting.
    assert "nested" not in str(e.value) and str(e.value).startswith("x: expected one of the keys")


# ----------------------------------------------------------------------------- encodings


@pytest.mark.parametrize("fmt", ["json", "toml"])
def test_binary_file_is_a_one_line_error_naming_the_file(tmp_path, fmt):
    path = tmp_path / f"binary.{fmt}"
    path.write_bytes(random.Random(17).randbytes(4096))
    rc, _, err, _ = run_cli(path)
    msg = assert_one_line_error(path, rc, err, field="file")
    assert "UTF-8" in msg or "valid" in msg


def test_latin1_key_names_the_byte_and_its_place(tmp_path):
    path = tmp_path / "latin1.json"
    path.write_bytes('{"format": "tgq-grasp/1",\n "pr\xe9cis": 1}'.encode("latin-1"))
    rc, _, err, _ = run_cli(path)
    assert_one_line_error(path, rc, err, field="file", contains=["0xE9 at line 2, column 5", "not UTF-8"])


@pytest.mark.parametrize("encoding", ["utf-16", "utf-32"])
def test_utf16_and_utf32_files_are_refused(tmp_path, encoding):
    path = tmp_path / "wide.json"
    path.write_bytes(VALID.read_text().encode(encoding))
    rc, _, err, _ = run_cli(path)
    assert_one_line_error(path, rc, err, field="file", contains=["UTF-8"])


@pytest.mark.parametrize("bad", [b"\xc0\xaf", b"\xed\xa0\x80", b"\xf4\x90\x80\x80", b"\xe2\x82"])
def test_overlong_surrogate_and_truncated_sequences_are_not_utf8(bad):
    with pytest.raises(tgq.InvalidInputError, match="not UTF-8"):
        _core_parse(b'{"format": "' + bad + b'"}')


def test_syntax_error_inside_a_multibyte_character_is_still_a_tgq_error(tmp_path):
    # Found by the fuzz test (seed 12345): the JSON parser quoted the first byte of "ҟ" alone.
    path = tmp_path / "cut.json"
    path.write_bytes(b'{"format": [0\xd2\x9f]}')
    rc, _, err, _ = run_cli(path)
    assert_one_line_error(path, rc, err, field="file", contains=["valid JSON", "\\xd2"])


def _core_parse(raw: bytes):
    # parse_grasp takes str; bytes that are not UTF-8 reach the core from a file.
    from tgq import _core

    return _core.parse_grasp(raw, "json")


def test_utf8_bom_and_non_ascii_names_are_fine(tmp_path):
    d = grasp()
    d["fingers"][0]["name"] = d["contacts"][0]["finger"] = "índice-指"
    path = tmp_path / "bom.json"
    path.write_bytes(b"\xef\xbb\xbf" + json.dumps(d, ensure_ascii=False).encode())
    rc, out, err, _ = run_cli(path)
    assert rc == 0 and "quality" in out, err


def test_file_name_that_is_not_utf8(tmp_path):
    name = os.fsencode(str(tmp_path)) + b"/\xff\xfe grasp.json"
    with open(name, "wb") as f:
        f.write(VALID.read_bytes())
    rc, out, err, _ = run_cli(name)
    assert rc == 0 and "quality" in out, err
    missing = os.fsencode(str(tmp_path)) + b"/\xff missing.toml"
    rc, _, err, _ = run_cli(missing)
    assert_one_line_error(missing, rc, err, field="file", contains=["readable file", "\\xff missing.toml"])
    with pytest.raises(tgq.InvalidInputError, match=r"got .*\\xff missing\.toml"):
        tgq.read_grasp(os.fsdecode(missing))


# ----------------------------------------------------------------------------- size limits


@pytest.mark.parametrize("k", [129, 10**6, 2**31 - 1])
def test_huge_cone_edges_are_refused_at_once(tmp_path, k):
    d = grasp()
    d["contacts"][1]["cone_edges"] = k
    path = tmp_path / "cone.json"
    path.write_text(json.dumps(d))
    rc, _, err, seconds = run_cli(path)
    assert_one_line_error(path, rc, err, field="contacts[1].cone_edges", contains=["<= 128", f"got {k}"])
    assert seconds < TIME_LIMIT


@pytest.mark.parametrize("k", [2**31, 2**63, 2**64 + 1, -(2**63) - 1])
def test_cone_edges_beyond_int_are_refused(k):
    d = grasp()
    d["contacts"][0]["cone_edges"] = k
    with pytest.raises(tgq.InvalidInputError, match=r"^contacts\[0\]\.cone_edges: expected an integer"):
        tgq.parse_grasp(json.dumps(d))


def test_128_cone_edges_are_accepted():
    d = grasp()
    d["contacts"][0]["cone_edges"] = 128
    assert tgq.quality(tgq.parse_grasp(json.dumps(d))).quality > 0


def test_cone_edges_limit_holds_for_grasps_built_in_python():
    g = tgq.parse_grasp(json.dumps(grasp()))
    c = g.contacts[0]
    with pytest.raises(tgq.InvalidInputError, match=r"cone_edges: expected an integer <= 128, got 1000000"):
        tgq.Grasp(fingers=list(g.fingers),
                  contacts=[tgq.Contact(c.finger, list(c.normal), friction=c.friction, cone_edges=10**6),
                            g.contacts[1]], torque_scale=g.torque_scale)


def test_too_many_joints_are_refused():
    d = grasp()
    f = d["fingers"][0]
    f["dh"] = f["dh"] * 40
    with pytest.raises(tgq.InvalidInputError, match=r"^fingers\[0\]\.dh: expected at most 64 rows \(joints\), got \d+ rows$"):
        tgq.parse_grasp(json.dumps(d))


def test_too_many_fingers_are_refused(tmp_path):
    d = grasp()
    proto = d["fingers"][0]
    d["fingers"] = [dict(proto, name=f"f{i}") for i in range(10_001)]
    path = tmp_path / "many.json"
    path.write_text(json.dumps(d))
    rc, _, err, seconds = run_cli(path)
    assert_one_line_error(path, rc, err, field="fingers", contains=["at most 10000 fingers", "got 10001"])
    assert seconds < TIME_LIMIT


# ----------------------------------------------------------------------------- TOML writer


def _toml_key(k):
    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else json.dumps(k)


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.items() if x is not None) + "}"
    return '"null"'  # TOML has no null


def to_toml(d) -> str:
    """TOML for any tree the mutations make (inline tables where a table nests), with
    arrays of tables as [[...]] sections the way people write grasp files."""
    if not isinstance(d, dict):
        return f"value = {_toml_value(d)}\n"
    lines, sections = [], []
    for k, v in d.items():
        if isinstance(v, dict):
            sections.append(f"\n[{_toml_key(k)}]")
            sections += [f"{_toml_key(a)} = {_toml_value(b)}" for a, b in v.items() if b is not None]
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            for x in v:
                sections.append(f"\n[[{_toml_key(k)}]]")
                sections += [f"{_toml_key(a)} = {_toml_value(b)}" for a, b in x.items() if b is not None]
        elif v is not None:
            lines.append(f"{_toml_key(k)} = {_toml_value(v)}")
    return "\n".join(lines + sections) + "\n"


def test_toml_writer_round_trips_a_valid_grasp():
    a = tgq.parse_grasp(json.dumps(grasp()))
    b = tgq.parse_grasp(to_toml(grasp()), "toml")
    assert a.to_json() == b.to_json()


# ----------------------------------------------------------------------------- fuzz: mutations

NUMBERS = [math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324, -5e-324, 1e-300, 1e300, 0.0, -0.0,
           2**31 - 1, 2**31, 2**53 + 1, 2**63, 2**64 + 1, -(2**63) - 1, 10**30, -1, 3, 1e-9, 1e9]
OTHERS = [None, True, False, "", "x", "nan", "1", [], {}, [1, 2], [[1], [2, 3]], {"a": 1}, "\u0000", "ü" * 3]


def _nodes(tree, path=()):
    yield path, tree
    if isinstance(tree, dict):
        for k, v in tree.items():
            yield from _nodes(v, path + (k,))
    elif isinstance(tree, list):
        for i, v in enumerate(tree):
            yield from _nodes(v, path + (i,))


def _set(tree, path, value):
    if not path:
        return value
    node = tree
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value
    return tree


def _scaled(v, f):
    if isinstance(v, bool):
        return v
    if isinstance(v, (int, float)):
        try:
            return v * f
        except OverflowError:
            return math.inf
    if isinstance(v, list):
        return [_scaled(x, f) for x in v]
    if isinstance(v, dict):
        return {k: _scaled(x, f) for k, x in v.items()}
    return v


def _nested(depth, leaf=1):
    v = leaf
    for _ in range(depth):
        v = [v]
    return v


def mutate_tree(tree, rng: random.Random):
    """One structural mutation of a grasp tree; returns (tree, description)."""
    nodes = list(_nodes(tree))
    path, node = rng.choice(nodes)
    op = rng.choice(["number", "number", "type", "scale", "shape", "key", "nest", "string", "tensions"])
    leaves = [(p, v) for p, v in nodes if isinstance(v, (int, float)) and not isinstance(v, bool)]
    if leaves and (op == "number" or (op == "type" and isinstance(node, (int, float)) and rng.random() < 0.5)):
        path, _ = rng.choice(leaves)
        value = rng.choice(NUMBERS)
        return _set(tree, path, value), f"number {path} = {value!r}"
    if op in ("type", "number"):
        value = copy.deepcopy(rng.choice(OTHERS + NUMBERS))
        return _set(tree, path, value), f"type {path} = {value!r}"
    if op == "scale":
        f = float(f"1e{rng.randint(-400, 400)}") if rng.random() < 0.8 else rng.choice([0.0, -1.0, 2.0**1000])
        return _set(tree, path, _scaled(node, f)), f"scale {path} x {f!r}"
    if op == "tensions":
        # Huge and tiny but legal magnitudes: every tension limit of one finger times 10^e.
        fingers = tree.get("fingers") if isinstance(tree, dict) else None
        if isinstance(fingers, list) and fingers and isinstance(fingers[0], dict):
            i = rng.randrange(len(fingers))
            e = rng.randint(-320, 320)
            for key in ("max_tensions", "min_tensions"):
                if key in fingers[i]:
                    fingers[i][key] = _scaled(fingers[i][key], float(f"1e{e}"))
            return tree, f"tensions of finger {i} x 1e{e}"
        op = "shape"
    if op == "shape":
        lists = [(p, v) for p, v in nodes if isinstance(v, list)]
        if lists:
            path, node = rng.choice(lists)
            kind = rng.choice(["drop", "dup", "append", "wrap", "unwrap", "empty", "transpose"])
            if kind == "drop" and node:
                node.pop(rng.randrange(len(node)))
            elif kind == "dup" and node:
                node.append(copy.deepcopy(rng.choice(node)))
            elif kind == "append":
                node.append(rng.choice(NUMBERS + OTHERS))
            elif kind == "wrap":
                return _set(tree, path, [node]), f"shape {path} wrap"
            elif kind == "unwrap" and node:
                return _set(tree, path, node[0]), f"shape {path} unwrap"
            elif kind == "transpose" and node and all(isinstance(r, list) for r in node):
                return _set(tree, path, [list(c) for c in zip(*node)]), f"shape {path} transpose"
            else:
                return _set(tree, path, []), f"shape {path} empty"
            return tree, f"shape {path} {kind}"
        op = "key"
    if op == "key":
        tables = [(p, v) for p, v in nodes if isinstance(v, dict) and v]
        if tables:
            path, node = rng.choice(tables)
            key = rng.choice(list(node))
            kind = rng.choice(["delete", "rename", "unknown"])
            if kind == "delete":
                del node[key]
            elif kind == "rename":
                node[key + rng.choice(["s", "_", " "])] = node.pop(key)
            else:
                node["extra"] = 1
            return tree, f"key {path}.{key} {kind}"
        op = "nest"
    if op == "nest":
        depth = rng.choice([2, 10, 63, 64, 65, 200, 5000, 100_000])
        if depth > 200:  # too deep for Python's json and copy: spliced into the text later
            return _set(tree, path, f"{DEEP}{depth}{DEEP}"), f"nest {path} depth {depth}"
        return _set(tree, path, _nested(depth, rng.choice([1, "a", {}]))), f"nest {path} depth {depth}"
    # string
    strings = [(p, v) for p, v in nodes if isinstance(v, str)]
    path, _ = rng.choice(strings) if strings else (path, node)
    value = rng.choice(["", " ", "a" * 100_000, "[[[", '"', "\\", "\u202e", "\ud7ff", "名前", "x\u0000y"])
    return _set(tree, path, value), f"string {path} = {value[:12]!r}"


DEEP = "\u0001DEEP"


def _splice_deep(text):
    """Replaces the DEEP markers (serialized as JSON strings) by that many nested brackets."""
    marker = json.dumps(DEEP)[1:-1]
    return re.sub('"' + re.escape(marker) + r'(\d+)' + re.escape(marker) + '"',
                  lambda m: "[" * int(m[1]) + "1" + "]" * int(m[1]), text)


def mutate_bytes(raw: bytes, rng: random.Random):
    """One text-level mutation: truncation, byte damage, encodings, repeated keys."""
    kind = rng.choice(["truncate", "flip", "insert", "encoding", "bom", "nul", "repeat-key", "none"])
    if kind == "truncate":
        return raw[: rng.randrange(len(raw) + 1)], kind
    if kind == "flip" and raw:
        i = rng.randrange(len(raw))
        return raw[:i] + bytes([raw[i] ^ (1 << rng.randrange(8))]) + raw[i + 1:], f"flip at {i}"
    if kind == "insert":
        i = rng.randrange(len(raw) + 1)
        return raw[:i] + rng.randbytes(rng.randint(1, 8)) + raw[i:], f"insert at {i}"
    if kind == "encoding":
        enc = rng.choice(["utf-16", "utf-32", "latin-1", "cp1252"])
        text = raw.decode("utf-8", "replace").replace("index", "índex")
        return text.encode(enc, "replace"), f"encoding {enc}"
    if kind == "bom":
        return b"\xef\xbb\xbf" + raw, kind
    if kind == "nul":
        i = rng.randrange(len(raw) + 1)
        return raw[:i] + b"\x00" + raw[i:], f"nul at {i}"
    if kind == "repeat-key":
        return raw.replace(b'"friction": ', b'"friction": 0.5, "friction": ', 1).replace(
            b"friction = ", b"friction = 0.5\nfriction = ", 1), kind
    return raw, kind


def fuzz_cases(n, seed, directory: Path):
    """n mutated files (seeded: the same files every run), with what was done to each."""
    rng = random.Random(seed)
    trees = [json.loads(p.read_text()) for p in SEEDS]
    cases = []
    for i in range(n):
        tree = copy.deepcopy(rng.choice(trees))
        what = []
        for _ in range(rng.choice([1, 1, 1, 2, 3])):
            tree, desc = mutate_tree(tree, rng)
            what.append(desc)
        fmt = rng.choice(["json", "toml"])
        try:
            text = json.dumps(tree) if fmt == "json" else to_toml(tree)
        except (ValueError, RecursionError):
            fmt, text = "json", json.dumps(tree, check_circular=False)
        raw = _splice_deep(text).encode("utf-8", "surrogatepass")
        if rng.random() < 0.3:
            raw, desc = mutate_bytes(raw, rng)
            what.append(desc)
        path = directory / f"case{i:05d}.{fmt}"
        path.write_bytes(raw)
        cases.append((path, "; ".join(what)))
    return cases


# The worker runs the CLI in-process on one case after another and reports each on its
# stdout; the parent restarts it after a crash or a hang, blaming the case it had begun.
WORKER = textwrap.dedent(r"""
    import io, json, sys, time, traceback
    import tgq, tgq.cli
    out = sys.__stdout__
    for line in open(sys.argv[1]):
        i, path = line.rstrip("\n").split("\t", 1)
        print("B", i, flush=True, file=out)
        t = time.process_time()
        kind = "ok"
        try:
            tgq.read_grasp(path)
        except tgq.InvalidInputError:
            kind = "invalid"
        except tgq.TgqError:
            kind = "other"
        except BaseException:
            kind = "escape"
        so, se = io.StringIO(), io.StringIO()
        sys.stdout, sys.stderr = so, se
        try:
            rc = tgq.cli.main(["quality", path])
        except BaseException:
            rc = "traceback: " + traceback.format_exc(limit=3)
        sys.stdout, sys.stderr = sys.__stdout__, sys.__stderr__
        print("E", i, json.dumps([rc, kind, so.getvalue(), se.getvalue(), time.process_time() - t]),
              flush=True, file=out)
""")


def _line_reader(fd):
    """next_line(deadline): the worker's next line, None past the deadline, "" at its end.
    It reads the pipe itself: select() on a buffered reader misses lines already buffered."""
    buf = bytearray()

    def next_line(deadline):
        while b"\n" not in buf:
            ready, _, _ = select.select([fd], [], [], max(0.0, deadline - time.monotonic()))
            if not ready:
                return None
            chunk = os.read(fd, 65536)
            if not chunk:
                return ""
            buf.extend(chunk)
        i = buf.index(b"\n")
        line = bytes(buf[: i + 1]).decode()
        del buf[: i + 1]
        return line

    return next_line


# A case with no answer after this much wall time is a hang. The contract's 10 s is
# checked on the CPU time each case reports (check_result); wall time on a loaded
# machine runs several times longer, so the hang guard allows for that.
HANG_WALL_SECONDS = 6 * TIME_LIMIT


def run_fuzz(cases, limit=HANG_WALL_SECONDS):
    """Runs every case; returns (results by index, problems)."""
    results, problems = {}, []
    todo = list(range(len(cases)))
    manifest = Path(cases[0][0]).parent / "fuzz-manifest.txt" if cases else None
    while todo:
        # The worker reads its cases from a file: through a pipe, the parent would block
        # writing them while the worker blocks writing its reports.
        manifest.write_text("".join(f"{i}\t{cases[i][0]}\n" for i in todo))
        proc = subprocess.Popen([sys.executable, "-P", "-c", WORKER, str(manifest)], stdin=subprocess.DEVNULL,
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, bufsize=0)
        next_line = _line_reader(proc.stdout.fileno())
        current, started = None, None
        while True:
            # Between cases only the worker's start-up is timed (a generous hang guard).
            deadline = time.monotonic() + 300.0 if current is None else started + limit
            line = next_line(deadline)
            if line is None:  # no word within the limit: a hang (or a worker that never starts)
                proc.kill()
                proc.wait()
                if current is None:
                    raise RuntimeError("the fuzz worker did not start")
                problems.append((current, f"no answer within {limit:g} s of wall time"))
                break
            if line == "":  # the worker died
                rc = proc.wait()
                if current is not None:
                    problems.append((current, f"crash: exit status {rc}"))
                break
            tag, rest = line.rstrip("\n").split(" ", 1)
            if tag == "B":
                current, started = int(rest), time.monotonic()
            else:
                i, payload = rest.split(" ", 1)
                results[int(i)] = json.loads(payload)
                current = None
        proc.stdout.close()
        proc.wait()
        done = set(results) | {i for i, _ in problems}
        todo = [i for i in todo if i not in done]
    return results, problems


def check_result(path, result):
    """Why the CLI's behaviour on this file breaks the contract, or None."""
    rc, kind, out, err, seconds = result
    if not isinstance(rc, int):
        return rc
    if kind == "escape":
        return "tgq.read_grasp raised something other than a TgqError"
    if seconds > TIME_LIMIT:
        return f"took {seconds:.1f} s of CPU time"
    if rc == 0:
        if err or kind != "ok":
            return f"status 0 with stderr {err!r} (read_grasp: {kind})"
        m = re.search(r"quality (\S+) N, force closure (yes|no)", out)
        # A whole hand's set may be all of wrench space: +inf, with force closure (the spec).
        whole_space = m and m[1] == "inf" and m[2] == "yes" and "tgq-grasp/2" in Path(path).read_text(errors="replace")
        if not m or not (float(m[1]) >= 0 and (math.isfinite(float(m[1])) or whole_space)):
            return f"bad answer {out!r}"
        return None
    if rc != 2:
        return f"exit status {rc}"
    m = ONE_LINE.match(err)
    if not m or m["path"] != str(path):
        return f"not a one-line error naming the file: {err!r}"
    if kind == "invalid" and not INVALID.match(m["msg"]):
        return f"an invalid-input message without field, expected and got: {m['msg']!r}"
    return None


def test_fuzz_structure_aware_mutations(tmp_path):
    n = int(os.environ.get("TGQ_FUZZ_CASES", "3000"))
    seed = int(os.environ.get("TGQ_FUZZ_SEED", "0"))
    cases = fuzz_cases(n, seed, tmp_path)
    t = time.monotonic()
    results, problems = run_fuzz(cases)
    elapsed = time.monotonic() - t
    for i, res in sorted(results.items()):
        why = check_result(cases[i][0], res)
        if why:
            problems.append((i, why))
    outcomes = {}
    for res in results.values():
        key = "answer" if res[0] == 0 else "error"
        outcomes[key] = outcomes.get(key, 0) + 1
    print(f"\nfuzz: {n} cases, seed {seed}, {elapsed:.1f} s, {outcomes}")
    keep = os.environ.get("TGQ_FUZZ_KEEP")
    if keep and problems:
        Path(keep).mkdir(parents=True, exist_ok=True)
        for i, _ in problems:
            Path(keep, cases[i][0].name).write_bytes(cases[i][0].read_bytes())
    report = "\n".join(f"{cases[i][0].name} [{cases[i][1]}]: {why}" for i, why in sorted(problems)[:20])
    assert not problems, f"{len(problems)} of {n} cases broke the contract (seed {seed}):\n{report}"
    # Both outcomes occur: the mutations reach the geometry, not only the parser.
    assert outcomes.get("answer", 0) > n // 20 and outcomes.get("error", 0) > n // 2, outcomes


def test_fuzz_harness_catches_a_crash_and_a_hang(tmp_path):
    """The harness itself: a segfault and a hang in the worker are reported, and the run
    goes on with the next case (tgq has neither, so they are simulated). The hang is told by
    a 10 s wall-time limit, a sixth of the fuzz test's (a hang is waited out in full here), and
    still far above a valid case's time on a loaded machine."""
    good = tmp_path / "good.json"
    good.write_text(VALID.read_text())
    cases = [(good, "valid"), (tmp_path / "SEGV.json", "crash"), (good, "valid"), (tmp_path / "HANG.json", "hang"),
             (good, "valid")]
    import tgq.cli as cli

    real = cli.main
    global WORKER
    saved = WORKER
    WORKER = WORKER.replace("import tgq, tgq.cli", "import tgq, tgq.cli, os, ctypes\n"
                            "real = tgq.cli.main\n"
                            "def main(argv):\n"
                            "    if 'SEGV' in argv[-1]: ctypes.string_at(0)\n"
                            "    if 'HANG' in argv[-1]: time.sleep(3600)\n"
                            "    return real(argv)\n"
                            "tgq.cli.main = main")
    try:
        results, problems = run_fuzz(cases, limit=TIME_LIMIT)
    finally:
        WORKER = saved
    assert real is cli.main
    assert sorted(results) == [0, 2, 4] and all(r[0] == 0 for r in results.values())
    assert problems[0][0] == 1 and problems[0][1].startswith("crash: exit status -11")
    assert problems[1] == (3, f"no answer within {TIME_LIMIT:g} s of wall time")
