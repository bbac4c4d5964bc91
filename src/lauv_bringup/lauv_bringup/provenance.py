"""What software produced a run: ``software_version()`` = package version, plus the git commit
of the source checkout the code runs from (``+g<short hash>``) and ``+dirty`` when tracked files
of that checkout differ from the commit (untracked files do not count, as in ``git describe
--dirty``). An installed copy (site-packages) has no checkout: the package version alone."""
from __future__ import annotations

import subprocess
from pathlib import Path


def source_checkout() -> Path | None:
    """The repository root this module runs from (``src/lauv_bringup/lauv_bringup/``), if any."""
    root = Path(__file__).resolve().parents[3]
    return root if (root / "src" / "lauv_bringup").is_dir() else None


def _git(root: Path, *args: str) -> str | None:
    try:
        p = subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.SubprocessError):
        return None
    return p.stdout if p.returncode == 0 else None


def software_version() -> str:
    """``<version>[+g<commit>[+dirty]]`` (see the module docstring)."""
    try:
        from importlib.metadata import version

        v = version("lauv_bringup")
    except Exception:  # noqa: BLE001 - metadata missing: not installed
        v = "unknown"
    root = source_checkout()
    if root is None:
        return v
    rev = _git(root, "rev-parse", "--short", "HEAD")
    if rev and rev.strip():
        v += f"+g{rev.strip()}"
        status = _git(root, "status", "--porcelain", "--untracked-files=no")
        if status is None or status.strip():
            v += "+dirty"
    return v
