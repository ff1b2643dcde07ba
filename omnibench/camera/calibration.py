"""Per-lens and dual-fisheye calibration: the data block of a Theta-style clip (``docs/reconstructions.md#lens-model``).

A dual-fisheye frame holds two image circles side by side. Each lens is described by
its image-circle centre ``(cx, cy)`` in source pixels, the pixel radius ``r90`` of its
90° circle, an in-plane roll ``ψ0`` and a radial model (:mod:`omnibench.camera.lens`).
Source pixel coordinates follow the ``cv2.remap`` / ERP ``(u, v)`` convention of
``docs/internals.md``: pixel ``(i, j)`` has its centre at ``(i, j)``.

The data block (``ClipInfo.camera["lens"]``) is a mapping; every key is optional and
falls back to the uncalibrated default for the frame size::

    lens:
      frame_size: [1280, 640]        # size the numbers below refer to (default: the clip's frame)
      model: theta_table             # theta_table | equidistant | kannala_brandt (both lenses)
      k: [0.017177, -0.023408, 0.0079356, -0.0016148]   # kannala_brandt only
      theta_max_deg: 100.0           # image-circle limit (half-angle)
      front_side: left               # which half holds the front lens (left | right)
      front: {cx: 320.0, cy: 320.0, r90: 282.88, roll_deg: 0.0}
      rear:  {cx: 960.0, cy: 320.0, r90: 282.88, roll_deg: 0.0}

Default (uncalibrated THETA S/V, [SRC: kozokomiya/opencv_theta_s:
EquirectangularConversion/ThetaConversion.cpp] via ``docs/reconstructions.md#lens-model``): circle centres
``(W/4, c)`` and ``(3W/4, c)`` with ``c = min(W/4, H/2)`` (``= H/2`` for the 2:1 frames
of a THETA V, ``W/4`` as in the 1280×720 THETA S stream of the source), 90° radius
``0.884·W/4``, roll 0, THETA table to 100°, front lens in the left half. The roll
convention (0 = camera "up" is image up in both circles) is RECON.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any, Literal

import numpy as np

from omnibench.camera.lens import (
    LENS_MODELS,
    THETA_KB_COEFFS,
    THETA_TABLE_MAX_DEG,
    angle_from_radius,
    check_model,
    normalised_radius,
)
from omnibench.camera.sizes import image_size
from omnibench.errors import OmnibenchError, unknown_key

FrontSide = Literal["left", "right"]
#: 90° image-circle radius of an uncalibrated THETA S/V frame, as a fraction of ``W/4`` (``docs/reconstructions.md#lens-model``, SRC).
DEFAULT_R90_FRACTION = 0.884


@dataclass(frozen=True, slots=True)
class LensCalibration:
    """Calibration of one fisheye lens of a dual-fisheye frame (``docs/reconstructions.md#lens-model``).

    Parameters
    ----------
    model : {"theta_table", "equidistant", "kannala_brandt"}
        Radial model.
    cx, cy : float
        Image-circle centre, source pixels (pixel ``(i, j)`` centred at ``(i, j)``).
    r90 : float
        Pixel radius of the 90° circle.
    roll_deg : float
        In-plane roll ``ψ0`` added to the image angle (``docs/reconstructions.md#lens-model``), degrees.
    k : tuple of 4 float
        Kannala–Brandt ``k1..k4`` (``kannala_brandt`` only).
    theta_max_deg : float
        Image-circle limit: rays farther than this from the axis are not imaged.
    """

    model: str
    cx: float
    cy: float
    r90: float
    roll_deg: float = 0.0
    k: tuple[float, float, float, float] = THETA_KB_COEFFS
    theta_max_deg: float = THETA_TABLE_MAX_DEG

    def validate(self, where: str) -> LensCalibration:
        """Raise :class:`OmnibenchError` naming ``where`` if a field is impossible; return self."""
        check_model(self.model, self.k, self.theta_max_deg, where)
        for name in ("cx", "cy", "r90", "roll_deg"):
            if not math.isfinite(getattr(self, name)):
                raise OmnibenchError(f"{where}.{name}", f"must be a finite number, got {getattr(self, name)}")
        if self.r90 <= 0:
            raise OmnibenchError(f"{where}.r90", f"must be positive, got {self.r90}")
        return self

    def radius_px(self, theta: np.ndarray | float) -> np.ndarray:
        """Image radius in pixels ``r(θ) = R90·ρ(θ)`` for angles ``theta`` (radians, vectorised)."""
        return self.r90 * normalised_radius(theta, self.model, self.k)

    def angle_of_radius(self, r_px: np.ndarray | float) -> np.ndarray:
        """Angle from the optical axis ``θ(r)`` (radians) for pixel radii ``r_px`` (vectorised)."""
        return angle_from_radius(np.asarray(r_px, dtype=np.float64) / self.r90, self.model, self.k)

    @property
    def max_radius_px(self) -> float:
        """Pixel radius of the image circle at :attr:`theta_max_deg`."""
        return float(self.radius_px(math.radians(self.theta_max_deg)))

    def scaled(self, sx: float, sy: float) -> LensCalibration:
        """The same lens in a frame resized by ``(sx, sy)`` (``r90`` scales with ``sx``)."""
        return replace(self, cx=self.cx * sx, cy=self.cy * sy, r90=self.r90 * sx)

    def to_mapping(self) -> dict[str, float]:
        """Per-lens keys of the data block (``cx``, ``cy``, ``r90``, ``roll_deg``)."""
        return {"cx": self.cx, "cy": self.cy, "r90": self.r90, "roll_deg": self.roll_deg}


@dataclass(frozen=True, slots=True)
class DualFisheyeCalibration:
    """Both lenses of a dual-fisheye frame and the frame size they refer to (``docs/reconstructions.md#lens-model``).

    Parameters
    ----------
    front : LensCalibration
        Lens looking along camera ``+z`` (ERP longitude 0).
    rear : LensCalibration
        Lens looking along ``-z``.
    frame_size : tuple of int
        ``(width, height)`` of the dual-fisheye frame.
    front_side : {"left", "right"}
        Which half of the frame holds the front lens (informational once centres are set).
    """

    front: LensCalibration
    rear: LensCalibration
    frame_size: tuple[int, int]
    front_side: FrontSide = "left"

    @classmethod
    def default(cls, frame_size: tuple[int, int], front_side: FrontSide = "left") -> DualFisheyeCalibration:
        """Uncalibrated THETA S/V side-by-side layout for a ``(W, H)`` frame (module docstring)."""
        width, height = image_size(frame_size, "lens.frame_size")
        if front_side not in ("left", "right"):
            raise OmnibenchError("lens.front_side", f"must be 'left' or 'right', got {front_side!r}")
        cy = min(width / 4.0, height / 2.0)
        r90 = DEFAULT_R90_FRACTION * width / 4.0
        left = LensCalibration("theta_table", width / 4.0, cy, r90)
        right = LensCalibration("theta_table", 3.0 * width / 4.0, cy, r90)
        front, rear = (left, right) if front_side == "left" else (right, left)
        return cls(front, rear, (width, height), front_side)

    def lenses(self) -> tuple[tuple[LensCalibration, bool], tuple[LensCalibration, bool]]:
        """``((front, False), (rear, True))``: each lens with its "is rear" flag."""
        return ((self.front, False), (self.rear, True))

    def scaled_to(self, frame_size: tuple[int, int]) -> DualFisheyeCalibration:
        """The same calibration for the frame resized to ``frame_size``.

        Raises
        ------
        OmnibenchError
            The aspect ratio changes by more than 0.5 %: the image circles would become
            ellipses, which the lens models cannot describe.
        """
        width, height = image_size(frame_size, "lens.frame_size")
        sx, sy = width / self.frame_size[0], height / self.frame_size[1]
        if abs(sx / sy - 1.0) > 0.005:
            raise OmnibenchError(
                "lens.frame_size",
                f"calibration for {self.frame_size[0]}x{self.frame_size[1]} cannot be rescaled to {width}x{height} "
                "(different aspect ratio)",
            )
        return DualFisheyeCalibration(
            self.front.scaled(sx, sy), self.rear.scaled(sx, sy), (width, height), self.front_side
        )

    def to_mapping(self) -> dict[str, Any]:
        """The data block stored in ``ClipInfo.camera["lens"]`` (round-trips with :meth:`from_mapping`)."""
        if self.front.model != self.rear.model or self.front.k != self.rear.k:
            raise OmnibenchError("lens.model", "both lenses must use the same model to be written as one block")
        out: dict[str, Any] = {
            "frame_size": [int(self.frame_size[0]), int(self.frame_size[1])],
            "model": self.front.model,
            "theta_max_deg": self.front.theta_max_deg,
            "front_side": self.front_side,
            "front": self.front.to_mapping(),
            "rear": self.rear.to_mapping(),
        }
        if self.front.model == "kannala_brandt":
            out["k"] = list(self.front.k)
        return out

    @classmethod
    def from_mapping(
        cls, mapping: Mapping[str, Any] | None, frame_size: tuple[int, int] | None = None, where: str = "camera.lens"
    ) -> DualFisheyeCalibration:
        """Read the data block; missing keys take the default layout (module docstring).

        Parameters
        ----------
        mapping : mapping or None
            The block (None or empty = uncalibrated default).
        frame_size : tuple of int, optional
            Size of the clip's frames; the result is scaled to it when the block's own
            ``frame_size`` differs. Needed when the block has no ``frame_size``.
        where : str
            Key path used in error messages.

        Raises
        ------
        OmnibenchError
            Unknown keys, wrong types, impossible values.
        """
        if mapping is not None and not isinstance(mapping, Mapping):
            raise OmnibenchError(where, f"must be a mapping, got {type(mapping).__name__}")
        mapping = dict(mapping or {})
        keys = {"frame_size", "model", "k", "theta_max_deg", "front_side", "front", "rear"}
        unknown = set(mapping) - keys
        if unknown:
            raise OmnibenchError(f"{where}.{sorted(unknown)[0]}", unknown_key(sorted(unknown)[0], keys))
        own_size = mapping.get("frame_size", frame_size)
        if own_size is None:
            raise OmnibenchError(f"{where}.frame_size", "missing (no clip frame size to fall back to)")
        own_size = image_size(own_size, f"{where}.frame_size")
        front_side = mapping.get("front_side", "left")
        if front_side not in ("left", "right"):
            raise OmnibenchError(f"{where}.front_side", f"must be 'left' or 'right', got {front_side!r}")
        base = cls.default(own_size, front_side)
        model = mapping.get("model", "theta_table")
        if model not in LENS_MODELS:
            raise OmnibenchError(
                f"{where}.model", f"unknown lens model {model!r}; expected one of {', '.join(LENS_MODELS)}"
            )
        k = _coefficients(mapping.get("k", THETA_KB_COEFFS), f"{where}.k")
        theta_max = _number(mapping.get("theta_max_deg", THETA_TABLE_MAX_DEG), f"{where}.theta_max_deg")
        lenses = []
        for name, lens in (("front", base.front), ("rear", base.rear)):
            block = mapping.get(name, {}) or {}
            if not isinstance(block, Mapping):
                raise OmnibenchError(f"{where}.{name}", "must be a mapping of cx, cy, r90, roll_deg")
            extra = set(block) - {"cx", "cy", "r90", "roll_deg"}
            if extra:
                raise OmnibenchError(f"{where}.{name}.{sorted(extra)[0]}",
                                     unknown_key(sorted(extra)[0], ("cx", "cy", "r90", "roll_deg")))
            values = {
                key: _number(block.get(key, getattr(lens, key)), f"{where}.{name}.{key}") for key in lens.to_mapping()
            }
            lenses.append(
                LensCalibration(model=model, k=k, theta_max_deg=theta_max, **values).validate(f"{where}.{name}")
            )
        calib = cls(lenses[0], lenses[1], own_size, base.front_side)
        if frame_size is not None and tuple(frame_size) != own_size:
            try:
                calib = calib.scaled_to(frame_size)
            except OmnibenchError as exc:
                raise OmnibenchError(f"{where}.frame_size", exc.what) from None
        return calib


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise OmnibenchError(where, f"must be a finite number, got {value!r}")
    return float(value)


def _coefficients(value: Any, where: str) -> tuple[float, float, float, float]:
    if not isinstance(value, list | tuple) or len(value) != 4:
        raise OmnibenchError(where, f"must be a list of 4 numbers k1..k4, got {value!r}")
    k1, k2, k3, k4 = (_number(v, f"{where}[{i}]") for i, v in enumerate(value))
    return (k1, k2, k3, k4)
