"""A real Dask scheduler with two worker processes on 127.0.0.1, shared by the study tests."""

from __future__ import annotations

import os

import pytest

#: This process's BLAS thread settings as numpy was loaded with them (read at collection, before
#: any test starts a cluster: distributed's nanny rewrites os.environ of the starting process).
_BLAS_ENV = {
    v: os.environ.get(v, str(os.cpu_count() or 1))
    for v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
}


@pytest.fixture(scope="package")
def dask_connection():
    """A LocalCluster (processes=True, two single-thread workers, dashboard on a free port)
    and a client; shut down after the tests whatever happens."""
    from distributed import Client, LocalCluster

    from kcdesign.study.run import Connection, _environment_kept

    with _environment_kept():
        cluster = LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address="127.0.0.1:0",  # None: the default :8787 on every interface
            worker_dashboard_address=None,
            # BLAS on as many threads as in this process (Dask's nanny would set 1): the layout
            # refinement's path depends on it, and the tests compare with runs made here
            env={"NUMBA_NUM_THREADS": "1"} | _BLAS_ENV,
        )
    client = Client(cluster)
    try:
        yield Connection(client, None, cluster.scheduler_address)
    finally:
        client.close()
        cluster.close()
