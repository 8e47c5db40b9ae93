"""Tolerances and settings of the execution layer, named once (m, rad, N, ms).

The execution planner and monitor decide with these; the simulator has its own constants
(``iras/sim/tolerances.py``) for the physics it models, which execution never reads.
"""

import math

#: A pickup succeeded when the measured jaw width is within this of the grasp's width (m).
JAW_WIDTH_TOL = 0.003

#: Two jaw widths this far apart are told apart by one measurement (m): a probing grasp of a
#: part vision read two ways takes the reading whose width is nearer the measured one by more
#: than this (the jaw encoder's resolution with margin).
JAW_WIDTH_RESOLUTION = 0.0008

#: A part is set down (on the table, into a fixture) this far above its resting pose and let
#: go there, so that sensing errors never press the held part into the support (m).
SETDOWN_CLEARANCE = 0.0015

#: Paths are checked and commanded with a configuration at least every this much in any joint
#: (rad): finer than the cell's own move check and as fine as its episode re-check, so that a
#: grazing contact between two checked configurations cannot slip through (and, while a part
#: is unseen, the cell checks every commanded configuration against it).
FINE_PATH_RESOLUTION = 0.0045

#: After a grasp the part is lifted straight up by this much before any transfer (m).
LIFT_HEIGHT = 0.08

#: A lifted transfer (used while some part is unseen) keeps the TCP at least this high between
#: its vertical rise and descent, above anything lying on the table (m, world z).
SAFE_TRANSFER_Z = 0.22

#: The insertion stops this far short of the seat and lets go there: the peg slides onto its
#: seat, and a held part sitting lower in the hand than sensed is not pushed into the floor (m).
MATE_STOP_SHORT = 0.0025

#: After releasing a mated part the gripper retreats this far along its approach axis (m).
RETREAT_DISTANCE = 0.08

#: A mate is confirmed when the axial force on the wrist is below this once seated (N).
MATE_MAX_AXIAL_FORCE = 25.0

#: Spiral fine-motion search about the hole axis after a jam (Sec. VIII item 5, [15]):
#: back off this much along the axis (m), then try offsets on an Archimedean spiral with
#: this pitch per turn (m) and step along it (m), up to this radius (m).
SPIRAL_BACKOFF = 0.004
SPIRAL_PITCH = 0.0008
SPIRAL_STEP = 0.0006
SPIRAL_MAX_RADIUS = 0.004
#: The farthest (m) the uncertainty reasoning lets the fine-motion search reach off the hole's
#: axis (its strategy for a mate whose check fails): beyond it the episode ends before the
#: mate with the bound and this limit as its reason.
FINE_MOTION_MAX_RADIUS = 0.008
#: When the uncertainty reasoning opens the jaws wider for a pickup, the bound of the grasp
#: point's offset along the closing axis fits with this much to spare on each side (m).
OPEN_WIDER_MARGIN = 0.001
#: How often the uncertainty reasoning looks at one part again to narrow its box (each look
#: is also a recovery, counted against MAX_RECOVERIES).
LOOK_AGAIN_MAX = 1
#: The first trial offset follows the lateral force reading by this gain (m/N).
FORCE_GUIDE_GAIN = 0.00005

#: A resting part whose bounding box a motion (gripper or held part) passed within this
#: distance of may have been disturbed: it is located again before it is used (m).
DISTURB_DISTANCE = 0.03

#: Regrasp placements: yaw quantization of the placement-orientation pairs (rad).
REGRASP_YAW_STEP = math.radians(30.0)

#: A putdown spot must keep this gap (m) between the part's footprint and any other part's.
PUTDOWN_GAP = 0.02

#: Final check of an assembly: the held part's pose against the mate transform (m, rad).
FINAL_POSITION_TOL = 0.0015
FINAL_ANGLE_TOL = math.radians(3.0)

#: How often an episode may recover (re-sense and replan, or fine-motion) before it gives up.
MAX_RECOVERIES = 6

#: how many more places (objects of the overhead image) the planner looks at for a part
#: after the sensor failed to locate it where it was believed and unaided
MAX_SENSING_LOOKS = 3

#: Before a pickup, an object the overhead view shows this close to the part (centre to
#: centre, m) that no belief accounts for is located first: the jaws must not close beside an
#: unseen part (a gripper's opening plus a finger and a part's size).
REVEAL_RADIUS = 0.12
