"""The toolkit's files: checked before any work, written atomically, read within bounds.

- **Outputs.** :func:`check_output_path` checks an output file or folder before any
  computation: it must be a regular file (a folder where a folder is asked) or absent, in a
  writable folder; a device, a FIFO, a socket (or a symbolic link to one, or to nothing) is
  refused, naming the path. :func:`atomic_path`, :func:`atomic_write_bytes` and
  :func:`atomic_write_text` write through a temporary file renamed into place, so a reader
  never sees a half-written file, and refuse to replace anything but a regular file.
- **Inputs.** :func:`read_input_bytes` reads a file only if it is a regular file (opened
  without blocking, so a FIFO never hangs the reader, and checked on the open descriptor),
  up to :data:`MAX_INPUT_BYTES`; :func:`read_input_text` decodes it as UTF-8 and
  :func:`read_json` / :func:`read_toml` parse it with at most :data:`MAX_NESTING` levels of
  nesting, integers within ± :data:`MAX_INTEGER` and finite floats only;
  :func:`read_csv_columns` reads a numeric CSV table by column. Every error names the file
  (and, for a value, its key, or its column and row).
"""

from __future__ import annotations

import contextlib
import math
import os
import stat
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

__all__ = ["atomic_write_text", "atomic_write_bytes", "atomic_path", "check_output_path",
           "check_output_file", "check_output_dir", "file_kind", "read_input_bytes",
           "read_input_text", "read_json", "read_toml", "check_tree", "to_jsonable",
           "format_value", "read_csv_columns", "MAX_INPUT_BYTES", "MAX_NESTING",
           "MAX_INTEGER"]

MAX_INPUT_BYTES = 64 * 2**20
"""Largest file the toolkit reads as a whole (64 MiB): configurations, cases and gains
files are a few kB, the shipped fronts file about 0.6 MB."""

MAX_NESTING = 64
"""Deepest nesting of tables and arrays in a JSON or TOML input (the shipped fronts file
nests six levels deep)."""

MAX_INTEGER = 2**63 - 1
"""Largest magnitude of an integer in a JSON or TOML input (a signed 64-bit integer)."""


