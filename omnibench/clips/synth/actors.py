"""Actor bodies, sizes, colours and speeds per class ([P] Sec. V-A).

Sizes follow common values (RECON): cars 4.2–4.8 m long, vans ~5.2 m, buses ~11.5 m,
pedestrians 1.5–1.85 m tall. Speeds: pedestrians 1.2–1.6 m/s, wheelchairs and strollers
0.6–1.2 m/s, cyclists 3–6 m/s (RECON), vehicles cruise 25–60 km/h and never
exceed :attr:`~omnibench.clips.synth.spec.TrafficSpec.max_vehicle_kmh` (≤ 70 km/h).
Colours vary per actor and include road-like greys (low contrast, as in [P] Sec. V).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omnibench.clips.synth.shapes import ActorShape, Band, Solid

PEDESTRIAN_SPEED = (1.2, 1.6)
WHEELED_SPEED = (0.6, 1.2)
CYCLIST_SPEED = (3.0, 6.0)
VEHICLE_CRUISE_KMH = (25.0, 60.0)

_PAINT = np.array(((0.85, 0.85, 0.85), (0.62, 0.63, 0.65), (0.08, 0.08, 0.09), (0.55, 0.08, 0.07),
                   (0.10, 0.18, 0.45), (0.31, 0.31, 0.32), (0.27, 0.29, 0.30), (0.75, 0.65, 0.45),
                   (0.12, 0.30, 0.18), (0.90, 0.88, 0.80)), np.float32)
_CLOTH = np.array(((0.10, 0.10, 0.12), (0.30, 0.30, 0.31), (0.20, 0.25, 0.45), (0.70, 0.10, 0.10),
                   (0.85, 0.85, 0.80), (0.45, 0.35, 0.25), (0.28, 0.30, 0.29), (0.15, 0.35, 0.20),
                   (0.80, 0.60, 0.15), (0.55, 0.55, 0.60)), np.float32)
_SKIN = np.array(((0.85, 0.68, 0.55), (0.62, 0.45, 0.33), (0.38, 0.26, 0.18), (0.20, 0.16, 0.12)), np.float32)
_GLASS = (0.10, 0.12, 0.15)
_TYRE = (0.06, 0.06, 0.06)


@dataclass(frozen=True, slots=True)
class ActorBody:
    """What an actor is: class, subclass, body and preferred speed."""

    cls: str
    subclass: str
    shape: ActorShape
    speed: float


def _pick(rng: np.random.Generator, palette: np.ndarray) -> tuple[float, float, float]:
    colour = palette[int(rng.integers(len(palette)))] * float(rng.uniform(0.85, 1.15))
    return tuple(float(c) for c in np.clip(colour, 0.0, 1.0))


def _person(rng: np.random.Generator, centre_f: float = 0.0, seated: bool = False, base: float = 0.0
            ) -> list[Solid]:
    height = float(rng.uniform(1.55, 1.85))
    shirt, trousers, skin = _pick(rng, _CLOTH), _pick(rng, _CLOTH), _pick(rng, _SKIN)
    if seated:
        torso = Solid(centre_f, 0.0, base, base + 0.55, shirt, radius=0.21)
        head = Solid(centre_f, 0.0, base + 0.55, base + 0.8, skin, radius=0.1)
        return [torso, head]
    hip, neck = 0.5 * height, 0.85 * height
    body = Solid(centre_f, 0.0, 0.0, neck, shirt, radius=0.2, bands=(Band(0.0, hip, trousers),))
    head = Solid(centre_f, 0.0, neck, height, skin, radius=0.1, bands=(Band(height - 0.06, height, (0.1, 0.08, 0.06)),))
    return [body, head]


def make_vehicle(rng: np.random.Generator, subclass: str, max_kmh: float) -> ActorBody:
    """A car, van or bus with a cruise speed in :data:`VEHICLE_CRUISE_KMH` capped at ``max_kmh``."""
    paint = _pick(rng, _PAINT)
    tyres = Band(0.0, 0.32, _TYRE)
    if subclass == "bus":
        length, width, height = float(rng.uniform(10.5, 12.0)), 2.5, float(rng.uniform(3.0, 3.3))
        solids = [Solid(0.0, 0.0, 0.0, height, paint, half_f=length / 2, half_r=width / 2,
                        bands=(tyres, Band(1.2, 2.5, _GLASS)))]
    elif subclass == "van":
        length, width, height = float(rng.uniform(4.9, 5.5)), 1.95, float(rng.uniform(1.9, 2.2))
        solids = [Solid(0.0, 0.0, 0.0, 0.95, paint, half_f=length / 2, half_r=width / 2, bands=(tyres,)),
                  Solid(-0.05 * length, 0.0, 0.95, height, paint, half_f=0.43 * length, half_r=width / 2,
                        bands=(Band(height - 0.75, height - 0.2, _GLASS),))]
    else:
        length, width, height = float(rng.uniform(4.2, 4.8)), float(rng.uniform(1.72, 1.85)), float(rng.uniform(1.42, 1.55))
        solids = [Solid(0.0, 0.0, 0.0, 0.82, paint, half_f=length / 2, half_r=width / 2, bands=(tyres,)),
                  Solid(-0.06 * length, 0.0, 0.82, height, paint, half_f=0.27 * length, half_r=0.45 * width,
                        bands=(Band(0.9, height - 0.06, _GLASS),))]
    lo, hi = VEHICLE_CRUISE_KMH
    kmh = min(float(rng.uniform(lo, hi)), max_kmh)
    return ActorBody("vehicle", subclass, ActorShape(tuple(solids)), kmh / 3.6)


def make_pedestrian(rng: np.random.Generator, speed: float | None = None) -> ActorBody:
    """A pedestrian walking at 1.2–1.6 m/s (or ``speed``, for group members)."""
    walk = float(rng.uniform(*PEDESTRIAN_SPEED)) if speed is None else speed
    return ActorBody("pedestrian", "adult", ActorShape(tuple(_person(rng))), walk)


def make_cyclist(rng: np.random.Generator) -> ActorBody:
    """A bicycle (thin box with dark wheels) and its rider, 3–6 m/s."""
    frame = _pick(rng, _PAINT)
    bike = Solid(0.0, 0.0, 0.0, 0.95, frame, half_f=0.88, half_r=0.07, bands=(Band(0.0, 0.66, _TYRE),))
    legs = Solid(0.0, 0.0, 0.45, 0.95, _pick(rng, _CLOTH), half_f=0.18, half_r=0.19)
    rider = _person(rng, seated=True, base=0.95)
    return ActorBody("cyclist", "bicycle", ActorShape((bike, legs, *rider)), float(rng.uniform(*CYCLIST_SPEED)))


def make_wheeled(rng: np.random.Generator, subclass: str) -> ActorBody:
    """A wheelchair user or a person pushing a stroller, 0.6–1.2 m/s (class ``wheelchair``)."""
    speed = float(rng.uniform(*WHEELED_SPEED))
    frame = _pick(rng, _CLOTH)
    if subclass == "stroller":
        pram = Solid(0.45, 0.0, 0.12, 1.0, frame, half_f=0.38, half_r=0.28, bands=(Band(0.12, 0.3, _TYRE),))
        solids = [pram, *_person(rng, centre_f=-0.3)]
    else:
        chair = Solid(0.0, 0.0, 0.0, 0.62, (0.12, 0.12, 0.13), half_f=0.5, half_r=0.34,
                      bands=(Band(0.0, 0.5, _TYRE),))
        solids = [chair, *_person(rng, centre_f=-0.05, seated=True, base=0.62)]
    return ActorBody("wheelchair", subclass, ActorShape(tuple(solids)), speed)
