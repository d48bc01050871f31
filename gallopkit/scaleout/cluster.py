"""The dask.distributed side of scale-out: local clusters of single-threaded workers, the
checks of a scheduler address and of a worker count before anything starts, and closing a
client quietly. Used by the sweeps (:mod:`gallopkit.scaleout.sweep`) and the bridges
(:mod:`gallopkit.scaleout.bridges.run`)."""
from __future__ import annotations

import os
import sys

from gallopkit.files.interrupts import interrupted
from gallopkit.parameters.messages import ParameterError, clip

__all__ = ["local_cluster", "dask_setup", "check_scheduler", "worker_cap", "local_workers", "client_for",
           "close_client"]

#: One BLAS/OpenMP thread a worker: the workers are the parallelism.
_SINGLE_THREAD = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def local_cluster(n_workers: int):
    """The LocalCluster of a sweep: single-threaded worker processes (a cluster of one
    eigen-solve per core) that ignore SIGINT (:func:`dask_setup`), and short diagnostic logs.

    The scheduler of a LocalCluster runs in the calling process; its transition and event
    logs (1000 and 10000 entries by default) are the part of the client's memory that grows
    with a sweep's task count, and nobody reads them for a sweep's own cluster.
    """
    import dask
    from distributed import LocalCluster

    if n_workers < 1:
        raise ParameterError(f"workers = {n_workers}: must be >= 1")
    # dask sets MALLOC_TRIM_THRESHOLD_=65536 in its workers (memory back to the OS at once):
    # our tasks make many small short-lived arrays, and a stay cost about 14 % more CPU with it
    # (measured on a stay of the example bridge, the README's issue-24 table): glibc's own thresholds, as in this process
    spawn_env = {k: v for k, v in dask.config.get("distributed.nanny.pre-spawn-environ", {}).items()
                 if k != "MALLOC_TRIM_THRESHOLD_"}
    with dask.config.set({"distributed.admin.log-length": 100, "distributed.admin.low-level-log-length": 100,
                          "distributed.nanny.pre-spawn-environ": spawn_env}):
        return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                            env=_SINGLE_THREAD, preload=["gallopkit.scaleout.cluster"])


def dask_setup(worker) -> None:
    """dask preload hook of the workers of a sweep's own cluster (:func:`local_cluster`):
    they ignore SIGINT. A Ctrl-C in the terminal reaches the whole process group; the
    sweep stops its workers itself, and a worker that took the signal would print a
    traceback of its own. Nor do they warn about the tasks an interrupted sweep cancels, or
    log a traceback when their heartbeat meets the scheduler already closed."""
    import logging
    import signal
    import threading

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    logging.getLogger("distributed.worker.state_machine").setLevel(logging.ERROR)
    logging.getLogger("distributed.worker").addFilter(_shutdown_heartbeat)


def _shutdown_heartbeat(record) -> bool:
    """False (drop it) for the worker's "Failed to communicate with scheduler during
    heartbeat" and its traceback: the heartbeat of a worker of our own cluster that fires
    while the sweep shuts the scheduler down (after Ctrl-C, or at the end) says nothing a user
    can act on. Every other record passes."""
    return not str(record.msg).startswith("Failed to communicate with scheduler during heartbeat")


#: The transports a scheduler address may use (``--scheduler``).
SCHEDULER_SCHEMES = ("tcp", "tls")
#: Seconds to wait for a scheduler to accept a connection, and for the Client to join it.
CONNECT_TIMEOUT = 10


def check_scheduler(address: str) -> None:
    """ParameterError unless a scheduler answers at `address` (checked before a Client is
    made: a Client that cannot connect lingers and blocks the interpreter's exit)."""
    import socket

    from distributed.comm.addressing import parse_address, parse_host_port

    shown = repr(clip(address, 80))
    try:
        scheme, loc = parse_address(address)
    except (ValueError, TypeError) as exc:
        raise ParameterError(f"--scheduler {shown}: not a scheduler address ({clip(exc, 60)}); "
                             "e.g. tcp://HOST:8786") from None
    # the scheme first, before any connection: inproc:// lives inside one process, and ucx://
    # needs a transport this package does not install
    if scheme == "inproc":  # a cluster of this very process (the Python API's in-process clusters)
        from distributed.comm.inproc import global_manager

        try:
            listener = global_manager.get_listener_for(loc)
        except (ValueError, TypeError):
            listener = None
        if listener is None:
            raise ParameterError(f"--scheduler {shown}: no in-process scheduler of that address in this process "
                                 "(inproc:// addresses live inside one process); give tcp://HOST:PORT")
        return
    if scheme not in SCHEDULER_SCHEMES:
        raise ParameterError(f"--scheduler {shown}: the scheme {clip(scheme, 20)!r} is not one a sweep or a bridge "
                             f"connects to; allowed are {', '.join(s + '://HOST:PORT' for s in SCHEDULER_SCHEMES)}")
    try:
        host, port = parse_host_port(loc)
    except (ValueError, TypeError) as exc:
        raise ParameterError(f"--scheduler {shown}: not a scheduler address ({clip(exc, 60)}); "
                             "e.g. tcp://HOST:8786") from None
    if not host or not port:
        raise ParameterError(f"--scheduler {shown}: give the host and the port, e.g. tcp://HOST:8786")
    try:
        socket.create_connection((host, port), timeout=CONNECT_TIMEOUT).close()
    except OSError as exc:
        raise ParameterError(f"--scheduler {shown}: no scheduler answers there "
                             f"({clip(exc.strerror or exc, 60)})") from None


