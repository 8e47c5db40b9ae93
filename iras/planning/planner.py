"""Plan a goal from Python: the entry point of the task planner.

:func:`plan_goal` loads the planner (``iras/logic/prolog/plan_export.pl`` and what it uses), optional user
rule files, runs ``planner:plan_result/3`` through the embedded engine and returns a
:class:`~iras.planning.plan.Plan` with a :class:`PlanInfo`. Plans are cached on disk
(:mod:`iras.planning.cache`) by goal, rule files, planner sources and cell configuration.
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from iras.errors import IrasError, PrologError, RuleFileError
from iras.planning import cache as plan_cache
from iras.planning.errors import BadGoal, PlanningFailed, PlanningTimeout
from iras.planning.plan import Plan

#: Goal aliases accepted besides the names of ``iras/logic/prolog/goals.pl``.
ALIASES = {
    "paper": "peg_in_block_clamp",
    "table": "peg_in_block_table",
    "two_pegs": "two_pegs_two_holes",
}

_loaded_rules: dict[Path, float] = {}


@dataclass(frozen=True)
class PlanInfo:
    """How a plan was obtained.

    Attributes:
        goal: the goal as given (name or term text), aliases resolved.
        cache: ``"hit"``, ``"miss"`` (planned and stored) or ``"off"`` (cache not used).
        planning_ms: wall time of this call (ms): the search on a miss, the lookup on a hit.
        search_ms: wall time of the search when it ran in this call, else the stored one.
        key: the cache key (``""`` when the cache was not used).
        rules: the user rule files loaded, absolute paths.
    """

    goal: str
    cache: str
    planning_ms: float
    search_ms: float
    key: str
    rules: tuple[str, ...] = ()


def engine():
    """The embedded engine with the planner loaded; when the data folders or their model
    files changed since the last call (another ``--data``, an edited part file), the
    geometric results and cell rows Prolog remembers are forgotten first."""
    global _data_stamp
    from iras.logic.engine import PROLOG_DIR, get_engine

    eng = get_engine()
    eng.consult(PROLOG_DIR / "plan_export.pl")
    stamp = plan_cache.data_stamp()
    if stamp != _data_stamp:
        if _data_stamp is not None:
            eng.query_once("actions:clear_geometry_memo, cell:forget_cell_database")
        _data_stamp = stamp
    return eng


#: :func:`iras.planning.cache.data_stamp` when Prolog's memos were last known to be current.
_data_stamp: tuple | None = None


def goal_names() -> list[str]:
    """The named goals of ``iras/logic/prolog/goals.pl``."""
    eng = engine()
    return sorted({str(r["N"]) for r in eng.query("goals:goal_name(N)")})


def resolve_goal(goal: str) -> str:
    """The goal text after aliases (``paper`` -> ``peg_in_block_clamp``)."""
    if not isinstance(goal, str) or not goal.strip():
        raise BadGoal(repr(goal), "a goal is a goal name or the text of a goal term")
    goal = goal.strip()
    return ALIASES.get(goal, goal)


#: The planner's search may take this long (s) before it is stopped
#: (:class:`~iras.planning.errors.PlanningTimeout`); ``IRAS_PLAN_SECONDS`` overrides.
PLANNING_TIME_LIMIT = 120.0


def planning_time_limit() -> float:
    """:data:`PLANNING_TIME_LIMIT`, or ``IRAS_PLAN_SECONDS`` when it is a positive number.

    Raises:
        InvalidValue: ``IRAS_PLAN_SECONDS`` set to something else.
    """
    raw = os.environ.get("IRAS_PLAN_SECONDS")
    if raw is None or raw == "":
        return PLANNING_TIME_LIMIT
    try:
        v = float(raw)
    except ValueError:
        v = math.nan
    if not (math.isfinite(v) and v > 0):
        from iras.errors import InvalidValue

        raise InvalidValue("IRAS_PLAN_SECONDS", raw, "must be a positive number of seconds")
    return v


def load_rules(paths: Sequence[str | Path]) -> tuple[str, ...]:
    """Load user rule files into the ``actions`` module and check their actions.

    A file is loaded again when it changed since it was last loaded.

    Raises:
        RuleFileError: missing file, syntax error, or an ill-formed action, naming file and line.
    """
    eng = engine()
    done = []
    for p in paths:
        path = Path(p).resolve()
        _check_rule_path(path)
        mtime = path.stat().st_mtime
        if _loaded_rules.get(path) != mtime:
            try:
                eng.load_rules(path, module="actions")
            except RuleFileError as exc:
                raise _tidy(exc, path) from None
            _loaded_rules[path] = mtime
        problems = eng.query_once(
            "atom_string(_A, F), actions:check_rule_file(_A, _Ps0), "
            "findall([_L, _M], member(problem(_, _L, _M), _Ps0), Ps)",
            F=str(path),
        )["Ps"]
        if problems:
            line, message = int(problems[0][0]), str(problems[0][1])
            more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
            unload_rules([path])
            raise RuleFileError(path, line or None, f"{message}{more}")
        done.append(str(path))
    return tuple(done)


def _check_rule_path(path: Path) -> None:
    """Raise :class:`RuleFileError` when ``path`` is not a readable file."""
    if path.is_dir():
        raise RuleFileError(path, None, "is a directory, not a rule file")
    if not path.is_file():
        raise RuleFileError(path, None, "no such rule file")
    try:
        with path.open("rb"):
            pass
    except OSError as exc:
        raise RuleFileError(path, None, f"cannot be read ({exc.strerror or exc})") from None


#: A goal text that is a bare name (not a term with arguments, not a list).
_NAME = re.compile(r"[a-z][A-Za-z0-9_]*")
_KPEG = re.compile(r"kpeg_(-?\d+)")


def _check_goal_name(text: str) -> None:
    """Raise :class:`BadGoal` for a bare name that no goal of ``iras/logic/prolog/goals.pl`` has (the
    built-in actions achieve only compound goals, so such a name can never be planned)."""
    if not _NAME.fullmatch(text):
        return
    m = _KPEG.fullmatch(text)
    if m and not 1 <= int(m.group(1)) <= 6:
        raise BadGoal(text, "the k-peg family has k = 1 .. 6 (kpeg_1 .. kpeg_6)")
    names = goal_names()
    if text not in names and not m:
        known = sorted(names + list(ALIASES))
        raise BadGoal(
            text,
            f"unknown goal name (known names: {', '.join(known)}; or give a "
            'goal term such as "[holding(peg, G, P)]")',
        )


def _tidy(exc: RuleFileError, path: Path) -> RuleFileError:
    """The same error without Prolog's own ``FILE:LINE:COL:`` prefix in the message (the
    error names file and line already)."""
    text = str(exc)
    m = re.search(re.escape(str(exc.file or path)) + r":(\d+):(\d+): (.*)$", text, re.S)
    if not m:
        return exc
    return RuleFileError(
        exc.file or path, int(m.group(1)), f"column {m.group(2)}: {m.group(3)}", term=exc.term
    )


def unload_rules(paths: Sequence[str | Path]) -> None:
    """Forget the rule files' clauses (tests, the console)."""
    eng = engine()
    for p in paths:
        path = Path(p).resolve()
        eng.query_once("atom_string(_A, F), unload_file(_A)", F=str(path))
        _loaded_rules.pop(path, None)


