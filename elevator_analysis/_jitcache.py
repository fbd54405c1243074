"""Where numba keeps the compiled laws, and how a damaged or unwritable cache heals.

Every compiled function of the toolkit is made by :func:`compiled`, which is
``numba.njit`` with a disk cache of the toolkit's own:

* **Outside the installed package.** The cache lives in ``NUMBA_CACHE_DIR`` when that is
  set, else in the user's cache directory (``$XDG_CACHE_HOME/elevator-analysis/numba``, by
  default ``~/.cache/elevator-analysis/numba``). Nothing is ever written beside the
  package's sources, so a read-only install works and no ``__pycache__`` folder is left in
  ``site-packages`` to shadow a later install.
* **One folder per version of the laws.** Under that root, the cache sits in a folder named
  by a hash of every source file that holds compiled code
  (:data:`COMPILED_SOURCES`). numba stamps a cached function with its own file only, so a
  function that calls compiled code of another file would otherwise keep stale machine
  code when that file changes; with the hash, any change to any of them starts a fresh
  cache.
* **Checked before it is trusted.** Every index and data file carries a SHA-256 digest of
  its contents. A truncated, scrambled or foreign file is set aside (renamed with a
  ``.damaged`` suffix), one note goes to stderr, and the function is compiled afresh.
* **A writable place, or none.** When the chosen root is not writable, the cache falls back
  to a per-user folder in the system's temporary directory, and when that fails too, the
  functions are compiled in every process without a cache; each case gives one note.

Examples
--------
>>> from elevator_analysis._jitcache import compiled
>>> @compiled(nogil=True)
... def twice(x):
...     return 2.0 * x
>>> twice(1.5)
3.0
"""

from __future__ import annotations

import getpass
import hashlib
import os
import pickle
import sys
import tempfile
import threading
from pathlib import Path

import numba
from numba.core import caching

__all__ = ["compiled", "cache_root", "COMPILED_SOURCES"]

_PACKAGE = Path(__file__).resolve().parent

_COMPILED_FOLDERS = ("_kernels",)
# the ride quality's kernels, and the one list of signals whose order the loop's log slots
# (constants frozen into its machine code) come from
_COMPILED_FILES = ("profiles/ride.py", "_quantities.py")

COMPILED_SOURCES: tuple[str, ...] = tuple(sorted(
    [p.relative_to(_PACKAGE).as_posix() for folder in _COMPILED_FOLDERS
     for p in (_PACKAGE / folder).glob("*.py")] + list(_COMPILED_FILES)))
"""The package's files (relative to the package folder) that hold compiled code or values
frozen into it: every module of ``_kernels/``, ``profiles/ride.py`` and ``_quantities.py``;
their contents name the cache folder (tests check that every module defining a compiled
function, and every module of the package a kernel module imports, is one of them)."""

_DIGEST = hashlib.sha256().digest_size
_lock = threading.Lock()
_notes: set[str] = set()
_root: list[Path | None] = []        # memo of cache_root(): [] until it is first asked for


def _note(text: str) -> None:
    """One line on stderr, at most once per process for each text."""
    with _lock:
        if text in _notes:
            return
        _notes.add(text)
    print(f"elevator-analysis: note: {text}", file=sys.stderr)


def _sources_digest() -> str:
    """Short hash of every file in :data:`COMPILED_SOURCES` (names and contents)."""
    h = hashlib.sha256()
    for rel in COMPILED_SOURCES:
        h.update(rel.encode())
        try:
            h.update((_PACKAGE / rel).read_bytes())
        except OSError:         # a file not shipped (a trimmed install): its name still counts
            pass
    return h.hexdigest()[:16]


def _writable(folder: Path) -> bool:
    """Whether ``folder`` exists (created if need be) and a file can be written in it."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError:
        return False
    return True


def _preferred_root() -> tuple[Path, str]:
    """The configured cache root and where it comes from."""
    env = os.environ.get("NUMBA_CACHE_DIR")
    if env:
        return Path(env).expanduser(), "NUMBA_CACHE_DIR"
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "elevator-analysis" / "numba", "the user's cache directory"


def cache_root() -> Path | None:
    """The folder the compiled laws are cached in, or None when no place is writable.

    Returns
    -------
    pathlib.Path or None
        ``<root>/laws-<hash of the compiled sources>``, where ``<root>`` is
        ``NUMBA_CACHE_DIR``, the user's cache directory or, when neither is writable, a
        per-user folder in the temporary directory. None means no cache (one note says so).

    Examples
    --------
    >>> root = cache_root()
    >>> root is None or root.name.startswith("laws-")
    True
    """
    with _lock:
        if _root:
            return _root[0]
    leaf = f"laws-{_sources_digest()}"
    try:
        preferred, origin = _preferred_root()
    except RuntimeError:            # no home directory to expand
        preferred, origin = None, "the user's cache directory"
    chosen: Path | None = None
    if preferred is not None and _writable(preferred / leaf):
        chosen = preferred / leaf
    else:
        uid = os.getuid() if hasattr(os, "getuid") else getpass.getuser()
        fallback = Path(tempfile.gettempdir()) / f"elevator-analysis-{uid}" / "numba" / leaf
        if _writable(fallback):
            chosen = fallback
            _note(f"{origin} ({preferred}) is not writable; the compiled code is cached in "
                  f"{fallback.parent}")
        else:
            _note(f"no writable cache folder ({preferred}, {fallback.parent}); the compiled "
                  "code is built afresh in every process")
    with _lock:
        if not _root:
            _root.append(chosen)
        return _root[0]


class _Damaged(Exception):
    """A cache file whose contents do not match their digest."""


class _Locator(caching._SourceFileBackedLocatorMixin, caching._CacheLocator):
    """numba cache locator: the toolkit's cache root, one sub-folder per source folder."""

    def __init__(self, py_func, py_file):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        root = cache_root()
        self._cache_path = os.path.join(str(root), self.get_suitable_cache_subpath(py_file))

    def get_cache_path(self):
        return self._cache_path

    @classmethod
    def from_function(cls, py_func, py_file):
        if cache_root() is None:
            return None
        return super().from_function(py_func, py_file)


