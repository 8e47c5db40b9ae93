"""Retrain the vision data shipped in the package (a developer's tool, not run by users).

Trains every shipped part model (``iras/data/parts``; user data folders are ignored) and the
overhead calibration with :data:`iras.harness.vision.TRAINING`, and writes them to
``iras/data/exemplars/`` with the content key each was trained under, so that
:func:`iras.harness.vision.vision_for` uses them while the parts, cameras and training stay
as they were (and trains afresh, into the user cache, once any of them changes). Run it after
changing a shipped part file, the cameras or the training (then bump
``TRAINING_VERSION`` too), and commit the two files.

Usage: ``.venv/bin/python scripts/ship_vision.py``
"""

from __future__ import annotations

import json
import os
import sys

os.environ.pop("IRAS_DATA", None)

from iras.datafolders import names
from iras.harness.vision import (
    SHIPPED_CALIBRATION,
    SHIPPED_EXEMPLARS,
    calibration_key,
    vision_for,
)


def main() -> int:
    models = names("parts")
    vd = vision_for(models, retrain=True, progress=lambda line: print(line, file=sys.stderr))
    ex = vd.exemplars
    ex.meta["seconds_per_part"] = vd.seconds
    ex.save(SHIPPED_EXEMPLARS)
    calib = vd.calibration.to_dict()
    calib["content_key"] = calibration_key()
    SHIPPED_CALIBRATION.write_text(json.dumps(calib, indent=1) + "\n", encoding="utf-8")
    print(json.dumps({"models": models, "seconds_per_part": vd.seconds}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
