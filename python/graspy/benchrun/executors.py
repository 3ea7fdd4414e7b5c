"""Where a run's objects run: a local thread pool, a Dask cluster or a Ray cluster. Each calls
``emit`` with every result as it arrives, from the thread that called :func:`~graspy.benchrun.run_bench`,
so that one thread writes the run directory."""

from __future__ import annotations

import contextlib
import importlib
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from typing import Any

from graspy.benchrun.records import ObjectResult, ObjectTask, _base_record, _error, run_object
from graspy.errors import InputError


@contextlib.contextmanager
def _sigint_deferred() -> Iterator[None]:
    """Ctrl-C waits until the block is done (so that a finished object's files are all written,
    or none is, and a finished result is never dropped between its arrival and its writing);
    then it is raised as usual. Only in the main thread, where Python handles signals."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    received: list[int] = []

    def hold(signum: int, frame: Any) -> None:
        received.append(signum)

    try:
        previous = signal.signal(signal.SIGINT, hold)
    except ValueError:  # not the main interpreter
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        if received and previous is not signal.SIG_IGN:
            if callable(previous):
                previous(signal.SIGINT, None)
            else:
                raise KeyboardInterrupt


Emit = Callable[[ObjectResult], None]
Note = Callable[[str], None]


def _failed(task: ObjectTask, exc: BaseException, stage: str = "worker") -> ObjectResult:
    record = _base_record(task)
    record["worker"] = None
    record["error"] = _error(stage, exc)
    return ObjectResult(record=record, grasps=None)


def _remote_run_object(task: ObjectTask, threads: int | None) -> ObjectResult:
    """:func:`run_object` in a Ray or Dask worker process: the core's thread pool gets the
    worker's share of the cores (``RAYON_NUM_THREADS``, unless the environment sets it),
    instead of every worker process starting one thread per core of the machine."""
    if threads is not None:
        os.environ.setdefault("RAYON_NUM_THREADS", str(threads))
    return run_object(task)


def _run_local(tasks: Sequence[ObjectTask], workers: int, emit: Emit, note: Note) -> None:
    """A thread pool over objects; the Rust calls release the GIL and share the core's one
    thread pool. Ctrl-C: objects not started are dropped and the running ones' core calls are
    stopped (``_core.interrupt``: a signal reaches only the main thread, which waits here in
    Python, so it must tell the workers' calls itself); they raise ``KeyboardInterrupt`` within
    milliseconds and are not kept (a resumed run does them again). A second Ctrl-C stops waiting
    for them."""
    from graspy import _core

    pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="graspy-bench")
    futures: dict[Future[ObjectResult], ObjectTask] = {pool.submit(run_object, t): t for t in tasks}
    pending = set(futures)
    interrupted = False
    try:
        while pending:
            try:
                if interrupted:
                    # Again at every wait: a request reaches only the core calls running when
                    # it is made, and a worker between two calls starts the next one after it.
                    _core.interrupt()
                done, _ = wait(pending, timeout=0.05 if interrupted else 0.2, return_when=FIRST_COMPLETED)
                for future in sorted(done, key=lambda f: futures[f].name):
                    with _sigint_deferred():
                        pending.discard(future)
                        try:
                            result = future.result()
                        except KeyboardInterrupt:
                            if not interrupted:
                                raise
                            continue  # stopped by the request: not done, not kept
                        except Exception as exc:  # noqa: BLE001 - run_object records its own errors
                            result = _failed(futures[future], exc)
                        emit(result)
            except KeyboardInterrupt:
                if interrupted:
                    note("abandoning the running objects")
                    break
                interrupted = True
                for future in pending:
                    future.cancel()
                _core.interrupt()
                pending = {f for f in pending if not f.cancelled()}
                if pending:
                    note(f"interrupted: stopping {len(pending)} running object(s) (Ctrl-C again to abandon them)")
    finally:
        pool.shutdown(wait=False, cancel_futures=True)
    if interrupted:
        raise KeyboardInterrupt


def _import_optional(module: str, executor: str, hint: str) -> Any:
    try:
        return importlib.import_module(module)
    except ImportError:
        raise InputError(f"--executor {executor} needs {hint}") from None


def _run_dask(tasks: Sequence[ObjectTask], workers: int, address: str | None, emit: Emit, note: Note, started: Callable[[], None]) -> None:
    distributed = _import_optional("dask.distributed", "dask", "Dask's distributed scheduler: pip install 'dask[distributed]'")
    import logging

    cluster = None
    try:
        if address:
            client = distributed.Client(address, timeout="30s")
            threads = None
        else:
            cluster = distributed.LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                silence_logs=logging.ERROR,
                env={"RAYON_NUM_THREADS": os.environ.get("RAYON_NUM_THREADS", "1")},
            )
            client = distributed.Client(cluster)
            threads = 1
        # Every worker imports graspy now, so that start-up is counted as such and not as the
        # first objects' time.
        client.run(importlib.import_module, "graspy.benchrun")
    except OSError as exc:
        raise InputError(f"--executor dask: cannot reach the scheduler{' at ' + address if address else ''}: {exc}") from None
    started()
    futures: list[Any] = []
    try:
        by_key: dict[str, ObjectTask] = {}
        for task in tasks:
            future = client.submit(_remote_run_object, task, threads, pure=False)
            by_key[future.key] = task
            futures.append(future)
        for future in distributed.as_completed(futures):
            with _sigint_deferred():
                try:
                    result = future.result()
                except Exception as exc:  # noqa: BLE001 - a worker that died: the object's record says so
                    result = _failed(by_key[future.key], exc)
                emit(result)
    except KeyboardInterrupt:
        note("interrupted: cancelling the objects not finished")
        client.cancel(futures)
        raise
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _run_ray(tasks: Sequence[ObjectTask], workers: int, address: str | None, emit: Emit, note: Note, started: Callable[[], None]) -> None:
    ray = _import_optional("ray", "ray", "Ray: pip install ray")
    import logging

    ours = False
    if not ray.is_initialized():
        if "coacd" in sys.modules:
            # coacd's library, once loaded, makes Ray's start-up in the same process abort
            # (std::regex_error inside ray.init, coacd 1.0, ray 2.x): refuse rather than crash.
            # The command line never loads it in the driver; Ray's workers load it after Ray.
            raise InputError(
                "--executor ray: coacd is loaded in this process (a convex decomposition ran here), and Ray cannot start"
                " in a process that has loaded it: start Ray first (ray.init) or run the bench in a fresh process"
            )
        try:
            if address:
                ray.init(address=address, logging_level=logging.ERROR, log_to_driver=False)
            else:
                ray.init(num_cpus=workers, include_dashboard=False, logging_level=logging.ERROR, log_to_driver=False)
        except ConnectionError as exc:
            raise InputError(f"--executor ray: cannot reach the cluster{' at ' + address if address else ''}: {exc}") from None
        ours = True
    started()
    remote = ray.remote(num_cpus=1, max_retries=0)(_remote_run_object)
    refs: dict[Any, ObjectTask] = {}
    try:
        for task in tasks:
            refs[remote.remote(task, 1)] = task
        pending = list(refs)
        while pending:
            with _sigint_deferred():
                ready, pending = ray.wait(pending, num_returns=1, timeout=0.5)
                for ref in ready:
                    try:
                        result = ray.get(ref)
                    except Exception as exc:  # noqa: BLE001 - a worker that died: the object's record says so
                        result = _failed(refs[ref], exc)
                    emit(result)
    except KeyboardInterrupt:
        note("interrupted: cancelling the objects not finished")
        for ref in refs:
            with contextlib.suppress(Exception):
                ray.cancel(ref, force=True)
        raise
    finally:
        if ours:
            ray.shutdown()