class _Impl(caching.CompileResultCacheImpl):
    _locator_classes = [_Locator]


class _CheckedFile(caching.IndexDataCacheFile):
    """numba's index and data files, each carrying the SHA-256 digest of its contents."""

    def _dump(self, obj):
        data = super()._dump(obj)
        return hashlib.sha256(data).digest() + data

    @staticmethod
    def _verified(data: bytes, path: str) -> bytes:
        body = data[_DIGEST:]
        if len(data) < _DIGEST or hashlib.sha256(body).digest() != data[:_DIGEST]:
            raise _Damaged(path)
        return body

    def _load_index(self):
        try:
            with open(self._index_path, "rb") as f:
                version = pickle.load(f)
                data = f.read()
        except FileNotFoundError:
            return {}
        if version != self._version:
            return {}
        stamp, overloads = pickle.loads(self._verified(data, self._index_path))
        return overloads if stamp == self._source_stamp else {}

    def _load_data(self, name):
        path = self._data_path(name)
        with open(path, "rb") as f:
            data = f.read()
        return pickle.loads(self._verified(data, path))

    def set_aside(self) -> list[str]:
        """Rename this function's index and data files with a ``.damaged`` suffix."""
        moved = []
        folder = Path(self._cache_path)
        stem = self._index_name[: -len(".nbi")]
        for path in folder.glob(f"{stem}*"):
            if path.suffix in (".nbi", ".nbc"):
                try:
                    path.replace(path.with_name(path.name + ".damaged"))
                    moved.append(path.name)
                except OSError:
                    pass
        return moved


class _GuardedCache(caching.FunctionCache):
    """numba's function cache in the toolkit's folder, healing damaged files."""

    _impl_class = _Impl

    def __init__(self, py_func):
        super().__init__(py_func)
        self._cache_file = _CheckedFile(cache_path=self._cache_path,
                                        filename_base=self._impl.filename_base,
                                        source_stamp=self._impl.locator.get_source_stamp())

    def load_overload(self, sig, target_context):
        try:
            return super().load_overload(sig, target_context)
        except Exception as exc:        # any damage: set the files aside and compile afresh
            moved = self._cache_file.set_aside()
            what = type(exc).__name__ if not isinstance(exc, _Damaged) else "digest mismatch"
            _note(f"the compiled-code cache in {self._cache_path} was damaged ({what}); "
                  f"set aside {len(moved)} file(s) and compiling afresh")
            return None

    def save_overload(self, sig, data):
        try:
            super().save_overload(sig, data)
        except OSError as exc:          # a full disk or a folder made read-only since
            self.disable()
            _note(f"could not write the compiled-code cache in {self._cache_path} "
                  f"({exc.strerror or exc}); compiling in this process only")


def _hold_interrupts_while_compiling(dispatcher) -> None:
    """Compile (or load from the cache) under :func:`~elevator_analysis.errors.
    deferred_interrupts`: llvmlite calls back into Python while it compiles, and an
    exception a signal handler raises inside that callback is printed and dropped ("Exception
    ignored on calling ctypes callback function"). Held, it is raised once the compilation
    has ended, a few seconds at most."""
    compile_for_args = dispatcher._compile_for_args

    def _compile_for_args(*args, **kws):
        from elevator_analysis.errors import deferred_interrupts

        with deferred_interrupts():
            return compile_for_args(*args, **kws)

    dispatcher._compile_for_args = _compile_for_args


def compiled(**options):
    """``numba.njit(**options)`` with the toolkit's self-healing disk cache.

    Parameters
    ----------
    **options
        Passed to ``numba.njit`` (``nogil``, ``error_model``, ``inline``, ``parallel``,
        ...); ``cache`` is not accepted: every compiled function of the toolkit is cached,
        in :func:`cache_root`.

    Returns
    -------
    callable
        A decorator. With ``NUMBA_DISABLE_JIT=1`` it returns the plain Python function.

    Examples
    --------
    >>> @compiled(error_model="numpy")
    ... def inverse(x):
    ...     return 1.0 / x
    >>> inverse(0.0)
    inf
    """
    if "cache" in options:
        raise ValueError("compiled() caches every function; do not pass cache")

    def decorate(func):
        dispatcher = numba.njit(**options)(func)
        if hasattr(dispatcher, "enable_caching"):       # not under NUMBA_DISABLE_JIT
            try:
                dispatcher._cache = _GuardedCache(dispatcher.py_func)
            except RuntimeError:        # no locator: no writable folder (noted)
                pass
            _hold_interrupts_while_compiling(dispatcher)
        return dispatcher

    return decorate
