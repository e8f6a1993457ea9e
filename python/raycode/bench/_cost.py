"""The cost model of docs/wide.md, fitted to a saved `cli` run: per ray,

    ns/ray = c_simd × SIMD box tests + c_box × scalar box tests + c_tri × triangle tests,

where a wide method's SIMD box tests are its node visits (one SIMD test covers a node's N
boxes), a binary method's scalar box tests are its box tests, and ns/ray is the series' median
time over its rays. The constants are the least-squares fit over every series of the run with
counters, on one thread count; each method's distance from the model is measured / model per
ray set (median and range)."""
from __future__ import annotations

import numpy as np


def _terms(s: dict) -> tuple[float, float, float]:
    c = s["counters"]
    wide = s["method"].startswith("wide")
    return (c["node_visits"] if wide else 0.0, 0.0 if wide else c["box_tests"], c["tri_tests"])


def fit(run: dict, threads: int = 1) -> tuple[np.ndarray, list[tuple[str, float, float, float]]]:
    """The constants (c_simd, c_box, c_tri) in ns and, per method, (id, median, min, max) of
    measured / model. A term no series has gets the constant 0."""
    rows = [s for s in run["series"] if s.get("counters") and s["threads"] == threads]
    if not rows:
        raise SystemExit(f"raycode.bench cost: no series with counters on {threads} thread(s)")
    x = np.array([_terms(s) for s in rows])
    y = np.array([float(np.median(s["seconds"])) * 1e9 / s["rays"] for s in rows])
    used = x.any(axis=0)
    coef = np.zeros(3)
    coef[used], *_ = np.linalg.lstsq(x[:, used], y, rcond=None)
    ratio = y / (x @ coef)
    methods = []
    for m in dict.fromkeys(s["method"] for s in rows):
        q = ratio[[i for i, s in enumerate(rows) if s["method"] == m]]
        methods.append((m, float(np.median(q)), float(q.min()), float(q.max())))
    return coef, methods


def table(run: dict, threads: int = 1) -> str:
    coef, methods = fit(run, threads)
    out = [f"ns/ray = {coef[0]:.2f} × SIMD box tests + {coef[1]:.2f} × scalar box tests + "
           f"{coef[2]:.2f} × triangle tests ({threads} thread(s), least squares)\n",
           "| method | measured / model, median | range over the ray sets |", "|---|---|---|"]
    out += [f"| {m} | {med:.2f} | {lo:.2f}–{hi:.2f} |" for m, med, lo, hi in methods]
    return "\n".join(out) + "\n"
