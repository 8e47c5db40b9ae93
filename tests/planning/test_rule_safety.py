"""Rule files cannot reach the operating system, halt the process or hang the planner: they are
checked before anything of them runs (rule_safety.pl), and planning runs under a time limit."""

from __future__ import annotations

import json

import pytest

from iras.cli import main
from iras.errors import RuleFileError
from iras.planning import plan_goal
from iras.planning.errors import PlanningTimeout

LOOP = (
    "rule(looped(X), template(_, loop(X), [], uncertainty_check(none, []), [looped(X)], []),"
    " []) :- repeat, fail.\n"
)


@pytest.mark.parametrize(
    ("text", "line", "says"),
    [
        (":- shell('touch {m}').\n", 1, "directive"),
        ("fact(a).\n:- initialization(shell('touch {m}')).\n", 2, "directive"),
        ("r(T) :-\n    T = 1,\n    shell('touch {m}').\n", 1, "shell/1"),
        ("r(_) :- janus:py_call(os:system('touch {m}'), _).\n", 1, "janus:py_call/2"),
        ("r(_) :- open('{m}', write, S), close(S).\n", 1, "open/3"),
        ("r(_) :- halt(9).\n", 1, "halt/1"),
        ("user:term_expansion(_, _) :- shell('touch {m}').\n", 1, "term_expansion/2"),
    ],
)
def test_a_hostile_rule_file_is_refused_with_file_and_line_having_done_nothing(
    tmp_path, capsys, text, line, says
):
    marker = tmp_path / "touched"
    rules = tmp_path / "hostile.pl"
    # the text is valid otherwise: appended to a good action it must still be refused
    rules.write_text(text.format(m=marker))
    with pytest.raises(RuleFileError) as e:
        plan_goal("paper", rules=[str(rules)], use_cache=False)
    assert e.value.line == line and says in str(e.value) and str(rules) in str(e.value)
    assert not marker.exists()
    code = main(["plan", "paper", "--rules", str(rules), "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 2 and out["type"] == "RuleFileError" and f"{rules}:{line}" in out["error"]
    assert not marker.exists()


def test_a_rule_body_that_loops_ends_in_a_timeout_naming_the_rule_file(tmp_path, monkeypatch):
    rules = tmp_path / "loop.pl"
    rules.write_text(LOOP)
    monkeypatch.setenv("IRAS_PLAN_SECONDS", "1.5")
    with pytest.raises(PlanningTimeout) as e:
        plan_goal("looped(block)", rules=[str(rules)], use_cache=False)
    assert e.value.seconds == 1.5 and str(rules) in str(e.value)
    # the engine is usable afterwards
    monkeypatch.delenv("IRAS_PLAN_SECONDS")
    plan, _ = plan_goal("paper", use_cache=False)
    assert plan.actions


def test_a_bad_time_limit_is_refused(monkeypatch):
    from iras.errors import InvalidValue

    monkeypatch.setenv("IRAS_PLAN_SECONDS", "-3")
    with pytest.raises(InvalidValue, match="IRAS_PLAN_SECONDS"):
        plan_goal("paper", use_cache=False)
