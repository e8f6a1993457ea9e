"""The CLI's .npy files as numpy sees them (docs/formats.md).

RAYCODE_BIN names the raycode binary.
"""
import io
import os
import subprocess

import numpy as np
import pytest

BIN = os.environ.get("RAYCODE_BIN", "build/release/bin/raycode")
SCENE = "proc:atrium"
HIT_DTYPE = np.dtype([("t", "<f4"), ("prim", "<u4"), ("u", "<f4"), ("v", "<f4")])


def run(*args, ok=True):
    r = subprocess.run([BIN, *map(str, args)], capture_output=True, text=True)
    if ok:
        assert r.returncode == 0, r.stderr
    return r


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("formats")
    rays, hits = d / "rays.npy", d / "hits.npy"
    run("rays", SCENE, "--kind", "primary", "--width", 48, "--height", 32, "--out", rays)
    run("trace", "--scene", SCENE, "--rays", rays, "--repeat", 1, "--out", hits)
    return d, rays, hits


def test_rays_file(files):
    _, rays, _ = files
    r = np.load(rays)
    assert r.dtype == np.float32 and r.shape == (48 * 32, 8) and r.flags.c_contiguous
    assert np.all(np.isfinite(r[:, :7]))
    assert np.all(r[:, 3] <= r[:, 7])
    assert np.all(np.linalg.norm(r[:, 4:7], axis=1) > 0)


def test_hits_file(files):
    _, rays, hits = files
    h = np.load(hits)
    assert h.dtype == HIT_DTYPE and h.shape == (48 * 32,)
    miss = h["prim"] == 0xFFFFFFFF
    assert np.all(np.isinf(h["t"][miss]))
    assert np.all(np.isfinite(h["t"][~miss])) and (~miss).sum() > 0
    # The header is byte for byte what numpy itself writes for the same array.
    buf = io.BytesIO()
    np.save(buf, h)
    assert buf.getvalue() == hits.read_bytes()
    buf = io.BytesIO()
    np.save(buf, np.load(rays))
    assert buf.getvalue() == rays.read_bytes()


def test_numpy_written_rays_are_accepted(files):
    d, rays, hits = files
    r = np.load(rays)
    mine = d / "numpy_rays.npy"
    np.save(mine, np.ascontiguousarray(r[::-1]))  # reversed order: a different, numpy-written file
    out = d / "numpy_hits.npy"
    run("trace", "--scene", SCENE, "--rays", mine, "--repeat", 1, "--out", out)
    h, h0 = np.load(out), np.load(hits)
    assert np.array_equal(h.view(np.uint8), h0[::-1].copy().view(np.uint8))


@pytest.mark.parametrize(
    "array,word",
    [
        (lambda r: r.astype(np.float64), "dtype"),
        (lambda r: np.where(np.isfinite(r), r, 0).astype(np.int32), "dtype"),
        (lambda r: np.ascontiguousarray(r[:, :7]), "shape"),
        (lambda r: np.asfortranarray(r), "Fortran"),
    ],
)
def test_bad_rays_are_rejected(files, array, word):
    d, rays, _ = files
    bad = d / "bad.npy"
    np.save(bad, array(np.load(rays)))
    r = run("trace", "--scene", SCENE, "--rays", bad, ok=False)
    assert r.returncode != 0
    assert r.stderr.startswith("raycode: error:") and r.stderr.count("\n") == 1, r.stderr
    assert word in r.stderr
