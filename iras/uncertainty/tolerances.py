"""The numbers of the uncertainty layer, named once (metres, radians).

The physical defaults (jaw and clamp centring) are what the propagation rules assume when the
caller does not say; the simulator's noise settings (issue 12, later) should set them from
the same constants.
"""

from __future__ import annotations

#: Outward widening of every bound (m, or unitless for the rect twist's and the propagation's
#: rotation expressions): covers the double-precision rounding of the chains. A chain of
#: about 20 products of coordinates up to 100 m rounds to within 20 x 100 x 1.1e-16 =
#: 2.2e-13, fifty times less.
ROUNDING_SLACK = 1e-11

#: Outward scaling of the tangent vertices of an angle's (cos, sin) enclosure.
ARC_VERTEX_SCALE = 1.0 + 1e-12

#: Largest sub-arc (rad) of an angle interval enclosed by one tangent vertex; an interval of
#: span w gets ceil(w / ARC_SUBARC_MAX) tangent vertices (1 for spans up to 22.5 degrees, so
#: a tangent vertex is at most 1 / cos(11.25 deg) - 1 = 1.9 % off the circle).
ARC_SUBARC_MAX = 0.39269908169872414

#: An angle interval must be narrower than this (rad): a full turn leaves no information.
MAX_ANGLE_SPAN = 6.283185307179586

#: Directions on the circle used to enclose a round peg's lateral distance |C_h - C_p|
#: (eq. 14): the clearance is shrunk by cos(pi / ROUND_MATE_DIRECTIONS) (1.9 % for 16).
ROUND_MATE_DIRECTIONS = 16

#: Half-width (m) of the jaws' own centring error: after the jaws close, the grasp point is
#: this close to the jaws' mid-plane in the actual gripper frame (Sec. VIII item 5).
JAW_CENTERING_ERROR = 1e-4

#: Half-width (m) of the clamp's own error along its clamping axis: after the clamp closes, the
#: part's contact face is this close to the fixed jaw (the fixture box adds the clamp's pose).
CLAMP_CENTERING_ERROR = 1e-4

#: The fraction of a rect mate's angular clearance granted to the twist by default; the
#: lateral clearances are those left at that twist.
RECT_TWIST_SHARE = 0.5
