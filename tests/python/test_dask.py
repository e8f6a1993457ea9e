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
SIDE = 2000  # 2000 × 2000 rays: 4 M
CHUNK = 500_000


def pinhole_rays(index, lo, hi):
    """Rays (n, 8) float32 of pixels `index` (int64) of a SIDE × SIDE view down the z axis onto
    the box [lo, hi]: a pure function of its arguments, so a worker makes the rays of its chunk
    with the same bits as the local ones."""
    u = (index % SIDE + 0.5) / SIDE
    v = (index // SIDE + 0.5) / SIDE
    eye = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, hi[2] + 2 * (hi[2] - lo[2])])
    target = np.stack([lo[0] + (hi[0] - lo[0]) * u, lo[1] + (hi[1] - lo[1]) * v,
                       np.full(len(index), (lo[2] + hi[2]) / 2)], axis=1)
    rays = np.empty((len(index), 8), np.float32)
    rays[:, 0:3] = eye
    rays[:, 3] = 0
    rays[:, 4:7] = target - eye
    rays[:, 7] = np.inf
    return rays


@pytest.fixture(scope="module")
def traced():
    scene = raycode.Scene.load(SCENE)
    accel = raycode.build(scene)
    bounds = scene.bounds.astype(np.float64)
    rays = pinhole_rays(np.arange(SIDE * SIDE, dtype=np.int64), *bounds)
    hits = accel.trace(rays)["hits"]
    assert (hits["prim"] != raycode.MISS).mean() > 0.2  # the scene is in view
    return accel, bounds, rays, hits


def test_dask_local_cluster_traces_bit_for_bit(traced):
    da = pytest.importorskip("dask.array")
    distributed = pytest.importorskip("dask.distributed")
    accel, bounds, _, hits = traced
    make_rays = pinhole_rays  # shipped by value with trace_block (workers need not import tests)

    def trace_block(index, accel, lo, hi):
        # Runs in a worker: the chunk's pixel indices in, hits (n, 4) float32 (t, prim bits,
        # u, v) out; the rays are made there, so only indices and hits cross the wire.
        out = accel.trace(make_rays(index, lo, hi), threads=1)["hits"]
        return out.view(np.float32).reshape(len(index), 4)

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        remote = client.scatter(accel, broadcast=True)  # pickled once, unpickled per worker
        index = da.arange(SIDE * SIDE, chunks=CHUNK, dtype=np.int64)
        y = index.map_blocks(trace_block, remote, bounds[0], bounds[1], new_axis=1,
                             chunks=(CHUNK, 4), dtype=np.float32)
        assert y.numblocks == (8, 1)
        got = y.compute()
        assert len(client.scheduler_info()["workers"]) == 2
    assert got.shape == (SIDE * SIDE, 4)
    assert bits(got).tobytes() == bits(hits.view(np.float32).reshape(-1, 4)).tobytes()


# multiprocessing's workers import this module and call these by name.
_worker_accel = None


def _init_worker(data):
    global _worker_accel
    _worker_accel = pickle.loads(data)


def _trace_chunk(rays):
    return _worker_accel.trace(rays, threads=1)["hits"]


def test_multiprocessing_pool_traces_bit_for_bit(traced):
    accel, _, rays, hits = traced
    part = rays[:400_000]
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(2, initializer=_init_worker, initargs=(pickle.dumps(accel),)) as pool:
        got = np.concatenate(pool.map(_trace_chunk, np.array_split(part, 4)))
    assert bits(got).tobytes() == bits(hits[:400_000]).tobytes()
