"""2-D vision (Sec. IX): from the cell's camera images to part, stable pose class, x, y, θ.

- :mod:`~iras.sensing.image`: Otsu threshold, connected components (``scipy.ndimage``).
- :mod:`~iras.sensing.calibration`: two-plane calibration of the overhead camera.
- :mod:`~iras.sensing.overhead`: overhead blobs and their world x, y.
- :mod:`~iras.sensing.contour`: sub-pixel contour, straight edges, corners.
- :mod:`~iras.sensing.gripper`: the gripper-camera features and fiducial search.
- :mod:`~iras.sensing.exemplars`: exemplars, classification, pose from corners.
- :mod:`~iras.sensing.judging`: what one component of a gripper image is taken for.
- :mod:`~iras.sensing.looks`: where the sensor looks, and what its looks explain.
- :mod:`~iras.sensing.sensor`: :class:`VisionSensor`, the Sensor the execution layer uses.
- :mod:`~iras.sensing.training`: the training session (the only one that renders).

See ``docs/sensing.md``.
"""

from iras.sensing.calibration import TwoPlaneCalibration
from iras.sensing.exemplars import Exemplar, ExemplarSet, PoseEstimate, classify, estimate_pose
from iras.sensing.gripper import GripperObservation, analyse_gripper_image
from iras.sensing.judging import ComponentResult
from iras.sensing.looks import GripperLook, LocateTrace
from iras.sensing.overhead import Blob, analyse_overhead_image
from iras.sensing.sensor import NoExemplars, VisionSensor

__all__ = [
    "Blob",
    "ComponentResult",
    "Exemplar",
    "ExemplarSet",
    "GripperLook",
    "GripperObservation",
    "LocateTrace",
    "NoExemplars",
    "PoseEstimate",
    "TwoPlaneCalibration",
    "VisionSensor",
    "analyse_gripper_image",
    "analyse_overhead_image",
    "classify",
    "estimate_pose",
]
