"""``iras cell``: what the model database holds (parts, fixtures, mates, cell layout).

With ``--json`` one object: ``parts`` (each ``name``, ``faces``, ``stable_pose_classes``
(``[{name, probability}]``), ``grasps`` (count), ...), ``fixtures`` (each ``name``,
``opening_m``), ``mate`` (the first mate) and ``mates`` (all: ``kind`` ``"round"`` with the
peg and hole radii, or ``"rect"`` with the peg and hole sections, the per-side and angular
clearances and the equivalent mate angles; both with the clearance and mate vector).
``--check FILE`` loads one part, fixture or cell file (a copy a user is editing; the kind is
read from its ``format``) and reports it, or the problem with it (exit 2). For a part it also
reports, for each of its mates, how many grasps are free of the mate partner at the mate
(``mate_grasps``, as the planner's assemble rule computes them) alone and for each named goal
that uses the mate (with the goal's fixture and contact face pairs), and warns (on stderr,
and as ``warnings`` in the JSON; the exit code stays 0) about pose classes with no pickup
grasp and mates or goals whose mate-grasp set is empty (no plan can exist for them).
"""

from __future__ import annotations

import argparse
import math
from typing import Any

from iras.commands._output import emit_json, say, warn

HELP = "show the part, fixture and mate models of the cell (or check one model file)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """``--check FILE``: validate and describe one part, fixture or cell file instead of the
    database."""
    parser.add_argument(
        "--check", metavar="FILE", help="load and describe this part, fixture or cell file"
    )


def _part_entry(part) -> dict[str, Any]:
    from iras.geometry import grasps, pickup_grasps, stable_pose_classes

    classes = stable_pose_classes(part)
    return {
        "name": part.name,
        "description": part.description,
        "file": str(part.path),
        "faces": list(part.faces),
        "fiducials": len(part.fiducials),
        "grasp_features": list(part.grasp_features),
        "mass_kg": part.mass,
        "extents_m": [float(x) for x in part.mesh.extents],
        "stable_pose_classes": [
            {
                "name": c.name,
                "probability": float(c.probability),
                "faces": list(c.faces),
                "pickup_grasps": len(pickup_grasps(part, c)),
            }
            for c in classes
        ],
        "grasps": len(grasps(part)),
    }


def _mate_entry(mate_id: str) -> dict[str, Any]:
    from iras.geometry.mates import mated_pose

    m = mated_pose(mate_id)
    entry: dict[str, Any] = {
        "id": mate_id,
        "kind": m.kind,
        "peg_part": m.mate.part,
        "hole_part": m.mate.other_part,
    }
    if m.kind == "rect":
        entry.update(
            peg_size_m=[float(x) for x in m.peg.size],
            hole_size_m=[float(x) for x in m.hole.size],
            clearances_m=[float(x) for x in m.clearances],
            angular_clearance_rad=float(m.angular_clearance),
            symmetry_angles_rad=[float(x) for x in m.symmetry_angles],
        )
    else:
        entry.update(peg_radius_m=float(m.peg.radius), hole_radius_m=float(m.hole.radius))
    entry.update(clearance_m=float(m.clearance), mate_vector=[float(x) for x in m.insertion])
    return entry


def _mate_line(m: dict[str, Any]) -> str:
    """The text line of one mate entry (:func:`_mate_entry`)."""
    if m["kind"] == "rect":
        peg = " x ".join(f"{x * 1000:.1f}" for x in m["peg_size_m"])
        hole = " x ".join(f"{x * 1000:.1f}" for x in m["hole_size_m"])
        n = len(m["symmetry_angles_rad"])
        return (
            f"mate {m['id']} (rect): {m['peg_part']} ({peg} mm) into {m['hole_part']} "
            f"({hole} mm), clearance {m['clearance_m'] * 1000:.1f} mm "
            f"({', '.join(f'{c * 1000:.1f}' for c in m['clearances_m'])} mm per side, "
            f"{math.degrees(m['angular_clearance_rad']):.1f} deg about the axis), "
            f"{n} equivalent angles"
        )
    return (
        f"mate {m['id']}: {m['peg_part']} (R_p = {m['peg_radius_m'] * 1000:.1f} mm) into "
        f"{m['hole_part']} (R_h = {m['hole_radius_m'] * 1000:.1f} mm), clearance "
        f"{m['clearance_m'] * 1000:.1f} mm"
    )


def _part_lines(p: dict[str, Any]) -> list[str]:
    return [
        f"part {p['name']}: {len(p['faces'])} faces ({', '.join(p['faces'])}), "
        f"{p['grasps']} grasps, {p['mass_kg'] * 1000:.0f} g"
    ] + [
        f"  pose class {c['name']:<18} p = {c['probability']:.3f}  "
        f"({c['pickup_grasps']} pickup grasps)"
        for c in p["stable_pose_classes"]
    ]


def _file_kind(path) -> str:
    """``"fixture"`` or ``"cell"`` when the file says so in its ``format``, else ``"part"``
    (whose loader reports any problem with the file, unreadable JSON included)."""
    from iras.jsonfile import JsonFileError, read_json_file

    try:
        fmt = read_json_file(path, dict).get("format", "")
    except JsonFileError:
        return "part"
    if isinstance(fmt, str) and fmt.startswith("iras-fixture/"):
        return "fixture"
    if isinstance(fmt, str) and fmt.startswith("iras-cell/"):
        return "cell"
    return "part"


def _check_fixture(path) -> tuple[dict[str, Any], list[str]]:
    from iras.geometry import load_fixture

    m = load_fixture(path)
    entry = {
        "name": m.name,
        "file": str(m.path),
        "opening_m": float(m.max_opening),
        "faces": list(m.faces),
        "boxes": [b.id for b in m.boxes],
    }
    return entry, [
        f"fixture model {m.name}: opens to {m.max_opening * 1000:.0f} mm, faces "
        f"{', '.join(m.faces)}"
    ]


def _check_cell(path) -> tuple[dict[str, Any], list[str]]:
    from iras.geometry import load_cell

    c = load_cell(path)
    entry = {"file": str(c.path), "fixtures": list(c.fixtures), "areas": list(c.areas)}
    return entry, [f"cell {c.path}: fixtures {', '.join(c.fixtures)}; areas {', '.join(c.areas)}"]


def _mated_pose(part, mate):
    """``(MatedPose, in_database)`` for ``mate`` of ``part``, with ``part``'s own peg
    feature, or ``(reason, False)`` when there is none. ``in_database``: the database's mate
    of that id is declared by this very file (then ``mates.mated_pose`` resolves it); a copy
    outside the database, which ``mated_pose`` would not find or would read from the
    installed file, is resolved here as ``mated_pose`` does (``mates.resolve_mate``: a round
    peg into a round hole, a rect peg into a rect hole), at its declared angle."""
    from iras.geometry.errors import ModelFileError, UnknownName
    from iras.geometry.mates import find_mate, mated_pose, resolve_mate
    from iras.geometry.parts import load_part

    try:
        owner, _ = find_mate(mate.id)
    except UnknownName:
        owner = None
    if owner is not None and owner.path == part.path:
        return mated_pose(mate.id), True
    other = load_part(mate.other_part)
    try:
        return resolve_mate(part, mate, other), False
    except ModelFileError as exc:
        return exc.problem, False


def _mate_goals() -> list[dict[str, Any]]:
    """The assembled goals of the named goals (``iras/logic/prolog/goals.pl``): goal name, held
    instance, mate id, fixture (``None`` for a base placed on the table) and contact pairs."""
    from iras.planning.planner import engine

    q = (
        "goals:goal_name(N), goals:goal(N, _Gs), member(_G, _Gs), "
        "_G =.. [assembled, _, gripper_held_object(H), _B | _Rest], "
        "memberchk(mate_transform(M), _Rest), "
        "(   _B = fixtured_object(_), memberchk(fixture(F), _Rest), "
        "    memberchk(contact_face_pairs(_Ps), _Rest) "
        "->  findall([_X, _Y], member(_X-_Y, _Ps), PL) "
        ";   F = none, PL = [] )"
    )
    return [
        {
            "goal": str(r["N"]),
            "held": str(r["H"]),
            "fixture": None if str(r["F"]) == "none" else str(r["F"]),
            "contact_face_pairs": [[str(a), str(b)] for a, b in r["PL"]],
            "mate": str(r["M"]),
        }
        for r in engine().query(q)
    ]


def _mate_report(part) -> tuple[list[dict[str, Any]], list[str]]:
    """Per mate of ``part``: the number of grasps free of the partner at the mate, alone
    and as each named goal with the mate places it (``mate_grasps``, the assemble rule's
    predicate); and a warning for each empty set."""
    from iras.errors import IrasError
    from iras.geometry.grasp_sets import fixture_pose_for, mate_grasps, mate_ok_grasps
    from iras.geometry.mates import resolve_mate
    from iras.geometry.parts import load_part

    if not part.mates:
        return [], []
    goals = _mate_goals()
    out: list[dict[str, Any]] = []
    warnings: list[str] = []
    for mate in part.mates.values():
        mp, in_db = _mated_pose(part, mate)
        mine = [g for g in goals if g["mate"] == mate.id]
        names = sorted({g["goal"] for g in mine})
        if isinstance(mp, str):
            warnings.append(f"mate {mate.id}: not checked: {mp}")
            out.append({"id": mate.id, "other_part": mate.other_part, "grasps": None})
            continue

        def ids(fixture, pairs, mate=mate, mp=mp, in_db=in_db) -> set[str]:
            pairs = [tuple(p) for p in pairs or ()]
            if in_db:  # the planner's predicate itself (cached)
                return {g.id for g in mate_grasps(part.name, mate.id, fixture, pairs or None)}
            fp = None if fixture is None else fixture_pose_for(mate.other_part, fixture, pairs)
            if mp.kind != "rect":
                return {g.id for g in mate_ok_grasps(part, mp, fp)}
            # a rect mate: a grasp free in any equivalent configuration counts, as in
            # mate_grasps
            other = load_part(mate.other_part)
            alts = [mp] + [resolve_mate(part, mate, other, a) for a in mp.symmetry_angles[1:]]
            return {g.id for alt in alts for g in mate_ok_grasps(part, alt, fp)}

        def count(fixture, pairs) -> int:
            return len(ids(fixture, pairs))

        free = ids(None, None)
        n = len(free)
        entry = {
            "id": mate.id,
            "kind": mp.kind,
            "other_part": mate.other_part,
            "clearance_m": float(mp.clearance),
        }
        if mp.kind == "rect":
            entry.update(
                peg_size_m=[float(x) for x in mp.peg.size],
                hole_size_m=[float(x) for x in mp.hole.size],
                clearances_m=[float(x) for x in mp.clearances],
                angular_clearance_rad=float(mp.angular_clearance),
                symmetry_angles_rad=[float(x) for x in mp.symmetry_angles],
            )
        entry.update(grasps=n, goals=[])
        if n == 0:
            warnings.append(
                f"mate {mate.id}: no grasp of {part.name} permits the mate (each grasp's "
                f"gripper hits {mate.other_part}): "
                + (
                    f"goals {', '.join(names)} have no plan"
                    if names
                    else "no goal with it has a plan"
                )
                + " (finer grasp_steps in the part file may give some)"
            )
        if n:
            stuck, p_stuck = _unreachable_classes(part, free)
            entry["p_no_regrasp_path"] = round(p_stuck, 4)
            if stuck:
                warnings.append(
                    f"mate {mate.id}: from pose class{'es' if len(stuck) > 1 else ''} "
                    + ", ".join(f"{c} (p = {p:.3f})" for c, p in stuck)
                    + f" no chain of regrasps reaches a grasp of {part.name} that permits the "
                    f"mate (G*, before the arm's reach): {100 * p_stuck:.1f} % of throws "
                    "cannot be assembled (they fail NoRegraspPath)"
                )
        counts: dict[tuple, int | str] = {}
        for g in mine:
            key = (g["fixture"], tuple(map(tuple, g["contact_face_pairs"])))
            if key not in counts:
                try:
                    counts[key] = count(*key) if n else 0
                except IrasError as exc:  # the geometry refuses the goal's fixturing
                    counts[key] = f"not checked: {exc}"
                    warnings.append(f"goal {g['goal']} ({mate.id}): {counts[key]}")
                else:
                    where = f"{key[0]} with {list(key[1])}" if key[0] else "the table"
                    if counts[key] == 0 and n:
                        warnings.append(
                            f"goal {g['goal']}: no grasp of {part.name} permits the mate "
                            f"{mate.id} with {mate.other_part} in {where}: no plan"
                        )
            entry["goals"].append({**g, "grasps": counts[key]})
        out.append(entry)
    return out, warnings


def _unreachable_classes(part, goal_ids: set[str]) -> tuple[list[tuple[str, float]], float]:
    """The pose classes of ``part`` from which no chain of regrasps in its G* (geometry
    only: table and gripper, not the arm's reach) ends in a grasp of ``goal_ids``, with
    their probabilities, and the probability of a throw landing in one of them."""
    from iras.geometry import stable_pose_classes
    from iras.geometry.gstar import load_gstar, regrasp_analysis

    a = regrasp_analysis(load_gstar(part), lambda gid: gid in goal_ids, n_throws=1)
    probability = {c.name: float(c.probability) for c in stable_pose_classes(part)}
    stuck = [(c, probability.get(c, 0.0)) for c, k in a.by_class.items() if k is None]
    return stuck, float(a.probability.get(None, 0.0))


def _check_part(path) -> tuple[dict[str, Any], list[str]]:
    from iras.geometry import load_part
    from iras.geometry.parts import check_model

    check_model(path)  # the file, and that its mates name existing parts and holes
    part = load_part(path)
    entry = _part_entry(part)
    warnings = [
        f"pose class {c['name']} (p = {c['probability']:.3f}) has no pickup grasp: "
        f"{part.name} resting in it cannot be picked up"
        for c in entry["stable_pose_classes"]
        if c["pickup_grasps"] == 0
    ]
    mates, mate_warnings = _mate_report(part)
    entry["mates"] = mates
    entry["warnings"] = warnings + mate_warnings
    lines = _part_lines(entry)
    for m in mates:
        if m["grasps"] is None:
            continue
        kind = ""
        if m.get("kind") == "rect":
            peg = " x ".join(f"{x * 1000:.1f}" for x in m["peg_size_m"])
            hole = " x ".join(f"{x * 1000:.1f}" for x in m["hole_size_m"])
            kind = (
                f" (rect, {peg} mm into {hole} mm, clearance {m['clearance_m'] * 1000:.1f} mm, "
                f"{len(m['symmetry_angles_rad'])} equivalent angles)"
            )
        line = f"  mate {m['id']}{kind}: {m['grasps']} grasps free of {m['other_part']}"
        by_count: dict[Any, list[str]] = {}
        for g in m["goals"]:
            by_count.setdefault(g["grasps"], []).append(g["goal"])
        for k, names in by_count.items():
            line += f"; goal{'s' if len(names) > 1 else ''} {', '.join(names)}: {k}"
        lines.append(line)
    return entry, lines


_CHECKS = {"fixture": _check_fixture, "cell": _check_cell, "part": _check_part}


def run(args: argparse.Namespace) -> int:
    """Print the database (or the checked file) as text or one JSON object."""
    from iras.geometry import load_cell, load_parts

    if args.check:
        from pathlib import Path

        from iras.errors import InvalidValue

        path = Path(args.check)
        if path.suffix != ".json" or not path.is_file():
            raise InvalidValue("model file", args.check, "must be an existing .json file")
        kind = _file_kind(path)
        from iras.datafolders import looking_beside

        # the files beside the checked one come first (a mate partner, a fixture model)
        with looking_beside("parts" if kind == "part" else "fixtures", path.parent):
            entry, lines = _CHECKS[kind](path)
        if args.json:
            emit_json({"ok": True, kind: entry})
        else:
            for line in lines:
                say(line)
            for w in entry.get("warnings", []):
                warn(f"warning: {w}")
        return 0

    cell = load_cell()
    parts = [_part_entry(p) for p in load_parts().values()]
    mate_ids = [m for p in load_parts().values() for m in p.mates]
    mates = [_mate_entry(m) for m in mate_ids]
    fixtures = [
        {
            "name": f.name,
            "model": f.model.name,
            "opening_m": float(f.model.max_opening),
            "faces": list(f.model.faces),
            "T_world_fixture": [[float(x) for x in row] for row in f.T_world_fixture],
        }
        for f in cell.fixtures.values()
    ]
    out = {
        "ok": True,
        "cell": str(cell.path),
        "parts": parts,
        "fixtures": fixtures,
        "mate": mates[0] if mates else None,
        "mates": mates,
        "gripper": {"name": cell.gripper.name, "max_opening_m": float(cell.gripper.max_opening)},
        "areas": {
            a.name: {"x": [a.x_min, a.x_max], "y": [a.y_min, a.y_max]} for a in cell.areas.values()
        },
    }
    if args.json:
        emit_json(out)
        return 0
    say(f"cell {cell.path}")
    for p in parts:
        for line in _part_lines(p):
            say(line)
    for f in fixtures:
        say(
            f"fixture {f['name']}: opens to {f['opening_m'] * 1000:.0f} mm, faces "
            f"{', '.join(f['faces'])}"
        )
    for m in mates:
        say(_mate_line(m))
    return 0
