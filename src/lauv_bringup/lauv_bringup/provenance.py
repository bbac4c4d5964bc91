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


def git_revision(root: Path) -> str | None:
    """Short commit of the git checkout at ``root``, ``+dirty`` if tracked files differ from it
    (untracked files do not count); None outside a checkout or without git."""
    try:
        rev = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"],
                             capture_output=True, text=True, timeout=10)
        if rev.returncode != 0 or not rev.stdout.strip():
            return None
        status = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                                capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    dirty = status.returncode != 0 or bool(status.stdout.strip())
    return rev.stdout.strip() + ("+dirty" if dirty else "")


def software_version() -> str:
    """``<version>[+g<commit>[+dirty]]`` (see the module docstring)."""
    try:
        from importlib.metadata import version

        v = version("lauv_bringup")
    except Exception:  # noqa: BLE001 - metadata missing: not installed
        v = "unknown"
    root = source_checkout()
    rev = git_revision(root) if root is not None else None
    return f"{v}+g{rev}" if rev else v
