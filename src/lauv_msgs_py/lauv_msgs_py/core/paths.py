"""Locate installed share/ files without relying on AMENT_PREFIX_PATH (the PyPI ROS wheels do
not set it): the environment override, the running Python's prefix, the module's own install
prefix (colcon), then the ament prefixes."""
from __future__ import annotations

import os
import sys
from pathlib import Path

#: the workspace root when running from a source checkout (src/<pkg>/<pkg>/core/paths.py)
_SOURCE_ROOT = Path(__file__).resolve().parents[4]


def share_dir(package: str) -> Path | None:
    """``<prefix>/share/<package>`` of an installed package, or None."""
    candidates = [Path(sys.prefix) / "share" / package]
    for parent in Path(__file__).resolve().parents:
        candidates.append(parent / "share" / package)
        candidates.append(parent / package / "share" / package)  # colcon isolated install
    for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        if prefix:
            candidates.append(Path(prefix) / "share" / package)
    for c in candidates:
        if c.is_dir():
            return c
    return None


def config_dir() -> Path:
    """The project's ``config/`` directory.

    Order: ``$LAUV_CONFIG_DIR``; the installed ``share/lauv_bringup/config``; the workspace's
    ``config/`` when running from a source checkout. Raises FileNotFoundError if none exists.
    """
    env = os.environ.get("LAUV_CONFIG_DIR")
    if env:
        p = Path(env)
        if not p.is_dir():
            raise FileNotFoundError(f"LAUV_CONFIG_DIR={env} is not a directory")
        return p
    share = share_dir("lauv_bringup")
    if share is not None and (share / "config").is_dir():
        return share / "config"
    src = _SOURCE_ROOT / "config"
    if src.is_dir():
        return src
    raise FileNotFoundError("cannot find the LAUV config/ directory; set LAUV_CONFIG_DIR")


def cache_dir() -> Path | None:
    """Directory for caches that only save time (never change a result): ``$LAUV_CACHE_DIR``
    (an empty value, or ``off``, disables them: None), else ``$XDG_CACHE_HOME/lauv``, else
    ``~/.cache/lauv``. Not created here."""
    env = os.environ.get("LAUV_CACHE_DIR")
    if env is not None:
        return None if env.strip() in ("", "off") else Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "lauv"


def msg_definition_path(type_name: str) -> Path:
    """Path of the installed ``.msg`` file for ``pkg/msg/Type`` (or ``pkg/Type``)."""
    parts = type_name.split("/")
    if len(parts) == 2:
        parts = [parts[0], "msg", parts[1]]
    pkg, sub, name = parts
    share = share_dir(pkg)
    if share is None:
        raise FileNotFoundError(f"message package '{pkg}' is not installed (no share/{pkg})")
    path = share / sub / f"{name}.{sub}"
    if not path.is_file():
        raise FileNotFoundError(f"no definition {path} for {type_name}")
    return path
