"""Every ``iras`` sub-command given bad input, as a demanding user gives it.

Each case runs ``iras`` and asserts the project's rule on bad input: a clear one-line message
on stderr naming what is wrong and where, exit 2 (bad input) or 1 (a run that failed), never a
traceback, an internal error (exit 70), a crash or a hang; and with ``--json`` exactly one JSON
object on stdout (``ok`` false, the same message), nothing else there. Most cases call
:func:`iras.cli.main` in this process (:func:`~tests.cli_helpers.run_cli`: stdout and stderr
caught at the file-descriptor level, so Prolog's own output counts too); a few run the real
``iras`` program (:func:`~tests.cli_helpers.run_program`) for what only a process shows: the
program's exit status and output after its imports and at exit, and ``SWIPL`` pointing at
something that is no usable SWI-Prolog (it matters only before the one engine of a process
starts). Only cases that fail at argument or file checks run the costly commands (``run``,
``batch``, ``vision``).
"""

from __future__ import annotations

import copy
import json
import os
from pathlib import Path

import pytest

from tests.cli_helpers import run_cli, run_program

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "iras" / "data"


def check_bad(res, code: int, *words: str, as_json: bool = True) -> str:
    """Assert the bad-input contract; return the error message."""
    both = res.stdout + res.stderr
    assert "Traceback" not in both, both
    assert res.returncode == code, (res.returncode, both)
    errors = [ln for ln in res.stderr.splitlines() if ln.startswith("iras: ")]
    assert len(errors) == 1, res.stderr
    message = errors[0]
    assert message.startswith("iras: error: "), message
    # one line: nothing but the message on stderr (no usage text, no Prolog noise)
    assert res.stderr.strip() == message, res.stderr
    for w in words:
        assert w.lower() in message.lower(), (w, message)
    if as_json:
        lines = res.stdout.strip().splitlines()
        assert len(lines) == 1, res.stdout
        obj = json.loads(lines[0])
        assert isinstance(obj, dict) and obj["ok"] is False, obj
        assert obj["error"] and obj["error"] in message, (obj, message)
        assert obj["type"] and not obj.get("internal"), obj
    else:
        assert res.stdout == "", res.stdout
    return message


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, Path]:
    """Bad rule, scenario, part, fixture and cell files (and a fake swipl or two)."""
    d = tmp_path_factory.mktemp("bad_input")
    f: dict[str, Path] = {}

    def text(name: str, content: str) -> Path:
        p = d / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(content)
        f[name] = p
        return p

    text("syntax.pl", "ok.\nfoo(:- bar.\n")
    text("no_action.pl", "action(x).\n")
    text("empty.pl", "")
    text("halts.pl", ":- halt.\n")
    text("halts_later.pl", "ok.\n:- initialization(halt(3)).\n")
    text("bad.json", "{bad")
    text("list.json", "[1, 2]")
    (d / "folder.pl").mkdir()
    (d / "folder.json").mkdir()
    f["folder.pl"], f["folder.json"] = d / "folder.pl", d / "folder.json"
    f["a_file"] = text("a_file", "x")

    cell = json.loads((DATA / "cell.json").read_text())
    c = copy.deepcopy(cell)
    c["fixtures"][0]["T_world_fixture"]["xyz"][0] = float("nan")
    text("cell_nan.json", json.dumps(c))
    peg = json.loads((DATA / "parts" / "peg.json").read_text())
    p = copy.deepcopy(peg)
    p["faces"][0]["normal"] = [float("nan"), 0, -1]
    text("nan_normal/peg.json", json.dumps(p))
    p = copy.deepcopy(peg)
    p["faces"][1]["id"] = p["faces"][0]["id"]
    text("dup_face/peg.json", json.dumps(p))
    clamp = json.loads((DATA / "fixtures" / "clamp.json").read_text())
    x = copy.deepcopy(clamp)
    x["approach_point"][2] = float("inf")
    text("clamp_inf.json", json.dumps(x))

    # a program that answers like SWI-Prolog 8.4.2, and one that is no SWI-Prolog
    old = text("old/swipl", "#!/bin/sh\necho 'PLVERSION=\"80402\";'\necho 'PLBASE=\"/nowhere\";'\n")
    old.chmod(0o755)
    other = text("other/swipl", "#!/bin/sh\nexit 3\n")
    other.chmod(0o755)
    text("noexec/swipl", "not a program")
    return f


# -- usage errors: argparse's text becomes the one-line message (and the JSON object) ---------

USAGE = [
    (["nosuchcmd"], "nosuchcmd"),
    (["plan", "--max-nodes", "abc"], "--max-nodes"),
    (["plan", "--bogus-flag"], "--bogus-flag"),
    (["run", "--seed", "abc"], "--seed"),
    (["run", "--sensor", "foo"], "--sensor"),
    (["batch"], "--trials"),
    (["batch", "--trials", "1.5"], "--trials"),
    (["batch", "--trials", "1", "--jobs", "two"], "--jobs"),
    (["batch", "--trials", "1", "--sensor", "x"], "--sensor"),
    (["vision", "bogus"], "bogus"),
    (["vision", "show"], "--seed"),
    (["vision", "train", "--views", "abc"], "--views"),
]


