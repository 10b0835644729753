"""Where numba keeps viz-sim's compiled code: a folder keyed by the package's own source.

numba's on-disk cache checks only the file that defines a function, not the files of the functions
it calls or inlines: edit the drag polar in ``performance/drag.py`` and the cached step (which
compiled ``drag_s`` into itself) would go on flying the old one. So every compiled function of one
version of the source shares one cache folder, named by a hash of all of the package's ``.py``
files: any edit starts a fresh folder (one recompile, about 30 s here), and no stale code is ever
loaded. ``$NUMBA_CACHE_DIR``, when the user sets it, is left alone.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent


def source_key(root: Path = PACKAGE) -> str:
    """A short hash of the relative paths and contents of every ``.py`` file below ``root``."""
    h = hashlib.sha256()
    for p in sorted(root.rglob("*.py")):
        if "__pycache__" in p.parts:
            continue
        h.update(p.relative_to(root).as_posix().encode())
        h.update(b"\0")
        h.update(p.read_bytes())
        h.update(b"\0")
    return h.hexdigest()[:16]


def cache_base() -> Path:
    """``$VIZ_SIM_CACHE_DIR``, else ``$XDG_CACHE_HOME/viz-sim``, else ``~/.cache/viz-sim``."""
    if os.environ.get("VIZ_SIM_CACHE_DIR"):
        return Path(os.environ["VIZ_SIM_CACHE_DIR"]).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg).expanduser() if xdg else Path.home() / ".cache") / "viz-sim"


def configure() -> str | None:
    """Point numba's cache at this source's folder (before any function is compiled); returns it,
    or None where the user chose ``$NUMBA_CACHE_DIR`` themselves."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    path = str(cache_base() / "numba" / source_key())
    os.environ["NUMBA_CACHE_DIR"] = path  # (numba reads it on import; subprocesses and workers agree)
    config = sys.modules.get("numba.core.config")
    if config is not None:  # numba was imported first: its config is already read
        config.CACHE_DIR = path
    return path
