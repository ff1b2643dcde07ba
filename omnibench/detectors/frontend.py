"""The shared detector front end: gamma LUT, dual-fisheye -> ERP, processing size, grayscale.

[P] Fig. 6, Secs. II-B and II-C; ``docs/reconstructions.md#front-end``. Every
detector in omnibench (the paper's, the reconstructions and the baselines) sees its
frames through this one front end, so that only the foreground extraction differs
between them ([P] Sec. V-C, "similar experimental environments").
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field

import cv2
import numpy as np

from omnibench.clips.model import ClipInfo
from omnibench.errors import OmnibenchError

#: Default ERP width of the processing image (``docs/reconstructions.md#processing-resolution``, RECON).
DEFAULT_ERP_WIDTH = 1280

#: The stages :meth:`FrontEnd.prepare` times (``grayscale`` only when it converts).
FRONT_END_STAGES: frozenset[str] = frozenset({"gamma", "erp", "resize", "grayscale"})


@dataclass(frozen=True, slots=True)
class FrontEndSettings:
    """Everything the front end reads: two detectors with equal settings see the same processing image.

    [P] Fig. 6 and Secs. II-B, II-C; ``docs/internals.md`` (Detectors, Runner). A detector
    exposes its settings as :attr:`omnibench.detectors.base.Detector.front_end_settings`; the
    runner computes one :class:`PreparedFrame` per frame and distinct settings and hands it
    to every detector of the pass with those settings.

    Parameters
    ----------
    gamma : float
        Gamma of the LUT ([P] Eq. 1–2); 1.0 skips the stage.
    processing_width : int or None
        Width of the processing image (see :class:`FrontEnd`).
    grayscale : bool
        Convert the processing image to one channel.
    """

    gamma: float = 1.5
    processing_width: int | None = None
    grayscale: bool = False


@dataclass(frozen=True)
class PreparedFrame:
    """The front end's output for one frame: the processing image and the time of each stage.

    Parameters
    ----------
    image : ndarray
        The processing image (``uint8``, BGR or one channel). Readers never write to it: one
        prepared frame may feed several detectors.
    frame_index : int
        The frame it was made from.
    stage_ms : mapping
        Wall time (ms) of each front-end stage (:data:`FRONT_END_STAGES`); readers copy it.
    settings : FrontEndSettings
        The settings that made it.
    """

    image: np.ndarray
    frame_index: int
    stage_ms: Mapping[str, float] = field(default_factory=dict)
    settings: FrontEndSettings = FrontEndSettings()


def gamma_lut(gamma: float) -> np.ndarray:
    """Return the 256-entry gamma-correction table of [P] Eq. 1–2.

    ``I_o = 255 (I_i / 255) ** (1 / gamma)`` ([P] Eqs. 1-2); ``gamma > 1`` brightens.

    Parameters
    ----------
    gamma : float
        Gamma, ``> 0``. [P] gives no value; the harness default is 1.5 (RECON).

    Returns
    -------
    ndarray
        ``uint8`` array of shape ``(256,)``, monotone, with ``lut[0] = 0`` and ``lut[255] = 255``.
    """
    if not gamma > 0:
        raise OmnibenchError("gamma", f"must be > 0 (got {gamma!r})")
    levels = np.arange(256, dtype=np.float64) / 255.0
    return np.clip(np.rint(255.0 * levels ** (1.0 / gamma)), 0, 255).astype(np.uint8)


def pair_lut(lut: np.ndarray) -> np.ndarray:
    """The 65536-entry table that applies a 256-entry ``uint8`` LUT to two bytes at once (``docs/gmm.md``).

    ``pair_lut(lut)[v]`` holds ``lut`` of both bytes of the ``uint16`` code ``v`` in place
    (``lut[v & 255] | lut[v >> 8] << 8``), so reading two neighbouring bytes as one
    ``uint16``, looking that up and writing it back gives ``lut`` of each byte, whatever
    the byte order. Half as many lookups as :func:`cv2.LUT`, whose 8-bit path is a
    scalar loop; the 128 KiB table stays in the L2 cache.

    Parameters
    ----------
    lut : ndarray
        ``uint8`` array of shape ``(256,)``, e.g. :func:`gamma_lut`.

    Returns
    -------
    ndarray
        ``uint16`` array of shape ``(65536,)``.
    """
    codes = np.arange(65536)
    return lut[codes & 0xFF].astype(np.uint16) | (lut[codes >> 8].astype(np.uint16) << 8)


def _lookup_loop(src, table, dst):
    for i in range(src.shape[0]):
        dst[i] = table[src[i]]


_COMPILED: list = []


def _lookup(src, table, dst):
    """``dst[i] = table[src[i]]``, compiled by numba on first use (importing numba costs about 0.25 s, which
    ``omnibench validate`` and the registry should not pay)."""
    if not _COMPILED:
        from numba import njit

        _COMPILED.append(njit(cache=True, nogil=True, boundscheck=False)(_lookup_loop))
    _COMPILED[0](src, table, dst)


def apply_lut(frame: np.ndarray, lut: np.ndarray, pairs: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """``cv2.LUT(frame, lut)`` (the same bytes) through the two-byte table ``pairs = pair_lut(lut)``.

    Parameters
    ----------
    frame : ndarray
        ``uint8`` image of any shape.
    lut, pairs : ndarray
        The 256-entry table and its :func:`pair_lut`.
    out : ndarray or None
        ``uint8`` C-contiguous array of ``frame``'s shape to write into; None = a new one.

    Returns
    -------
    ndarray
        ``out`` (or the new array) holding ``lut[frame]``.
    """
    flat = np.ascontiguousarray(frame).reshape(-1)
    if out is None:
        out = np.empty(frame.shape, np.uint8)
    dst = out.reshape(-1)
    even = flat.size - flat.size % 2
    _lookup(flat[:even].view(np.uint16), pairs, dst[:even].view(np.uint16))
    if even < flat.size:
        dst[-1] = lut[flat[-1]]
    return out


def _ms_since(start: float) -> float:
    return (time.perf_counter() - start) * 1000.0


class FrontEnd:
    """Gamma correction, ERP conversion, resizing and optional grayscale, timed per stage.

    [P] applies gamma to the original dual-fisheye image and then converts it to ERP
    (Fig. 3 -> 4 -> 5); this class keeps that order. What happens after gamma depends
    on the clip's projection:

    * ``dual_fisheye``: one bilinear remap to an ERP image of ``processing_width x
      processing_width / 2`` (default 1280 x 640) through
      :class:`omnibench.camera.dualfisheye.ErpConverter`, with the clip's lens
      calibration or the default Theta layout (``cv2.remap``'s bytes; 8-bit BGR frames
      through the compiled :class:`omnibench.camera.bilinear.FixedPointRemap`, ``docs/gmm.md``);
    * ``equirect``: resized (``INTER_AREA``) to ``processing_width x processing_width / 2``
      only when ``processing_width`` is given, else used as is;
    * ``perspective``: resized (``INTER_AREA``) to ``processing_width`` wide, keeping the
      frame's aspect ratio (height rounded), only when ``processing_width`` is given, else
      used as is; not periodic (evaluation scales
      the ground truth and the camera model to the processing size).

    Parameters
    ----------
    gamma : float
        Gamma of the LUT ([P] Eq. 1–2); 1.0 skips the stage.
    processing_width : int or None
        Width of the processing image; None = 1280 for dual-fisheye clips and the frame's
        own size for equirect and perspective clips.
    grayscale : bool
        Convert the processing image to one channel (``COLOR_BGR2GRAY``).
    """

    def __init__(self, gamma: float = 1.5, processing_width: int | None = None, grayscale: bool = False) -> None:
        self.settings = FrontEndSettings(gamma, processing_width, grayscale)
        self.lut = gamma_lut(gamma)
        self.apply_gamma = gamma != 1.0
        self._pairs = pair_lut(self.lut) if self.apply_gamma else None
        self._corrected: np.ndarray | None = None
        self.processing_width = processing_width
        self.grayscale = grayscale
        self._converter = None
        self._resize_to: tuple[int, int] | None = None
        self._info: ClipInfo | None = None
        self.image_size: tuple[int, int] = (0, 0)
        self.periodic = False

    @classmethod
    def of(cls, settings: FrontEndSettings) -> FrontEnd:
        """A front end with ``settings`` (the runner's one per distinct setting of a pass)."""
        return cls(gamma=settings.gamma, processing_width=settings.processing_width, grayscale=settings.grayscale)

    def reset(self, info: ClipInfo) -> None:
        """Prepare for a clip: build the ERP converter or the resize target from ``info``."""
        self._info = info
        self._converter = None
        self._resize_to = None
        self._corrected = None
        self.periodic = info.periodic
        fw, fh = info.frame_size
        if info.projection == "dual_fisheye":
            width = self.processing_width or DEFAULT_ERP_WIDTH
            erp_size = (width, width // 2)
            self._converter = _erp_converter(info, erp_size)
            self.image_size = erp_size
        elif info.projection == "equirect" and self.processing_width and self.processing_width != fw:
            self._resize_to = (self.processing_width, self.processing_width // 2)
            self.image_size = self._resize_to
        elif info.projection == "perspective" and self.processing_width and self.processing_width != fw:
            self._resize_to = (self.processing_width, max(1, round(fh * self.processing_width / fw)))
            self.image_size = self._resize_to
        else:
            self.image_size = (fw, fh)

    def prepare(self, frame: np.ndarray, frame_index: int) -> tuple[np.ndarray, dict[str, float]]:
        """Return the processing image of one BGR frame and the time of each stage (ms).

        Raises
        ------
        OmnibenchError
            If the frame is not ``uint8`` of the clip's frame size.
        """
        info = self._info
        if info is None:
            raise OmnibenchError(f"frame {frame_index}", "detector used before reset(info)")
        if frame.dtype != np.uint8 or frame.shape[1::-1] != tuple(info.frame_size):
            raise OmnibenchError(
                f"{info.source or info.clip_id} frame {frame_index}",
                f"expected uint8 frames of {info.frame_size[0]}x{info.frame_size[1]}, "
                f"got {frame.dtype} {frame.shape[1]}x{frame.shape[0]}",
            )
        times = {"gamma": 0.0, "erp": 0.0, "resize": 0.0}
        start = time.perf_counter()
        image = self._gamma(frame) if self.apply_gamma else frame
        times["gamma"] = _ms_since(start)
        if self._converter is not None:
            start = time.perf_counter()
            image = self._converter.convert(image)
            times["erp"] = _ms_since(start)
        if self._resize_to is not None:
            start = time.perf_counter()
            image = cv2.resize(image, self._resize_to, interpolation=cv2.INTER_AREA)
            times["resize"] = _ms_since(start)
        if self.grayscale and image.ndim == 3:
            start = time.perf_counter()
            image = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
            times["grayscale"] = _ms_since(start)
        return image, times

    def prepare_frame(self, frame: np.ndarray, frame_index: int) -> PreparedFrame:
        """:meth:`prepare` as a :class:`PreparedFrame` (what a detector's ``foreground_of`` reads)."""
        image, times = self.prepare(frame, frame_index)
        return PreparedFrame(image, frame_index, times, self.settings)

    def _gamma(self, frame: np.ndarray) -> np.ndarray:
        """The gamma-corrected frame ([P] Eq. 1–2), equal to ``cv2.LUT(frame, self.lut)``.

        When a remap or resize follows, the result goes into one buffer kept for the clip
        (no allocation per frame); when the corrected frame is itself the processing image,
        it is a new array, since a detector may keep it (look-ahead buffers).
        """
        if self._converter is None and self._resize_to is None:
            return apply_lut(frame, self.lut, self._pairs)
        if self._corrected is None or self._corrected.shape != frame.shape:
            self._corrected = np.empty(frame.shape, np.uint8)
        return apply_lut(frame, self.lut, self._pairs, self._corrected)


def _erp_converter(info: ClipInfo, erp_size: tuple[int, int]):
    """The camera package's dual-fisheye -> ERP converter for a clip (``docs/reconstructions.md#lens-model``).

    Lens calibration from ``info.camera["lens"]`` (the THETA default layout when absent)
    and the zenith rotation, both read by :func:`omnibench.clips.camera.converter_for`.
    """
    from omnibench.clips.camera import converter_for

    return converter_for(info, erp_size)
