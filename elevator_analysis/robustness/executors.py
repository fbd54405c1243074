"""Running chunks of a sweep on an executor: retries, progress, crash-safe CSV, Dask.

The sweep machinery is independent of what a chunk computes:

- :func:`chunk_runs` groups run indices into chunks aligned on multiples of the chunk size
  (one batch simulation each);
- :func:`run_chunks` submits ``fn(*args)`` per chunk to any executor in the
  :mod:`concurrent.futures` style (``executor.submit(fn, *args) -> Future``), keeps a bounded
  number in flight, retries a chunk whose task raised (``retries`` times), hands every
  finished chunk to a callback in the main process and shows a tqdm progress bar on stderr;
- :class:`CsvAppender` appends the rows of a finished chunk to a CSV file with **one**
  ``write`` followed by ``flush`` and ``fsync``, under a lock. An interrupted sweep (Ctrl-C,
  a killed process) therefore keeps every chunk that finished, and the file never holds a
  half row except if the process is killed inside that single write; :func:`read_csv_rows`
  drops such a trailing partial line on resume;
- :func:`open_executor` gives the executor for ``--workers N`` (a process pool that restarts
  itself if a worker dies, :class:`RestartingProcessPool`, or :class:`SerialExecutor`
  in-process for one worker), ``--scheduler ADDRESS`` (an existing Dask distributed cluster) or
  ``--scheduler local`` (a Dask ``LocalCluster`` of processes with one thread each).

Dask is optional (``pip install elevator-analysis[dask]``) and imported only when asked for.

Examples
--------
>>> [c.tolist() for c in chunk_runs(range(5), 2)]
[[0, 1], [2, 3], [4]]
>>> with open_executor(workers=1) as ex:
...     out = {}
...     run_chunks(pow, [(2, 3), (3, 2)], ex, lambda i, r: out.update({i: r}))
>>> out
{0: 8, 1: 9}
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import csv
import io
import os
import sys
import threading
from collections.abc import Callable, Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from elevator_analysis.errors import ElevatorAnalysisError
from elevator_analysis.io import format_value  # noqa: F401 - re-exported

__all__ = [
    "SerialExecutor",
    "RestartingProcessPool",
    "ChunkFailedError",
    "chunk_runs",
    "run_chunks",
    "open_executor",
    "CsvAppender",
    "read_csv_rows",
    "format_value",
    "die_with_parent",
    "end_pool",
]


def die_with_parent(parent_pid: int | None) -> None:
    """Make this (worker) process end when the process ``parent_pid`` ends.

    A pool initializer. The worker ignores SIGINT and takes SIGTERM's default action (the
    parent handles both and ends its workers). On Linux the kernel sends ``SIGKILL`` to
    this process when its parent dies (``prctl(PR_SET_PDEATHSIG)``), so workers never
    outlive a killed sweep or report (re-parented to PID 1, holding its stdout open).
    Elsewhere a daemon thread polls the parent every 0.5 s. If the parent is already
    gone, this process exits at once.
    ``parent_pid=None`` takes this process's parent as it is now: a ``forkserver`` worker's
    parent is the fork server, which itself ends when the process that started it ends.

    Notes
    -----
    Linux ties the signal to the *thread* that started the worker; the pools here start
    their workers from the main thread, which lives as long as the process.

    Examples
    --------
    >>> import concurrent.futures as cf, os
    >>> with cf.ProcessPoolExecutor(1, initializer=die_with_parent,
    ...                             initargs=(os.getpid(),)) as ex:     # doctest: +SKIP
    ...     ex.submit(abs, -1).result()
    1
    """
    if parent_pid is None:                   # a fork server's worker: die with the server
        parent_pid = os.getppid()
    import signal

    # A forked worker inherits the parent's Python signal handlers (the CLI's SIGTERM
    # handler raises in the main thread): the parent alone handles Ctrl-C and SIGTERM and
    # ends its workers, so a worker ignores SIGINT (no traceback per worker on Ctrl-C) and
    # dies plainly on SIGTERM.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if sys.platform.startswith("linux"):
        import ctypes

        try:
            libc = ctypes.CDLL(None, use_errno=True)
            pr_set_pdeathsig = 1
            libc.prctl(pr_set_pdeathsig, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):   # pragma: no cover - no prctl: poll instead
            _watch_parent(parent_pid)
    else:                                    # pragma: no cover - not Linux
        _watch_parent(parent_pid)
    if os.getppid() != parent_pid:           # the parent died before the signal was armed
        os._exit(1)


def end_pool(pool: cf.ProcessPoolExecutor, timeout: float = 5.0) -> None:
    """Stop a process pool at once: drop its queued work, end its workers, and release its
    queues before returning.

    A ``spawn`` or ``forkserver`` pool's queues hold named semaphores that multiprocessing's
    resource tracker (a process of its own) unlinks and warns about if this process ends
    with them still registered. The pool's management thread releases them as it finishes;
    it is waited for here, since an interrupted command ends with ``os._exit`` (which skips
    multiprocessing's clean-up at exit) right after this returns.

    Parameters
    ----------
    pool : concurrent.futures.ProcessPoolExecutor
        The pool; unusable afterwards.
    timeout : float
        Seconds to wait for each worker, then for the management thread [s].

    Examples
    --------
    >>> import concurrent.futures as cf
    >>> pool = cf.ProcessPoolExecutor(1)
    >>> pool.submit(abs, -1).result()
    1
    >>> end_pool(pool)
    """
    # ProcessPoolExecutor has no public way to end running workers before Python 3.14
    # (terminate_workers); its ``_processes`` map and management thread are the
    # documented-by-source fallback
    processes = list((getattr(pool, "_processes", None) or {}).values())
    manager = getattr(pool, "_executor_manager_thread", None)
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in processes:
        if proc.is_alive():
            proc.terminate()
    for proc in processes:
        proc.join(timeout=timeout)
    if manager is not None and manager.is_alive():
        manager.join(timeout=timeout)     # it has seen the workers end: closes the queues


def _watch_parent(parent_pid: int) -> None:
    import time

    def watch() -> None:
        while os.getppid() == parent_pid:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, name="parent-watchdog", daemon=True).start()


class ChunkFailedError(ElevatorAnalysisError, RuntimeError):
    """A chunk kept failing after all its retries.

    Parameters
    ----------
    message : str
        What failed, with the last error.
    chunk : int
        Index of the chunk in the task list.
    attempts : int
        How many times it was tried.

    Attributes
    ----------
    chunk : int
        Index of the chunk in the task list.
    attempts : int
        How many times it was tried.

    Examples
    --------
    >>> err = ChunkFailedError("chunk 3 failed 3 times: ValueError", chunk=3, attempts=3)
    >>> err.chunk, err.attempts
    (3, 3)
    """

    def __init__(self, message: str, chunk: int, attempts: int):
        super().__init__(message)
        self.chunk = chunk
        self.attempts = attempts


class SerialExecutor(cf.Executor):
    """Run each submitted call at once, in this process (``--workers 1``, tests, debugging).

    Examples
    --------
    >>> SerialExecutor().submit(divmod, 7, 2).result()
    (3, 1)
    """

    def submit(self, fn, /, *args, **kwargs) -> cf.Future:
        """Call ``fn(*args, **kwargs)`` now; its result or exception goes into the future.

        Parameters
        ----------
        fn : callable
            The function to run.
        *args
            Its positional arguments.
        **kwargs
            Its keyword arguments.

        Returns
        -------
        concurrent.futures.Future
            Already done.
        """
        fut: cf.Future = cf.Future()
        try:
            fut.set_result(fn(*args, **kwargs))
        except Exception as exc:  # noqa: BLE001 - delivered through the future
            fut.set_exception(exc)
        return fut


def _worker_threads(workers: int) -> int:
    """numba threads per worker of a pool of ``workers`` processes: this machine's cores
    shared out, at least one (two workers each running a two-thread batch on two cores
    oversubscribe them; measured in benchmarks/README.md)."""
    import numba

    return max(1, min(int(numba.config.NUMBA_NUM_THREADS), (os.cpu_count() or 1) // workers))


def _start_worker(parent_pid: int | None, threads: int) -> None:
    """Pool initializer: :func:`die_with_parent`, then this worker's share of numba threads
    (the results do not depend on it: each run of a batch is computed by one thread)."""
    die_with_parent(parent_pid)
    import numba

    numba.set_num_threads(threads)


def _process_pool(workers: int) -> cf.ProcessPoolExecutor:
    """A process pool; forked workers unless this process already started numba's thread
    pool (a batch of several runs), after which a fork is unsafe with GNU OpenMP: then
    ``forkserver`` workers, which load the compiled loop from numba's disk cache. Each
    worker runs its batches on its share of the cores (:func:`_worker_threads`)."""
    try:
        from numba.np.ufunc import parallel
        started = bool(getattr(parallel, "_is_initialized", False))
    except ImportError:  # pragma: no cover - numba is a dependency
        started = False
    threads = _worker_threads(workers)
    # workers die with this process (a SIGKILLed sweep leaves no worker behind)
    if not started:
        return cf.ProcessPoolExecutor(max_workers=workers, initializer=_start_worker,
                                      initargs=(os.getpid(), threads))
    import multiprocessing as mp

    # forkserver workers are the fork server's children; it ends when this process does.
    # The server loads the simulator once before its first fork (a no-op if it runs already)
    ctx = mp.get_context("forkserver")
    ctx.set_forkserver_preload(["__main__", "elevator_analysis.robustness._preload"])
    return cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx,
                                  initializer=_start_worker, initargs=(None, threads))


class RestartingProcessPool(cf.Executor):
    """A :class:`~concurrent.futures.ProcessPoolExecutor` that replaces itself when broken.

    Its workers die with this process (:func:`die_with_parent`).

    If a worker process dies (killed, out of memory, a crash in native code) the pool is
    *broken*: its pending futures fail with ``BrokenProcessPool`` and it refuses new work.
    :func:`run_chunks` then retries those chunks; this wrapper's :meth:`submit` starts a
    fresh pool for them, so a dead worker costs one retry, not the sweep.

    Parameters
    ----------
    max_workers : int
        Worker processes.
    """

    def __init__(self, max_workers: int):
        self.max_workers = int(max_workers)
        self._pool = _process_pool(self.max_workers)
        self.restarts = 0

    def _new_pool(self) -> cf.ProcessPoolExecutor:
        return _process_pool(self.max_workers)

    def submit(self, fn, /, *args, **kwargs) -> cf.Future:
        """Run ``fn(*args, **kwargs)`` in a worker; a broken pool is replaced first.

        Parameters
        ----------
        fn : callable
            The function to run (picklable).
        *args
            Its positional arguments.
        **kwargs
            Its keyword arguments.

        Returns
        -------
        concurrent.futures.Future
            Done when the worker has run it.
        """
        from concurrent.futures.process import BrokenProcessPool

        try:
            return self._pool.submit(fn, *args, **kwargs)
        except BrokenProcessPool:
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = _process_pool(self.max_workers)
            self.restarts += 1
            return self._pool.submit(fn, *args, **kwargs)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:  # noqa: D102
        self._pool.shutdown(wait=wait, cancel_futures=cancel_futures)

    def terminate(self) -> None:
        """Stop at once: cancel queued work and end the worker processes.

        Used on Ctrl-C or an error, where the results of chunks still running would be
        thrown away anyway: waiting for them could take a whole chunk's time.
        """
        end_pool(self._pool)


def chunk_runs(runs: Iterable[int], chunk_size: int) -> list[np.ndarray]:
    """Group run indices into chunks aligned on multiples of ``chunk_size``.

    Run ``i`` belongs to chunk ``i // chunk_size`` whatever other runs are present, so a
    resumed sweep (only the missing runs) forms exactly the chunks an uninterrupted sweep
    would have formed for them: every run is simulated in a batch of the same composition,
    which keeps results bit-identical (metric reductions over a batch sum in an order that
    depends on its layout, at the 1e-15 level).

    Raises
    ------
    ValueError
        ``chunk_size <= 0``.

    Examples
    --------
    >>> [c.tolist() for c in chunk_runs([0, 1, 3, 4, 5], 2)]
    [[0, 1], [3], [4, 5]]
    """
    if int(chunk_size) != chunk_size or chunk_size <= 0:
        raise ValueError(f"chunk_size must be a whole number > 0, got {chunk_size!r}")
    idx = np.unique(np.asarray(list(runs), dtype=np.int64))
    if idx.size == 0:
        return []
    keys = idx // int(chunk_size)
    cuts = np.flatnonzero(np.diff(keys)) + 1
    return list(np.split(idx, cuts))


def _progress_bar(total: int, desc: str, enabled: bool | None):
    from tqdm.auto import tqdm

    # enabled=None: show the bar only when stderr is a terminal
    disable = (not sys.stderr.isatty()) if enabled is None else (not enabled)
    return tqdm(total=total, desc=desc, unit="run", file=sys.stderr, disable=disable,
                dynamic_ncols=True, leave=True)


def run_chunks(
    fn: Callable[..., Any],
    tasks: Sequence[tuple],
    executor: cf.Executor,
    on_result: Callable[[int, Any], None],
    *,
    retries: int = 2,
    max_in_flight: int | None = None,
    progress: bool | None = False,
    sizes: Sequence[int] | None = None,
    desc: str = "sweep",
) -> None:
    """Run ``fn(*task)`` for every task on ``executor``; call ``on_result`` as each finishes.

    Parameters
    ----------
    fn : callable
        Picklable (module-level) function run per chunk.
    tasks : sequence of tuple
        Positional arguments of each call.
    executor : concurrent.futures.Executor-like
        Anything with ``submit(fn, *args) -> concurrent.futures.Future``
        (process pool, :class:`SerialExecutor`, a Dask ``Client.get_executor()``).
    on_result : callable
        ``on_result(task_index, result)``, called in this process and thread, in order of
        completion (e.g. to append the chunk's rows to a CSV file).
    retries : int
        How many times a task that raised an ``Exception`` is submitted again before
        :class:`ChunkFailedError` is raised. ``KeyboardInterrupt`` is never retried.
    max_in_flight : int, optional
        Tasks submitted ahead of completion (default ``2 × os.cpu_count()``; a
        :class:`SerialExecutor` always uses 1 so that results are written as they come).
    progress : bool or None
        Show a tqdm bar on stderr (``None``: only when stderr is a terminal).
    sizes : sequence of int, optional
        Runs per task, to count the bar in runs (default 1 per task).
    desc : str
        Label of the progress bar.

    Raises
    ------
    ChunkFailedError
        A task failed ``retries + 1`` times. Tasks still running are cancelled.

    Examples
    --------
    >>> results = {}
    >>> run_chunks(divmod, [(7, 2), (9, 4)], SerialExecutor(), results.__setitem__)
    >>> results
    {0: (3, 1), 1: (2, 1)}
    """
    if int(retries) != retries or retries < 0:
        raise ValueError(f"retries must be a whole number >= 0, got {retries!r}")
    if isinstance(executor, SerialExecutor):
        window = 1
    else:
        window = max(1, int(max_in_flight or 2 * _executor_slots(executor)))
    sizes = list(sizes) if sizes is not None else [1] * len(tasks)
    attempts = [0] * len(tasks)
    todo = list(range(len(tasks)))[::-1]          # pop() from the end: submission order
    pending: dict[cf.Future, int] = {}
    bar = _progress_bar(sum(sizes), desc, progress)

    def submit(i: int) -> None:
        attempts[i] += 1
        pending[executor.submit(fn, *tasks[i])] = i

    try:
        while todo or pending:
            while todo and len(pending) < window:
                submit(todo.pop())
            done, _ = cf.wait(list(pending), return_when=cf.FIRST_COMPLETED)
            for fut in done:
                i = pending.pop(fut)
                try:
                    result = fut.result()
                except ValueError as exc:    # bad input fails the same way every time
                    raise ChunkFailedError(f"chunk {i} failed: {exc}", i, attempts[i]) from exc
                except Exception as exc:  # noqa: BLE001 - a worker failed: retry
                    if attempts[i] > retries:
                        raise ChunkFailedError(
                            f"chunk {i} failed {attempts[i]} times; last error: "
                            f"{type(exc).__name__}: {exc}", i, attempts[i]) from exc
                    bar.write(f"chunk {i} failed ({type(exc).__name__}: {exc}); "
                              f"retry {attempts[i]}/{retries}", file=sys.stderr)
                    submit(i)
                    continue
                on_result(i, result)
                bar.update(sizes[i])
    finally:
        for fut in pending:
            fut.cancel()
        bar.close()


def _executor_slots(executor) -> int:
    """Parallel slots of an executor: a Dask cluster's threads, else this machine's cores."""
    client = getattr(executor, "client", None)
    nthreads = getattr(client, "nthreads", None)
    if callable(nthreads):
        try:
            return max(1, sum(nthreads().values()))
        except Exception:  # noqa: BLE001 - fall back to local cores
            pass
    return os.cpu_count() or 1


# ------------------------------------------------------------------ executors
def _dask_client(scheduler: str, workers: int | None, timeout: float):
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise ElevatorAnalysisError(
            "--scheduler needs Dask: pip install 'elevator-analysis[dask]'") from None
    if scheduler == "local":
        from elevator_analysis.errors import deferred_interrupts

        # Ctrl-C or SIGTERM while the cluster starts is held until it has started and is
        # then closed: a cluster interrupted half-way cannot be closed (Dask's own exit
        # handler fails on it with a traceback)
        cluster = client = None
        try:
            with deferred_interrupts():
                cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1,
                                       threads_per_worker=1, processes=True,
                                       dashboard_address=None)
                client = Client(cluster)
                client.run(_quiet_cancelled_tasks)
        except BaseException:
            _close_quietly(client, cluster)
            raise
        return client, cluster
    return _connect_within(Client, scheduler, timeout), None


def _quiet_cancelled_tasks() -> None:
    """In a worker of the sweep's own cluster: no warning for a task cancelled because the
    sweep was interrupted (its other warnings, memory ones say, are kept)."""
    import logging

    logging.getLogger("distributed.worker.state_machine").setLevel(logging.ERROR)


_SHUTDOWN_LOGGERS = ("distributed", "tornado", "asyncio")
"""The loggers that write while a Dask cluster goes down (closed comms, missed heartbeats)."""


def _silence_shutdown_logs() -> None:
    """In a worker of a cluster about to be closed: nothing more from the loggers that report
    its comms closing (a heartbeat that finds the scheduler gone logs a traceback)."""
    import logging

    for name in _SHUTDOWN_LOGGERS:
        logging.getLogger(name).setLevel(logging.CRITICAL + 1)


def _close_quietly(client, cluster) -> None:
    """Close a Dask client and cluster after an interrupt or a failure, without the log
    lines (cancelled futures, closed comms, missed heartbeats) Dask writes, in this process
    and in the cluster's workers, while it goes down."""
    import logging

    loggers = [logging.getLogger(n) for n in _SHUTDOWN_LOGGERS]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.CRITICAL + 1)
    try:
        if client is not None and cluster is not None:     # only the sweep's own workers
            with contextlib.suppress(Exception):
                client.run(_silence_shutdown_logs, on_error="ignore")
        for part in (client, cluster):
            if part is not None:
                with contextlib.suppress(Exception):
                    part.close()
    finally:
        for lg, level in zip(loggers, levels, strict=True):
            lg.setLevel(level)


def _connect_within(client_cls, scheduler: str, timeout: float):
    """``client_cls(scheduler)`` with the *whole* attempt bounded by ``timeout`` seconds.

    Dask's own ``timeout`` covers the TCP connection, not a peer that accepts it and then
    speaks another protocol (an HTTP server, a proxy), which can hang or fail deep inside
    the handshake. The attempt runs in a daemon thread; past the deadline it is abandoned
    (and a client it makes later is closed), and any failure is one
    :class:`ElevatorAnalysisError`.
    """
    box: dict = {}
    lock = threading.Lock()

    def attempt() -> None:
        try:
            # Dask's own limit a little inside ours, so that its reason can be reported
            client = client_cls(scheduler, timeout=f"{0.8 * timeout}s")
        except BaseException as exc:  # noqa: BLE001 - reported in the calling thread
            box["error"] = exc
            return
        with lock:
            if box.get("abandoned"):
                with contextlib.suppress(Exception):
                    client.close()
                return
            box["client"] = client

    thread = threading.Thread(target=attempt, name="dask-connect", daemon=True)
    thread.start()
    thread.join(timeout)
    with lock:
        if "client" in box:
            return box["client"]
        box["abandoned"] = True
    exc = box.get("error")
    if exc is None:
        why = "no answer a Dask scheduler would give"
    else:
        why = " ".join(f"{type(exc).__name__}: {exc}".split())[:200]
    raise ElevatorAnalysisError(
        f"cannot reach the Dask scheduler at {scheduler} within {timeout:g} s ({why}); "
        "check the address (tcp://host:8786) or raise --timeout")


@contextlib.contextmanager
def open_executor(workers: int | None = None, scheduler: str | None = None, *,
                  timeout: float = 5.0) -> Iterator[cf.Executor]:
    """Open the executor of a sweep and shut it down afterwards.

    Parameters
    ----------
    workers : int, optional
        Local worker processes (default ``os.cpu_count()``); ``1`` runs in this process.
        With ``scheduler="local"`` the number of Dask workers.
    scheduler : str, optional
        ``None``: local processes. ``"local"``: a new Dask ``LocalCluster`` (processes,
        ``threads_per_worker=1``). Otherwise the address of a running Dask scheduler, e.g.
        ``"tcp://10.0.0.5:8786"``.
    timeout : float
        Seconds to wait for the scheduler before giving up [s].

    Yields
    ------
    concurrent.futures.Executor
        With a ``submit`` returning :class:`concurrent.futures.Future`. For Dask it is
        ``Client.get_executor(pure=False)``; the client is available as ``.client``.

    Raises
    ------
    ElevatorAnalysisError
        Dask missing, or the scheduler unreachable within ``timeout``.
    ValueError
        ``workers <= 0``.

    Examples
    --------
    >>> with open_executor(workers=1) as ex:
    ...     ex.submit(divmod, 7, 2).result()
    (3, 1)
    """
    if workers is not None and (int(workers) != workers or workers <= 0):
        raise ValueError(f"workers must be a whole number > 0, got {workers!r}")
    if scheduler is None:
        n = int(workers or os.cpu_count() or 1)
        executor = SerialExecutor() if n == 1 else RestartingProcessPool(n)
        try:
            yield executor
        except BaseException:
            # Ctrl-C or a failed chunk: finished chunks are already written; don't wait
            # for the running ones only to discard them
            if isinstance(executor, RestartingProcessPool):
                executor.terminate()
            else:
                executor.shutdown(wait=True, cancel_futures=True)
            raise
        executor.shutdown(wait=True, cancel_futures=True)
        return
    import logging

    client, cluster = _dask_client(str(scheduler), workers, float(timeout))
    # a chunk cancelled on Ctrl-C makes Dask's executor log the cancellation from its event
    # loop ("Exception in callback ... FutureCancelledError"): not the sweep's to show
    loop_log = logging.getLogger("tornado.application")
    level = loop_log.level
    loop_log.setLevel(logging.CRITICAL + 1)
    try:
        executor = client.get_executor(pure=False)
        executor.client = client
        yield executor
    except BaseException:
        # Ctrl-C, SIGTERM or a failed chunk: finished chunks are written; close without
        # Dask's log lines about the chunks cancelled
        _close_quietly(client, cluster)
        raise
    else:
        client.close()
        if cluster is not None:
            cluster.close()
    finally:
        loop_log.setLevel(level)


class CsvAppender:
    """Append rows to a CSV file chunk by chunk, crash-safely.

    Each :meth:`append` formats all rows of a chunk into one string and writes it with a
    single ``write`` followed by ``os.fsync``, under a lock, so a reader (or a resumed sweep)
    sees whole chunks; a write that fails (a full disk, a file-size limit) is taken back.
    The header is written when the file is new or empty; an existing file must have the
    same header (checked before anything is changed), and a trailing line cut short by a
    kill is then removed.

    Parameters
    ----------
    path : str or Path
        CSV file (parent directories are created).
    columns : sequence of str
        Column names; every appended row is a mapping with these keys.

    Raises
    ------
    ValueError
        The existing file's header differs from ``columns``.
    OSError
        The file cannot be written (a full disk, a file-size limit), naming it.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "r.csv"
    >>> w = CsvAppender(p, ["run", "rmse"])
    >>> w.append([{"run": 0, "rmse": 0.1}, {"run": 1, "rmse": 0.2}])
    >>> p.read_text()
    'run,rmse\\n0,0.1\\n1,0.2\\n'
    """

    def __init__(self, path: str | os.PathLike, columns: Sequence[str]):
        self.path = Path(path)
        self.columns = list(columns)
        self._lock = threading.Lock()
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if self.path.exists() and self.path.stat().st_size > 0:
            header, _, cut = _read_csv(self.path)
            if header != self.columns:
                raise ValueError(f"{self.path} has columns {header}, expected {self.columns}; "
                                 "use another --out or drop --resume")
            _drop_partial_line(self.path, cut)
        else:
            self._write(",".join(self.columns) + "\n", create=True)

    def _write(self, text: str, create: bool = False) -> None:
        # after the header the file is never re-created: if it vanished (moved by a report
        # swapping its folder for a moment, or deleted), rows must not go to a new file
        # that nobody reads; one retry covers the swap
        import time

        flags = os.O_WRONLY | os.O_APPEND | (os.O_CREAT if create else 0)
        with self._lock:
            for attempt in range(2):
                try:
                    fd = os.open(self.path, flags, 0o666)
                    break
                except FileNotFoundError:
                    if attempt:
                        raise FileNotFoundError(
                            f"{self.path} disappeared during the sweep; the rows written "
                            "so far are wherever it was moved") from None
                    time.sleep(0.2)
                except OSError as exc:
                    raise type(exc)(exc.errno, f"cannot write {self.path}: {exc.strerror}"
                                    ) from None
            data = text.encode("utf-8")
            try:
                size = os.fstat(fd).st_size
                try:
                    view = memoryview(data)
                    while view:
                        view = view[os.write(fd, view):]
                    os.fsync(fd)
                except OSError:
                    # ENOSPC, EFBIG (ulimit -f): the chunk's rows are taken back, so that
                    # the file holds whole chunks only
                    with contextlib.suppress(OSError):
                        os.ftruncate(fd, size)
                    raise
            except OSError as exc:
                raise type(exc)(exc.errno, f"cannot write {self.path}: {exc.strerror}"
                                ) from None
            finally:
                os.close(fd)

    def append(self, rows: Iterable[dict]) -> None:
        """Append rows (mappings keyed by the columns) with one write and an fsync."""
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        for row in rows:
            writer.writerow([format_value(row[c]) for c in self.columns])
        if buf.tell():
            self._write(buf.getvalue())


def _read_csv(path: Path) -> tuple[list[str], list[tuple[int, dict[str, str]]], int]:
    """Header, ``(line, row)`` pairs and the length of the whole lines of a sweep CSV.

    Read within bounds (a regular file of at most
    :data:`~elevator_analysis.robustness.limits.MAX_CSV_BYTES`, UTF-8, fields of at most
    ``csv.field_size_limit()`` characters); a trailing line without its newline (a write cut
    short by a kill) is left out.
    """
    from elevator_analysis.io import read_input_bytes
    from elevator_analysis.robustness.limits import MAX_CSV_BYTES

    data = read_input_bytes(path, "sweep CSV", max_bytes=MAX_CSV_BYTES)
    cut = data.rfind(b"\n") + 1 if data and not data.endswith(b"\n") else len(data)
    try:
        text = data[:cut].decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[:exc.start].count(b"\n") + 1
        raise ValueError(f"{path}: line {line}: not UTF-8 text (byte {exc.start}); the file "
                         "is damaged (repair or remove it)") from None
    reader = csv.reader(io.StringIO(text))
    try:
        header = next(reader)
        rows = []
        for r in reader:
            line = reader.line_num
            if not r:
                continue
            if len(r) != len(header):
                raise ValueError(f"{path}: line {line} has {len(r)} fields, the header "
                                 f"{len(header)}; the file is damaged (repair or remove it)")
            rows.append((line, dict(zip(header, r, strict=True))))
    except StopIteration:
        return [], [], cut
    except csv.Error as exc:
        raise ValueError(f"{path}: line {reader.line_num}: {exc} (a field holds at most "
                         f"{csv.field_size_limit()} characters); the file is damaged (repair "
                         "or remove it)") from None
    return header, rows, cut


def _is_sweep_header(header: Sequence[str]) -> bool:
    return list(header[:2]) == ["controller", "run"]


def _drop_partial_line(path: Path, cut: int) -> None:
    """Remove a trailing line cut short by a kill (the file was checked to be a sweep CSV)."""
    if path.stat().st_size > cut:
        with open(path, "r+b") as fh:
            fh.truncate(cut)


def read_csv_rows(path: str | os.PathLike, *, repair: bool = False
                  ) -> tuple[list[str], list[dict[str, str]]]:
    """Read a sweep CSV: header and rows as dicts of strings.

    Read within bounds (see :func:`_read_csv`). A trailing line without its newline (a write
    cut short by a kill) is ignored, and with ``repair=True`` truncated away so that
    appending can continue, but only in a file whose header is a sweep's
    (``controller,run,...``).

    Raises
    ------
    ValueError
        Missing, not a regular file, too large, not UTF-8, a field too long or a line of
        the wrong length (naming the file and the line); ``repair=True`` on a file that is
        not a sweep CSV.
    """
    path = Path(path)
    header, rows, cut = _read_csv(path)
    if repair:
        if header and not _is_sweep_header(header):
            raise ValueError(f"{path} is not a sweep CSV (its header does not start with "
                             "'controller,run'); nothing was changed")
        _drop_partial_line(path, cut)
    return header, [r for _, r in rows]