# ------------------------------------------------------------------ outputs
def file_kind(mode: int) -> str:
    """What a ``st_mode`` is, in words (``"a FIFO"``, ``"a character device"``, ...).

    Examples
    --------
    >>> import os
    >>> file_kind(os.stat(".").st_mode)
    'a folder'
    """
    for test, name in ((stat.S_ISREG, "a regular file"), (stat.S_ISDIR, "a folder"),
                       (stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "a special file"


def _special(target: Path, what: str, st: os.stat_result, folder: bool = False) -> ValueError:
    link = " (through a symbolic link)" if target.is_symlink() else ""
    wanted = "a folder" if folder else "a regular file"
    return ValueError(f"{what} {target} is {file_kind(st.st_mode)}{link}, not {wanted}; the "
                      "toolkit writes only regular files and folders")


def _nearest_existing(path: Path) -> Path:
    p = path
    while not os.path.lexists(p) and p != p.parent:
        p = p.parent
    return p


def _stat(target: Path, what: str) -> os.stat_result | None:
    """``os.stat`` of ``target`` (following links); None if absent. A link to nothing, or a
    path through a file, is an error naming ``what``."""
    try:
        return os.stat(target)
    except FileNotFoundError:
        if os.path.islink(target):
            raise ValueError(f"{what} {target} is a symbolic link to nothing "
                             f"({os.readlink(target)}); remove it or give another path"
                             ) from None
        return None
    except NotADirectoryError:
        base = _nearest_existing(target)
        raise NotADirectoryError(f"{what} {target}: {base} is "
                                 f"{file_kind(os.stat(base).st_mode)}, not a folder") from None
    except OSError as exc:
        raise type(exc)(exc.errno, f"{what} {target}: {exc.strerror}") from None


def _check_writable_folder(folder: Path, what: str) -> Path:
    base = _nearest_existing(folder)
    st = _stat(base, what)
    if st is None or not stat.S_ISDIR(st.st_mode):
        kind = "missing" if st is None else file_kind(st.st_mode)
        raise NotADirectoryError(f"{what}: {base} is {kind}, not a folder")
    if not os.access(base, os.W_OK | os.X_OK):
        raise PermissionError(f"{what}: the folder {base} is not writable")
    return base


def check_output_path(path: str | os.PathLike, what: str = "output file", *,
                      folder: bool = False) -> Path:
    """Check, before any work, that ``path`` may be written by the toolkit.

    A file (``folder=False``) must be a regular file or absent; a folder (``folder=True``)
    a folder or absent. A device, a FIFO, a socket, a symbolic link to one of those or to
    nothing, a folder given as a file and a file given as a folder are refused. The folder
    that receives it (its nearest existing ancestor) must be writable; nothing is created.

    Parameters
    ----------
    path : str or os.PathLike
        The output path.
    what : str
        How the message names it, e.g. ``"--csv"``.
    folder : bool
        Whether a folder is asked for.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ValueError
        ``path`` is a special file or a dangling link (named, with its kind).
    OSError
        A folder where a file is asked (or the reverse), or an unwritable folder (named).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> check_output_path(d / "new" / "a.csv").name
    'a.csv'
    >>> check_output_path("/dev/null", "--out")           # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: --out /dev/null is a character device, not a regular file; ...
    """
    target = Path(path)
    st = _stat(target, what)
    if st is not None:
        if folder and stat.S_ISREG(st.st_mode):
            raise NotADirectoryError(f"{what} {target} is a file; give a folder")
        if not folder and stat.S_ISDIR(st.st_mode):
            raise IsADirectoryError(f"{what} {target} is a folder; give a file name")
        if not (stat.S_ISDIR(st.st_mode) if folder else stat.S_ISREG(st.st_mode)):
            raise _special(target, what, st, folder)
    if folder:
        _check_writable_folder(target, f"{what} {target}")
    else:
        _check_writable_folder(target.parent, f"{what} {target}: folder")
    return target


def check_output_dir(path: str | os.PathLike, what: str = "output folder") -> Path:
    """Check, before any computation, that files can be written into the folder ``path``.

    :func:`check_output_path` with ``folder=True``; the folder need not exist yet.

    Returns
    -------
    pathlib.Path
        The nearest existing folder of ``path`` (``path`` itself when it exists).

    Raises
    ------
    OSError
        Naming ``what`` and the path: a file in the way, or a folder not writable.
    ValueError
        ``path`` is a special file.

    Examples
    --------
    >>> import tempfile
    >>> check_output_dir(tempfile.mkdtemp()).is_dir()
    True
    """
    check_output_path(path, what, folder=True)
    return _nearest_existing(Path(path))


def check_output_file(path: str | os.PathLike, what: str = "output file") -> Path:
    """Check, before any computation, that the file ``path`` can be written.

    :func:`check_output_path` for a file.

    Raises
    ------
    OSError
        ``path`` is a folder, or its folder cannot be created or written (named).
    ValueError
        ``path`` is a special file (a device, a FIFO, a socket) or a dangling link.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> check_output_file(pathlib.Path(tempfile.mkdtemp()) / "new" / "a.csv").name
    'a.csv'
    """
    return check_output_path(path, what)


def _check_replaceable(target: Path) -> None:
    st = _stat(target, "cannot write")
    if st is not None and not stat.S_ISREG(st.st_mode):
        if stat.S_ISDIR(st.st_mode):
            raise IsADirectoryError(f"cannot write {target}: it is a folder")
        raise _special(target, "cannot write", st)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; rename it onto ``path`` on success.

    Use it for libraries that insist on writing a file themselves, such as
    ``Figure.savefig``. If the body raises, the temporary file is removed and
    ``path`` is left untouched. Only a regular file (or nothing) is ever replaced: a
    device, a FIFO, a socket or a folder at ``path`` is refused before anything is written.

    Raises
    ------
    ValueError
        ``path`` is a special file (named, with its kind).
    OSError
        ``path`` is a folder, or cannot be written (named, never the temporary file).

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
    _check_replaceable(target)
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
        _check_replaceable(target)          # nothing else appeared there meanwhile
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

    import numpy as np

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
    """Text of a CSV cell: floats at full precision (``repr``) so they read back bit-exactly.

    Examples
    --------
    >>> format_value(0.1), format_value(True), format_value("pi")
    ('0.1', '1', 'pi')
    """
    kind = type(value)
    if kind is float:
        return repr(value)
    if kind is str or kind is int:
        return str(value)
    import numpy as np

    if isinstance(value, bool | np.bool_):
        return "1" if value else "0"
    if isinstance(value, float | np.floating):
        return repr(float(value))
    if isinstance(value, np.integer):
        return str(int(value))
    return str(value)


# ------------------------------------------------------------------ inputs
def read_input_bytes(path: str | os.PathLike, what: str = "file", *,
                     max_bytes: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of the regular file ``path``, at most ``max_bytes`` of them.

    The file is opened without blocking and checked on the open descriptor, so a FIFO, a
    device (``/dev/zero``) or a socket is refused without reading from it (and a FIFO
    without a writer never blocks), and a file that grows past ``max_bytes`` is refused
    rather than read on.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    what : str
        How messages name it (``"config"``, ``"--gains"``).
    max_bytes : int
        The size limit [bytes] (default :data:`MAX_INPUT_BYTES`).

    Returns
    -------
    bytes
        The whole file.

    Raises
    ------
    ValueError
        Missing, a folder, not a regular file, or larger than ``max_bytes`` (named).
    OSError
        The file cannot be read (permission, I/O error), naming it.

    Examples
    --------
    >>> read_input_bytes("/dev/zero", "--cases")          # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: --cases file /dev/zero is a character device, not a regular file; ...
    """
    p = Path(path)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0) | \
        getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(p, flags)
    except FileNotFoundError:
        raise ValueError(f"{what} file {str(p)!r} not found") from None
    except IsADirectoryError:
        raise ValueError(f"{what} file {str(p)!r} is a directory") from None
    except OSError as exc:
        with contextlib.suppress(OSError):       # a socket cannot be opened (ENXIO)
            mode = os.stat(p).st_mode
            if not stat.S_ISREG(mode):
                raise ValueError(f"{what} file {p} is {file_kind(mode)}, not a regular "
                                 "file; nothing was read from it") from None
        raise type(exc)(exc.errno, f"cannot read {what} file {p}: {exc.strerror}") from None
    try:
        st = os.fstat(fd)
        if stat.S_ISDIR(st.st_mode):
            raise ValueError(f"{what} file {str(p)!r} is a directory")
        if not stat.S_ISREG(st.st_mode):
            raise ValueError(f"{what} file {p} is {file_kind(st.st_mode)}, not a regular "
                             "file; nothing was read from it")
        limit = f"larger than {max_bytes} bytes ({max_bytes / 2**20:.3g} MiB), the limit"
        if st.st_size > max_bytes:
            raise ValueError(f"{what} file {p} is {limit}")
        if hasattr(os, "set_blocking"):
            os.set_blocking(fd, True)
        chunks, size = [], 0
        while True:
            chunk = os.read(fd, min(1 << 20, max_bytes + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
            if size > max_bytes:
                raise ValueError(f"{what} file {p} is {limit} (it grew while being read)")
        return b"".join(chunks)
    except OSError as exc:
        raise type(exc)(exc.errno, f"cannot read {what} file {p}: {exc.strerror}") from None
    finally:
        os.close(fd)


def read_input_text(path: str | os.PathLike, what: str = "file", *,
                    max_bytes: int = MAX_INPUT_BYTES) -> str:
    """:func:`read_input_bytes` decoded as UTF-8; invalid UTF-8 is a ``ValueError`` naming
    the file and the byte.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "latin1.txt"
    >>> _ = p.write_bytes(b"caf\\xe9")
    >>> read_input_text(p)                              # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: ...latin1.txt: not UTF-8 text (byte 3 is 0xe9)
    """
    data = read_input_bytes(path, what, max_bytes=max_bytes)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path}: not UTF-8 text (byte {exc.start} is "
                         f"0x{data[exc.start]:02x})") from None


def _where(keys: tuple) -> str:
    out = ""
    for k in keys:
        out += f"[{k}]" if isinstance(k, int) else (f".{k}" if out else str(k))
    return out or "the top level"


def check_tree(data: Any, source: str, *, finite: bool = True) -> Any:
    """Check a parsed JSON or TOML document: at most :data:`MAX_NESTING` levels deep,
    integers within ± :data:`MAX_INTEGER`, and (``finite``) no NaN or infinite float.

    Returns
    -------
    object
        ``data``.

    Raises
    ------
    ValueError
        Naming ``source`` and the key path of the first offending value.

    Examples
    --------
    >>> check_tree({"a": [1, 2.5]}, "x.json")
    {'a': [1, 2.5]}
    >>> check_tree({"a": {"b": float("inf")}}, "x.toml")
    Traceback (most recent call last):
    ...
    ValueError: x.toml: a.b = inf is not a finite number
    """
    stack: list[tuple[Any, tuple]] = [(data, ())]
    while stack:
        value, keys = stack.pop()
        if isinstance(value, Mapping | list | tuple) and len(keys) >= MAX_NESTING:
            raise ValueError(f"{source}: nested more than {MAX_NESTING} levels deep (at "
                             f"{_where(keys[:3])}...)")
        if isinstance(value, Mapping):
            stack.extend((v, (*keys, k)) for k, v in value.items())
        elif isinstance(value, list | tuple):
            stack.extend((v, (*keys, i)) for i, v in enumerate(value))
        elif isinstance(value, bool):
            continue
        elif isinstance(value, int) and abs(value) > MAX_INTEGER:
            digits = len(str(abs(value)))
            raise ValueError(f"{source}: {_where(keys)} is an integer of {digits} digits, "
                             f"outside [-{MAX_INTEGER}, {MAX_INTEGER}]")
        elif finite and isinstance(value, float) and not math.isfinite(value):
            raise ValueError(f"{source}: {_where(keys)} = {value!r} is not a finite number")
    return data


def _no_constant(name: str):
    raise ValueError(f"{name} is not a number JSON allows")


def read_json(path: str | os.PathLike, what: str = "file", *,
              max_bytes: int = MAX_INPUT_BYTES) -> Any:
    """Parse the JSON file ``path`` within the toolkit's bounds (see the module docstring).

    ``NaN`` and ``Infinity`` (which Python's :mod:`json` accepts but JSON does not) and
    numbers that overflow to infinity are refused.

    Raises
    ------
    ValueError
        Unreadable, not UTF-8, not valid JSON, too deep, or a value out of range (the
        message names the file).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "deep.json"
    >>> _ = p.write_text("[" * 100000 + "]" * 100000)
    >>> read_json(p)                                    # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: ...deep.json: nested more than 64 levels deep
    """
    import json

    text = read_input_text(path, what, max_bytes=max_bytes)
    try:
        data = json.loads(text, parse_constant=_no_constant)
    except RecursionError:
        raise ValueError(f"{path}: nested more than {MAX_NESTING} levels deep") from None
    except ValueError as exc:        # JSONDecodeError, a refused constant, a huge integer
        raise ValueError(f"{path}: not valid JSON: {' '.join(str(exc).split())}") from None
    return check_tree(data, str(path))


def read_toml(path: str | os.PathLike, what: str = "file", *,
              max_bytes: int = MAX_INPUT_BYTES) -> dict:
    """Parse the TOML file ``path`` within the toolkit's bounds (see the module docstring).

    TOML's ``inf`` and ``nan`` are refused (no setting of the toolkit takes them), naming
    the key.

    Raises
    ------
    ValueError
        Unreadable, not UTF-8, invalid TOML, too deep, or a value out of range (the message
        names the file and the key).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "c.toml"
    >>> _ = p.write_text("[robustness]\\nduration = inf\\n")
    >>> read_toml(p)                                    # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: ...c.toml: robustness.duration = inf is not a finite number
    """
    import tomllib

    text = read_input_text(path, what, max_bytes=max_bytes)
    try:
        data = tomllib.loads(text)
    except RecursionError:
        raise ValueError(f"{path}: nested more than {MAX_NESTING} levels deep") from None
    except ValueError as exc:        # TOMLDecodeError is a ValueError; so is a huge integer
        raise ValueError(f"{path}: invalid TOML: {' '.join(str(exc).split())}") from None
    return check_tree(data, str(path))


def read_csv_columns(path: str | os.PathLike, what: str = "CSV file", *,
                     max_bytes: int = MAX_INPUT_BYTES) -> dict[str, list[float]]:
    """Read a numeric CSV table (a header row, then numbers) within bounds, by column.

    Cells are parsed as floats; an empty cell or ``nan`` is NaN (the caller decides whether
    a column may hold one). Lines starting with ``#`` are comments.

    Returns
    -------
    dict of str to list of float
        Each header name to its column, in file order.

    Raises
    ------
    ValueError
        Unreadable or not UTF-8, no header, a repeated or empty column name, a row of the
        wrong length or a cell that is not a number: the message names the file, the column
        and the row (rows count from 1 after the header).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "log.csv"
    >>> _ = p.write_text("t,torque\\n0,1.5\\n0.001,x\\n")
    >>> read_csv_columns(p)                              # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: ...log.csv: column 'torque', row 2: 'x' is not a number
    """
    import csv

    text = read_input_text(path, what, max_bytes=max_bytes)
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise ValueError(f"{path}: empty {what}, expected a header row of column names")
    rows = csv.reader(lines)
    header = [h.strip() for h in next(rows)]
    if any(not h for h in header):
        raise ValueError(f"{path}: the header has an empty column name: {lines[0]!r}")
    seen = set()
    for h in header:
        if h in seen:
            raise ValueError(f"{path}: column {h!r} appears twice in the header")
        seen.add(h)
    cols: dict[str, list[float]] = {h: [] for h in header}
    lists = [cols[h] for h in header]
    for i, row in enumerate(rows, start=1):
        if len(row) != len(header):
            raise ValueError(f"{path}: row {i} has {len(row)} cells, the header "
                             f"{len(header)}")
        for j, cell in enumerate(row):
            cell = cell.strip()
            try:
                lists[j].append(float(cell) if cell else math.nan)
            except ValueError:
                raise ValueError(f"{path}: column {header[j]!r}, row {i}: {cell!r} is not a "
                                 "number") from None
    return cols