@pytest.mark.parametrize("args, word", USAGE, ids=[" ".join(a) for a, _ in USAGE])
def test_usage_error_is_one_line_and_one_json_object(args, word):
    check_bad(run_cli(*args, "--json"), 2, word)


def test_usage_error_without_json_prints_nothing_on_stdout():
    # the real program: nothing on its stdout, up to its exit, and its exit status
    check_bad(run_program("run", "--seed", "-x1"), 2, "--seed", as_json=False)


# -- plan and console: goals and rule files ------------------------------------------------

PLAN = [
    (["nosuchgoal"], 2, ["nosuchgoal", "unknown goal name", "peg_in_block_clamp"]),
    (["kpeg_9"], 2, ["kpeg_9", "1 .. 6"]),
    (["assembled("], 2, ["assembled(", "bad goal"]),
    (["--max-nodes", "-5"], 2, ["--max-nodes", "-5"]),
    (["--max-actions", "0"], 2, ["--max-actions", "0"]),
    (["[holding(gizmo, _, _)]", "--no-cache"], 1, ["gizmo", "no plan"]),
    (
        [
            "[assembled(peg_on_gizmo, gripper_held_object(peg), placed_object(gizmo, regrasp_area, "
            "c), mate_faces([]), mate_transform(peg_in_block_hole), mate_vector([0, 0, -1]))]",
            "--no-cache",
        ],
        1,
        ["unknown_part(gizmo)"],
    ),
]


@pytest.mark.parametrize("args, code, words", PLAN, ids=[a[0][:30] for a, _, _ in PLAN])
def test_plan_bad_goal_or_bound(args, code, words):
    # a plan that fails (exit 1) after SWI-Prolog started runs as the real program: its exit
    # status, and one JSON object on its stdout up to the end of the process
    run = run_program if args[0] == "[holding(gizmo, _, _)]" else run_cli
    check_bad(run("plan", *args, "--json"), code, *words)


@pytest.fixture
def forget_rule_files(files, tmp_path):
    """A process loads rule files into a fresh engine: after a case, the engine of this
    process forgets the rule files (a file that failed to load leaves its clauses there)."""
    yield
    from iras.logic import engine

    if engine._engine is not None:
        from iras.planning.planner import unload_rules

        pl = [*files.values(), *tmp_path.iterdir()]
        unload_rules([p for p in pl if p.suffix == ".pl" and p.is_file()])


RULES = [
    ("missing.pl", ["missing.pl", "no such rule file"]),
    ("folder.pl", ["folder.pl", "directory"]),
    ("syntax.pl", ["syntax.pl:2:", "syntax error"]),
    ("no_action.pl", ["no_action.pl", "no rule/3"]),
    ("empty.pl", ["empty.pl", "defines no action"]),
    ("halts.pl", ["halts.pl:1:", "halt"]),
    ("halts_later.pl", ["halts_later.pl", "halt"]),
]


@pytest.mark.parametrize("name, words", RULES, ids=[n for n, _ in RULES])
def test_plan_bad_rule_file(files, name, words, forget_rule_files):
    path = files.get(name, Path(files["bad.json"]).parent / name)
    check_bad(run_cli("plan", "--rules", str(path), "--no-cache", "--json"), 2, *words)


def test_plan_bad_rule_file_without_json(files, forget_rule_files):
    check_bad(
        run_cli("plan", "--rules", str(files["syntax.pl"]), "--no-cache"),
        2,
        "syntax.pl:2:",
        as_json=False,
    )


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads a file whatever its mode")
def test_plan_unreadable_rule_file(tmp_path, forget_rule_files):
    p = tmp_path / "secret.pl"
    p.write_text("ok.\n")
    p.chmod(0)
    check_bad(run_cli("plan", "--rules", str(p), "--json"), 2, "secret.pl", "cannot be read")


@pytest.mark.parametrize(
    "name, words", [("syntax.pl", ["syntax.pl:2:"]), ("missing.pl", ["no such rule file"])]
)
def test_console_bad_rule_file(files, name, words, forget_rule_files):
    path = files.get(name, Path(files["bad.json"]).parent / name)
    check_bad(run_cli("console", "--rules", str(path), "--json"), 2, *words)


# -- run and batch: fail at argument checking, before any episode ----------------------------

RUN = [
    (["--seed", "-1"], ["--seed", "-1"]),
    (["--scenario", "nosuch"], ["scenario", "nosuch", "peg_in_block_clamp"]),
    (["--faults", "bogus=0.1"], ["fault", "bogus", "slip"]),
    (["--faults", "slip=nan"], ["slip", "nan"]),
    (["--faults", "slip"], ["slip", "name=value"]),
]


