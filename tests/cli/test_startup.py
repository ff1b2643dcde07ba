"""The command line starts at once: importing it, ``--version`` and ``--help`` load none of the heavy libraries.

Each check runs in a fresh interpreter, so what another test imported does not hide a
heavy import. The commands import the library they need when they run.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import omnibench
from omnibench.cli import main

REPO = Path(__file__).resolve().parents[2]
#: Libraries that take from a tenth of a second to seconds to import.
HEAVY = ("scipy", "pandas", "matplotlib", "cv2", "numba")
#: Prints, as JSON, which of HEAVY are loaded after importing the CLI and building its commands; then, for each
#: argument list given, after running it.
PROBE = """
import contextlib, io, json, sys
import typer
import omnibench.cli
typer.main.get_command(omnibench.cli.app)
heavy = {heavy!r}
loaded = {{"import": sorted(m for m in heavy if m in sys.modules)}}
for argv in {argvs!r}:
    with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit):
        omnibench.cli.main(argv)
    loaded[" ".join(argv)] = sorted(m for m in heavy if m in sys.modules)
print(json.dumps(loaded))
"""


def _python(*args: str) -> subprocess.CompletedProcess[str]:
    """Run this interpreter on ``args`` with the repository first on the path."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")]))}
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, env=env, cwd=REPO, timeout=120)


def test_importing_the_cli_and_its_help_load_no_heavy_library():
    argvs = [["--version"], ["--help"], ["run", "--help"], ["evaluate", "--help"], ["clips", "--help"]]
    done = _python("-c", PROBE.format(heavy=HEAVY, argvs=argvs))
    assert done.returncode == 0, done.stderr
    loaded = json.loads(done.stdout.strip().splitlines()[-1])
    assert loaded == {key: [] for key in loaded}, f"heavy libraries imported: {loaded}"
    assert len(loaded) == 1 + len(argvs)


def test_version_in_a_subprocess():
    done = _python("-m", "omnibench", "--version")
    assert done.returncode == 0, done.stderr
    assert done.stdout == f"omnibench {omnibench.__version__}\n"


def test_the_console_script_names_the_entry_point():
    scripts = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["project"]["scripts"]
    module, _, name = scripts["omnibench"].partition(":")
    assert module == "omnibench.cli" and name == "main"
    assert getattr(sys.modules[module], name) is main



#: What ``validate`` may not import: the statistics, table and plotting libraries, and the compiled kernels
#: (cv2 is allowed: the detectors' parameter models live beside their OpenCV code).
VALIDATE_HEAVY = ("scipy.stats", "pandas", "matplotlib", "numba", "dask", "distributed")


def test_validate_loads_no_statistics_table_plot_or_kernel_library():
    argvs = [["validate", "configs/sunny.yaml"], ["list", "detectors"]]
    done = _python("-c", PROBE.format(heavy=VALIDATE_HEAVY, argvs=argvs))
    assert done.returncode == 0, done.stderr
    loaded = json.loads(done.stdout.strip().splitlines()[-1])
    assert loaded == {key: [] for key in loaded}, f"heavy libraries imported: {loaded}"
