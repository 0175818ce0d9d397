"""Runs of a sweep on a Dask cluster (`pronav bench --dask ADDRESS`): the local pool's runs.

Each task carries what its run needs:

- the Case, its World built in the client, so that no worker reads worlds/ or the BARN and
  DynaBARN data files;
- the controller's name and factory (the registry's or a tuning candidate, pickled by Dask);
- the client's fingerprint of the code that makes a result.

A worker checks the fingerprint (every worker is asked before the sweep, one that joins later
at each task). It calls the same `runner.run_case` as the local pool, so a record is the one a
local run gives (but wall_time). A worker that dies has its runs given to another by the
scheduler (up to its `distributed.scheduler.allowed-failures`, 3 by default). A task that
raises is retried RETRIES times.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import platform
import uuid
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path

import numpy as np
import scipy
from distributed import Client, Future, LocalCluster, as_completed

import pronav_core
import sim_node
from pronav_bench import barn, dynabarn, runner
from pronav_bench.runner import RunRecord
from pronav_bench.suites import Case
from pronav_core.controllers import ControllerFactory

LOCAL = "local"  # `--dask local`: a LocalCluster on this machine
RETRIES = 2  # reruns of a task that raised (a dead worker's runs are rerun anyway)
CONNECT_TIMEOUT = 30.0  # s to reach the scheduler
WORKER_TIMEOUT = 60.0  # s to wait for a first worker


class ClusterError(RuntimeError):
    """A scheduler that cannot be reached, a cluster without workers, or a run lost on it."""


class WorkerCodeError(RuntimeError):
    """A worker whose code or numerics differ from the client's: its runs could differ."""


@functools.cache
def fingerprint() -> str:
    """Digest of what a run's record depends on: the Python and numpy, scipy versions, the
    sources of pronav_core, sim_node, the runner and the BARN and DynaBARN worlds."""
    versions = f"{platform.python_version()} {np.__version__} {scipy.__version__}"
    digest = hashlib.sha256(versions.encode())
    files = []
    for module in (runner, barn, dynabarn):
        path = Path(str(module.__file__))
        files.append((path.name, path))
    for package in (pronav_core, sim_node):
        root = Path(package.__path__[0])
        files += sorted((str(p.relative_to(root.parent)), p) for p in root.rglob("*.py"))
    for name, path in files:
        digest.update(name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def run_task(
    case: Case, controller_name: str, factory: ControllerFactory, client_fingerprint: str
) -> RunRecord:
    """On a worker: `runner.run_case` of one case, once the worker's code matches the client's."""
    mine = fingerprint()
    if mine != client_fingerprint:
        raise WorkerCodeError(
            f"worker code {mine[:12]} != client code {client_fingerprint[:12]}: install the "
            "client's checkout (pinned requirements and package) on every worker"
        )
    return runner.run_case(case, controller_name, factories={controller_name: factory})


@contextlib.contextmanager
def connect(address: str, workers: int | None = None) -> Iterator[Client]:
    """A client of the scheduler at `address` (`tcp://host:8786`), or of a LocalCluster of
    `workers` single-threaded processes (default one per core) for `local`; closed on exit."""
    if address == LOCAL:
        count = workers or runner.default_workers()
        with (
            LocalCluster(
                n_workers=count, threads_per_worker=1, processes=True, dashboard_address=None
            ) as local,
            Client(local) as client,
        ):
            yield client
        return
    if workers is not None:
        raise ClusterError(f"--workers {workers} with --dask {address}: the cluster's workers run")
    try:
        client = Client(address, timeout=CONNECT_TIMEOUT)
    except OSError as error:
        raise ClusterError(f"no Dask scheduler answers at {address}: {error}") from None
    with client:
        try:
            client.wait_for_workers(1, timeout=WORKER_TIMEOUT)
        except TimeoutError:
            raise ClusterError(
                f"the Dask scheduler at {address} has no worker after {WORKER_TIMEOUT:g} s"
            ) from None
        yield client


def thread_count(client: Client) -> int:
    """Worker threads of the client's cluster now: the runs it does at once."""
    workers = client.scheduler_info(n_workers=-1)["workers"].values()
    return sum(int(worker["nthreads"]) for worker in workers)


def cluster_results(
    client: Client,
    cases: Sequence[Case],
    tasks: Sequence[tuple[int, str]],
    factories: Mapping[str, ControllerFactory],
) -> Iterator[tuple[int, RunRecord]]:
    """Every (case index, controller) task run on the client's cluster, as (case index,
    record) in the order they complete, once every worker's code matches the client's."""
    mine = fingerprint()
    others = sorted(address for address, code in client.run(fingerprint).items() if code != mine)
    if others:
        raise ClusterError(
            f"worker {', '.join(others)} runs other code than this client ({mine[:12]}): "
            "install the client's checkout (pinned requirements and package) on every worker"
        )
    sweep = uuid.uuid4().hex[:12]  # keys of their own, whoever else uses the scheduler
    futures: dict[Future[RunRecord], tuple[int, str]] = {
        client.submit(
            run_task,
            cases[index],
            name,
            factories[name],
            mine,
            key=f"run_case-{sweep}-{position}",
            retries=RETRIES,
        ): (index, name)
        for position, (index, name) in enumerate(tasks)
    }
    try:
        for future in as_completed(futures):
            index, name = futures[future]
            try:
                record = future.result()
            except Exception as error:
                raise ClusterError(f"{name} on {cases[index].name}: {error!r}") from error
            yield index, record
    finally:
        client.cancel(list(futures))
