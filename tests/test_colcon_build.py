"""The workspace builds with colcon (as on a ROS 2 Jazzy install) and puts every executable
where `ros2 run` looks: <install>/<pkg>/lib/<pkg>/<exe>."""
from __future__ import annotations

import configparser
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = [pytest.mark.unit, pytest.mark.slow]

REPO = Path(__file__).resolve().parents[1]
COLCON = Path(sys.executable).parent / "colcon"


def _console_scripts(pkg_dir: Path) -> list[str]:
    text = (pkg_dir / "setup.py").read_text()
    return [line.split("=")[0].strip().strip("'\"") for line in text.splitlines()
            if ":main'" in line]


@pytest.mark.skipif(not COLCON.exists(), reason="colcon not installed in this environment")
def test_colcon_build_installs_ros2_run_executables(tmp_path):
    ws = tmp_path / "ws"
    ws.mkdir()
    shutil.copytree(REPO / "src", ws / "src", ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
    shutil.copytree(REPO / "config", ws / "config")
    proc = subprocess.run([str(COLCON), "build", "--event-handlers", "console_direct-"],
                          cwd=ws, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    packages = sorted(p.name for p in (REPO / "src").iterdir() if (p / "package.xml").exists())
    assert len(packages) == 5
    for pkg in packages:
        cfg = configparser.ConfigParser()
        cfg.read(REPO / "src" / pkg / "setup.cfg")
        assert cfg["install"]["install_scripts"] == f"$base/lib/{pkg}"
        marker = ws / "install" / pkg / "share" / "ament_index" / "resource_index" / "packages" / pkg
        assert marker.exists(), marker
        for exe in _console_scripts(REPO / "src" / pkg):
            path = ws / "install" / pkg / "lib" / pkg / exe
            assert path.exists() and path.stat().st_mode & 0o111, path
    # the config/ tree ships with the bringup package
    shipped = ws / "install" / "lauv_bringup" / "share" / "lauv_bringup" / "config"
    for f in (REPO / "config").rglob("*.yaml"):
        assert (shipped / f.relative_to(REPO / "config")).is_file(), f
