"""The process pool of the campaigns (``lauv campaign``'s table and its Monte Carlo, ``--seeds``):
one function applied to independent jobs, in this process, a ``concurrent.futures`` process pool or
Dask distributed."""
from __future__ import annotations


def run_pool(fn, todo: list, keep, workers: int = 1, dask: str | None = None,
             dask_local: bool = False) -> None:
    """``keep(fn(item))`` for every item of ``todo``, in completion order: in this process
    (``workers`` <= 1), in a ``concurrent.futures`` process pool of ``workers`` processes, or on
    Dask (``dask_local``: a LocalCluster on 127.0.0.1; ``dask``: an existing scheduler's address).
    ``fn`` and the items must be picklable (module-level function, plain data)."""
    if not todo:
        return
    if dask or dask_local:
        _execute_dask(fn, todo, keep, workers, dask)
    elif workers <= 1:
        for j in todo:
            keep(fn(j))
    else:
        from concurrent.futures import ProcessPoolExecutor, as_completed

        with ProcessPoolExecutor(max_workers=workers) as pool:
            for fut in as_completed([pool.submit(fn, j) for j in todo]):
                keep(fut.result())


def _execute_dask(fn, todo: list, keep, workers: int, address: str | None) -> None:
    from distributed import Client, LocalCluster, as_completed

    cluster = None
    if address is None:
        cluster = LocalCluster(n_workers=max(1, workers), threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None)
        address = cluster.scheduler_address
    try:
        with Client(address) as client:
            futs = client.map(fn, todo, pure=False)
            for fut in as_completed(futs):
                keep(fut.result())
    finally:
        if cluster is not None:
            cluster.close()
