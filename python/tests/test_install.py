"""The install rule: `cmake --install` puts the package where Debian's python3 finds it
(lib/python3/dist-packages/flyloc under the prefix), and it imports and runs from there alone."""

import os
import subprocess
import sys
from pathlib import Path


def test_the_installed_package_imports_and_localizes(tmp_path):
    cmake, build = os.environ.get("FLYLOC_CMAKE"), os.environ.get("FLYLOC_BUILD_DIR")
    assert cmake and build, "ctest sets FLYLOC_CMAKE and FLYLOC_BUILD_DIR (python/CMakeLists.txt)"
    prefix = tmp_path / "prefix"
    done = subprocess.run([cmake, "--install", build, "--prefix", str(prefix)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    package = prefix / os.environ.get("FLYLOC_PYTHON_INSTALL_DIR", "lib/python3/dist-packages") / "flyloc"
    names = sorted(p.name for p in package.iterdir())
    assert {"__init__.py", "_flyloc.pyi", "py.typed"} <= set(names)
    assert any(n.startswith("_flyloc") and n.endswith(".so") for n in names), names
    script = ("import flyloc; s = flyloc.simulate('paper'); "
              "r = flyloc.localize(camera=s['camera'], telemetry=s['telemetry'], detections=s['detections']); "
              "print(flyloc.__file__); print(r.targets[0].status)")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(package.parent)
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    file, status = run.stdout.split()
    assert Path(file).resolve() == (package / "__init__.py").resolve()
    assert status == "ok"
