"""Sweeps on a Dask cluster: a real scheduler and two worker processes started here, run from a
temporary folder, forbidden to open anything under the repository's worlds/ (the preload
test/helpers/dask_guard.py). Their records are the local pool's, but wall_time, and a worker
killed mid-sweep loses no run."""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from distributed import Client

import sim_node
from pronav_bench import barn
from pronav_bench.cluster import ClusterError
from pronav_bench.engine_perf import WORLDS_DIR
from pronav_bench.runner import RunRecord, run_bench
from pronav_bench.suites import (
    Case,
    barn_suite,
    dynabarn_suite,
    fleet_suite,
    paper_suite,
    random_world,
)
from pronav_bench.tuning import candidates
from pronav_ros.cli import main

GUARD = Path(__file__).resolve().parents[1] / "helpers" / "dask_guard.py"
START_TIMEOUT = 60.0  # s for the scheduler and workers to come up


@dataclass
class Cluster:
    """A scheduler of ours and the worker processes started for it, by name."""

    address: str
    home: Path
    env: dict[str, str]
    workers: dict[str, subprocess.Popen[bytes]] = field(default_factory=dict)

    def start_worker(self, name: str, **env: str) -> subprocess.Popen[bytes]:
        """A single-threaded `dask worker` process, in the cluster's folder, under the guard,
        with `env` added to its environment."""
        worker = _dask(
            [
                "worker",
                self.address,
                "--no-nanny",  # one process: its SIGKILL is the worker's death
                "--nthreads",
                "1",
                "--name",
                name,
                "--no-dashboard",
                "--local-directory",
                str(self.home / name),
                "--preload",
                str(GUARD),
            ],
            self.home,
            {**self.env, **env},
            self.home / f"{name}.log",
        )
        self.workers[name] = worker
        return worker


def worker_address(client: Client, name: str) -> str:
    """The address of the worker `name` once it has joined the scheduler."""
    deadline = time.monotonic() + START_TIMEOUT
    while time.monotonic() < deadline:
        for address, info in client.scheduler_info(n_workers=-1)["workers"].items():
            if info["name"] == name:
                return str(address)
        time.sleep(0.1)
    raise TimeoutError(f"worker {name} did not join in {START_TIMEOUT:g} s")


def _dask(args: list[str], cwd: Path, env: dict[str, str], log: Path) -> subprocess.Popen[bytes]:
    with log.open("wb") as out:
        return subprocess.Popen(
            [sys.executable, "-m", "dask", *args],
            cwd=cwd,
            env=env,
            stdout=out,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
        )


def _stop(processes: list[subprocess.Popen[bytes]]) -> None:
    """SIGTERM to every process still running, then SIGKILL to any left after 10 s."""
    for process in processes:
        if process.poll() is None:
            process.send_signal(signal.SIGTERM)
    for process in processes:
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


@pytest.fixture(scope="module")
def cluster(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Cluster]:
    """`dask scheduler` on a free loopback port and two workers, w0 and w1, run from a
    temporary folder that is not the repository."""
    home = tmp_path_factory.mktemp("cluster")
    env = {**os.environ, "PRONAV_FORBIDDEN": str(WORLDS_DIR.resolve())}
    scheduler_file = home / "scheduler.json"
    scheduler = _dask(
        [
            "scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            "0",
            "--no-dashboard",
            "--scheduler-file",
            str(scheduler_file),
        ],
        home,
        env,
        home / "scheduler.log",
    )
    cluster = None
    try:
        deadline = time.monotonic() + START_TIMEOUT
        while not scheduler_file.is_file() and time.monotonic() < deadline:
            assert scheduler.poll() is None, (home / "scheduler.log").read_text()
            time.sleep(0.1)
        time.sleep(0.2)  # the file is written whole before it is read
        cluster = Cluster(json.loads(scheduler_file.read_text())["address"], home, env)
        for name in ("w0", "w1"):
            cluster.start_worker(name)
        with Client(cluster.address, timeout=START_TIMEOUT) as client:
            client.wait_for_workers(2, timeout=START_TIMEOUT)
        yield cluster
    finally:
        _stop(list(cluster.workers.values()) if cluster else [])  # before their scheduler
        _stop([scheduler])


def without_wall_time(value: Any) -> Any:
    """The JSON value with every *wall_time field left out."""
    if isinstance(value, dict):
        return {k: without_wall_time(v) for k, v in value.items() if "wall_time" not in k}
    if isinstance(value, list):
        return [without_wall_time(v) for v in value]
    return value


