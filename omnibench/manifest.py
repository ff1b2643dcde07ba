"""The run manifest: what ran, with what, on what machine, and when.

Written as ``manifest.json`` in every run directory (atomically); it holds the
config as written (``${VAR}`` references kept, never their values: ``docs/guarantees.md``, Containment) and the
hash of the resolved config, the omnibench version, the git commit when available,
the versions of the key packages, the CPU model and core count, start/end times, and the wall and CPU
seconds of each phase of the run (:class:`PhaseTime`, ``docs/internals.md``, Run directory).
"""

from __future__ import annotations

import os
import platform
import subprocess
from dataclasses import asdict, dataclass, field, fields
from datetime import UTC, datetime
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

from omnibench import storage
from omnibench._version import __version__
from omnibench.errors import OmnibenchError, did_you_mean

KEY_PACKAGES = ("numpy", "scipy", "opencv-contrib-python-headless", "numba", "llvmlite", "pandas", "pyarrow",
                "matplotlib", "scikit-image", "filterpy", "pydantic", "motmetrics", "dask", "distributed")


#: The phases of a run, in the order they run (``report`` is written by the caller of the runner).
PHASES = ("generate", "train", "open clips", "detect", "evaluate", "combine", "readings", "report")


@dataclass(frozen=True)
class PhaseTime:
    """The cost of one phase of a run.

    Parameters
    ----------
    name : str
        One of :data:`PHASES`.
    wall_s : float
        Wall seconds from the phase's start to its end.
    cpu_s : float
        CPU seconds of the run's own process in the phase plus those the jobs it ran spent in worker processes
        (each job measures its own; a job that raised reports none).
    """

    name: str
    wall_s: float
    cpu_s: float

    def to_json(self) -> dict[str, Any]:
        """The JSON object stored in ``extra.phases``."""
        return {"name": self.name, "wall_s": self.wall_s, "cpu_s": self.cpu_s}

    @classmethod
    def from_json(cls, data: Any) -> PhaseTime:
        """A phase from its JSON object (:meth:`to_json`)."""
        if not isinstance(data, dict) or not {"name", "wall_s", "cpu_s"} <= set(data):
            raise OmnibenchError("manifest.json: extra.phases", "each phase is an object with name, wall_s and cpu_s")
        return cls(str(data["name"]), float(data["wall_s"]), float(data["cpu_s"]))


@dataclass
class Manifest:
    """Contents of ``manifest.json``."""

    config: dict[str, Any]
    config_hash: str
    config_source: str
    omnibench_version: str = __version__
    git_commit: str | None = None
    packages: dict[str, str] = field(default_factory=dict)
    python: str = platform.python_version()
    platform: str = platform.platform()
    cpu_model: str = ""
    cpu_count: int = 0
    started_utc: str = ""
    finished_utc: str | None = None
    status: str = "running"
    extra: dict[str, Any] = field(default_factory=dict)

    # What the runner records under ``extra`` as it goes, read typed (absent in runs that stopped earlier).
    @property
    def remap(self) -> str | None:
        """How the front end remapped frames (``docs/frames.md``), when a detector pass ran."""
        value = self.extra.get("remap")
        return None if value is None else str(value)

    @property
    def config_dir(self) -> str:
        """The folder relative config paths were taken from."""
        return str(self.extra.get("config_dir", "."))

    @property
    def load_average(self) -> float | None:
        """The 1-minute load average after the detectors ran."""
        value = self.extra.get("load_average")
        return None if value is None else float(value)

    @property
    def cpus(self) -> int | None:
        """The CPU count beside :attr:`load_average`."""
        value = self.extra.get("cpus")
        return None if value is None else int(value)

    @property
    def workers(self) -> int | None:
        """The executor's worker count of the run's last invocation (None in runs made before it was recorded)."""
        value = self.extra.get("workers")
        return None if value is None else int(value)

    @property
    def phases(self) -> tuple[PhaseTime, ...]:
        """The wall and CPU seconds of each phase of the run's last invocation (empty in runs made before they were
        recorded)."""
        value = self.extra.get("phases", [])
        if not isinstance(value, list):
            raise OmnibenchError("manifest.json: extra.phases", "is a list of phases")
        return tuple(PhaseTime.from_json(item) for item in value)

    @classmethod
    def new(cls, config: dict[str, Any], config_hash: str, config_source: str) -> Manifest:
        """A manifest for a run starting now, with the machine and package facts filled in."""
        return cls(config=config, config_hash=config_hash, config_source=config_source,
                   git_commit=git_commit(), packages=package_versions(), cpu_model=cpu_model(),
                   cpu_count=os.cpu_count() or 0, started_utc=utc_now())

    def save(self, run_dir: str | Path) -> Path:
        """Write ``manifest.json`` atomically into ``run_dir``."""
        return storage.write_json(Path(run_dir) / "manifest.json", asdict(self))

    @classmethod
    def load(cls, run_dir: str | Path) -> Manifest:
        """Read ``manifest.json`` from ``run_dir``; one that is not a manifest is an OmnibenchError."""
        path = Path(run_dir) / "manifest.json"
        data = storage.read_json(path, "run manifest")
        if not isinstance(data, dict):
            raise OmnibenchError(str(path), f"a run manifest is a JSON object, not {type(data).__name__}")
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - names)
        if unknown:
            raise OmnibenchError(str(path), f"unknown key {unknown[0]!r} in the run manifest{did_you_mean(unknown[0], names)}")
        missing = [k for k in ("config", "config_hash", "config_source") if k not in data]
        if missing:
            raise OmnibenchError(str(path), f"{missing[0]}: missing from the run manifest")
        if not isinstance(data["config"], dict) or not isinstance(data.get("extra", {}), dict):
            raise OmnibenchError(str(path), "config and extra of a run manifest are JSON objects")
        return cls(**data)


def utc_now() -> str:
    """The current UTC time, ISO 8601 with seconds."""
    return datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


def git_commit() -> str | None:
    """The commit of the omnibench source tree, when it is a git checkout."""
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return out.stdout.strip() or None if out.returncode == 0 else None


def package_versions() -> dict[str, str]:
    """Installed versions of :data:`KEY_PACKAGES` (missing ones omitted)."""
    found = {}
    for name in KEY_PACKAGES:
        try:
            found[name] = version(name)
        except PackageNotFoundError:
            continue
    return found


def cpu_model() -> str:
    """The CPU model name (``/proc/cpuinfo`` on Linux, else ``platform.processor()``)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()
