"""Tolerances, rates and model constants of the simulated cell, named once.

Lengths in metres, angles in radians, forces in newtons, times in seconds. The cell, its
tests and ``docs/simulator.md`` refer to these names.
"""

import math

from iras.kinematics.tolerances import PATH_JOINT_RESOLUTION

# -- motion -------------------------------------------------------------------------------
#: Every joint path is checked for collision at configurations no further apart than this in
#: any joint (rad): by ``move`` before the arm moves and again by the episode checks
#: (``violations``), so a contact that one of them sees the other sees too. Half the
#: kinematics layer's planning resolution: a motion planned clear at that resolution is
#: confirmed (or refused) at a finer one.
PATH_RESOLUTION = PATH_JOINT_RESOLUTION / 2.0

#: A first waypoint this close (every joint, rad) to the current configuration is taken as
#: the current configuration.
SAME_CONFIG_TOL = 1e-6

#: Simulated time: the largest joint speed (rad/s), and fixed durations of the other commands.
JOINT_SPEED = 1.0
GRIPPER_TIME = 0.5
CLAMP_TIME = 1.0
IMAGE_TIME = 0.2

# -- throwing and placing -----------------------------------------------------------------
#: Thrown parts keep at least this gap between their footprints (m).
THROW_MIN_GAP = 0.003

#: Thrown (placed, fallen, bumped) parts keep at least this gap from the clamp's footprint (m).
CLAMP_GAP = 0.01

#: Rejection sampling gives up a throw after this many draws per part.
THROW_MAX_TRIES = 2000

# -- gripper ------------------------------------------------------------------------------
#: Standard deviation of the measured jaw width (m).
JAW_WIDTH_NOISE = 0.0002

#: A closing jaw pair that meets no part closes to this width (m, before noise).
JAW_CLOSED = 0.0

#: Release: a part whose lowest point is within this height of a support (table, fixture base
#: plate) is set down there; higher, it falls (m).
SETDOWN_TOL = 0.002

#: A part is between a fixture's jaws when its lowest point is within this height of the base
#: plate (m) and its footprint lies inside the jaws' extent.
FIXTURE_SUPPORT_TOL = 0.003

#: A grasp that slips while lifting lets go once the TCP has risen this much (m).
SLIP_LIFT_HEIGHT = 0.02

# -- bumps --------------------------------------------------------------------------------
#: A motion passes close to a resting part when the gripper's (or held part's) bounding box
#: comes within this distance of the part's bounding box (m).
BUMP_DISTANCE = 0.02

#: A bumped part moves by up to this much (m) and turns by up to this much (rad).
BUMP_MAX_SHIFT = 0.03
BUMP_MAX_TURN = math.radians(30.0)

# -- mating contact model ------------------------------------------------------------------
#: The peg is in the hole's entry corridor when the axes are within this angle (rad) ...
MATE_CORRIDOR_ANGLE = math.radians(20.0)

#: ... and its tip is no higher than this above the hole's entry plane (m).
MATE_CORRIDOR_HEIGHT = 0.005

#: A jam fault can fire only during a mating motion: the held peg in the hole's entry
#: corridor with its lateral error below this many clearances (R_h - R_p), pushed in along
#: the insertion direction past the entry plane.
JAM_CORRIDOR_CLEARANCES = 3.0

#: Released with its shaft inserted at least this deep (m, and the axes within the
#: clearance), the peg slides down to its seat and stays mated.
MATE_HOLD_DEPTH = 0.005

#: A peg within this distance of full depth is seated (m).
MATE_SEAT_TOL = 0.0005

#: Lateral contact stiffness of the wall (N/m of lateral error beyond the clearance).
LATERAL_STIFFNESS = 2.0e4

#: Axial force at a jam (N) and when the shoulder sits on the seat (N).
JAM_AXIAL_FORCE = 40.0
SEAT_AXIAL_FORCE = 15.0

#: Standard deviation of the force/torque reading (N, N·m).
FT_FORCE_NOISE = 0.05
FT_TORQUE_NOISE = 0.005

#: The truth sensor's Gaussian noise is clipped at this many standard deviations (the same
#: draw, clipped: the random stream is unchanged), and its bounds are this many sigma wide on
#: either side (docs/noise.md).
TRUTH_NOISE_CLIP = 3.0
