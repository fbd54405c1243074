"""Atomic file writing: a reader never sees a half-written file."""

from __future__ import annotations

import contextlib
import math
import os
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["atomic_write_text", "atomic_write_bytes", "atomic_path", "check_output_file",
           "check_output_dir", "to_jsonable", "format_value"]


def _nearest_existing(path: Path) -> Path:
    p = path
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def check_output_dir(path: str | os.PathLike, what: str = "output folder") -> Path:
    """Check, before any computation, that files can be written into the folder ``path``.

    The folder need not exist yet; its nearest existing ancestor must be a writable folder.

    Raises
    ------
    OSError
        Naming ``what`` and the path: a file in the way, or a folder not writable.

    Examples
    --------
    >>> import tempfile
    >>> check_output_dir(tempfile.mkdtemp()).is_dir()
    True
    """
    target = Path(path)
    base = _nearest_existing(target)
    if not base.is_dir():
        raise NotADirectoryError(f"{what} {target}: {base} is a file, not a folder")
    if not os.access(base, os.W_OK | os.X_OK):
        raise PermissionError(f"{what} {target}: the folder {base} is not writable")
    return base


def check_output_file(path: str | os.PathLike, what: str = "output file") -> Path:
    """Check, before any computation, that the file ``path`` can be written.

    Raises
    ------
    OSError
        ``path`` is a folder, or its folder cannot be created or written (named).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> check_output_file(pathlib.Path(tempfile.mkdtemp()) / "new" / "a.csv").name
    'a.csv'
    """
    target = Path(path)
    if target.is_dir():
        raise IsADirectoryError(f"{what} {target} is a folder; give a file name")
    check_output_dir(target.parent, f"{what} {target}: folder")
    return target


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; rename it onto ``path`` on success.

    Use it for libraries that insist on writing a file themselves, such as
    ``Figure.savefig``. If the body raises, the temporary file is removed and
    ``path`` is left untouched.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> with atomic_path(d / "a.txt") as tmp:
    ...     _ = tmp.write_text("hello")
    >>> (d / "a.txt").read_text()
    'hello'
    """
    target = Path(path)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=target.suffix,
                                   dir=target.parent)
    except OSError as exc:
        # name the file asked for, not the temporary one (``.a.txt.8ns1e7_l``)
        raise type(exc)(exc.errno, f"cannot write {target}: {exc.strerror}") from None
    os.close(fd)
    tmp_path = Path(tmp)
    # mkstemp creates the file 0600; give the result the permissions a plain open() would.
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp_path, 0o666 & ~umask)
    try:
        yield tmp_path
        try:
            os.replace(tmp_path, target)
        except OSError as exc:
            raise type(exc)(exc.errno, f"cannot write {target}: {exc.strerror}") from None
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()
        raise


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically and return the path.

    Raises
    ------
    OSError
        Naming ``path`` (never the temporary file), e.g. a full disk.
    """
    with atomic_path(path) as tmp:
        try:
            with open(tmp, "wb") as fh:
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
        except OSError as exc:
            raise type(exc)(exc.errno, f"cannot write {path}: {exc.strerror}") from None
    return Path(path)


def atomic_write_text(path: str | os.PathLike, text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically and return the path."""
    return atomic_write_bytes(path, text.encode(encoding))


def to_jsonable(obj):
    """Convert numpy scalars/arrays and dataclasses into JSON-serialisable objects."""
    import dataclasses

    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return to_jsonable(dataclasses.asdict(obj))
    if isinstance(obj, Mapping):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return to_jsonable(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


# ------------------------------------------------------------------ CSV
def format_value(value: Any) -> str:
    """Text of a CSV cell: floats at full precision (``repr``) so they read back bit-exactly."""
    if isinstance(value, bool | np.bool_):
        return "1" if value else "0"
    if isinstance(value, float | np.floating):
        return repr(float(value))
    if isinstance(value, np.integer):
        return str(int(value))
    return str(value)
