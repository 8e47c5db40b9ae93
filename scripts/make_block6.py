"""Write the k-peg parts: ``iras/data/parts/block6.json`` and ``iras/data/parts/peg6.json``.

``block6`` is a 90 × 70 × 40 mm block with six blind round holes (R_h = 5 mm, 30 mm deep) in
its top face, in two rows of three, numbered row by row from +x to -x: ``hole_1``,
``hole_2``, ``hole_3`` at x = +37, 0, -37 mm, y = -26.5 mm (the ``yneg`` side, which goes on
the clamp's fixed jaw), ``hole_4``, ``hole_5``, ``hole_6`` at x = +37, 0, -37 mm,
y = +26.5 mm. Its mesh is :func:`iras.geometry.meshgen.box_with_hole_grid`, written out as
an explicit mesh (the part file format has no parametric shape with several holes).

``peg6`` is the peg made to fit those holes: a 34 × 32 × 30 mm head and a shaft of
R_p = 4 mm, 25 mm long (clearance R_h - R_p = 1 mm and a shaft shorter than the hole is
deep, as peg and block). Mated (``peg6_in_block6_hole_<k>``), the head's 34 mm sides lie
along the rows and leave 3 mm between neighbours (pitch 37 mm), and the jaws close on the
32 mm faces, along block6 y, with 21 mm between the two rows (pitch 53 mm) for a finger:
12 mm thick, 5 mm off the face when the jaws open to let go. A finger never fits between
two heads of a row, so a peg whose row neighbours are both in place (the middle column)
goes in only with the jaws across the rows and the approach straight down the shaft (a
grasp picked up only from the peg standing on its shaft, so after a regrasp); the other
holes also take the grasps tilted 45° towards their free side along x, which the arm picks
up straight from a peg lying on its ``xneg`` side.

The head is turned half a turn (``angle`` = π: peg x along block6 -x; the same solid, the
peg being symmetric under it, but other grasp ids) so that those directly picked tilted
grasps come from block6's -x side, the side of the robot (the clamp stands at +x, +y of
the robot's base), and the holes are numbered from +x so that the pegs already in place
when ``peg_i`` goes in (the plans of ``kpeg_K`` put the pegs in in the order 1 .. K) are on
its +x side, away from that approach. With angle 0 (or the holes numbered from -x) the
direct grasps lean back towards the robot and the arm leaves its joint limits on the 8 cm
retreat after letting go at the far corner of the block (``hole_4`` here).

The head is at least 32 mm each way so that a peg lying on a side has grasps free of the
table (the TCP 15 mm above the fingertips), and the block at most 90 mm long (the jaws open
to 100 mm around it in the clamp) and 70 mm wide (the clamp opens to 80 mm).

Run from the repository root: ``.venv/bin/python scripts/make_block6.py`` (``--check``: exit
1 when the files on disk differ from what it would write). The tests
(``tests/geometry/test_kpeg_parts.py``) check the shipped files match it.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from iras.geometry.meshgen import box_with_hole_grid  # noqa: E402

PART_DIR = REPO / "iras" / "data" / "parts"

# -- block6 (m) ---------------------------------------------------------------------------
BLOCK_SIZE = (0.09, 0.07, 0.04)
HOLE_XS = (-0.037, 0.0, 0.037)
HOLE_YS = (-0.0265, 0.0265)
HOLE_RADIUS = 0.005
HOLE_DEPTH = 0.03
SECTIONS = 32

# -- peg6 (m) -----------------------------------------------------------------------------
HEAD_SIZE = (0.034, 0.032, 0.03)
SHAFT_RADIUS = 0.004
SHAFT_LENGTH = 0.025
#: the mates turn the peg half a turn: peg x along block6 -x (the head's 34 mm side along
#: the rows); see the module docstring
MATE_ANGLE = math.pi

#: fiducial triangles: right-angle corner INSET from two edges of the face, legs LEG long
INSET, LEG = 0.003, 0.008


def hole_centres() -> list[tuple[float, float]]:
    """``hole_1`` .. ``hole_6``: row y = HOLE_YS[0] first, each row by decreasing x."""
    return [(x, y) for y in HOLE_YS for x in reversed(HOLE_XS)]


def _mm(v: float) -> str:
    return f"{v * 1000:g}"


def _r(v: float) -> float:
    return round(float(v), 12) + 0.0


def _fiducial(face: str, p0, du, dv) -> dict:
    p0 = np.asarray(p0, dtype=float)
    pts = [p0, p0 + LEG * np.asarray(du), p0 + LEG * np.asarray(dv)]
    return {"face": face, "vertices": [[_r(c) for c in p] for p in pts]}


def _box_faces(hx: float, hy: float, sz: float, top: str) -> list[dict]:
    return [
        {"id": "bottom", "kind": "plane", "normal": [0, 0, -1], "point": [0, 0, 0]},
        {"id": top, "kind": "plane", "normal": [0, 0, 1], "point": [0, 0, _r(sz)]},
        {"id": "xpos", "kind": "plane", "normal": [1, 0, 0], "point": [_r(hx), 0, _r(sz / 2)]},
        {"id": "xneg", "kind": "plane", "normal": [-1, 0, 0], "point": [_r(-hx), 0, _r(sz / 2)]},
        {"id": "ypos", "kind": "plane", "normal": [0, 1, 0], "point": [0, _r(hy), _r(sz / 2)]},
        {"id": "yneg", "kind": "plane", "normal": [0, -1, 0], "point": [0, _r(-hy), _r(sz / 2)]},
    ]


def _box_fiducials(hx: float, hy: float, sz: float, top: str, top_y: float) -> list[dict]:
    """One mark per box face, each at a different corner (as block2's and peg2's)."""
    a, b = INSET, INSET
    return [
        _fiducial(top, [hx - a, top_y, sz], [-1, 0, 0], [0, -1, 0]),
        _fiducial("bottom", [-hx + a, hy - b, 0], [1, 0, 0], [0, -1, 0]),
        _fiducial("xpos", [hx, -hy + a, sz - b], [0, 1, 0], [0, 0, -1]),
        _fiducial("xneg", [-hx, -hy + a, b], [0, 1, 0], [0, 0, 1]),
        _fiducial("ypos", [-hx + a, hy, sz - b], [1, 0, 0], [0, 0, -1]),
        _fiducial("yneg", [hx - a, -hy, b], [-1, 0, 0], [0, 0, 1]),
    ]


def block6() -> dict:
    sx, sy, sz = BLOCK_SIZE
    hx, hy = sx / 2, sy / 2
    v, f = box_with_hole_grid(BLOCK_SIZE, HOLE_XS, HOLE_YS, HOLE_RADIUS, HOLE_DEPTH, SECTIONS)
    floor = sz - HOLE_DEPTH
    holes = hole_centres()
    faces = _box_faces(hx, hy, sz, "top")
    for k, (x, y) in enumerate(holes, 1):
        faces.append(
            {
                "id": f"hole_{k}_wall",
                "kind": "cylinder",
                "axis_point": [_r(x), _r(y), _r(floor)],
                "axis": [0, 0, 1],
                "radius": HOLE_RADIUS,
                "length": HOLE_DEPTH,
            }
        )
    faces.append(
        {"id": "hole_floors", "kind": "plane", "normal": [0, 0, 1], "point": [0, 0, _r(floor)]}
    )
    layout = ", ".join(f"hole_{k} ({_mm(x)}, {_mm(y)})" for k, (x, y) in enumerate(holes, 1))
    return {
        "format": "iras-part/1",
        "name": "block6",
        "description": (
            "Block with six blind round holes (the k-peg goals kpeg_1 .. kpeg_6 of the task "
            f"planner): a {_mm(sx)} x {_mm(sy)} x {_mm(sz)} mm box, holes of radius "
            f"{_mm(HOLE_RADIUS)} mm and depth {_mm(HOLE_DEPTH)} mm in the top face in two rows "
            f"of three, centres (x, y) in mm: {layout} (each row numbered from +x; hole_1 .. "
            "hole_3 on the yneg side, the clamp's fixed jaw in the goal). Part frame: origin "
            "at the centre of the bottom face, x along the long edge, z up along the hole "
            "axes. Lengths in metres. Mesh generated by scripts/make_block6.py "
            "(iras.geometry.meshgen.box_with_hole_grid)."
        ),
        "density_kg_m3": 2700.0,
        "shape": {
            "kind": "mesh",
            "vertices": [[_r(c) for c in p] for p in v],
            "faces": [[int(i) for i in t] for t in f],
        },
        "faces": faces,
        # the top mark sits in the hole-free band between the rows
        "fiducials": _box_fiducials(hx, hy, sz, "top", HOLE_YS[1] - HOLE_RADIUS - 0.004),
        "grasp_features": [
            {"id": "x_pair", "kind": "parallel_faces", "faces": ["xpos", "xneg"]},
            {"id": "y_pair", "kind": "parallel_faces", "faces": ["ypos", "yneg"]},
            {"id": "z_pair", "kind": "parallel_faces", "faces": ["top", "bottom"]},
        ],
        "mate_features": [
            {
                "id": f"hole_{k}",
                "kind": "round_hole",
                "face": f"hole_{k}_wall",
                "entry_point": [_r(x), _r(y), _r(sz)],
                "axis": [0, 0, 1],
                "radius": HOLE_RADIUS,
                "depth": HOLE_DEPTH,
            }
            for k, (x, y) in enumerate(holes, 1)
        ],
        "mates": [],
    }


def peg6() -> dict:
    sx, sy, sz = HEAD_SIZE
    hx, hy = sx / 2, sy / 2
    tip = sz + SHAFT_LENGTH
    faces = _box_faces(hx, hy, sz, "shoulder")
    faces += [
        {
            "id": "shaft_side",
            "kind": "cylinder",
            "axis_point": [0, 0, _r(sz)],
            "axis": [0, 0, 1],
            "radius": SHAFT_RADIUS,
            "length": SHAFT_LENGTH,
        },
        {"id": "shaft_tip", "kind": "plane", "normal": [0, 0, 1], "point": [0, 0, _r(tip)]},
    ]
    return {
        "format": "iras-part/1",
        "name": "peg6",
        "description": (
            "Peg of the k-peg goals, mated into any of the six holes of block6: a "
            f"{_mm(sx)} x {_mm(sy)} x {_mm(sz)} mm head and a round shaft of radius "
            f"{_mm(SHAFT_RADIUS)} mm, {_mm(SHAFT_LENGTH)} mm long (the 1 mm clearance and the "
            "shaft shorter than the hole of peg and block). Mated, peg x runs along block6 -x: "
            "the heads of a row leave 3 mm between them, and the jaws close across the head "
            "along block6 y, between the rows. Part frame: origin at the centre of the head's "
            "bottom face, z along the shaft (from the head towards the tip). Lengths in "
            "metres. Written by scripts/make_block6.py."
        ),
        "density_kg_m3": 2700.0,
        "shape": {
            "kind": "box_with_round_feature",
            "size": list(HEAD_SIZE),
            "feature": {"radius": SHAFT_RADIUS, "height": SHAFT_LENGTH},
            "sections": SECTIONS,
        },
        "faces": faces,
        "fiducials": _box_fiducials(hx, hy, sz, "shoulder", hy - INSET),
        "grasp_features": [
            {"id": "x_pair", "kind": "parallel_faces", "faces": ["xpos", "xneg"]},
            {"id": "y_pair", "kind": "parallel_faces", "faces": ["ypos", "yneg"]},
            {"id": "shaft", "kind": "cylinder", "face": "shaft_side"},
        ],
        "mate_features": [
            {
                "id": "shaft",
                "kind": "round_peg",
                "face": "shaft_side",
                "base_point": [0, 0, _r(sz)],
                "axis": [0, 0, 1],
                "radius": SHAFT_RADIUS,
                "length": SHAFT_LENGTH,
            }
        ],
        "mates": [
            {
                "id": f"peg6_in_block6_hole_{k}",
                "feature": "shaft",
                "other_part": "block6",
                "other_feature": f"hole_{k}",
                "angle": MATE_ANGLE,
                "description": (
                    f"Peg shaft inserted in block6's hole_{k} along its axis, shoulder on "
                    "block6's top face, peg x along block6 -x (half a turn)."
                ),
            }
            for k in range(1, len(hole_centres()) + 1)
        ],
    }


def dumps(data: dict) -> str:
    """JSON with one line per innermost list (a vertex, a triangle, a point)."""
    text = json.dumps(data, indent=1, ensure_ascii=False)
    flat = re.compile(r"\[\s*((?:-?[0-9.e+-]+\s*,\s*)*-?[0-9.e+-]+)\s*\]")
    return flat.sub(lambda m: "[" + ", ".join(re.split(r"\s*,\s*", m.group(1))) + "]", text) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="only compare with the files on disk")
    args = ap.parse_args(argv)
    stale = []
    for data in (block6(), peg6()):
        path = PART_DIR / f"{data['name']}.json"
        text = dumps(data)
        if args.check:
            if not path.is_file() or path.read_text() != text:
                stale.append(path)
        else:
            path.write_text(text)
            print(f"wrote {path.relative_to(REPO)}")
    for path in stale:
        print(f"{path.relative_to(REPO)} differs from scripts/make_block6.py", file=sys.stderr)
    return 1 if stale else 0


if __name__ == "__main__":
    raise SystemExit(main())
