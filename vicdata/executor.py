"""Where units of work run: ``--executor local`` (this process or W spawned processes) or
``--executor ray`` (Ray tasks on a cluster: an existing distributed engine, never a
home-made scheduler).

A unit of work is a plain module-level function and its argument tuple (for ``generate`` a
range of planned episodes); the same function runs under either executor. Results come back
to the driver (through Ray's object store under ``ray``), which alone writes files, so no
shared file system is assumed. What every executor guarantees (:func:`run_tasks`):

- results are yielded as ``(index, result)`` in completion order; callers that need an order
  restore it from the index, so the output never depends on the executor or the worker count;
- a task that raises stops the run with :class:`TaskError`, one line naming the task;
- under Ray, a task whose worker process dies (killed, out of memory, a lost node) is retried
  by Ray (``max_retries``) and its result is the same as a clean run's;
- leaving early (Ctrl-C, an error in the caller) cancels the tasks still outstanding.

Every Ray node needs the same vicdata install as the driver (the tasks import it by name).
"""
from __future__ import annotations

import os
import socket
from contextlib import contextmanager
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

from vicdata.errors import VicdataError
from vicdata.extras import require
import multiprocessing as mp
import time

EXECUTORS = ("local", "ray")
RAY_RETRIES = 3
"""Times Ray re-runs a task whose worker process died (not one that raised)."""


class TaskError(VicdataError):
    """A unit of work failed for a reason of its own (not a lost worker)."""


@dataclass(frozen=True)
class Executor:
    """How to run units of work: ``local`` with ``workers`` processes (1: in this process), or
    ``ray`` on the cluster at ``address`` (``RAY_ADDRESS``; neither: a local Ray instance of
    ``workers`` CPUs). Not part of any result's identity: the data does not depend on it."""

    kind: str = "local"
    workers: int = 1
    address: str | None = None

    def __post_init__(self):
        if self.kind not in EXECUTORS:
            raise VicdataError(f"--executor {self.kind!r}: expected one of {', '.join(EXECUTORS)}")
        if self.workers < 1:
            raise VicdataError(f"--workers {self.workers}: must be >= 1")
        if self.address and self.kind != "ray":
            raise VicdataError(f"--ray-address {self.address}: needs --executor ray")
        if self.kind == "ray":
            require("ray", "--executor ray")           # before any work, not in the middle of it
            address = self.address or os.environ.get("RAY_ADDRESS")
            if address:
                _reachable(address)

    @contextmanager
    def session(self):
        """Ray up for the block (a local one started here is shut down after it); nothing for
        ``local``. Commands enter it before they write anything, so a Ray that does not come up
        is one line with nothing left behind."""
        started = ray_init(self) if self.kind == "ray" else False
        try:
            yield self
        finally:
            if started:
                import ray
                ray.shutdown()

    @property
    def parallel(self) -> bool:
        """Whether tasks run outside this process (each then steps on one thread)."""
        return self.kind == "ray" or self.workers > 1


def run_tasks(fn: Callable, tasks: Sequence[tuple], executor: Executor = Executor(),
              describe: Callable[[tuple], str] = lambda t: "a task") -> Iterator[tuple[int, object]]:
    """Run ``fn(*task)`` for every task; yield ``(index, result)`` as they finish. See the
    module docstring for the guarantees."""
    if executor.kind == "ray":
        yield from _ray(fn, tasks, executor, describe)
    elif executor.workers == 1 or len(tasks) <= 1:
        for i, task in enumerate(tasks):
            yield i, _call(fn, task, describe)
    else:
        yield from _pool(fn, tasks, executor.workers, describe)


def _call(fn, task, describe):
    try:
        return fn(*task)
    except VicdataError as exc:
        raise TaskError(f"{describe(task)}: {exc}") from exc
    except Exception as exc:  # noqa: BLE001 - named, with the task, in one line
        raise TaskError(f"{describe(task)}: {type(exc).__name__}: {exc}") from exc


def _indexed(args):
    fn, i, task = args
    try:
        return i, fn(*task), None
    except Exception as exc:  # noqa: BLE001 - sent back to the driver, which names the task
        return i, None, f"{type(exc).__name__}: {exc}" if not isinstance(exc, VicdataError) else str(exc)


def _pool(fn, tasks, workers, describe):

    with mp.get_context("spawn").Pool(min(workers, len(tasks))) as pool:
        for i, result, error in pool.imap_unordered(_indexed, [(fn, i, t) for i, t in enumerate(tasks)]):
            if error is not None:
                pool.terminate()
                raise TaskError(f"{describe(tasks[i])}: {error}")
            yield i, result


def ray_init(executor: Executor) -> bool:
    """Connect to the cluster (or start a local one) unless Ray is up already; returns whether
    this call started it (and so should shut it down)."""
    ray = require("ray", "--executor ray")

    if ray.is_initialized():
        return False
    address = executor.address or os.environ.get("RAY_ADDRESS") or None
    kwargs = {"address": address} if address else {"num_cpus": executor.workers}
    try:
        ray.init(include_dashboard=False, logging_level="ERROR", log_to_driver=False, **kwargs)
    except Exception as exc:  # noqa: BLE001 - Ray raises ConnectionError, RuntimeError, its own types
        where = f"the cluster at {address}" if address else "a local Ray instance"
        text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        hint = "check --ray-address / RAY_ADDRESS" if address else "see `ray start --head` for why"
        raise VicdataError(f"--executor ray: could not connect to {where} ({text}); {hint}, "
                           "or run with --executor local") from None
    return True


def _reachable(address: str, timeout_s: float = 5.0) -> None:
    """One line at once when ``HOST:PORT`` does not answer (Ray itself retries for minutes)."""
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit():
        return                                     # "auto" and other forms: Ray resolves them
    try:
        socket.create_connection((host, int(port)), timeout=timeout_s).close()
    except OSError as exc:
        raise VicdataError(f"--executor ray: nothing answers at {address} ({exc.strerror or exc}); check "
                           "--ray-address / RAY_ADDRESS (the head's `ray start --head` prints it), or run with "
                           "--executor local") from None


def _ray(fn, tasks, executor, describe):
    import ray
    from ray.exceptions import RayTaskError, TaskCancelledError

    started = ray_init(executor)
    remote = ray.remote(num_cpus=1, max_retries=RAY_RETRIES, retry_exceptions=False)(fn)
    refs = {remote.remote(*t): i for i, t in enumerate(tasks)}
    pending = list(refs)
    try:
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            ref = done[0]
            try:
                result = ray.get(ref)
            except RayTaskError as exc:
                cause = exc.cause if getattr(exc, "cause", None) is not None else exc
                text = str(cause) if isinstance(cause, VicdataError) else f"{type(cause).__name__}: {cause}"
                raise TaskError(f"{describe(tasks[refs[ref]])}: {text.splitlines()[0] if text else ''}") from None
            except TaskCancelledError:
                raise TaskError(f"{describe(tasks[refs[ref]])}: cancelled") from None
            yield refs[ref], result
    finally:
        _cancel(ray, pending)                # Ctrl-C, an error, or a caller that stopped early
        if started:
            ray.shutdown()


def _cancel(ray, refs, timeout_s: float = 30.0) -> None:
    """Cancel ``refs`` and wait until each has ended: a cancel that reaches a task while it is
    being handed to a worker can be lost, so what still runs is cancelled again."""

    deadline = time.monotonic() + timeout_s
    while refs and time.monotonic() < deadline:
        for ref in refs:
            ray.cancel(ref, force=True)
        _, refs = ray.wait(refs, num_returns=len(refs), timeout=0.5)