def action_sources() -> dict[str, str]:
    """Action name -> the file of the first rule that defines it (``iras/logic/prolog/actions.pl`` or a
    user's rule file loaded now)."""
    out: dict[str, str] = {}
    q = (
        "clause(actions:rule(_, template(_, _N, _, _, _, _), _), _, _R), "
        "nonvar(_N), functor(_N, Name, _), clause_property(_R, file(F))"
    )
    for row in engine().query(q):
        out.setdefault(str(row["Name"]), str(row["F"]))
    return out


def cell_signature() -> str:
    """The Prolog cell database as text (part of the cache key)."""
    return str(engine().query_once("cell:cell_signature(_S), format(string(T), '~q', [_S])")["T"])


def plan_goal(
    goal: str = "paper",
    rules: Sequence[str | Path] | None = None,
    use_cache: bool = True,
    options: dict[str, int] | None = None,
    cache_dir: str | Path | None = None,
) -> tuple[Plan, PlanInfo]:
    """Plan ``goal`` and return ``(plan, info)``.

    Args:
        goal: a goal name of ``iras/logic/prolog/goals.pl`` (``peg_in_block_clamp``, ``kpeg_3``, ...), an
            alias (``paper``), or the text of a goal term or list of goal terms.
        rules: user rule files (``.pl``) with more actions, loaded before planning; rule
            files an earlier call loaded and this one does not name are unloaded first.
        use_cache: look the plan up in, and store it into, the on-disk plan cache.
        options: planner bounds ``max_actions``, ``max_reopen``, ``max_nodes``.
        cache_dir: the cache directory (default ``~/.cache/iras/plans`` or ``$IRAS_PLAN_CACHE``).

    Raises:
        BadGoal: the goal text is not a goal name nor a term.
        RuleFileError: a rule file cannot be loaded or has an ill-formed action.
        PlanningFailed: there is no plan within the bound (the reason says why).
    """
    t0 = time.perf_counter()
    text = resolve_goal(goal)
    opts = dict(options or {})
    for k, v in opts.items():
        if k not in ("max_actions", "max_reopen", "max_nodes") or not isinstance(v, int) or v < 0:
            raise BadGoal(text, f"bad planner option {k}={v!r}")
    rule_paths = tuple(str(Path(r).resolve()) for r in (rules or ()))
    for r in rule_paths:
        _check_rule_path(Path(r))
    # The key hashes the files the plan depends on (cell.pl among them), so a hit needs no
    # Prolog at all.
    key = plan_cache.plan_key(text, "", rule_paths, opts) if use_cache else ""
    if use_cache:
        hit = plan_cache.load(key, cache_dir)
        if hit is not None:
            plan = Plan.from_dict(hit["plan"])
            if _adopt_poses(plan, hit.get("pose_entries", {})):
                ms = (time.perf_counter() - t0) * 1000
                return plan, PlanInfo(
                    text, "hit", ms, float(hit.get("search_ms", 0.0)), key, rule_paths
                )
            # the ids do not name their poses (another version's entry): plan afresh (a miss)
    if not rule_paths:  # (after the cache: a hit needs no Prolog)
        _check_goal_name(text)
    # exactly the given rule files: forget those an earlier call loaded
    unload_rules([p for p in _loaded_rules if str(p) not in rule_paths])
    load_rules(rule_paths)
    eng = engine()
    prolog_opts = "[" + ", ".join(f"{k}({v})" for k, v in sorted(opts.items())) + "]"
    t1 = time.perf_counter()
    limit = planning_time_limit()
    try:
        d = eng.query_once(
            f"bridge:within_seconds({limit}, plan_export:goal_plan_dict(G, {prolog_opts}, D))",
            G=text,
        )["D"]
    except PrologError as exc:
        if "iras_time_limit" in (exc.term or ""):
            raise PlanningTimeout(text, limit, tuple(rule_paths)) from None
        if "syntax_error" in (exc.term or "") or "syntax" in str(exc).lower():
            raise BadGoal(
                text,
                "neither a goal name nor a well-formed goal term "
                f"(known names: {', '.join(goal_names())})",
            ) from None
        raise BadGoal(text, str(exc)) from None
    search_ms = (time.perf_counter() - t1) * 1000
    if _false(d.get("ok")):
        raise PlanningFailed(text, str(d.get("reason")))
    plan = Plan.from_dict(d)
    plan = _with_poses(plan)
    if use_cache:
        plan_cache.store(
            key,
            {
                "goal": text,
                "search_ms": search_ms,
                "plan": plan.to_dict(),
                "pose_entries": _pose_entries(plan),
            },
            cache_dir,
        )
    ms = (time.perf_counter() - t0) * 1000
    return plan, PlanInfo(text, "miss" if use_cache else "off", ms, search_ms, key, rule_paths)


