"""Shape-named array aliases used across iras.

Vectors are shape ``(N,)``, transforms ``(4, 4)``, batches lead with ``K``.
"""

from typing import Annotated

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
Vec3 = Annotated[FloatArray, (3,)]
Vec6 = Annotated[FloatArray, (6,)]
Mat3 = Annotated[FloatArray, (3, 3)]
Mat4 = Annotated[FloatArray, (4, 4)]
Mat4Batch = Annotated[FloatArray, ("K", 4, 4)]
Vec3Batch = Annotated[FloatArray, ("K", 3)]
JointBatch = Annotated[FloatArray, ("K", 6)]
