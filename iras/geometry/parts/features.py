"""Reading the named geometry of a part file (:mod:`iras.geometry.parts`) on its mesh: faces
(every mesh triangle on exactly one), fiducial marks, grasp features, mate features (round and
rect holes and pegs, checked against their faces) and mates."""

from __future__ import annotations

import numpy as np
import trimesh

from iras.geometry._io import Reader
from iras.geometry.parts.model import (
    HOLE_KIND_OF_PEG,
    MATE_FEATURE_KINDS,
    Face,
    Fiducial,
    GraspFeature,
    Mate,
    MateFeature,
)
from iras.geometry.parts.queries import _points_in_planar_triangles
from iras.geometry.tolerances import DIRECTION_TOL, MATE_AXES_TOL, MODEL_FACE_TOL


def _read_faces(r: Reader, mesh: trimesh.Trimesh, hint: str = "") -> dict[str, Face]:
    faces: dict[str, Face] = {}
    normals = mesh.face_normals
    tris = mesh.triangles
    claimed = np.full(len(mesh.faces), "", dtype=object)
    for fr in r.items("faces"):
        fid = fr.str("id")
        if fid in faces:
            fr.fail(f"face {fid!r} is named twice")
        kind = fr.str("kind")
        if kind == "plane":
            n = fr.vector("normal", unit=True)
            p = fr.vector("point")
            on_plane = np.all(np.abs((tris - p) @ n) <= MODEL_FACE_TOL, axis=1)
            sel = np.flatnonzero(on_plane & (normals @ n > 1 - DIRECTION_TOL))
            face = Face(fid, "plane", n, p, triangles=sel)
        elif kind == "cylinder":
            a = fr.vector("axis", unit=True)
            p = fr.vector("axis_point")
            radius, length = fr.number("radius", positive=True), fr.number("length", positive=True)
            rel = tris - p
            along = rel @ a
            radial = np.linalg.norm(rel - along[..., None] * a, axis=2)
            sel = np.flatnonzero(
                np.all(np.abs(radial - radius) <= MODEL_FACE_TOL, axis=1)
                & np.all((along >= -MODEL_FACE_TOL) & (along <= length + MODEL_FACE_TOL), axis=1)
            )
            face = Face(fid, "cylinder", a, p, radius, length, triangles=sel)
        else:
            fr.fail(f"{fr.where}.kind {kind!r} is not 'plane' or 'cylinder'")
        if len(face.triangles) == 0:
            fr.fail(
                f"face {fid!r} ({kind}) matches no triangle of the mesh: check its "
                f"normal/axis, point and radius{hint}"
            )
        twice = [i for i in face.triangles if claimed[i]]
        if twice:
            fr.fail(
                f"face {fid!r} overlaps face {claimed[twice[0]]!r} (mesh triangle "
                f"{twice[0]} lies on both)"
            )
        claimed[face.triangles] = fid
        faces[fid] = face
    orphans = np.flatnonzero(claimed == "")
    if len(orphans):
        c = mesh.triangles_center[orphans[0]]
        r.fail(
            f"{len(orphans)} mesh triangle(s) lie on no named face (first: triangle "
            f"{orphans[0]} centred at {np.round(c, 6).tolist()}, normal "
            f"{np.round(normals[orphans[0]], 6).tolist()})"
        )
    return faces


def _read_fiducials(
    r: Reader, faces: dict[str, Face], mesh: trimesh.Trimesh
) -> tuple[Fiducial, ...]:
    out = []
    for fr in r.items("fiducials"):
        fid = fr.str("face")
        face = faces.get(fid)
        if face is None or face.kind != "plane":
            fr.fail(f"{fr.where}.face {fid!r} is not a planar face of the part")
        verts = fr.raw("vertices")
        if not isinstance(verts, list) or len(verts) != 3:
            fr.fail(f"{fr.where}.vertices must be three points")
        v = np.array([fr.as_vector(p, f"{fr.where}.vertices[{i}]") for i, p in enumerate(verts)])
        if np.any(np.abs((v - face.point) @ face.normal) > MODEL_FACE_TOL):
            fr.fail(f"{fr.where}: a vertex is off the plane of face {fid!r}")
        if np.linalg.norm(np.cross(v[1] - v[0], v[2] - v[0])) < 1e-10:
            fr.fail(f"{fr.where}: the triangle is degenerate")
        inside = _points_in_planar_triangles(mesh.triangles[face.triangles], face.normal, v)
        if not inside.all():
            fr.fail(f"{fr.where}: a vertex lies outside face {fid!r}")
        out.append(Fiducial(fid, v))
    return tuple(out)