#: Memory a local worker process takes [bytes] (about 160 MB measured in a bridge run; with margin).
WORKER_BYTES = 250 * 2**20


def _available_memory() -> int | None:
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def worker_cap() -> tuple[int, str]:
    """The most local workers this machine takes: one a core (of those this process may
    use), and :data:`WORKER_BYTES` each within the available memory; and why, in words."""
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cores = os.cpu_count() or 1
    mem = _available_memory()
    by_memory = cores if mem is None else max(1, mem // WORKER_BYTES)
    cap = max(1, min(cores, by_memory))
    why = f"{cores} core{'s' if cores != 1 else ''}" + ("" if mem is None else
                                                          f", {mem / 2**30:.3g} GB available at ~250 MB a worker")
    return cap, why


def local_workers(workers: int | None) -> int:
    """The workers of a local cluster: `workers` if this machine takes them (else a
    ParameterError naming the cap), by default the cap (:func:`worker_cap`), said on stderr
    when memory, not the cores, sets it."""
    cap, why = worker_cap()
    if workers is None:
        try:
            cores = len(os.sched_getaffinity(0))
        except (AttributeError, OSError):
            cores = os.cpu_count() or 1
        if cap < cores:
            print(f"gallopkit: {cap} local worker(s), not one a core: {why}", file=sys.stderr, flush=True)
        return cap
    if workers > cap:
        raise ParameterError(f"workers = {workers}: this machine takes at most {cap} local workers ({why}); "
                             f"give --workers {cap} or fewer, or --scheduler of a larger cluster")
    return workers


#: The one-BLAS-thread limits held for clients whose workers are threads of this process.
_HELD: dict[int, object] = {}


def client_for(workers, scheduler):
    from distributed import Client

    # not the process's default client: a sweep's client (or one that failed to connect)
    # must not take over the dask computations of the caller
    if scheduler is not None:
        check_scheduler(str(scheduler))
        client = Client(scheduler, set_as_default=False, timeout=3 * CONNECT_TIMEOUT)
        _hold_blas_if_in_process(client)
        return client, None
    cluster = local_cluster(local_workers(workers))
    return Client(cluster, set_as_default=False), cluster


def _hold_blas_if_in_process(client) -> None:
    """BLAS on one thread for the whole process while `client` lives, when its workers are
    threads of this process (an in-process cluster, ``LocalCluster(processes=False)``). The
    thread count is the process's: a worker thread's own limit (:mod:`gallopkit._blas`) was
    seen not to take hold (OpenBLAS 0.3.30: set from some worker threads, it still reported
    two), and the last bits of a result then depended on the worker count. Set from here, the
    calling thread, it holds in every worker thread. Workers in processes of their own (a local
    cluster's, a remote scheduler's) keep their own limits and are left alone."""
    import os

    try:
        pids = set(client.run(os.getpid).values())
    except Exception:  # noqa: BLE001 - a scheduler without workers yet: nothing in this process
        return
    if pids == {os.getpid()}:
        from threadpoolctl import threadpool_limits

        _HELD[id(client)] = threadpool_limits(limits=1, user_api="blas")


def close_client(client, cluster) -> None:
    """Close the client and the sweep's own cluster, quietly: after an interrupt, the
    scheduler and the workers log the tasks they lose on the way down."""
    import logging

    quiet = {name: logging.getLogger(name) for name in ("distributed", "tornado", "asyncio")}
    levels = {name: log.level for name, log in quiet.items()}
    if interrupted():
        for log in quiet.values():
            log.setLevel(logging.CRITICAL)
    try:
        client.close()
        if cluster is not None:
            cluster.close()
    finally:
        held = _HELD.pop(id(client), None)
        if held is not None:
            held.restore_original_limits()
        for name, log in quiet.items():
            log.setLevel(levels[name])

