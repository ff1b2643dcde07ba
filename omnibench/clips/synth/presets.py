"""Named scenes: the paper's conditions and stress conditions (``omnibench list presets``).

Paper conditions ([P] Sec. V-A), calibrated to what the paper *states* about its videos,
never to its results:

* ``sunny``: clear sky, hard cast shadows, strong contrast, slow daylight drift (2 %
  amplitude over a 240 s period, at most about 0.1 % per second), no cloud transits.
* ``cloudy``: overcast, no hard shadows, low contrast, illumination drifting slowly as the
  cloud deck thickens and thins (8 % over 150 s, at most about 0.5 % per second).
* ``paper``: the sunny scene for 110 minutes, the paper's scale (~400 objects per class).

Both use the traffic of :class:`~omnibench.clips.synth.spec.TrafficSpec`'s defaults:
"400 objects at each [class]" in "110 min" of sunny and cloudy video is 400 / 110 = 3.64
arrivals per class and minute (vehicles, pedestrians, cyclists, wheelchairs; a walking group
of 2-4 is one pedestrian arrival, 20 % of them), "not very crowded", "without traffic jams",
vehicles at most 70 km/h, and signals with a 66 s cycle at which traffic queues and
pedestrians wait as at a real intersection.

Stress conditions (:data:`STRESS_PRESETS`), each changing one thing the paper does not test
or only asserts:

* ``sunny_clouds``: the sunny scene with sharp cloud-shadow transits (the ground dims by
  about a third within seconds; [P] Sec. III-A claims the GMM is robust to light that
  "sometimes changes sharply following the changes of cloud conditions"). Same traffic as
  ``sunny`` for the same seed.
* ``busy``: sunny light with dense traffic and crowds (the density the sunny preset had
  before it was calibrated: 26 vehicles, 12 pedestrian arrivals, 23 cyclists, 18 wheelchairs
  per minute, 30 % groups), many occlusions.
* ``wind``: the sunny scene with the camera swaying by a fraction of a degree (the
  moving-camera case of [S2]); same traffic as ``sunny`` (isolates the sway).
* ``shaky``: the sunny scene on a vibrating mount (2.5 degrees at 1.2 Hz), a camera that moves
  enough to make ego-motion compensation matter ([S2] Sec. IV-B, ``docs/s2.md``); same traffic as
  ``sunny``.
* ``rain``: streaks, haze (lower contrast), darker wet road with sky reflections ([P]
  Sec. VI future work).
* ``dusk``: low, warm sun and little light: dark frames where gamma correction matters.

Lighting values are RECON. A scene YAML file holds a mapping with the keys of
:class:`~omnibench.clips.synth.spec.SceneSpec`, optionally ``base: <preset>`` to start
from a preset and override only some keys (nested sections merge key by key).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from omnibench import storage
from omnibench.clips.synth.spec import (
    PAPER_OBJECTS_PER_CLASS,
    PAPER_RATE_PER_MIN,
    PAPER_VIDEO_MIN,
    SceneSpec,
    scene_from_mapping,
)
from omnibench.errors import OmnibenchError

_PAPER = (f"[P] Sec. V-A conditions: {PAPER_OBJECTS_PER_CLASS} objects per class in {PAPER_VIDEO_MIN:g} min "
          f"(= {PAPER_RATE_PER_MIN:g} arrivals per class and minute), not crowded, no jams, vehicles <= 70 km/h")
_SUNNY_LIGHT: dict[str, Any] = {"sun": 1.0, "ambient": 0.42, "sun_elevation_deg": 48.0, "sun_azimuth_deg": 150.0,
                                "drift": 0.02, "drift_period_s": 240.0}
_SUNNY_SENSOR: dict[str, Any] = {"exposure": 0.95, "noise_sigma": 2.0}

PRESETS: dict[str, dict[str, Any]] = {
    "sunny": {
        "name": "sunny",
        "description": f"clear sky, hard cast shadows, strong contrast, slow daylight drift, no cloud transits; {_PAPER}",
        "lighting": _SUNNY_LIGHT,
        "sensor": _SUNNY_SENSOR,
    },
    "cloudy": {
        "name": "cloudy",
        "description": f"overcast: no hard shadows, low contrast, illumination drifting slowly; {_PAPER}",
        "lighting": {"sun": 0.0, "ambient": 0.95, "sky_colour": (0.72, 0.74, 0.78), "drift": 0.08,
                     "drift_period_s": 150.0},
        "traffic": {"stream": 1},
        "sensor": {"exposure": 0.85, "noise_sigma": 2.0},
    },
    "sunny_clouds": {
        "name": "sunny_clouds",
        "description": "stress: the sunny scene with sharp cloud-shadow transits (ground -30 % within seconds)",
        "lighting": {**_SUNNY_LIGHT, "cloud_shadows": 0.55, "cloud_speed_mps": 5.0},
        "sensor": _SUNNY_SENSOR,
    },
    "busy": {
        "name": "busy",
        "description": "stress: sunny rush hour, dense traffic and crowds, frequent occlusions",
        "lighting": _SUNNY_LIGHT,
        "traffic": {"vehicles_per_min": 26.0, "pedestrians_per_min": 12.0, "cyclists_per_min": 23.0,
                    "wheelchairs_per_min": 18.0, "group_fraction": 0.3, "stream": 4},
        "sensor": _SUNNY_SENSOR,
    },
    "wind": {
        "name": "wind",
        "description": "stress: the sunny scene with the camera swaying by a fraction of a degree (moving camera, [S2])",
        "lighting": _SUNNY_LIGHT,
        "camera": {"sway_deg": 0.35, "sway_hz": 0.4},
        "sensor": _SUNNY_SENSOR,
    },
    "shaky": {
        "name": "shaky",
        "description": "stress: the sunny scene on a vibrating mount, the camera swinging by 2.5 degrees at 1.2 Hz "
                       "(a strongly moving camera, [S2] Sec. IV-B)",
        "lighting": _SUNNY_LIGHT,
        "camera": {"sway_deg": 2.5, "sway_hz": 1.2},
        "sensor": _SUNNY_SENSOR,
    },
    "rain": {
        "name": "rain",
        "description": "stress: rain streaks, haze, darker wet road with sky reflections, no hard shadows",
        "lighting": {"sun": 0.0, "ambient": 0.8, "sky_colour": (0.6, 0.62, 0.66), "drift": 0.08},
        "weather": {"rain": 0.8},
        "traffic": {"stream": 3},
        "sensor": {"exposure": 0.85, "noise_sigma": 2.5},
    },
    "dusk": {
        "name": "dusk",
        "description": "stress: low warm sun, dim light and higher relative noise (where gamma correction matters)",
        "lighting": {"sun": 0.5, "ambient": 0.3, "sun_elevation_deg": 6.0, "sun_azimuth_deg": 250.0,
                     "sun_colour": (1.0, 0.62, 0.35), "sky_colour": (0.5, 0.42, 0.55)},
        "traffic": {"stream": 2},
        "sensor": {"exposure": 0.75, "noise_sigma": 3.0, "vignetting": 0.35},
    },
    "paper": {
        "name": "paper",
        "description": f"the sunny scene for 110 minutes at the paper's scale (for clusters); {_PAPER}",
        "seconds": 6600.0,
        "lighting": _SUNNY_LIGHT,
        "traffic": {"stream": 5},
        "sensor": _SUNNY_SENSOR,
    },
}
#: The presets of ``configs/stress.yaml``: conditions harder than the paper's.
STRESS_PRESETS: tuple[str, ...] = ("sunny_clouds", "busy", "wind", "rain", "dusk")


def _merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for key, value in over.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def preset(name: str) -> SceneSpec:
    """The preset scene ``name`` (raises :class:`OmnibenchError` for an unknown name)."""
    if name not in PRESETS:
        raise OmnibenchError(name, f"unknown scene preset (choose from {', '.join(PRESETS)}, or give a scene YAML file)")
    return scene_from_mapping(PRESETS[name], f"preset {name}")


def describe() -> dict[str, str]:
    """One-line summary per preset name (``omnibench list presets``): conditions, traffic rates, clip size."""
    out = {}
    for name in PRESETS:
        s = preset(name)
        t = s.traffic
        cycle = 2 * (t.green_s + t.all_red_s)
        traffic = (f"traffic per minute: {t.vehicles_per_min:g} vehicles, {t.pedestrians_per_min:g} pedestrians "
                   f"({t.group_fraction:.0%} walking groups of 2-4, a group counts once), {t.cyclists_per_min:g} "
                   f"cyclists, {t.wheelchairs_per_min:g} wheelchairs; signal cycle {cycle:g} s")
        out[name] = (f"{s.description}. {traffic} "
                     f"[{s.seconds:g} s at {s.fps:g} fps, {s.frame_size[0]}x{s.frame_size[1]}]")
    return out


def load_scene_file(path: str | Path) -> SceneSpec:
    """Load a scene YAML file (optionally ``base: <preset>`` plus overrides)."""
    path = Path(path)
    data = storage.read_yaml(path, "scene file")
    if not isinstance(data, Mapping):
        raise OmnibenchError(str(path), "a scene file must hold a mapping of keys to values")
    base_name = data.get("base")
    data = {k: v for k, v in data.items() if k != "base"}
    data.setdefault("name", path.stem.removesuffix(".scene"))
    if base_name is not None:
        if base_name not in PRESETS:
            raise OmnibenchError(f"{path}: base", f"unknown preset {base_name!r} (choose from {', '.join(PRESETS)})")
        data = _merge(PRESETS[base_name], data)
    return scene_from_mapping(data, str(path))


def scene_for(name_or_path: str | Path) -> SceneSpec:
    """A preset by name, or a scene YAML file by path."""
    text = str(name_or_path)
    if text in PRESETS:
        return preset(text)
    if text.endswith((".yaml", ".yml")) or Path(text).is_file():
        return load_scene_file(text)
    raise OmnibenchError(text, f"neither a scene preset ({', '.join(PRESETS)}) nor a scene YAML file")
