"""[S1]'s detector: block motion vectors, discontinuity test, closed boundary, fine boundary.

``docs/reconstructions.md#s1-block-motion`` (Burde & Chhabria, [S1] Sec. III), on the shared front end
and back end: grayscale ``G_t`` of the processing (ERP) image ->
full-search SAD block vectors (:mod:`omnibench.detectors.block_motion`) -> boundary
blocks by [S1] Alg. 1 and their filled closed curves by Alg. 2
(:mod:`omnibench.detectors.motion_boundary`) -> pixel mask by the RECON fine boundary
(:mod:`omnibench.detectors.fine_boundary`) -> the common erode/dilate, ``C_p > T_h``
filter and box centres.
"""

from __future__ import annotations

from typing import Annotated, Any

import numpy as np
from pydantic import Field

from omnibench import registry
from omnibench.clips.model import ClipInfo
from omnibench.detectors.block_motion import PaddedFrame, match_blocks
from omnibench.detectors.fine_boundary import FineBoundary, fine_boundary
from omnibench.detectors.motion_boundary import (
    Verification,
    closed_regions,
    possible_boundary_blocks,
    verified_boundary_blocks,
)
from omnibench.detectors.pipeline import (
    PipelineDetector,
    with_common_parameters,
)
from omnibench.detectors.temporal import to_gray


@registry.detectors.register("s1_block_motion")
@with_common_parameters
class S1BlockMotionDetector(PipelineDetector):
    """[S1] detector: SAD block motion vectors, Alg. 1 boundary blocks, Alg. 2 closed curves, filled (reconstructed).

    ``docs/reconstructions.md#s1-block-motion`` on ``G_{t-1}``, ``G_t``: one vector per ``b x b`` block by full
    search ``+-s`` (SAD); possible boundary blocks where ``||2 v_P2 - v_P1 - v_P3|| >
    epsilon`` along a row or a column; boundary blocks by the verification rule; their
    outer closed curves on the block grid, filled; rim blocks refined to pixels. The
    first frame of a clip has an empty mask. ERP images wrap in x throughout (the block
    grid too, when the width is a multiple of ``b``).

    Parameters
    ----------
    block_size : int
        ``b`` (RECON 16, the MPEG macroblock; [S1] gives none).
    search_range : int
        ``s`` of the full search (default 7).
    epsilon : float
        Tolerance on the second difference of the vectors, pixels (RECON; [S1] writes ``!=``).
    still_px : float
        Zero-motion suppression: a triple of vectors all shorter than this marks no
        boundary (RECON 0.5 px); also the least motion that makes a region move.
    zero_bias : float
        Per-pixel mean absolute difference a non-zero vector must gain over zero
        motion (RECON; codec-style zero-vector preference against noise in flat areas);
        also the margin by which the inside motion must explain a refined pixel better.
    verification : {"as_written", "symmetric", "none"}
        Alg. 1 step 3: ``P3..P5`` possible and ``P1, P2, P6`` not ([S1]), or also ``P7``
        not (the symmetric variant of ``docs/reconstructions.md#s1-block-motion``), or every possible block (no verification;
        a step between two constant motions makes runs of two possible blocks, which
        neither written rule accepts).
    fine_boundary : {"blocks", "dense", "none"}
        Pixel refinement of the rim and possible boundary blocks of each filled curve
        (RECON, ``docs/reconstructions.md#s1-block-motion``): inside vs outside block vector; [S1]'s dense
        field vs outside vector ("this refined dense motion field is used to define detail
        boundaries in each boundary block": higher pixel F-measure on CDnet highway, but
        the blended vectors at an uncovered edge leave small extra blobs); or none (the
        filled blocks).
    residual_window : int
        Box filter side on the residuals of the refinement (RECON).
    """

    display_name = "S1 block motion vectors (reconstructed)"
    method_kind = "reconstruction"

    def __init__(
        self,
        *,
        block_size: Annotated[int, Field(ge=4, le=64)] = 16,
        search_range: Annotated[int, Field(ge=1, le=32)] = 7,
        epsilon: Annotated[float, Field(ge=0)] = 1.0,
        still_px: Annotated[float, Field(ge=0)] = 0.5,
        zero_bias: Annotated[float, Field(ge=0)] = 1.0,
        verification: Verification = "as_written",
        fine_boundary: FineBoundary = "blocks",
        residual_window: Annotated[int, Field(ge=1, le=31)] = 5,
        **common: Any,
    ) -> None:
        super().__init__(**common)
        self.block_size, self.search_range = block_size, search_range
        self.epsilon, self.still_px, self.zero_bias = epsilon, still_px, zero_bias
        self.verification, self.fine_boundary, self.residual_window = verification, fine_boundary, residual_window
        self._previous: np.ndarray | None = None

    def start(self, info: ClipInfo) -> None:
        """Forget the previous frame."""
        self._previous = None

    def foreground(self, image: np.ndarray, frame_index: int) -> tuple[np.ndarray, int]:
        """Mask of the moving objects between the previous frame and this one."""
        gray = to_gray(image)
        previous, self._previous = self._previous, gray
        if previous is None:
            return np.zeros(gray.shape, np.uint8), frame_index
        periodic = self.front.periodic
        grid_wraps = periodic and gray.shape[1] % self.block_size == 0
        padded = PaddedFrame.of(previous, self.search_range, periodic)
        vectors = match_blocks(padded, gray, self.block_size, self.zero_bias)
        possible = possible_boundary_blocks(vectors, self.epsilon, self.still_px, grid_wraps)
        boundary = verified_boundary_blocks(possible, self.verification, grid_wraps)
        regions = closed_regions(boundary, grid_wraps)
        mask = fine_boundary(regions, possible, vectors, padded, gray, self.block_size, self.fine_boundary,
                             self.residual_window, self.zero_bias, self.still_px, grid_wraps)
        return mask, frame_index