def _read_grasp_features(r: Reader, faces: dict[str, Face]) -> dict[str, GraspFeature]:
    out: dict[str, GraspFeature] = {}
    for gr in r.items("grasp_features"):
        gid = gr.str("id")
        if gid in out:
            gr.fail(f"grasp feature {gid!r} is named twice")
        kind = gr.str("kind")
        if kind == "parallel_faces":
            ids = gr.raw("faces")
            if (
                not isinstance(ids, list)
                or len(ids) != 2
                or not all(isinstance(i, str) for i in ids)
            ):
                gr.fail(f"{gr.where}.faces must name two faces (strings), got {ids!r}")
            f = [faces.get(i) for i in ids]
            if any(x is None or x.kind != "plane" for x in f):
                gr.fail(f"{gr.where}.faces {ids} must be planar faces of the part")
            if f[0].normal @ f[1].normal > -1 + DIRECTION_TOL:
                gr.fail(f"{gr.where}: faces {ids} are not opposite and parallel")
            if f[0].offset + f[1].offset <= 0:
                gr.fail(f"{gr.where}: faces {ids} face each other (no material between)")
            out[gid] = GraspFeature(gid, kind, tuple(ids))
        elif kind == "cylinder":
            fid = gr.str("face")
            if fid not in faces or faces[fid].kind != "cylinder":
                gr.fail(f"{gr.where}.face {fid!r} is not a cylindrical face of the part")
            out[gid] = GraspFeature(gid, kind, (fid,))
        else:
            gr.fail(f"{gr.where}.kind {kind!r} is not 'parallel_faces' or 'cylinder'")
    return out


def _read_mate_features(r: Reader, faces: dict[str, Face]) -> dict[str, MateFeature]:
    out: dict[str, MateFeature] = {}
    for mr in r.items("mate_features"):
        mid = mr.str("id")
        if mid in out:
            mr.fail(f"mate feature {mid!r} is named twice")
        kind = mr.str("kind")
        if kind not in MATE_FEATURE_KINDS:
            mr.fail(
                f"{mr.where}.kind {kind!r} is not one of "
                + ", ".join(repr(k) for k in MATE_FEATURE_KINDS)
            )
        if kind in ("rect_hole", "rect_peg"):
            out[mid] = _read_rect_feature(mr, mid, kind, faces)
            continue
        fid = mr.str("face")
        face = faces.get(fid)
        if face is None or face.kind != "cylinder":
            mr.fail(f"{mr.where}.face {fid!r} is not a cylindrical face of the part")
        axis = mr.vector("axis", unit=True)
        radius = mr.number("radius", positive=True)
        if abs(abs(axis @ face.normal) - 1) > DIRECTION_TOL:
            mr.fail(f"{mr.where}.axis is not the axis of face {fid!r}")
        if abs(radius - face.radius) > MODEL_FACE_TOL:
            mr.fail(f"{mr.where}.radius {radius} differs from face {fid!r} ({face.radius})")
        if kind == "round_hole":
            point, length = mr.vector("entry_point"), mr.number("depth", positive=True)
        else:  # round_peg
            point, length = mr.vector("base_point"), mr.number("length", positive=True)
        off_axis = (point - face.point) - ((point - face.point) @ face.normal) * face.normal
        if np.linalg.norm(off_axis) > MODEL_FACE_TOL:
            mr.fail(f"{mr.where}: the point is not on the axis of face {fid!r}")
        out[mid] = MateFeature(mid, kind, fid, point, axis, radius, length, faces=(fid,))
    return out