def _false(v: Any) -> bool:
    return v is False or v == "false"


def _pose_entries(plan: Plan) -> dict[str, list[Any]]:
    """``{id: [part, kind]}`` of the plan's poses (:attr:`Plan.poses`): with the matrices,
    what another process needs to enter them under the same content-addressed ids."""
    from iras.geometry.poses import pose_entry

    out = {}
    for k in plan.poses:
        try:
            e = pose_entry(k)
        except IrasError:
            continue
        out[k] = [e.part, e.kind]
    return out


def _adopt_poses(plan: Plan, entries: dict[str, list[Any]]) -> bool:
    """Enter a cached plan's poses into this process's pose table under their ids (which
    are functions of the poses, :func:`iras.geometry.poses.pose_id`: nothing is recomputed).
    False when an id does not name its stored content (a cache of another version)."""
    from iras.geometry.poses import adopt_pose

    for k, T in plan.poses.items():
        part, kind = (entries.get(k) or [None, "pose"])[:2]
        if not adopt_pose(k, T, part, kind):
            return False
    return True


def _with_poses(plan: Plan) -> Plan:
    """Attach the 4x4 of every pose id a ``same_pose`` constraint posted (PTm, FTm, ...), so a
    plan read from the cache keeps them."""
    from iras.geometry.poses import pose_entry

    ids = {
        c[2]
        for a in plan.actions
        for c in a.geometric
        if isinstance(c, tuple) and len(c) == 3 and c[0] == "same_pose"
    }
    for name, labels in plan.variables.items():  # the fixture's poses are posted by its rule
        if name.startswith("fpos") and labels:
            ids.update(labels)
    poses: dict[str, list[list[float]]] = {}
    for lab in sorted(x for x in ids if isinstance(x, str)):
        try:
            poses[lab] = pose_entry(lab).T_world_part.tolist()
        except IrasError:
            continue
    if not poses:
        return plan
    return dataclasses.replace(plan, poses=poses)
