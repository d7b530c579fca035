"""A sweep of problems × seeds on a dask.distributed LocalCluster of 2 worker processes gives
exactly the serial sweep's results (problems sent by path and by TOML text)."""

import pytest

distributed = pytest.importorskip(
    "distributed", reason="dask.distributed is not installed (pip install dask distributed)"
)

import stamp  # noqa: E402
from conftest import MINIMAL, OFFICE1, without_measured  # noqa: E402

SEEDS = range(1, 5)
ITERATIONS = 1000


def test_a_local_cluster_sweep_equals_the_serial_sweep():
    problems = [
        stamp.Problem.load(OFFICE1),  # sent as its path
        stamp.Problem.from_toml(MINIMAL.read_text()),  # sent as its text
    ]
    serial = [p.solve(seed=s, iterations=ITERATIONS) for p in problems for s in SEEDS]
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        futures = [
            client.submit(p.solve, seed=s, iterations=ITERATIONS, pure=False)
            for p in problems
            for s in SEEDS
        ]
        runs = client.gather(futures)
        workers = client.run(lambda: __import__("os").getpid())
    assert len(set(workers.values())) == 2
    assert all(isinstance(r, stamp.Run) for r in runs)
    assert [without_measured(r.to_json()) for r in runs] == [
        without_measured(r.to_json()) for r in serial
    ]
