"""The Kalman noise parameters every built-in tracker shares, declared once (``docs/reconstructions.md#kalman-noise-and-update``).

``sigma_z``, ``sigma_a`` and ``sigma_v0`` (``docs/reconstructions.md#kalman-noise-and-update``, RECON defaults 1.5 px,
2 px/frame², 10 px/frame) mean the same in ``paper_kalman``, ``s3_multi`` and ``sort``.
They are typed and documented here; a tracker's ``__init__`` takes its own parameters and
hands ``**noise`` on to :func:`kalman_noise`, and the class decorator
:func:`with_noise_parameters` shows them to the registry (``omnibench list trackers``)
after the tracker's own, as :func:`omnibench.detectors.pipeline.with_common_parameters`
does for the detectors' shared parameters.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

from pydantic import Field

from omnibench.shared_parameters import share_parameters

SigmaZ = Annotated[float, Field(gt=0)]
SigmaA = Annotated[float, Field(ge=0)]
SigmaV0 = Annotated[float, Field(gt=0)]

#: numpydoc text of the shared noise parameters, appended to every tracker's docstring.
NOISE_PARAMETERS_DOC = """\
sigma_z : float
    Detection (centre measurement) noise, px: ``R = sigma_z² I`` and the initial position
    spread (``docs/reconstructions.md#kalman-noise-and-update``, RECON default 1.5).
sigma_a : float
    White-acceleration noise of the constant-velocity model, px/frame² (``Q``; ``docs/reconstructions.md#kalman-noise-and-update``,
    RECON default 2; ``paper_kalman`` in ``paper`` mode uses Q = 0, [P]'s ``w_t = 0``).
sigma_v0 : float
    Initial velocity spread, px/frame (velocity starts at 0, [P] Sec. IV-A; RECON default 10).
"""


@dataclass(frozen=True, slots=True)
class KalmanNoise:
    """The three noise parameters of a tracker's constant-velocity filter (see :data:`NOISE_PARAMETERS_DOC`)."""

    sigma_z: float
    sigma_a: float
    sigma_v0: float


def kalman_noise(*, sigma_z: SigmaZ = 1.5, sigma_a: SigmaA = 2.0, sigma_v0: SigmaV0 = 10.0) -> KalmanNoise:
    """The shared noise parameters, typed and with their defaults (the provider of :func:`with_noise_parameters`).

    Parameters
    ----------
    sigma_z, sigma_a, sigma_v0 : float
        See :data:`NOISE_PARAMETERS_DOC`.
    """
    return KalmanNoise(sigma_z=sigma_z, sigma_a=sigma_a, sigma_v0=sigma_v0)


def with_noise_parameters(cls: type) -> type:
    """Class decorator: ``sigma_z``, ``sigma_a``, ``sigma_v0`` join ``cls.__init__``'s signature and docstring.

    ``cls.__init__`` declares its own parameters and takes ``**noise``, which it passes
    to :func:`kalman_noise`.
    """
    return share_parameters(cls, kalman_noise, NOISE_PARAMETERS_DOC, "noise")
