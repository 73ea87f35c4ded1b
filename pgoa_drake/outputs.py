"""Output files written whole or not at all: checked before the work that fills them, then
written to a temporary file in the same directory and renamed over the path (``os.replace``).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from pgoa_drake.experiments.scenario import ScenarioError


def plot_formats() -> dict[str, str]:
    """Extension (no dot) -> description, of every format matplotlib's Agg canvas writes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    return FigureCanvasAgg.get_supported_filetypes()


def check_output(path: str, option: str, formats: dict[str, str] | None = None) -> None:
    """ScenarioError ``PATH: OPTION: what is wrong`` unless `path` can be written: not a
    directory, its directory exists and is writable, and (given `formats`) its extension is
    one of them."""
    p = Path(path)
    if not str(path) or p.is_dir() or str(path).endswith(os.sep):
        raise ScenarioError(option, "is a directory, not a file", str(path))
    if formats is not None:
        ext = p.suffix[1:].lower()
        if ext not in formats:
            what = f"unknown extension '.{ext}'" if ext else "no extension"
            raise ScenarioError(option, f"{what} (can write: {', '.join(sorted(formats))})", str(path))
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise ScenarioError(option, f"no such directory: {parent}", str(path))
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ScenarioError(option, f"directory not writable: {parent}", str(path))
    if p.exists() and not p.is_file():
        raise ScenarioError(option, "exists and is not a regular file", str(path))


@contextlib.contextmanager
def replacing(path: str, mode: str = "w", **open_args):
    """An open temporary file next to `path`, renamed to `path` if the block ends normally
    and removed if it raises: a reader never sees a partial file."""
    p = Path(path)
    fd, tmp = tempfile.mkstemp(dir=p.parent if str(p.parent) else ".", prefix=f".{p.name}.", suffix=".tmp")
    umask = os.umask(0)
    os.umask(umask)
    try:
        os.fchmod(fd, 0o666 & ~umask)   # the mode open() would have given, not mkstemp's 0600
        with os.fdopen(fd, mode, **open_args) as f:
            yield f
        os.replace(tmp, p)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
