"""Named thresholds of the vision pipelines (pixels unless stated), set once here."""

#: The threshold is at least this many grey levels above the table (the histogram's mode).
MIN_CONTRAST = 25

#: Components smaller than this (pixels) are noise, not objects (overhead and gripper images).
MIN_BLOB_PX_OVERHEAD = 40
MIN_BLOB_PX_GRIPPER = 400

#: The differential chain code (turning angle) is taken over this arc length each way (px).
CORNER_SPAN_PX = 8.0
#: Turning angles above this are corners (rad, 35 deg); a 90 deg corner turns about 90 deg.
CORNER_TURN = 0.61
#: Corners closer than this along the contour are one (the sharper is kept) (px).
MIN_EDGE_PX = 18.0
#: Consecutive edges closer in direction than this are one edge (rad, 17 deg).
MERGE_ANGLE = 0.30
#: Contour points this close to a segment's ends are left out of its line fit (px).
FIT_TRIM_PX = 3.0

#: The fiducial is searched along each convex corner's bisector up to this fraction of the
#: corner's distance to the centroid.
FIDUCIAL_SEARCH_FRACTION = 0.35
#: Interior dark regions smaller than this are speckle, neither fiducial nor hole (px).
MIN_DARK_REGION_PX = 12
#: Pose fit: the template's fiducial (and each of its holes) must fall this close to an
#: observed dark mark for a corner correspondence to count (m).
MARK_MATCH_TOL = 0.003
#: Training takes for a view's fiducial the mark on the face looking most nearly up, if the
#: up component of that face's normal is above this (cos 60 deg): the top face, or in a
#: class resting on an edge and a tip a face tilted less than 60 deg (unitless).
FIDUCIAL_MIN_UP = 0.5
#: A template edge whose two corners' heights differ by no more than this is level: its
#: image is a line of one plane, and the pose's rotation may be read from it (m).
EDGE_LEVEL_TOL = 0.001

#: Another object closer than this to a component's boundary makes it unmeasurable
#: (reason "overlap": too close to other parts) (px; 1.3 mm at the gripper camera).
NEAR_PX = 4
#: Bright regions smaller than this in a component's box are specks of its own dim edges,
#: not neighbours (px).
MIN_NEIGHBOUR_PX = 20

#: Floors of the per-feature spread used by the classifier (area, perimeter: relative;
#: corners, holes: absolute).
FEATURE_SPREAD_FLOOR = (0.006, 0.006, 0.25, 0.25)
#: A component matches an exemplar when its normalized squared distance is at most this.
MATCH_D2 = 36.0
#: An unmatched component at least this fraction of the smallest exemplar area is taken
#: for touching or overlapping parts (reason "overlap"), a smaller one for "no_match".
OVERLAP_AREA_FRACTION = 0.9
#: Pose fit: RMS corner residual above which the pose is refused (m).
MAX_CORNER_RMS = 0.0015
#: A component whose corners are off its class's outline by more than this (m) and that is
#: as large as a part (OVERLAP_AREA_FRACTION) is taken for several parts ("overlap"), not
#: for an unknown object ("no_match"): a single part of a known model fits within
#: MAX_CORNER_RMS, parts side by side or on each other can resemble a class by their joint
#: features and then fit it grossly.
MISFIT_OVERLAP_RMS = 0.0045

#: Overhead blobs larger than this factor times the largest single-part overhead area are
#: overlapping parts.
OVERHEAD_OVERLAP_FACTOR = 1.18
#: Height of the plane the overhead centroid rays are intersected with (m).
OVERHEAD_PLANE_Z = 0.03

#: A component whose centroid is farther than this from the image centre is looked at once
#: more from straight above it (px; 21 mm on the table).
RECENTRE_PX = 60.0

#: A blob whose view from above its centroid shows its parts merged, or cut by the image
#: border, is looked at from above points of its principal axis: these fractions of the way
#: from the centroid to either end (in turn, while the look budget lasts).
AXIS_VIEW_FRACTIONS = (0.5, 0.85)
#: A blob whose views measured a neighbour of what dominates it is looked at from just
#: inside the rest of it beside that neighbour: this far on from the neighbour's outline
#: towards the blob's centroid (m; each in turn).
BESIDE_VIEW_INSETS = (0.013, 0.008, 0.018)
#: A component refused as merged in one view is explained by the objects other views
#: measured inside it when their areas make up at least this fraction of its area.
MERGED_EXPLAINED_FRACTION = 0.9
#: A view point closer than this to a view already taken is not looked from again (m).
VIEW_SPACING = 0.008

#: A gripper image with more than this fraction of its pixels darker than BLOCKED_GREY (the
#: table is never that dark) does not see the table: something right in front of the
#: camera blocks its view (a part held in the gripper).
BLOCKED_FRACTION = 0.5
BLOCKED_GREY = 20

#: The gripper camera must be this close to the height the exemplars were trained at (m).
CAMERA_HEIGHT_TOL = 0.005

#: Overhead blobs within this distance of a fixture's origin are the fixture (m).
FIXTURE_RADIUS = 0.12

#: Two templates closer than this (m, every corner, the fiducial and the holes) look alike.
AMBIGUITY_TOL = 0.002

#: Templates whose corner residuals are within this of the best are a tie (m); the tie goes
#: to the first template, the class's representative face.
TIE_TOL = 0.0003

#: Classes of one model whose features both match a component are told apart by their
#: outlines; one whose corner residual is within this of the best fit's (m) is reported as an
#: alternative reading (the detection's ``info["alternatives"]``), for execution to resolve.
ALIKE_RMS_MARGIN = 0.0004

#: The overhead image is analysed at every OVERHEAD_STEP-th pixel: a coarse location is all
#: it gives (the gripper camera does the rest), a part still covers some 60 samples.
OVERHEAD_STEP = 2

#: The gripper image is segmented at every SEGMENT_STEP-th pixel, each component then
#: analysed at full resolution in its box.
SEGMENT_STEP = 2

#: Two pose classes whose exemplars have the same corner and hole counts and whose area and
#: perimeter are closer than this (in units of the larger spread, squared and summed) cannot
#: be told apart by the 2-D features: ``iras vision train`` warns about them, and a model
#: whose every class looks like a class of another model (``peg2`` and ``peg``) is not
#: classified against that model when it is the one looked for.
ALIKE_D2 = 25.0

#: ``locate(..., avoid_xy=...)``: an object whose outline passes within this of an avoid
#: point is the other instance known to lie there (m).
AVOID_MARGIN = 0.003

#: The vision bounds (:mod:`iras.sensing.bounds`): the multiple of the pose fit's corner
#: residual, and the floors of the position (m, per axis) and angle (rad) half-widths that
#: cover the edges' common bias. Measured in docs/noise.md (coverage >= 99.9 % of located
#: parts at the default noise and at pixel_sigma=6, blur_px=1.5).
BOUND_K_FIT = 4.0
BOUND_XY_FLOOR = 0.0004
BOUND_THETA_FLOOR = 0.003