def _read_rect_feature(mr: Reader, mid: str, kind: str, faces: dict[str, Face]) -> MateFeature:
    """A ``rect_hole`` or ``rect_peg`` feature: ``axis``, ``x_axis`` (perpendicular to it),
    ``size: [wx, wy]`` (positive), the entry or base point and depth or length, and its wall
    faces (``faces``, or one ``face``): planar faces whose normals are ``±x_axis`` or
    ``±(axis × x_axis)`` and which lie ``wx/2`` or ``wy/2`` from the axis (a peg's walls face
    away from the axis, a hole's towards it)."""
    w = mr.where
    if mr.has("faces") == mr.has("face"):
        mr.fail(f"{w} needs its wall faces: 'faces' (a list of face ids) or one 'face'")
    ids = mr.raw("faces") if mr.has("faces") else [mr.str("face")]
    if (
        not isinstance(ids, list)
        or not 1 <= len(ids) <= 4
        or not all(isinstance(i, str) and i for i in ids)
    ):
        mr.fail(f"{w}.faces must name one to four wall faces (strings), got {ids!r}")
    axis = mr.vector("axis", unit=True)
    x_axis = mr.vector("x_axis", unit=True)
    cos = float(x_axis @ axis)
    if abs(cos) > MATE_AXES_TOL:
        mr.fail(
            f"{w}.x_axis {np.round(x_axis, 6).tolist()} is not perpendicular to "
            f"{w}.axis {np.round(axis, 6).tolist()} (cosine {cos:.3g})"
        )
    x_axis = x_axis - cos * axis
    x_axis = x_axis / np.linalg.norm(x_axis)
    size = mr.vector("size", n=2)
    if size.min() <= 0:
        mr.fail(f"{w}.size must be two positive lengths [wx, wy], got {size.tolist()}")
    if kind == "rect_hole":
        point, length = mr.vector("entry_point"), mr.number("depth", positive=True)
    else:
        point, length = mr.vector("base_point"), mr.number("length", positive=True)
    y_axis = np.cross(axis, x_axis)
    sign = 1.0 if kind == "rect_peg" else -1.0  # a hole's walls face the void, the axis
    for fid in ids:
        face = faces.get(fid)
        if face is None or face.kind != "plane":
            mr.fail(f"{w}.faces: {fid!r} is not a planar face of the part")
        n = face.normal
        if abs(n @ axis) > MATE_AXES_TOL:
            mr.fail(f"{w}: wall face {fid!r} is not parallel to the axis")
        if abs(abs(n @ x_axis) - 1.0) <= MATE_AXES_TOL:
            half, side = size[0] / 2.0, "wx"
        elif abs(abs(n @ y_axis) - 1.0) <= MATE_AXES_TOL:
            half, side = size[1] / 2.0, "wy"
        else:
            mr.fail(f"{w}: wall face {fid!r} is not perpendicular to x_axis or to axis x x_axis")
        dist = float(n @ (face.point - point))
        if abs(dist - sign * half) > MODEL_FACE_TOL:
            where = "away from" if kind == "rect_peg" else "towards"
            mr.fail(
                f"{w}.size: wall face {fid!r} lies {abs(dist) * 1000:.3f} mm from the axis"
                f"{'' if dist * sign > 0 else ' on the wrong side'}, but {side}/2 = "
                f"{half * 1000:.3f} mm (a {kind}'s walls face {where} the axis)"
            )
    size_t = (float(size[0]), float(size[1]))
    return MateFeature(
        mid,
        kind,
        ids[0],
        point,
        axis,
        float(np.hypot(*size_t) / 2.0),
        length,
        size=size_t,
        x_axis=x_axis,
        faces=tuple(ids),
    )


def _read_mates(r: Reader, name: str, features: dict[str, MateFeature]) -> dict[str, Mate]:
    out: dict[str, Mate] = {}
    for mr in r.items("mates") if r.has("mates") else []:
        mid = mr.str("id")
        if mid in out:
            mr.fail(f"mate {mid!r} is named twice")
        feat = mr.str("feature")
        if feat not in features or features[feat].kind not in HOLE_KIND_OF_PEG:
            mr.fail(f"{mr.where}.feature {feat!r} is not a round_peg or rect_peg feature of {name}")
        out[mid] = Mate(
            mid,
            name,
            feat,
            mr.str("other_part"),
            mr.str("other_feature"),
            mr.number("angle", 0.0),
            str(mr.raw("description", "")),
        )
    return out
