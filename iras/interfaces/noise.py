"""How far the cell's devices may be off: the bounded noise of the cameras, the clamp and the
grasp (issue 12, Sec. VI).

A :class:`NoiseSpec` is the cell's declared accuracy. The simulator draws its errors inside
these bounds (uniformly, once per episode for the calibrations and the clamp's placement, at
every grasp for the grasp's shift); the uncertainty reasoning of the execution layer takes the
same numbers as the bounds of what it cannot see. Both read them from here, so the bounds are
exact: a true error never lies outside them.

``--noise SPEC`` (``iras run``, ``iras batch``) and a scenario's ``"noise"`` object give them:
``SPEC`` is ``key=value`` pairs separated by commas, in the units the keys name
(``camera_xy_mm=2,camera_theta_deg=0.5,clamp_xy_mm=1``). Every key not given is 0 (or, for
``pixel_sigma`` and ``blur_px``, the cameras' own setting): the defaults are today's cell.

Keys (:data:`KEYS`):

* ``camera_xy_mm``: the gripper camera's hand-eye calibration error: its true position in
  the TCP frame is off by up to this much along each of its image axes (mm);
* ``camera_theta_deg``: the same camera turned about its optical axis by up to this much;
* ``overhead_xy_mm``: the overhead camera's calibration error: the world points it reports
  are off by up to this much along each world axis (mm);
* ``pixel_sigma``: the image noise of both cameras (grey levels, standard deviation);
  ``blur_px``: their blur (pixels, standard deviation of the Gaussian);
* ``clamp_xy_mm``, ``clamp_theta_deg``: the clamp's placement on the table: it stands off its
  cell-database pose by up to this much along each world axis, turned by up to this much;
* ``grasp_shift_mm``: when the jaws close on a part, it slides between the pads along the
  approach axis by up to this much; ``grasp_turn_deg``: and turns about the jaws' closing
  axis by up to this much.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from iras.errors import InvalidValue

#: SPEC key -> (attribute, factor from the key's unit to the attribute's SI unit).
KEYS: dict[str, tuple[str, float]] = {
    "camera_xy_mm": ("camera_xy_m", 1e-3),
    "camera_theta_deg": ("camera_theta_rad", math.pi / 180),
    "overhead_xy_mm": ("overhead_xy_m", 1e-3),
    "pixel_sigma": ("pixel_sigma", 1.0),
    "blur_px": ("blur_px", 1.0),
    "clamp_xy_mm": ("clamp_xy_m", 1e-3),
    "clamp_theta_deg": ("clamp_theta_rad", math.pi / 180),
    "grasp_shift_mm": ("grasp_shift_m", 1e-3),
    "grasp_turn_deg": ("grasp_turn_rad", math.pi / 180),
}


@dataclass(frozen=True)
class NoiseSpec:
    """Bounds of the cell's errors (SI units; see the module docstring). ``pixel_sigma`` and
    ``blur_px`` None keep the cameras' own settings (``cameras.json``)."""

    camera_xy_m: float = 0.0
    camera_theta_rad: float = 0.0
    overhead_xy_m: float = 0.0
    pixel_sigma: float | None = None
    blur_px: float | None = None
    clamp_xy_m: float = 0.0
    clamp_theta_rad: float = 0.0
    grasp_shift_m: float = 0.0
    grasp_turn_rad: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if v is None and f.name in ("pixel_sigma", "blur_px"):
                continue
            if (
                not isinstance(v, int | float)
                or isinstance(v, bool)
                or not math.isfinite(v)
                or v < 0
            ):
                raise InvalidValue(f"noise {f.name}", v, "must be a finite number >= 0")

    @property
    def is_default(self) -> bool:
        """True when nothing is set (today's cell)."""
        return self == NoiseSpec()

    def spec(self) -> str:
        """The SPEC string that gives this noise (keys in their units; '' for the default)."""
        out = []
        for key, (attr, factor) in KEYS.items():
            v = getattr(self, attr)
            if v is None or (v == 0 and attr not in ("pixel_sigma", "blur_px")):
                continue
            out.append(f"{key}={round(v / factor, 9):g}")
        return ",".join(out)

    def as_dict(self) -> dict[str, float]:
        """``{key: value}`` in the keys' units, the keys set only (a scenario's ``noise``)."""
        return {k: float(v) for k, v in (p.split("=") for p in self.spec().split(",") if p)}


def parse_noise(spec: str | dict | None, where: str = "--noise") -> NoiseSpec:
    """The :class:`NoiseSpec` of a SPEC string (``"camera_xy_mm=2,clamp_xy_mm=1"``) or of a
    ``{key: value}`` object (a scenario's ``noise``); None or '' is the default.

    Raises:
        InvalidValue: an unknown key, a pair without ``=``, a value that is not a finite
            number >= 0, or a key given twice; the message names ``where`` and the key.
    """
    if spec is None or spec == "":
        return NoiseSpec()
    items: list[tuple[str, float]] = []
    if isinstance(spec, str):
        for part in spec.split(","):
            part = part.strip()
            if not part:
                continue
            if "=" not in part:
                raise InvalidValue(
                    where, spec, f"{part!r} is not key=value (keys: {', '.join(KEYS)})"
                )
            key, text = (s.strip() for s in part.split("=", 1))
            try:
                items.append((key, float(text)))
            except ValueError:
                raise InvalidValue(f"{where} {key}", text, "must be a number") from None
    elif isinstance(spec, dict):
        for k, v in spec.items():
            if not isinstance(v, int | float) or isinstance(v, bool):
                raise InvalidValue(f"{where} {k}", v, "must be a number")
            items.append((str(k), float(v)))
    else:
        raise InvalidValue(where, spec, "must be a SPEC string key=value,... or an object")
    values: dict[str, float] = {}
    for k, v in items:
        if k not in KEYS:
            raise InvalidValue(f"{where} key", k, f"not a key (known: {', '.join(KEYS)})")
        if k in values:
            raise InvalidValue(f"{where} key", k, "given twice")
        if not math.isfinite(v) or v < 0:
            raise InvalidValue(f"{where} {k}", v, "must be a finite number >= 0")
        values[k] = v
    return NoiseSpec(**{KEYS[k][0]: v * KEYS[k][1] for k, v in values.items()})


__all__ = ["KEYS", "NoiseSpec", "parse_noise"]
