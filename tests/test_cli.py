"""The command line's surface: --version, -o/--out and its deprecated spellings, --json on
every command that prints results, several files, contacts by name. Run in-process through
``tgq.cli.main`` (the child-process runs of hostile use are in test_cli_hostile.py)."""
from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

import strict_json
import tgq
from tgq import cli

DATA = Path(__file__).parent / "data" / "grasps"
SMALL = DATA / "paper" / "N+1_2finger.json"


def test_version(capsys):
    with pytest.raises(SystemExit) as done:
        cli.main(["--version"])
    assert done.value.code == 0
    assert capsys.readouterr().out.strip() == f"tgq {tgq.__version__}"


def test_every_command_dispatches_through_its_parser():
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name, p in sub.choices.items():
        if name == "paper":
            continue
        assert callable(p.get_default("func")), name


def test_every_command_that_writes_takes_o_and_out():
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    from tgq.paper import reproduce

    writers = {"import-mjcf": sub.choices["import-mjcf"], "plot": sub.choices["plot"],
               "optimize": sub.choices["optimize"], "paper": reproduce._parser()}
    for name, p in writers.items():
        options = {s for a in p._actions for s in a.option_strings}
        assert {"-o", "--out"} <= options, name


@pytest.mark.parametrize("command,options", [("quality", []), ("sensitivity", ["--paths", "fingers[0].max_tensions[0]"]),
                                             ("verify", ["--timeout", "5"])])
def test_json_of_several_files_is_a_strict_list(capsys, command, options):
    assert cli.main([command, str(SMALL), str(SMALL), *options, "--json"]) == 0
    out = strict_json.loads(capsys.readouterr().out)
    assert isinstance(out, list) and [d["file"] for d in out] == [str(SMALL)] * 2


def test_sensitivity_reads_several_files_and_reports_each_bad_one(capsys, tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{")
    assert cli.main(["sensitivity", str(SMALL), str(bad), str(SMALL), "--paths", "fingers[0].max_tensions[0]"]) == 2
    captured = capsys.readouterr()
    assert captured.out.count("quality ") == 2
    assert captured.err.count("\n") == 1 and captured.err.startswith(f"tgq: error: {bad}: ")


def test_quality_simplify_and_sensitivity_certified(capsys):
    assert cli.main(["quality", str(SMALL), "--simplify", "12", "--json"]) == 0
    simplified = strict_json.loads(capsys.readouterr().out)
    g = tgq.read_grasp(SMALL)
    assert simplified["quality"] == tgq.quality(g, simplify=12).quality
    assert cli.main(["sensitivity", str(SMALL), "--certified", "--json", "--paths", "grasp.torque_scale"]) == 0
    d = strict_json.loads(capsys.readouterr().out)
    assert d["certificate"] == "verified" and "/" in d["quality_squared_exact"]


def test_plot_deprecated_output_and_a_contact_by_finger_name(capsys, tmp_path):
    pytest.importorskip("matplotlib")
    assert cli.main(["plot", str(SMALL), "--contact", "top", "--output", str(tmp_path / "c")]) == 0
    captured = capsys.readouterr()
    assert captured.out == f"{tmp_path / 'c.png'}\n" and (tmp_path / "c.png").is_file()
    assert "--output is deprecated; use -o/--out" in captured.err
    assert cli.main(["plot", str(SMALL), "--contact", "pinky", "-o", str(tmp_path / "d.png")]) == 2
    assert "contact: expected" in capsys.readouterr().err


def test_contacts_by_finger_name_in_the_api():
    g = tgq.read_grasp(SMALL)
    top = [i for i, c in enumerate(g.contacts) if c.finger == "top"][0]
    assert (tgq.contact_wrenches(g, "top") == tgq.contact_wrenches(g, top)).all()
    assert (tgq.friction_cone(g, "top") == tgq.friction_cone(g, top)).all()
    assert (tgq.object_force_set(g, "bottom").vertices == tgq.object_force_set(g, 1 - top).vertices).all()
    with pytest.raises(tgq.InvalidInputError, match=re.escape("contact: expected an index in 0..1 or the finger")):
        tgq.contact_wrenches(g, "pinky")
    with pytest.raises(tgq.InvalidInputError, match=re.escape("contact: expected an index in 0..1, got 2")):
        tgq.friction_cone(g, 2)


def test_optimize_json(capsys, tmp_path):
    args = ["optimize", "--case", "N+1/2", "--params", "tension1", "--evaluations", "12", "-o", str(tmp_path),
            "--json"]
    assert cli.main(args) == 0
    d = strict_json.loads(capsys.readouterr().out)
    assert d["files"] == [str(tmp_path / "optimized.json"), str(tmp_path / "result.json")]
    on_disk = strict_json.loads((tmp_path / "result.json").read_text())
    assert d["quality"] == on_disk["quality"] and "/" in d["quality_squared_exact"]
    json.loads(json.dumps(d))


def test_the_library_itself_reads_no_deprecated_name(capsys):
    """Commands and the study's evaluator run with DeprecationWarning as an error: the
    deprecated spellings are for users' code, and tgq's own code must not warn them."""
    import warnings

    import tgq.paper as paper
    from tgq.paper import montecarlo as mc

    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        assert cli.main(["quality", str(SMALL), "--certified", "--json"]) == 0
        assert cli.main(["verify", str(SMALL), "--timeout", "5", "--json"]) == 0
        q, closed = mc.TgqEvaluator("N+1", 2)(paper.baseline_parameters("N+1"))
    capsys.readouterr()
    assert closed and q == tgq.quality(paper.baseline("N+1", 2)).quality


def test_certified_json_where_the_float_run_gave_up(capsys, monkeypatch):
    """Where the float run gives up, the core reports its float quality as NaN and the
    certified answer as "corrected"; the JSON says null. No grasp of the test data makes
    the float path give up, so the core's result is the real certified one of SMALL with
    those two fields set as such a run sets them."""
    import types

    from tgq import _core, pipeline

    real = _core.quality

    def gave_up(*args):
        r = real(*args)
        fields = {k: getattr(r, k) for k in dir(r) if not k.startswith("_")}
        return types.SimpleNamespace(**{**fields, "float_value": float("nan"), "certificate": "corrected"})

    monkeypatch.setattr(pipeline._core, "quality", gave_up)
    assert cli.main(["quality", str(SMALL), "--certified", "--json"]) == 0
    d = strict_json.loads(capsys.readouterr().out)
    assert d["certificate"] == "corrected" and d["float_quality"] is None
    assert d["quality"] == real(tgq.read_grasp(SMALL), "float", True).value
