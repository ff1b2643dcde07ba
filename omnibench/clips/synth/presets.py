"""Named scenes (issue 4 "Presets"; [P] Sec. V sunny and cloudy, future-work stress cases).

* ``sunny``: hard cast shadows, passing cloud shadows, strong contrast ([P] Sec. V).
* ``cloudy``: no hard shadows, low contrast, illumination drifting as clouds move ([P] Sec. V).
* ``dusk``: low, warm sun and little light: dark frames where gamma correction matters.
* ``rain``: streaks, haze (lower contrast), darker wet road with sky reflections.
* ``wind``: the camera sways by a fraction of a degree (the moving-camera case of [S2]).
* ``busy``: dense traffic and crowds, many occlusions.
* ``paper``: the sunny scene for 110 minutes, about the paper's scale (~400 objects per class).

Lighting values are RECON. A scene YAML file holds a mapping with the keys of
:class:`~omnibench.clips.synth.spec.SceneSpec`, optionally ``base: <preset>`` to start
from a preset and override only some keys (nested sections merge key by key).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from omnibench import storage
from omnibench.clips.synth.spec import SceneSpec, scene_from_mapping
from omnibench.errors import OmnibenchError

_SUNNY: dict[str, Any] = {
    "name": "sunny",
    "description": "clear sky, hard cast shadows, passing cloud shadows, strong contrast ([P] Sec. V)",
    "lighting": {"sun": 1.0, "ambient": 0.42, "sun_elevation_deg": 48.0, "sun_azimuth_deg": 150.0,
                 "cloud_shadows": 0.55, "cloud_speed_mps": 5.0},
    "sensor": {"exposure": 0.95, "noise_sigma": 2.0},
}

PRESETS: dict[str, dict[str, Any]] = {
    "sunny": _SUNNY,
    "cloudy": {
        "name": "cloudy",
        "description": "overcast: no hard shadows, low contrast, illumination drifting as clouds move ([P] Sec. V)",
        "lighting": {"sun": 0.0, "ambient": 0.95, "sky_colour": (0.72, 0.74, 0.78), "drift": 0.18,
                     "drift_period_s": 35.0},
        "traffic": {"stream": 1},
        "sensor": {"exposure": 0.85, "noise_sigma": 2.0},
    },
    "dusk": {
        "name": "dusk",
        "description": "low warm sun, dim light and higher relative noise (where gamma correction matters)",
        "lighting": {"sun": 0.5, "ambient": 0.3, "sun_elevation_deg": 6.0, "sun_azimuth_deg": 250.0,
                     "sun_colour": (1.0, 0.62, 0.35), "sky_colour": (0.5, 0.42, 0.55)},
        "traffic": {"stream": 2},
        "sensor": {"exposure": 0.75, "noise_sigma": 3.0, "vignetting": 0.35},
    },
    "rain": {
        "name": "rain",
        "description": "rain streaks, haze, darker wet road with sky reflections, no hard shadows",
        "lighting": {"sun": 0.0, "ambient": 0.8, "sky_colour": (0.6, 0.62, 0.66), "drift": 0.08},
        "weather": {"rain": 0.8},
        "traffic": {"stream": 3},
        "sensor": {"exposure": 0.85, "noise_sigma": 2.5},
    },
    "wind": {
        "name": "wind",
        "description": "sunny scene with the camera swaying by a fraction of a degree (moving camera, [S2])",
        "lighting": _SUNNY["lighting"],
        "camera": {"sway_deg": 0.35, "sway_hz": 0.4},
        "sensor": _SUNNY["sensor"],
    },
    "busy": {
        "name": "busy",
        "description": "sunny rush hour: dense traffic and crowds, frequent occlusions",
        "lighting": _SUNNY["lighting"],
        "traffic": {"vehicles_per_min": 34.0, "pedestrians_per_min": 26.0, "cyclists_per_min": 20.0,
                    "wheelchairs_per_min": 16.0, "group_fraction": 0.45, "stream": 4},
        "sensor": _SUNNY["sensor"],
    },
    "paper": {
        "name": "paper",
        "description": "sunny scene for 110 minutes at the paper's scale (~400 objects per class; for clusters)",
        "seconds": 6600.0,
        "lighting": _SUNNY["lighting"],
        "traffic": {"vehicles_per_min": 3.6, "pedestrians_per_min": 2.4, "cyclists_per_min": 3.6,
                    "wheelchairs_per_min": 3.6, "stream": 5},
        "sensor": _SUNNY["sensor"],
    },
}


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
    """One-line summary per preset name (``omnibench list presets``)."""
    out = {}
    for name in PRESETS:
        s = preset(name)
        out[name] = f"{s.description} [{s.seconds:g} s at {s.fps:g} fps, {s.frame_size[0]}x{s.frame_size[1]}]"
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
