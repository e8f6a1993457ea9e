"""Ready for a cluster: a pickled accel traced by a dask.distributed LocalCluster of two worker
processes, 4 M rays in chunks through dask.array.map_blocks, and by a multiprocessing pool, bit
for bit equal to the local trace (docs/python.md, "Many machines: Dask and multiprocessing")."""
import multiprocessing
import pickle

import numpy as np
import pytest

from module_support import bits, import_raycode

raycode = import_raycode()

SCENE = "proc:spheres:20000"
SIDE = 2000  # 2000 × 2000 primary rays: 4 M


@pytest.fixture(scope="module")
def traced():
    scene = raycode.Scene.load(SCENE)
    accel = raycode.build(scene)
    rays = raycode.generate_rays(scene, "primary", width=SIDE, height=SIDE)
    assert len(rays) == 4_000_000
    hits = accel.trace(rays)["hits"]
    assert (hits["prim"] != raycode.MISS).mean() > 0.2  # the scene is in view
    return accel, rays, hits


def test_dask_local_cluster_traces_bit_for_bit(traced):
    da = pytest.importorskip("dask.array")
    distributed = pytest.importorskip("dask.distributed")
    accel, rays, hits = traced

    def trace_block(block, accel):
        # Runs in a worker: rays (n, 8) float32 in, hits (n, 4) float32 (t, prim bits, u, v) out.
        out = accel.trace(block, threads=1)["hits"]
        return out.view(np.float32).reshape(len(block), 4)

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        remote = client.scatter(accel, broadcast=True)  # pickled once, unpickled per worker
        x = da.from_array(rays, chunks=(500_000, 8))
        y = x.map_blocks(trace_block, remote, dtype=np.float32, chunks=(500_000, 4))
        got = y.compute()
        assert len(client.scheduler_info()["workers"]) == 2
    assert bits(got).tobytes() == bits(hits.view(np.float32).reshape(-1, 4)).tobytes()


# multiprocessing's workers import this module and call these by name.
_worker_accel = None


def _init_worker(data):
    global _worker_accel
    _worker_accel = pickle.loads(data)


def _trace_chunk(rays):
    return _worker_accel.trace(rays, threads=1)["hits"]


def test_multiprocessing_pool_traces_bit_for_bit(traced):
    accel, rays, hits = traced
    part = rays[:400_000]
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(2, initializer=_init_worker, initargs=(pickle.dumps(accel),)) as pool:
        got = np.concatenate(pool.map(_trace_chunk, np.array_split(part, 4)))
    assert bits(got).tobytes() == bits(hits[:400_000]).tobytes()
