"""Grasp files and grasp objects from Python: every malformed field raises an
InvalidInputError that names the field, what was expected and what arrived;
JSON, TOML, to_json and pickle all carry the same doubles bit for bit."""

import copy
import json
import math
import pathlib
import pickle
import struct

import numpy as np
import pytest

from tgq import _core

DATA = pathlib.Path(__file__).parent / "data" / "grasps"

# Two fingers with three joints each; doubles chosen so that any loss of
# precision on the way through a parser would change bits (0.1, pi/2, ...).
VALID = {
    "format": "tgq-grasp/1",
    "grasp": {"torque_origin": [0.0, 0.0, 0.01], "torque_scale": 12.5},
    "fingers": [
        {
            "name": "index",
            "base": [[1, 0, 0, -0.08], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
            "dh": [[0, math.pi / 2, 0, 0], [0.05, 0, 0, 0.1], [0.035, 0, 0, 0]],
            "posture": [0.2, 0.6, 0.5],
            "moment_arms": [
                [0.01, -0.01, 0.01, -0.01],
                [0.012, 0.012, -0.012, -0.008],
                [0.008, 0.006, 0.006, -0.009],
            ],
            "max_tensions": [3, 3, 3, 3],
            "min_tensions": [0.5, 0.5, 0.5, 0.5],
        },
        {
            "name": "thumb",
            "base": [[-1, 0, 0, 0.08], [0, -1, 0, 0], [0, 0, 1, 0.01], [0, 0, 0, 1]],
            "dh": [[0, math.pi / 2, 0, 0], [0.045, 0, 0, 0], [0.03, 0, 0, 0.05]],
            "posture": [-0.1, 0.7, 1 / 3],
            "moment_arms": [[0.01, -0.01, 0.0], [0.009, 0.009, -0.011], [0.007, 0.007, -0.007]],
            "max_tensions": [15, 15, 12.5],
            "coupling": [[1, 0], [0, 1], [0, 0.7]],
        },
    ],
    "contacts": [
        {"finger": "index", "normal": [1, 0, 0.1], "friction": 0.6, "cone_edges": 6,
         "torsional_friction": 0.005},
        {"finger": "thumb", "normal": [-1, 0, 0], "friction": 0.5, "cone_edges": 8,
         "cone_reference": [0, 0, 1]},
    ],
}


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        # repr is the shortest text that reads back to the same double.
        return {"nan": "nan", "inf": "inf", "-inf": "-inf"}.get(repr(v), repr(v))
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise TypeError(v)


def to_toml(d):
    """A minimal TOML writer for grasp-shaped dicts (the stdlib only reads TOML)."""
    lines = [f"{k} = {toml_value(v)}" for k, v in d.items() if not isinstance(v, (dict, list)) or
             (isinstance(v, list) and not any(isinstance(x, dict) for x in v))]
    for k, v in d.items():
        if isinstance(v, dict):
            lines.append(f"[{k}]")
            lines += [f"{kk} = {toml_value(vv)}" for kk, vv in v.items()]
        elif isinstance(v, list) and any(isinstance(x, dict) for x in v):
            for item in v:
                lines.append(f"[[{k}]]")
                lines += [f"{kk} = {toml_value(vv)}" for kk, vv in item.items()]
    return "\n".join(lines) + "\n"


def write(tmp_path, d, fmt):
    path = tmp_path / f"grasp.{fmt}"
    path.write_text(json.dumps(d, allow_nan=False) if fmt == "json" else to_toml(d))
    return path


def edited(edit):
    d = copy.deepcopy(VALID)
    edit(d)
    return d


def bits(x):
    return np.asarray(x, dtype=np.float64).tobytes()


def grasp_fields(g):
    """Every field of a Grasp as bytes/strings, so == means bit-identical."""
    fingers = [(f.name, bits(f.base), bits(f.dh), bits(f.posture), bits(f.moment_arms),
                bits(f.max_tensions), None if f.min_tensions is None else bits(f.min_tensions),
                None if f.coupling is None else bits(f.coupling)) for f in g.fingers]
    contacts = [(c.finger, bits(c.normal), struct.pack("<d", c.friction), c.cone_edges,
                 None if c.cone_reference is None else bits(c.cone_reference),
                 struct.pack("<d", c.torsional_friction)) for c in g.contacts]
    return struct.pack("<d", g.torque_scale), bits(g.torque_origin), fingers, contacts


def set_key(*path_and_value):
    *path, value = path_and_value

    def edit(d):
        node = d
        for p in path[:-1]:
            node = node[p]
        node[path[-1]] = value
    return edit


def drop_key(*path):
    def edit(d):
        node = d
        for p in path[:-1]:
            node = node[p]
        del node[path[-1]]
    return edit


def both(*edits):
    def edit(d):
        for e in edits:
            e(d)
    return edit


MISSING = "nothing (missing key)"

# (id, edit, field, expected, got): the message must be "field: expected
# <expected>, got <got>" for both JSON and TOML files.
CASES = [
    ("negative max tension", set_key("fingers", 0, "max_tensions", 2, -1),
     "fingers[0].max_tensions[2]", "a finite number >= 0", "-1"),
    ("zero normal", set_key("contacts", 1, "normal", [0, 0, 0]),
     "contacts[1].normal", "a nonzero vector", "[0, 0, 0]"),
    ("unknown finger", set_key("contacts", 0, "finger", "c"),
     "contacts[0].finger", 'the name of a finger (one of "index", "thumb")', '"c"'),
    ("min above max", set_key("fingers", 0, "min_tensions", [0, 5, 0, 0]),
     "fingers[0].min_tensions[1]", "<= max_tensions[1] = 3", "5"),
    ("zero friction", set_key("contacts", 0, "friction", 0),
     "contacts[0].friction", "a finite number > 0", "0"),
    ("two cone edges", set_key("contacts", 0, "cone_edges", 2),
     "contacts[0].cone_edges", "an integer >= 3", "2"),
    ("fractional cone edges", set_key("contacts", 0, "cone_edges", 6.5),
     "contacts[0].cone_edges", "an integer >= 3", "6.5"),
    ("zero torque scale", set_key("grasp", "torque_scale", 0),
     "grasp.torque_scale", "a finite number > 0", "0"),
    ("text torque scale", set_key("grasp", "torque_scale", "abc"),
     "grasp.torque_scale", "a number", '"abc"'),
    ("no torque scale", drop_key("grasp", "torque_scale"),
     "grasp.torque_scale", "a number > 0 (or grasp.characteristic_length)", MISSING),
    ("bad characteristic length", set_key("grasp", "characteristic_length", -0.5),
     "grasp.characteristic_length", "a finite number > 0 whose inverse is finite and > 0", "-0.5"),
    ("missing dh", drop_key("fingers", 0, "dh"),
     "fingers[0].dh", "n rows of [a, alpha, d, theta_offset]", MISSING),
    ("short dh row", set_key("fingers", 1, "dh", 2, [0.03, 0, 0]),
     "fingers[1].dh[2]", "4 numbers [a, alpha, d, theta_offset]", "3"),
    ("posture length", set_key("fingers", 1, "posture", [0.1, 0.2]),
     "fingers[1].posture", "3 numbers (one per dh row)", "2"),
    ("text in posture", set_key("fingers", 0, "posture", 1, "x"),
     "fingers[0].posture[1]", "a number", '"x"'),
    ("ragged moment arms", set_key("fingers", 0, "moment_arms", 1, [0.01, 0.01]),
     "fingers[0].moment_arms[1]", "4 numbers (as many as row 0)", "2"),
    ("moment arm rows", set_key("fingers", 0, "moment_arms", [[0.01, 0.01, 0.01, 0.01]]),
     "fingers[0].moment_arms", "3 rows (one per dh row) of l >= 1 numbers (one per tendon)",
     "1 row of 4 numbers"),
    ("tension count", set_key("fingers", 1, "max_tensions", [1, 2]),
     "fingers[1].max_tensions", "3 numbers (one per moment_arms column)", "2"),
    ("coupling too wide", set_key("fingers", 1, "coupling", [[1, 0, 0, 0]] * 3),
     "fingers[1].coupling", "3 rows (one per dh row) of k numbers with 1 <= k <= 3", "3 rows of 4 numbers"),
    ("base last row", set_key("fingers", 1, "base", 3, [0, 0, 0.5, 1]),
     "fingers[1].base", "an orthonormal rotation (R^T R = I within 1e-9) with last row [0 0 0 1]",
     "last row [0, 0, 0.5, 1]"),
    ("base three rows", set_key("fingers", 1, "base", [[1, 0, 0, 0]] * 3),
     "fingers[1].base", "4 rows of 4 numbers (a homogeneous pose)", "3 rows"),
    ("duplicate finger name", set_key("fingers", 1, "name", "index"),
     "fingers[1].name", "a unique finger name (it is used by an earlier finger)", '"index"'),
    ("no contacts", set_key("contacts", []), "contacts", "at least one contact", "none"),
    ("finger used twice", set_key("contacts", 1, "finger", "index"),
     "contacts[1].finger", 'a finger not used by another contact (contacts[0] uses "index")', '"index"'),
    ("negative torsion", set_key("contacts", 0, "torsional_friction", -0.01),
     "contacts[0].torsional_friction", "a finite number >= 0", "-0.01"),
    ("parallel cone reference", set_key("contacts", 1, "cone_reference", [3, 0, 0]),
     "contacts[1].cone_reference", "a nonzero vector not parallel to the normal [-1, 0, 0]", "[3, 0, 0]"),
    ("short normal", set_key("contacts", 1, "normal", [1, 0]), "contacts[1].normal", "3 numbers", "2"),
    ("normal as number", set_key("contacts", 1, "normal", 1), "contacts[1].normal", "3 numbers", "1"),
    ("wrong format", set_key("format", "tgq-grasp/3"), "format", '"tgq-grasp/1" or "tgq-grasp/2"', '"tgq-grasp/3"'),
    ("missing format", drop_key("format"), "format", '"tgq-grasp/1" or "tgq-grasp/2"', MISSING),
    ("unknown top-level key", set_key("comment", "hello"),
     "comment", 'one of the keys "format", "grasp", "fingers", "contacts", "tendons"', "an unknown key"),
    ("unknown grasp key", set_key("grasp", "torque_scal", 3),
     "grasp.torque_scal", 'one of the keys "torque_origin", "torque_scale", "characteristic_length"',
     "an unknown key"),
    ("misspelt finger key", both(set_key("fingers", 0, "postur", [0.2, 0.6, 0.5]),
                                 drop_key("fingers", 0, "posture")),
     "fingers[0].postur", 'one of the keys "name", "base", "dh", "posture", "moment_arms", "max_tensions", '
     '"min_tensions", "coupling", "parent", "shared_moment_arms"', "an unknown key"),
    ("unknown contact key", set_key("contacts", 1, "frction", 0.5),
     "contacts[1].frction", 'one of the keys "finger", "normal", "friction", "cone_edges", "cone_reference", '
     '"torsional_friction", "link", "point"', "an unknown key"),
    ("missing friction", drop_key("contacts", 0, "friction"), "contacts[0].friction", "a number > 0", MISSING),
]


@pytest.mark.parametrize("fmt", ["json", "toml"])
@pytest.mark.parametrize("edit,field,expected,got", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_malformed_field_is_named(tmp_path, fmt, edit, field, expected, got):
    path = write(tmp_path, edited(edit), fmt)
    with pytest.raises(_core.InvalidInputError) as info:
        _core.read_grasp(path)
    assert str(info.value) == f"{field}: expected {expected}, got {got}"
    assert info.value.field == field
    assert isinstance(info.value, _core.TgqError)
    assert isinstance(info.value, ValueError)


def test_base_not_orthonormal_shows_the_matrix(tmp_path):
    path = write(tmp_path, edited(set_key("fingers", 1, "base", 0, [-1.1, 0, 0, 0.08])), "json")
    with pytest.raises(_core.InvalidInputError, match=r"^fingers\[1\]\.base: expected an orthonormal rotation "
                       r"\(R\^T R = I within 1e-9\) with last row \[0 0 0 1\], got \[\[-1\.1, 0, 0, 0\.08\]"):
        _core.read_grasp(path)


@pytest.mark.parametrize("literal,field,expected", [
    ("nan", "contacts[0].friction", "a finite number > 0"),
    ("inf", "contacts[0].friction", "a finite number > 0"),
])
def test_toml_nan_and_inf(tmp_path, literal, field, expected):
    # JSON cannot spell NaN; TOML can, so the check behind it is reachable.
    text = to_toml(VALID).replace("friction = 0.6", f"friction = {literal}")
    with pytest.raises(_core.InvalidInputError) as info:
        _core.parse_grasp(text, "toml")
    assert str(info.value) == f"{field}: expected {expected}, got {literal}"


def test_toml_nan_in_matrix():
    text = to_toml(VALID).replace("[0.05, 0, 0, 0.1]", "[0.05, nan, 0, 0.1]")
    with pytest.raises(_core.InvalidInputError, match=r"^fingers\[0\]\.dh\[1\]\[1\]: expected a finite number, got nan$"):
        _core.parse_grasp(text, "toml")


def test_json_nan_is_a_syntax_error(tmp_path):
    path = tmp_path / "nan.json"
    path.write_text(json.dumps(edited(set_key("contacts", 0, "friction", float("nan")))))
    with pytest.raises(_core.InvalidInputError, match=r"^file: expected valid JSON, got parse error at line \d+"):
        _core.read_grasp(path)


@pytest.mark.parametrize("fmt,text,expected", [
    ("json", '{"format": "tgq-grasp/1",', "valid JSON"),
    ("toml", 'format = "tgq-grasp/1"\n[grasp\n', "valid TOML"),
])
def test_syntax_errors(tmp_path, fmt, text, expected):
    path = tmp_path / f"broken.{fmt}"
    path.write_text(text)
    with pytest.raises(_core.InvalidInputError) as info:
        _core.read_grasp(path)
    msg = str(info.value)
    assert msg.startswith(f"file: expected {expected}, got ")
    assert "\n" not in msg
    assert info.value.field == "file"


def test_file_errors(tmp_path):
    other = tmp_path / "grasp.yaml"
    other.write_text("{}")
    with pytest.raises(_core.InvalidInputError, match=r"^file: expected a \.json or \.toml file, got .*grasp\.yaml$"):
        _core.read_grasp(other)
    with pytest.raises(_core.InvalidInputError, match=r"^file: expected a readable file, got .*missing\.json$"):
        _core.read_grasp(tmp_path / "missing.json")
    with pytest.raises(_core.InvalidInputError, match=r'^parse_grasp\(format\): expected "json" or "toml", got "yml"$'):
        _core.parse_grasp("{}", "yml")


def test_characteristic_length(tmp_path):
    d = edited(both(drop_key("grasp", "torque_scale"), set_key("grasp", "characteristic_length", 0.08)))
    assert _core.read_grasp(write(tmp_path, d, "json")).torque_scale == 1 / 0.08
    d["grasp"]["torque_scale"] = 1 / 0.08
    assert _core.read_grasp(write(tmp_path, d, "toml")).torque_scale == 1 / 0.08
    d["grasp"]["torque_scale"] = 13.0
    with pytest.raises(_core.InvalidInputError,
                       match=r"^grasp\.characteristic_length: expected 1/torque_scale = .* when both are given, got 0\.08$"):
        _core.read_grasp(write(tmp_path, d, "json"))


def test_json_and_toml_give_equal_fields(tmp_path):
    from_json = _core.read_grasp(write(tmp_path, VALID, "json"))
    from_toml = _core.read_grasp(write(tmp_path, VALID, "toml"))
    assert grasp_fields(from_json) == grasp_fields(from_toml)
    # And the values are the ones written, not merely equal to each other.
    assert from_json.fingers[1].posture[2] == 1 / 3
    assert from_json.fingers[0].dh[0, 1] == math.pi / 2
    assert from_json.fingers[0].moment_arms[1, 3] == -0.008
    assert from_json.fingers[1].min_tensions is None
    assert from_json.contacts[0].cone_reference is None
    np.testing.assert_array_equal(from_json.contacts[1].cone_reference, [0, 0, 1])


def test_shipped_example_files_agree():
    a = _core.read_grasp(DATA / "valid_two_finger.json")
    b = _core.read_grasp(str(DATA / "valid_two_finger.toml"))
    assert grasp_fields(a) == grasp_fields(b)


def test_json_round_trip_is_bit_identical(tmp_path):
    d = edited(both(set_key("fingers", 0, "dh", 1, [0.1 + 0.2, -0.0, 5e-324, 1e300]),
                    set_key("fingers", 1, "posture", [math.e, -1 / 7, 2.0 ** 55])))
    g = _core.read_grasp(write(tmp_path, d, "json"))
    text = g.to_json()
    again = _core.parse_grasp(text)
    assert grasp_fields(again) == grasp_fields(g)
    assert again.to_json() == text
    assert math.copysign(1.0, again.fingers[0].dh[1, 1]) == -1.0
    # The file's values survive, not just a self-consistent rounding.
    assert again.fingers[0].dh[1, 0] == 0.1 + 0.2
    assert again.fingers[1].posture[1] == -1 / 7


def test_pickle_round_trip():
    g = _core.read_grasp(DATA / "valid_two_finger.json")
    back = pickle.loads(pickle.dumps(g))
    assert isinstance(back, _core.Grasp)
    assert grasp_fields(back) == grasp_fields(g)
    f = pickle.loads(pickle.dumps(g.fingers[1]))
    assert f.name == "thumb" and bits(f.coupling) == bits(g.fingers[1].coupling)
    c = pickle.loads(pickle.dumps(g.contacts[1]))
    assert bits(c.cone_reference) == bits(g.contacts[1].cone_reference) and c.cone_edges == 8


def make_python_grasp(**overrides):
    a = dict(name="a", dh=[[0, math.pi / 2, 0, 0], [0.05, 0, 0, 0]], posture=[0.1, 0.2],
             moment_arms=[[0.01, -0.01, 0.01], [0.01, 0.01, -0.01]], max_tensions=[5, 5, 5])
    b = dict(a, name="b", base=np.diag([-1.0, -1.0, 1.0, 1.0]))
    fingers = [_core.Finger(**a), _core.Finger(**b)]
    contacts = [_core.Contact("a", [1, 0, 0]), _core.Contact("b", normal=np.array([-1.0, 0, 0]), friction=0.4)]
    kwargs = dict(fingers=fingers, contacts=contacts, torque_scale=10.0)
    kwargs.update(overrides)
    return _core.Grasp(**kwargs)


def test_python_constructors_and_properties():
    g = make_python_grasp(torque_origin=[0, 0, 0.5])
    assert [f.name for f in g.fingers] == ["a", "b"]
    assert g.fingers[0].joints == 2 and g.fingers[0].tendons == 3
    np.testing.assert_array_equal(g.fingers[0].base, np.eye(4))
    assert g.contacts[0].friction == 0.5 and g.contacts[0].cone_edges == 8
    assert g.contacts[1].friction == 0.4 and g.contacts[1].torsional_friction == 0.0
    np.testing.assert_array_equal(g.torque_origin, [0, 0, 0.5])
    assert g.torque_scale == 10.0
    assert _core.Grasp(g.fingers, g.contacts, characteristic_length=0.25).torque_scale == 4.0
    assert repr(g).startswith("Grasp(fingers=['a', 'b'], contacts=2")
    assert repr(g.fingers[0]) == "Finger(name='a', joints=2, tendons=3)"
    assert repr(g.contacts[1]).startswith("Contact(finger='b', normal=[-1.0, 0.0, 0.0], friction=0.4")
    # Writable properties; the grasp keeps its own copies.
    c = g.contacts[0]
    c.friction = 0.9
    assert g.contacts[0].friction == 0.5
    g.contacts = [c, g.contacts[1]]
    assert g.contacts[0].friction == 0.9
    g.torque_scale = -1
    with pytest.raises(_core.InvalidInputError, match=r"^grasp\.torque_scale: expected a finite number > 0, got -1$"):
        g.validate()
    with pytest.raises(_core.InvalidInputError, match=r"^grasp\.torque_scale"):
        g.to_json()


@pytest.mark.parametrize("make,field", [
    (lambda: _core.Finger("a", [[0, 0, 0, 0], [1, 2]], [0.1], [[1]], [1]), "Finger.dh"),
    (lambda: _core.Finger("a", "0 0 0 0", [0.1], [[1]], [1]), "Finger.dh"),
    (lambda: _core.Finger("a", [0, 0, 0, 0], [0.1], [[1]], [1]), "Finger.dh"),
    (lambda: _core.Finger("a", [[0, 0, 0, 0]], "0.1", [[1]], [1]), "Finger.posture"),
    (lambda: _core.Finger("a", [[0, 0, 0, 0]], [0.1], [[1]], [1], base=np.eye(3)), "Finger.base"),
    (lambda: _core.Finger("a", [[0, 0, 0, 0]], [0.1], [["x"]], [1]), "Finger.moment_arms"),
    (lambda: _core.Finger(3, [[0, 0, 0, 0]], [0.1], [[1]], [1]), "Finger.name"),
    (lambda: _core.Finger("a", [[0, 0, 0, 0]], [0.1], [[1]], [True]), "Finger.max_tensions"),
    (lambda: _core.Contact("a", [1, 0]), "Contact.normal"),
    (lambda: _core.Contact("a", [1, 0, 0], cone_edges=8.0), "Contact.cone_edges"),
    (lambda: _core.Contact("a", [1, 0, 0], friction="0.5"), "Contact.friction"),
    (lambda: _core.Contact("a", [1, 0, 0], cone_reference=[[0, 0, 1]]), "Contact.cone_reference"),
    # The field table's own checks: a missing field, an unknown or repeated keyword, too many.
    (lambda: _core.Finger("a", [[0, 0, 0, 0]]), "Finger.posture"),
    (lambda: _core.Finger("a", [[0, 0, 0, 0]], [0.1], [[1]], [1], tensions=[1]), "Finger.tensions"),
    (lambda: _core.Contact("a", [1, 0, 0], 0.5, normal=[1, 0, 0]), "Contact.normal"),
    (lambda: _core.Contact("a", [1, 0, 0], 0.5, 8, None, 0.0, None, [0, 0, 0], 1), "Contact"),
    (lambda: make_python_grasp(fingers=["a"]), "Grasp.fingers[0]"),
    (lambda: make_python_grasp(torque_scale=None), "Grasp.torque_scale"),
    (lambda: make_python_grasp(torque_origin=[0, 0]), "Grasp.torque_origin"),
])
def test_python_arguments_are_checked_by_field(make, field):
    with pytest.raises(_core.InvalidInputError) as info:
        make()
    assert info.value.field == field
    assert str(info.value).startswith(f"{field}: expected ")
    assert ", got " in str(info.value)


FINGER_FIELDS = ("name", "dh", "posture", "moment_arms", "max_tensions", "base", "min_tensions", "coupling", "parent",
                 "shared_moment_arms")
CONTACT_FIELDS = ("finger", "normal", "friction", "cone_edges", "cone_reference", "torsional_friction", "link", "point")


def test_field_tables_drive_constructor_properties_and_pickling():
    g = _core.read_grasp(DATA / "valid_two_finger.json")
    for obj, names in ((g.fingers[1], FINGER_FIELDS), (g.contacts[1], CONTACT_FIELDS)):
        cls = type(obj)
        # The constructor takes the fields positionally in table order and by keyword, and
        # the docstring's signature lists them in that order.
        values = [getattr(obj, n) for n in names]
        by_position, by_name = cls(*values), cls(**dict(zip(names, values)))
        back = pickle.loads(pickle.dumps(obj))
        for copy_ in (by_position, by_name, back):
            for n in names:
                a, b = getattr(copy_, n), getattr(obj, n)
                if isinstance(b, dict):
                    same = sorted((k, bits(v)) for k, v in a.items()) == sorted((k, bits(v)) for k, v in b.items())
                else:
                    same = a == b if isinstance(b, (str, int)) or b is None else bits(a) == bits(b)
                assert same, (cls.__name__, n, a, b)
        assert f"{cls.__name__}({', '.join(names[:2])}" in cls.__doc__
    # A setter and the constructor state the same expectation for a field.
    c = _core.Contact("a", [0, 0, 1])
    with pytest.raises(_core.InvalidInputError) as set_error:
        c.cone_edges = 2.5
    with pytest.raises(_core.InvalidInputError) as init_error:
        _core.Contact("a", [0, 0, 1], cone_edges=2.5)
    assert str(set_error.value) == str(init_error.value) == "Contact.cone_edges: expected an integer >= 3, got 2.5"
    # Grasp too: by keyword from its own properties, and its pickled state is the fields
    # (not JSON text), rebuilt and validated by the constructor.
    names = ("fingers", "contacts", "torque_scale", "torque_origin", "tendons", "format_version")
    again = _core.Grasp(**{n: getattr(g, n) for n in names})
    assert grasp_fields(again) == grasp_fields(g)
    state = g.__getstate__()
    assert isinstance(state, tuple) and len(state) == len(names)
    assert ("Grasp(fingers, contacts, torque_scale=None, characteristic_length=None, torque_origin=None, tendons=None, "
            "format_version=None)") in _core.Grasp.__doc__
    with pytest.raises(_core.InvalidInputError, match=r"^Grasp.__setstate__: expected a tuple of 6 fields"):
        _core.Grasp.__new__(_core.Grasp).__setstate__(("x",))
    bad = (state[0], state[1], -1.0) + tuple(state[3:])
    with pytest.raises(_core.InvalidInputError, match=r"^grasp\.torque_scale: expected a finite number > 0"):
        _core.Grasp.__new__(_core.Grasp).__setstate__(bad)
    # None for an optional field is its default; the documented defaults are the C++ ones.
    d = _core.Contact("a", [0, 0, 1], friction=None, cone_edges=None)
    assert (d.friction, d.cone_edges, d.cone_reference, d.torsional_friction) == (0.5, 8, None, 0.0)
    assert ("friction=0.5, cone_edges=8, cone_reference=None, torsional_friction=0.0, link=None, point=None)"
            in _core.Contact.__doc__)


def test_grasp_constructor_validates_with_field_paths():
    g = make_python_grasp()
    f = g.fingers[1]
    f.max_tensions = [5, -2, 5]
    with pytest.raises(_core.InvalidInputError,
                       match=r"^fingers\[1\]\.max_tensions\[1\]: expected a finite number >= 0, got -2$"):
        _core.Grasp([g.fingers[0], f], g.contacts, torque_scale=1.0)
    bad = _core.Contact("c", [0, 0, 1])
    with pytest.raises(_core.InvalidInputError, match=r'^contacts\[1\]\.finger: expected the name of a finger'):
        _core.Grasp(g.fingers, [g.contacts[0], bad], torque_scale=1.0)


# --- tgq-grasp/2: whole hands ---------------------------------------------

WHOLE = json.loads((DATA / "valid_whole_hand.json").read_text())


def whole_fields(g):
    """grasp_fields plus every /2 field, as bytes/strings."""
    extra = ([(f.parent, sorted((k, bits(v)) for k, v in f.shared_moment_arms.items())) for f in g.fingers],
             [(c.link, bits(c.point)) for c in g.contacts],
             [(t.name, struct.pack("<d", t.max_tension), struct.pack("<d", t.min_tension)) for t in g.tendons],
             g.format_version)
    return grasp_fields(g), extra


def write_whole(tmp_path, d, fmt):
    from tgq.grasp_io import to_toml as tgq_to_toml
    path = tmp_path / f"grasp.{fmt}"
    path.write_text(json.dumps(d, allow_nan=False) if fmt == "json" else tgq_to_toml(d))
    return path


def whole_edited(edit):
    d = copy.deepcopy(WHOLE)
    edit(d)
    return d


def test_whole_hand_reads_alike_from_json_and_toml_and_round_trips(tmp_path):
    import tgq
    g = _core.read_grasp(str(write_whole(tmp_path, WHOLE, "json")))
    h = _core.read_grasp(str(write_whole(tmp_path, WHOLE, "toml")))
    assert whole_fields(g) == whole_fields(h)
    assert g.format_version == 2 and not g.is_minkowski()
    assert [t.name for t in g.tendons] == ["flexor"]
    assert g.fingers[1].parent == "wrist" and g.fingers[0].parent is None
    assert list(g.fingers[2].shared_moment_arms) == ["flexor"]
    assert g.contacts[0].link is None and g.contacts[1].link == 2
    for suffix in ("json", "toml"):
        path = tgq.write_grasp(g, tmp_path / f"again.{suffix}")
        assert whole_fields(tgq.read_grasp(path)) == whole_fields(g)
    assert whole_fields(pickle.loads(pickle.dumps(g))) == whole_fields(g)


WHOLE_CASES = [
    ("link out of range", set_key("contacts", 1, "link", 4), "contacts[1].link",
     'an integer 0 ... 3 (a frame of finger "index")', "4"),
    ("unknown tendon name", set_key("fingers", 1, "shared_moment_arms", {"flexr": [0, 0, 0]}),
     "fingers[1].shared_moment_arms.flexr", "the name of a top-level tendon", '"flexr"'),
    ("wrong length", set_key("fingers", 1, "shared_moment_arms", {"flexor": [0, 0]}),
     "fingers[1].shared_moment_arms.flexor", "3 numbers (one per dh row)", "2"),
    ("missing parent", set_key("fingers", 1, "parent", "elbow"), "fingers[1].parent",
     "the name of another finger", '"elbow"'),
    ("cycle of parents", set_key("fingers", 0, "parent", "thumb"), "fingers[0].parent",
     "a finger that is not below this one", '"thumb" (a cycle: thumb -> wrist -> thumb)'),
    ("tendon named twice", lambda d: d["tendons"].append(dict(d["tendons"][0])), "tendons[1].name",
     "a unique tendon name (it is used by an earlier tendon)", '"flexor"'),
    ("tendon no finger names", lambda d: d["tendons"].append({"name": "spare", "max_tension": 2.0}),
     "tendons[1].name", "a tendon some finger's shared_moment_arms names", '"spare"'),
    ("/2 field in a /1 file", set_key("format", "tgq-grasp/1"), "fingers[1].parent",
     "no such key in a tgq-grasp/1 file (it needs format tgq-grasp/2)", '"wrist"'),
    ("bad point", set_key("contacts", 1, "point", [0.0, 1.0]), "contacts[1].point", "3 numbers", "2"),
]


@pytest.mark.parametrize("fmt", ["json", "toml"])
@pytest.mark.parametrize("edit,field,expected,got", [c[1:] for c in WHOLE_CASES], ids=[c[0] for c in WHOLE_CASES])
def test_whole_hand_errors_name_the_field(tmp_path, fmt, edit, field, expected, got):
    with pytest.raises(_core.InvalidInputError) as e:
        _core.read_grasp(str(write_whole(tmp_path, whole_edited(edit), fmt)))
    assert str(e.value) == f"{field}: expected {expected}, got {got}"


def test_whole_hand_python_objects():
    import tgq
    g = _core.read_grasp(str(DATA / "valid_whole_hand.json"))
    t = tgq.Tendon("flexor", 40.0, min_tension=1.0)
    assert (t.name, t.max_tension, t.min_tension) == ("flexor", 40.0, 1.0)
    # Rebuilt from its parts, the grasp infers /2 from the fields it uses.
    h = tgq.Grasp(g.fingers, g.contacts, torque_scale=g.torque_scale, torque_origin=g.torque_origin, tendons=[t])
    assert h.format_version == 2 and whole_fields(h) == whole_fields(g)
    one = _core.read_grasp(str(DATA / "valid_two_finger.json"))
    assert tgq.Grasp(one.fingers, one.contacts, torque_scale=1.0).format_version == 1
    with pytest.raises(_core.InvalidInputError, match=r"^contacts\[0\]\.link: expected no such field in a "
                                                      r"tgq-grasp/1 grasp"):
        c = one.contacts[0]
        c.link = 3
        tgq.Grasp(one.fingers, [c, one.contacts[1]], torque_scale=1.0, format_version=1)
    with pytest.raises(_core.InvalidInputError, match=r"^Contact\.link: expected an integer 0 \.\.\. n, or None"):
        tgq.Contact("index", [1, 0, 0], link=-2)
    with pytest.raises(_core.InvalidInputError, match=r"^Finger\.shared_moment_arms: expected a dict"):
        tgq.Finger("f", [[0, 0, 0, 0]], [0], [[1]], [1], shared_moment_arms=[1, 2])
