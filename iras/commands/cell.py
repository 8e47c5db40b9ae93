"""``iras cell``: what the model database holds (parts, fixtures, mates, cell layout).

With ``--json`` one object: ``parts`` (each ``name``, ``faces``, ``stable_pose_classes``
(``[{name, probability}]``), ``grasps`` (count), ...), ``fixtures`` (each ``name``,
``opening_m``), ``mate`` (the peg and hole radii of the first mate) and ``mates`` (all).
``--check FILE`` loads one part, fixture or cell file (a copy a user is editing; the kind is
read from its ``format``) and reports it, or the problem with it (exit 2).
"""

from __future__ import annotations

import argparse
from typing import Any

from iras.commands._output import emit_json, say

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
    return {
        "id": mate_id,
        "peg_part": m.mate.part,
        "hole_part": m.mate.other_part,
        "peg_radius_m": float(m.peg.radius),
        "hole_radius_m": float(m.hole.radius),
        "clearance_m": float(m.clearance),
        "mate_vector": [float(x) for x in m.insertion],
    }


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
    import json

    try:
        fmt = json.loads(path.read_text(encoding="utf-8")).get("format", "")
    except (OSError, ValueError, AttributeError):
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


def _check_part(path) -> tuple[dict[str, Any], list[str]]:
    from iras.geometry import load_part
    from iras.geometry.parts import check_model

    check_model(path)  # the file, and that its mates name existing parts and holes
    entry = _part_entry(load_part(path))
    return entry, _part_lines(entry)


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
        entry, lines = _CHECKS[kind](path)
        if args.json:
            emit_json({"ok": True, kind: entry})
        else:
            for line in lines:
                say(line)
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
        say(
            f"mate {m['id']}: {m['peg_part']} (R_p = {m['peg_radius_m'] * 1000:.1f} mm) into "
            f"{m['hole_part']} (R_h = {m['hole_radius_m'] * 1000:.1f} mm), clearance "
            f"{m['clearance_m'] * 1000:.1f} mm"
        )
    return 0
