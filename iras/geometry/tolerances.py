"""Tolerances, clearances and quantization steps of the geometry layer, named once.

Lengths in metres, angles in radians, areas in square metres. Every other geometry module,
the tests and ``docs/geometry.md`` refer to these names; none repeats the numbers. Changing a
quantization step or clearance changes the grasp and placement sets, and therefore the cache
key of the grasp-placement graph (:mod:`iras.geometry.gstar`).
"""

import math

# -- numerical ---------------------------------------------------------------------------
#: Two unit vectors are parallel (or a vector is a unit vector) to this tolerance.
DIRECTION_TOL = 1e-9

#: A point lies on a plane, or two points coincide, to this distance (m).
POINT_TOL = 1e-7

#: The mesh of a model is checked against its named faces to this distance (m).
MODEL_FACE_TOL = 1e-6

#: ``|c| - hypot(a, b)`` below this counts as the double root of a·cosθ + b·sinθ + c = 0.
TRIG_DOUBLE_ROOT_TOL = 1e-12

#: Brent's method stops when the bracket is narrower than this (rad).
BRENT_XTOL = 1e-14

#: Two face normals whose cross product is shorter than this are parallel: their faces
#: cannot fix the orientation about them (the "coplanar" pairs of Sec. V).
PARALLEL_NORMALS_TOL = 1e-6

#: The angle between two object normals must equal the angle between the two fixture normals
#: they touch; cosines differing by more than this make the face pairs impossible.
FACE_ANGLE_TOL = 1e-6

#: Two poses are the same pose (same_pose/2) within this translation (m) and rotation (rad).
SAME_POSE_POS_TOL = 1e-6

#: Pose ids name their content (:func:`iras.geometry.poses.pose_id`): the pose's entries are
#: rounded to this many decimals (0.1 µm, 1e-7 of a rotation entry) before they are digested,
#: so the same pose computed in another process, or read back from a cache, has the same id.
POSE_ID_DECIMALS = 7

#: Two symmetries that map a part's down direction onto its class's normal with cosines this
#: close are a tie (a turn about the normal: only rounding tells them apart); the tie goes to
#: the one nearest the identity (:func:`iras.geometry.stable_poses.classify_orientation`).
SYMMETRY_TIE_TOL = 1e-9
SAME_POSE_ROT_TOL = 1e-6

#: A pose is in a stable pose class when the world down direction, seen in the part frame,
#: is within this angle (rad) of the class's contact normal.
POSE_CLASS_ANGLE_TOL = math.radians(2.0)

#: A rotation maps a mesh onto itself (a symmetry) when every vertex lands this close to a
#: vertex (m).
SYMMETRY_TOL = 1e-6

# -- gripper and collision ---------------------------------------------------------------
#: Each finger stands this far off its contact face when a grasp is checked for collision
#: (the pre-grasp opening is the object width plus twice this), m.
FINGER_PREGRASP_CLEARANCE = 0.005

#: Gripper primitives are grown by this margin in every direction before collision checks,
#: so that a grasp that merely grazes the table or a jaw is rejected (m).
COLLISION_MARGIN = 0.001

#: The gripper is swept back along its approach axis by this distance (m), so a grasp is only
#: accepted when the straight approach to it and the retreat from it are free as well.
APPROACH_SWEEP = 0.10

#: A jaw pad must touch a planar grasp face over at least this area (m²) ...
MIN_CONTACT_AREA = 1.5e-4
#: ... and a cylindrical grasp face along at least this length (m).
MIN_CONTACT_LENGTH = 0.010

#: Number of sample points along each side of a jaw pad when its contact area is measured.
PAD_SAMPLES = (9, 21)

# -- quantization (Sec. VIII) --------------------------------------------------------------
#: Grasp points are placed on a grid of this step on the mid-plane of a face pair (m).
GRASP_POSITION_STEP = 0.015

#: Approach directions are quantized at this step about the jaw closing axis (rad).
GRASP_APPROACH_STEP = math.radians(45.0)

#: Rotations of a cylindrical grasp's closing axis about the cylinder axis (rad).
GRASP_CYLINDER_ROLL_STEP = math.radians(45.0)

#: Grasp steps fitted to a small grasp feature (:func:`iras.geometry.grasps.feature_steps`):
#: a parallel face pair gets at least this many grasp points along each axis of the faces'
#: overlap. Along an extent L shorter than (MIN_GRASP_POSITIONS - 1) x GRASP_POSITION_STEP
#: (30 mm) the grid step is L / (MIN_GRASP_POSITIONS - 1), so the points are both edges and
#: the centre; longer extents keep GRASP_POSITION_STEP (every shipped face pair is at least
#: 30 mm each way, so its grasps are those of the plain 15 mm grid).
MIN_GRASP_POSITIONS = 3

#: Approach directions of a face pair with an extent below 30 mm (above) are quantized at
#: this finer step (rad): a divisor of GRASP_APPROACH_STEP, so the 45° directions stay.
GRASP_FINE_APPROACH_STEP = math.radians(15.0)

#: The finest steps a part file may ask for in ``grasp_steps`` (m, rad): finer grids multiply
#: the candidates (and the G* build time) without giving grasps a real gripper could tell apart.
MIN_GRASP_POSITION_STEP = 0.001
MIN_GRASP_ANGLE_STEP = math.radians(5.0)

#: Placement orientations (rotation about world Z) of each stable pose class are quantized at
#: this step for regrasping (rad).
PLACEMENT_YAW_STEP = math.radians(30.0)

# -- fixture ------------------------------------------------------------------------------
#: When a part is set down in a fixture (pose PTm) it stands this far off the fixed jaw; the
#: moving jaw then pushes it onto the fixed jaw (pose FTm), m.
FIXTURE_PLACEMENT_OFFSET = 0.004

#: Fixture and part surfaces that touch in a fixtured pose are shrunk by this much before the
#: penetration check, so that contact does not count as collision (m).
CONTACT_SHRINK = 1e-4

#: Each contact face pair of a fixtured pose must overlap: the part face, at the fixtured pose
#: (FTm), must cover at least this area (m², 20 mm²) of its fixture face's rectangle, or the
#: pair is refused (:func:`iras.geometry.fixture_pose.check_contact_areas`). Faces that meet
#: only along an edge or a corner give zero; a face that reaches a jaw's edge by less than
#: :data:`CONTACT_SHRINK` gives a sliver of at most 0.1 mm × 140 mm (the clamp's jaw length) =
#: 14 mm², which must not count either. Any contact that can hold a part is far larger: the
#: shipped goals' pairs overlap by 4050 mm² (the block's bottom on the base plate) and
#: 2250 mm² (its side on the 25 mm high fixed jaw; block6: 6300 and 2250 mm²), and the
#: smallest head side of a shipped peg on a jaw by 750 mm² (peg6, 30 mm × 25 mm).
MIN_FIXTURE_CONTACT_AREA = 2e-5

# -- mates --------------------------------------------------------------------------------
#: A rect mate feature's ``x_axis`` is perpendicular to its ``axis`` (and a wall face's normal
#: perpendicular to the axis and parallel to ``x_axis`` or to the y axis) when the cosine
#: between them is below this; ``x_axis`` is then made exactly perpendicular.
MATE_AXES_TOL = 1e-6

#: A rect peg's cross-section is square (its mate has four equivalent angles, a quarter
#: turn apart, instead of two, a half turn apart) when its two sides differ by less than
#: this (m).
SQUARE_SECTION_TOL = 1e-6