@pytest.mark.parametrize("args, words", RUN, ids=[" ".join(a) for a, _ in RUN])
def test_run_bad_argument(args, words):
    check_bad(run_cli("run", *args, "--json"), 2, *words)


def test_run_bad_scenario_file(files):
    check_bad(run_cli("run", "--scenario", str(files["bad.json"]), "--json"), 2, "bad.json", "json")


BATCH = [
    (["--trials", "0"], ["--trials", "0"]),
    (["--trials", "-3"], ["--trials", "-3"]),
    (["--trials", "1", "--jobs", "0"], ["--jobs", "0"]),
    (["--trials", "1", "--jobs", "-1"], ["--jobs", "-1"]),
    (["--trials", "1", "--seed", "-1"], ["--seed", "-1"]),
    (["--trials", "1", "--faults", "jam=nan"], ["jam", "nan"]),
    (["--trials", "1", "--faults", "slip=-0.1"], ["slip", "-0.1", "[0, 1]"]),
    (["--trials", "1", "--faults", "bump=1.5"], ["bump", "1.5", "[0, 1]"]),
    (["--trials", "1", "--faults", "slip=inf"], ["slip", "inf"]),
    (["--trials", "1", "--faults", "slip=0.1,slip=0.2"], ["slip", "twice"]),
    (["--trials", "1", "--faults", "=0.1"], ["fault name"]),
    (["--trials", "1", "--faults", "slip=0.1,,jam=0.1"], ["name=value"]),
    (["--trials", "10", "--faults", "wobble=1"], ["wobble", "slip, bump, jam"]),
    (["--trials", "1", "--scenario", "nosuch"], ["scenario", "nosuch"]),
]


@pytest.mark.parametrize("args, words", BATCH, ids=[" ".join(a) for a, _ in BATCH])
def test_batch_bad_argument(args, words):
    check_bad(run_cli("batch", *args, "--json"), 2, *words)


# -- cell --check: malformed and NaN model files ---------------------------------------------

CELL = [
    ("cell_nan.json", ["cell_nan.json", "T_world_fixture", "nan"]),
    ("nan_normal/peg.json", ["peg.json", "faces[0].normal", "nan"]),
    ("dup_face/peg.json", ["peg.json", "twice"]),
    ("clamp_inf.json", ["clamp_inf.json", "approach_point", "inf"]),
    ("bad.json", ["bad.json", "invalid json", "line 1"]),
    ("list.json", ["list.json", "object"]),
    ("folder.json", ["folder.json"]),
    ("missing.json", ["missing.json"]),
]


@pytest.mark.parametrize("name, words", CELL, ids=[n for n, _ in CELL])
def test_cell_check_bad_model_file(files, name, words):
    path = files.get(name, Path(files["bad.json"]).parent / name)
    check_bad(run_cli("cell", "--check", str(path), "--json"), 2, *words)


# -- vision show: bad seed and places it cannot write to ------------------------------------


def test_vision_show_negative_seed(tmp_path):
    check_bad(
        run_cli("vision", "show", "--seed", "-1", "--out", str(tmp_path), "--json"),
        2,
        "--seed",
        "-1",
    )
    assert not list(tmp_path.iterdir())


def test_vision_train_negative_seed_writes_nothing():
    check_bad(run_cli("vision", "train", "--seed", "-1", "--json"), 2, "--seed", "-1")


@pytest.mark.parametrize("where", ["a_file", "a_file/sub", "/proc/no_such_folder"])
def test_vision_show_unwritable_out(files, where):
    out = where if where.startswith("/") else str(files["a_file"].parent / where)
    check_bad(run_cli("vision", "show", "--seed", "0", "--out", out, "--json"), 2, "--out", out)


# -- SWIPL pointing at something that is not a usable SWI-Prolog -----------------------------
# (real processes: SWIPL is read once, when a process starts its one SWI-Prolog engine)

SWIPL = [
    ("missing", ["not an executable"]),
    ("noexec/swipl", ["not an executable"]),
    ("folder.pl", ["not an executable"]),
    ("old/swipl", ["8.4.2", "too old", "9.1.12"]),
    ("other/swipl", ["PLVERSION", "SWI-Prolog"]),
]


@pytest.mark.parametrize("name, words", SWIPL, ids=[n for n, _ in SWIPL])
def test_doctor_with_unusable_swipl(files, name, words):
    path = files.get(name, Path(files["bad.json"]).parent / name)
    check_bad(run_program("doctor", "--json", env={"SWIPL": str(path)}), 2, str(path), *words)


@pytest.mark.parametrize("cmd", [["plan", "--no-cache"], ["console"]])
def test_prolog_commands_with_too_old_swipl(files, cmd):
    check_bad(run_program(*cmd, "--json", env={"SWIPL": str(files["old/swipl"])}), 2, "too old")
