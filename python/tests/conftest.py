"""Shared fixtures of the Python tests: the CLI binary (FLYLOC_BINARY, set by ctest) and simulated
flights written by it, so that the module is compared with the command line on the same files."""

import json
import math
import os
import subprocess
from pathlib import Path

import pytest

# The flight-log samples (../shared/data/flightlogs, read in place; ctest sets the variable).
FLIGHTLOGS = Path(os.environ.get("FLYLOC_FLIGHTLOGS_DIR", "FLYLOC_FLIGHTLOGS_DIR-is-not-set"))
P4_RTK = FLIGHTLOGS / "dji_srt" / "juanirache" / "p4_rtk.SRT"  # 55 s of a P4 RTK with gimbal angles
CUAV_TLOG = FLIGHTLOGS / "datasets" / "cuav_cmac_2016-11-12" / "flight.tlog"  # boot clock 70.6-659 s


def binary() -> str:
    path = os.environ.get("FLYLOC_BINARY")
    assert path, "FLYLOC_BINARY must name the flyloc CLI (ctest sets it: python/CMakeLists.txt)"
    assert os.access(path, os.X_OK), f"FLYLOC_BINARY={path} is not an executable"
    return path


def run_cli(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    """Runs `flyloc ARGS...`; with check, a non-zero exit fails the test with its stderr."""
    done = subprocess.run([binary(), *args], capture_output=True, text=True)
    if check:
        assert done.returncode == 0, f"flyloc {' '.join(args)} exited {done.returncode}: {done.stderr}"
    return done


@pytest.fixture(scope="session")
def paper_run(tmp_path_factory) -> Path:
    """`flyloc simulate --preset paper-45 --seed 3` with telemetry streams (gps.csv 10 Hz,
    attitude.csv 50 Hz, frames.csv) and a WGS84 origin: every input format localize reads."""
    out = tmp_path_factory.mktemp("paper") / "run"
    run_cli("simulate", "--preset", "paper-45", "--seed", "3", "--gps-hz", "10", "--attitude-hz", "50",
            "--origin", "45,7,300", "--out", str(out), "--quiet")
    return out


@pytest.fixture(scope="session")
def two_targets_run(tmp_path_factory) -> Path:
    """`flyloc simulate --preset two-targets --seed 5`."""
    out = tmp_path_factory.mktemp("two") / "run"
    run_cli("simulate", "--preset", "two-targets", "--seed", "5", "--out", str(out), "--quiet")
    return out


@pytest.fixture(scope="session")
def rendered(tmp_path_factory) -> Path:
    """`flyloc render` of the paper flight, 16 frames (1280x720 JPEGs and an .avi, telemetry, true boxes)."""
    root = tmp_path_factory.mktemp("rendered")
    scenario = root / "short.json"
    scenario.write_text('{"schema": "flyloc.scenario/1", "preset": "paper", "flight": {"num_frames": 16}}\n')
    out = root / "flight"
    run_cli("render", "--scenario", str(scenario), "--out", str(out), "--format", "jpg", "--video",
            str(out / "flight.avi"), "--quiet")
    return out


def assert_same(a, b, path: str = "", rel: float = 0.0) -> None:
    """Recursive equality of parsed JSON: the same keys, lists and strings; numbers bit for bit
    (the module and the CLI given the same input bits compute the same), or to `rel` relative
    where a test's inputs differ in their last bits and it says so."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), f"{path}: keys {sorted(a)} != {sorted(b)}"
        for k in a:
            assert_same(a[k], b[k], f"{path}.{k}", rel)
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), f"{path}: {a} != {b}"
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{path}[{i}]", rel)
    elif isinstance(a, bool) or a is None or isinstance(a, str):
        assert a == b, f"{path}: {a!r} != {b!r}"
    elif isinstance(a, (int, float)):
        assert isinstance(b, (int, float)) and not isinstance(b, bool), f"{path}: {a!r} != {b!r}"
        assert math.isclose(a, b, rel_tol=rel, abs_tol=0.0) or a == b, f"{path}: {a!r} != {b!r}"
    else:
        raise AssertionError(f"{path}: unexpected {type(a)}")


def load(path: Path):
    return json.loads(Path(path).read_text())