def test_dask_takes_no_worker_count_for_a_scheduler_nor_runs_perf(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["bench", "--suite", "paper", "--dask", "tcp://127.0.0.1:1", "--workers", "2"]) == 2
    assert "the cluster's workers run" in capsys.readouterr().err
    assert main(["bench", "--perf", "--dask", "local"]) == 2
    assert "not --perf" in capsys.readouterr().err


def test_the_workers_may_not_open_the_repositorys_world_files(cluster: Cluster) -> None:
    with Client(cluster.address) as client:
        error = client.submit(barn.grids, pure=False).exception(timeout=START_TIMEOUT)
    assert isinstance(error, PermissionError) and "grids.npz" in str(error)


def test_a_paper_suite_swept_on_a_dask_cluster_writes_the_json_of_a_local_sweep(
    cluster: Cluster, tmp_path: Path
) -> None:
    sweep = ["bench", "--suite", "paper", "--limit", "3", "--controller", "pure-pursuit", "dwa"]
    local, remote = tmp_path / "local.json", tmp_path / "dask.json"
    assert main([*sweep, "--workers", "2", "--json", str(local), "--no-progress"]) == 0
    assert main([*sweep, "--dask", cluster.address, "--json", str(remote), "--no-progress"]) == 0
    local_document, dask_document = json.loads(local.read_text()), json.loads(remote.read_text())
    assert len(dask_document["runs"]) == 6 and dask_document["workers"] == 2
    assert not any(run["error"] for run in dask_document["runs"])
    assert without_wall_time(dask_document) == without_wall_time(local_document)


def test_tuning_candidates_run_on_the_cluster_as_they_run_here(cluster: Cluster) -> None:
    factories = candidates("potential-field", {"influence": 1.0})  # closures, sent by value
    names = list(factories)[1:3]
    world = dataclasses.replace(random_world("forest", 0.12, seed=0), timeout=8.0)
    cases = [Case("forest", world)]
    local = run_bench(cases, names, workers=1, progress=False, factories=factories)
    with Client(cluster.address) as client:
        remote = run_bench(cases, names, client=client, progress=False, factories=factories)
    assert [r.controller for r in remote] == names
    assert remote[0].path_length != remote[1].path_length  # two configurations, two paths
    assert without_wall_time([r.as_json() for r in remote]) == without_wall_time(
        [r.as_json() for r in local]
    )


def test_a_worker_with_other_code_stops_the_sweep_before_it_starts(
    cluster: Cluster, tmp_path: Path
) -> None:
    other = tmp_path / "other"
    shutil.copytree(Path(sim_node.__path__[0]), other / "sim_node")
    with (other / "sim_node" / "engine.py").open("a") as engine:
        engine.write("# an edit on one machine\n")
    stale = cluster.start_worker("stale", PYTHONPATH=str(other))
    try:
        with Client(cluster.address) as client:
            address = worker_address(client, "stale")
            with pytest.raises(ClusterError, match=f"worker {address} runs other code"):
                run_bench(paper_suite()[1:2], ["dwa"], client=client, progress=False)
    finally:
        _stop([stale])


def test_a_worker_killed_mid_sweep_loses_no_run(cluster: Cluster) -> None:
    cases = [*barn_suite([0]), *dynabarn_suite([0]), *fleet_suite(0, per_kind=1)[:1]]
    controllers = ["pronav", "dwa"]
    local = run_bench(cases, controllers, workers=2, progress=False)
    doomed = cluster.start_worker("w2")  # the one to kill; w0 and w1 stay for other tests
    held: list[str] = []  # the runs w2 held when it was killed
    with Client(cluster.address) as client:
        address = worker_address(client, "w2")

        def kill_w2_once_it_holds_a_run(record: RunRecord) -> None:
            keys = client.processing().get(address, ())
            if not held and keys:
                doomed.send_signal(signal.SIGKILL)
                held.extend(str(key) for key in keys)

        remote = run_bench(
            cases, controllers, client=client, progress=False, on_record=kill_w2_once_it_holds_a_run
        )
        survivors = {
            info["name"] for info in client.scheduler_info(n_workers=-1)["workers"].values()
        }
    assert held, "w2 held no run whenever a record came in"
    assert doomed.wait(timeout=10) == -signal.SIGKILL and survivors == {"w0", "w1"}
    assert [len(record.robots) for record in remote[:3]] == [1, 1, 2]
    assert not any(record.error for record in remote)
    assert without_wall_time([r.as_json() for r in remote]) == without_wall_time(
        [r.as_json() for r in local]
    )
    for here, there in zip(local, remote, strict=True):  # the plots' paths too
        assert np.array_equal(here.path, there.path)
        assert all(map(np.array_equal, here.robot_paths, there.robot_paths))
