"""The scene description of a synthetic intersection clip ([P] Sec. II-A, V-A).

A :class:`SceneSpec` fixes everything that is not random: intersection layout, camera
mounting, lighting, weather, sensor and traffic rates. The random parts (which actors,
when, their colours and speeds) come from the seed given to
:func:`omnibench.clips.synth.generate.generate_clip`. Scenes load from YAML mappings
with the same keys (unknown keys are errors); presets live in
:mod:`omnibench.clips.synth.presets`.

All numbers are RECON: [P] describes its recording site only as a road intersection seen
by a THETA camera about 3 m above the ground at one corner; dimensions here follow
common urban design values (lane 3.5 m).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from omnibench.errors import OmnibenchError

#: [P] Sec. V-A: detection rates "calculated for 400 objects at each [class]" over "110 min" of sunny
#: and cloudy video, "not very crowded", "without traffic jams".
PAPER_OBJECTS_PER_CLASS = 400
PAPER_VIDEO_MIN = 110.0
#: Arrivals per class and minute under the paper's conditions: 400 / 110 = 3.64.
PAPER_RATE_PER_MIN = round(PAPER_OBJECTS_PER_CLASS / PAPER_VIDEO_MIN, 2)

_STRICT = ConfigDict(extra="forbid", frozen=True)
Positive = Annotated[float, Field(gt=0)]
NonNegative = Annotated[float, Field(ge=0)]
Unit = Annotated[float, Field(ge=0, le=1)]
Colour = tuple[Unit, Unit, Unit]


class CameraSpec(BaseModel):
    """Camera mounting: height, corner position, heading, tilt and wind sway."""

    model_config = _STRICT
    height_m: Annotated[float, Field(gt=0.5, le=20)] = 3.0
    corner_offset_m: Annotated[float, Field(ge=0)] = 10.25
    yaw_deg: float = 45.0
    tilt_deg: Annotated[float, Field(ge=-30, le=30)] = 0.0
    sway_deg: Annotated[float, Field(ge=0, le=5)] = 0.0
    sway_hz: Positive = 0.4


class FisheyeRigSpec(BaseModel):
    """The single downward fisheye rig (``docs/fisheye.md``): one lens on a pole instead of the THETA.

    The lens is a :class:`~omnibench.camera.fisheye.FisheyeCamera` with its image circle
    centred in a ``image_size`` frame, radius ``circle_radius_px`` (default ``min(W, H)/2``)
    at the rim half-angle ``fov_deg / 2``. It stands where the THETA stands
    (``camera.corner_offset_m``), its image "up" towards ``camera.yaw_deg``, swaying as
    ``camera.sway_deg`` says; ``height_m``, ``tilt_deg`` (0 = straight down, 90 = the horizon)
    and ``roll_deg`` replace the THETA's ``camera.height_m`` and ``camera.tilt_deg``.

    Defaults (RECON, docs/fisheye.md): a 180° equidistant lens, 1024 x 1024 frames, 8 m up,
    looking straight down. [P]'s 3 m would put 25 m at ``θ = atan(25/3) = 83°``, near the rim,
    where the 1024 px circle resolves 0.65 m of ground per radial pixel and an object's width
    outweighs its radial extent twelve times; overhead cameras stand higher, on signal and
    lighting poles (mounting guides for traffic-analytics cameras ask for 4-7 m up to 8-20 m).
    At 8 m, 25 m lies at ``θ = 72°`` with 0.26 m per radial pixel (the THETA's ERP: 1.0 m).
    """

    model_config = _STRICT
    kind: Literal["fisheye"] = "fisheye"
    model: Literal["equidistant", "equisolid", "stereographic", "orthographic"] = "equidistant"
    fov_deg: Annotated[float, Field(gt=0, lt=360)] = 180.0
    image_size: tuple[Annotated[int, Field(ge=64)], Annotated[int, Field(ge=64)]] = (1024, 1024)
    circle_radius_px: Positive | None = None
    height_m: Annotated[float, Field(gt=0.5, le=30)] = 8.0
    tilt_deg: Annotated[float, Field(ge=0, le=90)] = 0.0
    roll_deg: Annotated[float, Field(ge=-180, le=180)] = 0.0

    @model_validator(mode="after")
    def _lens(self) -> FisheyeRigSpec:
        if self.model == "orthographic" and self.fov_deg > 180:
            raise ValueError("an orthographic lens images at most 90 degrees off axis (fov_deg <= 180)")
        return self


class LayoutSpec(BaseModel):
    """Intersection of two roads: lanes, sidewalks, crosswalks and corner buildings (metres)."""

    model_config = _STRICT
    lanes_per_direction: Annotated[int, Field(ge=1, le=3)] = 2
    lane_width_m: Annotated[float, Field(ge=2.5, le=5)] = 3.5
    sidewalk_m: Annotated[float, Field(ge=1.5, le=8)] = 3.5
    crosswalk_m: Annotated[float, Field(ge=2, le=6)] = 3.0
    arm_length_m: Annotated[float, Field(ge=40, le=400)] = 120.0
    building_height_m: tuple[Positive, Positive] = (6.0, 22.0)


class LightingSpec(BaseModel):
    """Sun, sky and cloud illumination (Lambert shading, hard cast shadows)."""

    model_config = _STRICT
    sun_elevation_deg: Annotated[float, Field(gt=0, lt=90)] = 50.0
    sun_azimuth_deg: float = 140.0
    sun: NonNegative = 1.0
    ambient: NonNegative = 0.45
    sun_colour: Colour = (1.0, 0.97, 0.9)
    sky_colour: Colour = (0.55, 0.7, 0.95)
    cloud_shadows: Unit = 0.0
    cloud_speed_mps: NonNegative = 4.0
    drift: Unit = 0.0
    drift_period_s: Positive = 40.0


class WeatherSpec(BaseModel):
    """Rain (streaks, haze, wet road)."""

    model_config = _STRICT
    rain: Unit = 0.0


class SensorSpec(BaseModel):
    """Exposure, vignetting, sensor noise and optional lossy encoding."""

    model_config = _STRICT
    exposure: Positive = 1.0
    vignetting: Unit = 0.25
    noise_sigma: NonNegative = 2.0
    lossy: bool = False


class TrafficSpec(BaseModel):
    """Arrival rates (objects per minute over the whole intersection), signal timing, traffic stream.

    The defaults are [P] Sec. V-A's conditions, not its results: 400 objects per class in
    110 minutes of video is :data:`PAPER_RATE_PER_MIN` = 3.64 arrivals per class and minute
    (the paper gives no split between sunny and cloudy, so both get the same rate, and no
    split between classes beyond "400 at each"). A walking group is one pedestrian arrival,
    because [P] counts "such clusters as a pedestrian"; "in some cases" is read as
    ``group_fraction`` = 0.2 of the pedestrian arrivals (RECON), groups of 2-4.
    Signals: a fixed-time two-phase cycle of 2 x (30 s green + 3 s all-red) = 66 s (RECON:
    urban fixed-time cycles run 60-120 s), so that vehicles queue at red and pedestrians
    wait at the kerb as at a real intersection. Vehicles never exceed 70 km/h ([P] Sec. V-A,
    the roads' maximum).

    ``stream`` selects which traffic a seed produces: scenes with different ``stream`` give
    different actors for the same seed (the weather presets differ, so that sunny and
    cloudy clips of seeds 1 and 2 hold distinct objects); equal streams give the same
    actors (``wind`` replays ``sunny`` traffic to isolate the camera sway).
    """

    model_config = _STRICT
    vehicles_per_min: NonNegative = PAPER_RATE_PER_MIN
    pedestrians_per_min: NonNegative = PAPER_RATE_PER_MIN
    cyclists_per_min: NonNegative = PAPER_RATE_PER_MIN
    wheelchairs_per_min: NonNegative = PAPER_RATE_PER_MIN
    group_fraction: Unit = 0.2
    bus_fraction: Unit = 0.1
    van_fraction: Unit = 0.2
    stroller_fraction: Unit = 0.4
    green_s: Annotated[float, Field(ge=5, le=120)] = 30.0
    all_red_s: Annotated[float, Field(ge=0, le=10)] = 3.0
    max_vehicle_kmh: Annotated[float, Field(gt=5, le=70)] = 70.0
    stream: Annotated[int, Field(ge=0)] = 0


class SceneSpec(BaseModel):
    """A complete synthetic scene; defaults give a sunny 60 s clip at 10 fps.

    Parameters
    ----------
    name : str
        Preset or scene name (used in clip ids and messages).
    seconds, fps : float
        Clip length and frame rate (overridable per generation).
    frame_size : tuple of int
        Dual-fisheye output frame ``(W, H)``.
    erp_size : tuple of int
        ERP reference frame of the ground truth ``(W, H)``.
    annotate_max_m : float
        Objects farther than this ground distance are marked ``ignore``.
    rig : FisheyeRigSpec or None
        None: the THETA dual-fisheye of [P] (``frame_size``, ``erp_size``, ``camera``). A
        :class:`FisheyeRigSpec` (YAML ``rig: fisheye`` or a ``rig:`` mapping): one downward
        fisheye lens whose frames are also the ground truth's reference frame
        (``frame_size`` and ``erp_size`` then only size the renderer's ray index).
    """

    model_config = _STRICT
    name: str = "custom"
    description: str = ""
    seconds: Positive = 60.0
    fps: Positive = 10.0
    frame_size: tuple[Annotated[int, Field(ge=64)], Annotated[int, Field(ge=32)]] = (1280, 640)
    erp_size: tuple[Annotated[int, Field(ge=64)], Annotated[int, Field(ge=32)]] = (1280, 640)
    annotate_max_m: Positive = 60.0
    camera: CameraSpec = CameraSpec()
    layout: LayoutSpec = LayoutSpec()
    lighting: LightingSpec = LightingSpec()
    weather: WeatherSpec = WeatherSpec()
    sensor: SensorSpec = SensorSpec()
    traffic: TrafficSpec = TrafficSpec()
    rig: FisheyeRigSpec | None = None

    @field_validator("rig", mode="before")
    @classmethod
    def _rig_name(cls, value: Any) -> Any:
        """``rig: fisheye`` is the default fisheye rig, ``rig: dual_fisheye`` the THETA (None)."""
        if value == "fisheye":
            return {}
        if value == "dual_fisheye":
            return None
        return value

    def to_mapping(self) -> dict[str, Any]:
        """Plain-data form (the runner hashes it into the clip cache key).

        The THETA rig (``rig`` None) leaves the key out, so that dual-fisheye scenes keep
        the mapping, and so the clip keys, they had before the fisheye rig existed.
        """
        out = self.model_dump(mode="json")
        if out["rig"] is None:
            del out["rig"]
        return out

    def with_overrides(self, **changes: Any) -> SceneSpec:
        """A copy with top-level fields replaced (validated)."""
        return scene_from_mapping({**self.to_mapping(), **changes}, where=self.name)


def scene_from_mapping(data: Mapping[str, Any], where: str) -> SceneSpec:
    """Validate a scene mapping (from YAML); raise :class:`OmnibenchError` naming the first bad key."""
    if not isinstance(data, Mapping):
        raise OmnibenchError(where, "a scene must be a mapping of keys to values")
    try:
        return SceneSpec.model_validate(dict(data))
    except ValidationError as exc:
        err = exc.errors()[0]
        key = ".".join(str(p) for p in err["loc"])
        raise OmnibenchError(f"{where}: {key}", err["msg"]) from None


def resolve_scene(scene: SceneSpec | Mapping[str, Any], seconds: float | None, fps: float | None,
                  size: tuple[int, int] | None) -> SceneSpec:
    """Apply the per-generation overrides.

    ``size`` sets the dual-fisheye and the ERP reference size, or, for the fisheye rig, the
    fisheye frame (any aspect; the image circle keeps its default radius ``min(W, H)/2``
    unless the rig gives one).
    """
    if not isinstance(scene, SceneSpec):
        scene = scene_from_mapping(scene, "scene")
    changes: dict[str, Any] = {}
    if seconds is not None:
        changes["seconds"] = seconds
    if fps is not None:
        changes["fps"] = fps
    if size is not None and scene.rig is not None:
        changes["rig"] = {**scene.rig.model_dump(mode="json"), "image_size": tuple(int(v) for v in size)}
    elif size is not None:
        w, h = (int(v) for v in size)
        if w != 2 * h:
            raise OmnibenchError("size", f"dual-fisheye frames are 2:1 (W = 2H), got {w}x{h}")
        changes["frame_size"] = (w, h)
        changes["erp_size"] = (w, h)
    return scene.with_overrides(**changes) if changes else scene
