"""Object pose in a fixture from contact face pairs (paper Sec. V, Fig. 7, 8).

Given two contact pairs (object face f_i^o touching fixture face f_i^f) with fixture normals
η_i and object normals ξ_i, both in the fixture frame, find the rotation R with
``-η_i = R ξ_i`` (eq. 1, 4) as the paper does, ``R = R2 · R1``:

- R1 aligns the first pair: ``R1 = rot(y, β) · R̂1``, where R̂1 turns ξ_1 about x (or z) so
  that its y component equals -η_1y, and rot(y, β) then matches the x and z components;
- R2 turns about η_1 so that ξ'_2 = R1 ξ_2 meets -η_2: ``R2 = R̂2⁻¹ · rot(z, ψ) · R̂2``
  (eq. 5), where R̂2 takes η_1 to the z axis and ψ is an inverse tangent.

Each elementary angle is a root of ``F(θ) = a cos θ + b sin θ + c`` (eq. 2), found by Brent's
method (``scipy.optimize.brentq``) on a bracketing interval: F = hypot(a, b) · cos(θ - φ) + c
is monotone between its extrema θ = φ and θ = φ + π, so each half-turn between them brackets
exactly one root. The closed form ``θ = φ ± acos(-c / hypot(a, b))`` is the independent check
(``method="closed"``) and handles the double root |c| = hypot(a, b), which has no sign change.

Step 1 of R1 (the paper: rotate about x or z) can fail when ξ_1 is far from both planes it
would sweep; then ξ_1 is first turned about z into the y-z plane (again a root of eq. 2),
after which the rotation about x always exists. This is recorded in ``docs/geometry.md``.

The translation then puts each object face in the plane of its fixture face and centres the
part's centre of mass on the fixture datum along the direction left free; the fixtured pose
(FTm, jaws closed) has the part on the fixed jaw, the placement pose (PTm, jaws open) the same
orientation :data:`FIXTURE_PLACEMENT_OFFSET` off it. The object width between the jaws (Wo)
is the part's extent along the clamping axis. The part at FTm is then checked against the
opening, the fixture boxes and the table (:mod:`~iras.geometry.fixture_pose.translation`). With
``check_contact`` (the planner's and executor's :func:`iras.geometry.grasp_sets.fixture_pose_for`
asks for it) each part face must also overlap its fixture face by
:data:`MIN_FIXTURE_CONTACT_AREA` (:func:`contact_areas`, :func:`check_contact_areas`): faces
that meet only along an edge cannot hold the part.

Nothing is memoized here: each call is a full solve. The Sec. V algebra runs on plain float
triples (tuples of rows), which for single unit vectors is several times faster than numpy's
small-array calls; numpy is used where there are many numbers (the part's vertices). What
does not depend on a solve's inputs is computed once per part and fixture instance
(:mod:`~iras.geometry.fixture_pose.constants`): the part's convex-hull vertices
(where a linear function's extremes over the part are), the fixture's rows, unit normals

The package, one concept a module (pure functions first, the solver API over them):

- :mod:`~iras.geometry.fixture_pose.trig`: the roots of eq. 2 (Brent's method, closed form);
- :mod:`~iras.geometry.fixture_pose.rows`: 3×3 rotations and 3-vectors as float triples;
- :mod:`~iras.geometry.fixture_pose.rotation`: R = R2 · R1 for two contact pairs
  (:func:`align_first_pair`, :func:`fixture_rotation`) and the checks of the pairs' normals;
- :mod:`~iras.geometry.fixture_pose.constants`: what a solve needs of a part and a fixture
  instance, computed once per object;
- :mod:`~iras.geometry.fixture_pose.translation`: the translation and Wo, and the checks
  against the opening, the fixture boxes and the table;
- :mod:`~iras.geometry.fixture_pose.contact`: the contact area of each pair
  (:func:`contact_areas`, :func:`check_contact_areas`);
- :mod:`~iras.geometry.fixture_pose.solver`: :class:`FixturePose` and
  :func:`solve_fixture_pose`.
"""

from iras.geometry.fixture_pose.contact import (
    InsufficientContact,
    check_contact_areas,
    clipped_triangle_areas,
    contact_areas,
    fixture_face_rectangle,
)
from iras.geometry.fixture_pose.rotation import align_first_pair, fixture_rotation
from iras.geometry.fixture_pose.solver import FixturePose, solve_fixture_pose
from iras.geometry.fixture_pose.trig import (
    TWO_PI,
    NoRoot,
    solve_trig_brent,
    solve_trig_closed_form,
    trig_root_brent,
    trig_root_closed_form,
)

__all__ = [
    "TWO_PI",
    "FixturePose",
    "InsufficientContact",
    "NoRoot",
    "align_first_pair",
    "check_contact_areas",
    "clipped_triangle_areas",
    "contact_areas",
    "fixture_face_rectangle",
    "fixture_rotation",
    "solve_fixture_pose",
    "solve_trig_brent",
    "solve_trig_closed_form",
    "trig_root_brent",
    "trig_root_closed_form",
]
