"""Output paths, checked before any work: each file or folder a command will write is refused in
one line (a :class:`ConfigError` naming it) if it cannot be written or would overwrite an input."""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

from mjsmc.errors import ConfigError


def output_file(path: str | Path, what: str, inputs: Iterable[str | Path] = ()) -> Path:
    """``path`` as a file this command may write: not empty, not a folder, in an existing
    writable folder, and none of ``inputs`` (the files the command reads)."""
    if not str(path).strip():
        raise ConfigError(f"{what} is empty")
    p = Path(path)
    if p.is_dir():
        raise ConfigError(f"{what} {str(path)!r} is a folder, not a file")
    parent = p.parent
    if not parent.is_dir():
        raise ConfigError(f"{what} {str(path)!r}: there is no folder {str(parent)!r}")
    if not os.access(parent, os.W_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise ConfigError(f"{what} {str(path)!r} is not writable")
    for src in inputs:
        if Path(src).resolve() == p.resolve():
            raise ConfigError(f"{what} {str(path)!r} is the input {str(src)!r}: it would be overwritten")
    return p


def output_folder(path: str | Path, what: str) -> Path:
    """``path`` as a folder this command may create and write into: not empty, not an existing
    file, its nearest existing ancestor a writable folder."""
    if not str(path).strip():
        raise ConfigError(f"{what} is empty")
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise ConfigError(f"{what} {str(path)!r} is a file, not a folder")
    existing = p
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir() or not os.access(existing, os.W_OK):
        raise ConfigError(f"{what} {str(path)!r} cannot be created: {str(existing)!r} is not a writable folder")
    return p


def output_folders(rrd_dir: str | Path | None, plots_dir: str | Path | None) -> None:
    """A command's recordings and figures folders (None: not written), checked as :func:`output_folder`."""
    if rrd_dir is not None:
        output_folder(rrd_dir, "the recordings folder")
    if plots_dir is not None:
        output_folder(plots_dir, "the figures folder")
