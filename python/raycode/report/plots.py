"""The plots of the page (matplotlib, Agg backend), drawn in parallel worker processes.

Each plot is a job (kind, scene, builder) whose PNG name follows from it; a worker draws it from
the results dict it inherited (fork) or was handed once (spawn), never from a copy per job. The
figures have fixed layouts (no layout engine: it redraws a figure to place it) and the direction
maps are images over one precomputed Mollweide grid (sphere.py)."""
from __future__ import annotations

import math
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import sphere
from .model import MAIN_RATE, Case, is_naive, is_reference, slug
from .numbers import dig, is_num
from .progress import progress
from .readings import BTO_IN, BTO_OUT, SHARES

SHARE_COLOURS = {"entered": "#2e7d32", "beside": "#9e9e9e", "behind": "#1565c0", "beyond": "#ef6c00"}
DPI = 100


def pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


@dataclass(frozen=True)
class Job:
    kind: str  # direction, builders, inside, naive, speed
    si: int
    bi: int  # -1 for a plot per scene



def _save(fig, out_dir: Path, name: str) -> str:
    rel = f"plots/{name}.png"
    tmp = out_dir / f"plots/.{name}.tmp.png"
    # The fastest zlib level: the PNGs are a little larger, their encoding several times cheaper.
    fig.savefig(tmp, dpi=DPI, pil_kwargs={"compress_level": 1})
    os.replace(tmp, out_dir / rel)
    pyplot().close(fig)
    return rel


def _bars(ax, labels, series, ylabel, colours=None, stacked=False):
    """Grouped (or stacked) bars: series = [(name, [value or None per label])]."""
    x = np.arange(len(labels))
    width = 0.8 / (1 if stacked else max(len(series), 1))
    bottom = np.zeros(len(labels))
    for j, (name, values) in enumerate(series):
        v = np.array([np.nan if y is None else y for y in values], dtype=float)
        colour = colours[j] if colours else None
        if stacked:
            ax.bar(x, np.nan_to_num(v), width, bottom=bottom, label=name, color=colour)
            bottom += np.nan_to_num(v)
        else:
            ax.bar(x - 0.4 + width * (j + 0.5), v, width, label=name, color=colour)
    ax.set_xticks(x, labels, rotation=30, ha="right", fontsize=8)
    ax.set_ylabel(ylabel, fontsize=9)
    ax.grid(True, axis="y", alpha=0.3)
    ax.set_axisbelow(True)


def _figure(width, height, rows=1, cols=1, bottom=0.28, top=0.86, wspace=0.25, hspace=0.6, **kw):
    plt = pyplot()
    fig, axes = plt.subplots(rows, cols, figsize=(width, height), squeeze=False, **kw)
    fig.subplots_adjust(left=0.07, right=0.98, bottom=bottom, top=top, wspace=wspace, hspace=hspace)
    return fig, axes.ravel()


def plot_direction(case: Case, out_dir):
    """One figure of every method's map on one colour scale. The maps are tiles of one image and
    the graticules, dots and marks one artist each: a figure costs the same few draws however
    many methods it has."""
    ms = [m for m in case.traversals if case.get(m, "direction", "dirs")
          and any(is_num(x) for x in case.get(m, "direction", "box_tests_per_oracle") or [])]
    if not ms:
        return None
    from matplotlib.collections import LineCollection

    plt = pyplot()
    vals = [x for m in ms for x in case.get(m, "direction", "box_tests_per_oracle") if is_num(x)]
    vmin, vmax = min(vals), max(vals)
    vmax = vmax if vmax > vmin else vmin + 1e-9
    cols = min(3, len(ms))
    rows = math.ceil(len(ms) / cols)
    # The axes' units are the map's (the ellipse is 4√2 wide, 2√2 high); a tile is a map with room
    # above it for its title, tiles in rows of `cols`, y downwards like the image's rows.
    ew, eh = 4 * sphere.SQRT2, 2 * sphere.SQRT2
    tw, th = ew * 1.06, eh * 1.28
    mh, mw = sphere.MAP_HEIGHT, sphere.MAP_WIDTH
    img = np.full((rows * round(mh * th / eh), cols * round(mw * tw / ew)), np.nan)
    ph, pw = img.shape[0] // rows, img.shape[1] // cols
    lines, outline = sphere.graticule()
    segs, dots, marks = [], [], {"best_dir": [], "worst_dir": []}
    fig = plt.figure(figsize=(4.4 * cols, 2.35 * rows + 1.1))
    ax = fig.add_axes([0.005, 0.9 / fig.get_figheight(), 0.99, 1 - 1.35 / fig.get_figheight()])
    for i, m in enumerate(ms):
        r, c = divmod(i, cols)
        y0, x0 = r * ph + (ph - mh) - 2, c * pw + (pw - mw) // 2
        img[y0:y0 + mh, x0:x0 + mw] = sphere.field(case.get(m, "direction", "dirs"),
                                                   case.get(m, "direction", "box_tests_per_oracle"))
        # The centre of the tile's map.
        cx, cy = c * tw + tw / 2, r * th + th - eh / 2 - 2 * th / ph
        shift = lambda x, y, cx=cx, cy=cy: np.column_stack([cx + np.asarray(x), cy - np.asarray(y)])  # noqa: E731
        segs += [shift(x, y) for x, y in lines]
        segs.append(shift(*outline))
        dots.append(shift(*sphere.project(case.get(m, "direction", "dirs"))))
        for key in marks:
            d = case.get(m, "direction", key)
            if d:
                marks[key].append(shift(*sphere.project([d])))
        ax.text(cx, r * th + (th - eh) / 2, m, ha="center", va="center", fontsize=10)
    image = ax.imshow(img, extent=(0, cols * tw, rows * th, 0), vmin=vmin, vmax=vmax, cmap="viridis",
                      interpolation="bilinear", aspect="equal")
    ax.add_collection(LineCollection(segs, colors="white", linewidths=0.4, alpha=0.35))
    dots = np.concatenate(dots)
    ax.scatter(dots[:, 0], dots[:, 1], s=3, c="white", linewidths=0)
    for key, marker, colour in (("best_dir", "o", "white"), ("worst_dir", "X", "red")):
        if marks[key]:
            p = np.concatenate(marks[key])
            ax.scatter(p[:, 0], p[:, 1], s=60, marker=marker, linewidths=1.5, edgecolors=colour,
                       facecolors="none" if marker == "o" else colour)
    ax.set_xlim(0, cols * tw)
    ax.set_ylim(rows * th, 0)
    ax.set_axis_off()
    cax = fig.add_axes([0.2, 0.42 / fig.get_figheight(), 0.6, 0.12 / fig.get_figheight()])
    cb = fig.colorbar(image, cax=cax, orientation="horizontal")
    cb.set_label("box tests / oracle (one scale for every method; ○ best, ✕ worst direction)", fontsize=9)
    fig.suptitle(f"Direction dependence: {case.title}", fontsize=11, y=1 - 0.12 / fig.get_figheight())
    return _save(fig, out_dir, f"direction-{case.slug}")


def plot_builders(data, si, out_dir):
    scene = data["scenes"][si]
    cs = [Case(data, si, bi) for bi in range(len(scene["builders"]))]
    ms = [m for m in data["methods"]
          if not is_reference(data["method_info"][m]) and any(m in c.builder["methods"] for c in cs)]
    fig, (a, b) = _figure(11, 3.8, 1, 2)
    _bars(a, ms, [(c.name, [c.get(m, *BTO_OUT) for m in ms]) for c in cs], "box tests / oracle (outside)")
    rates = [(c.name, [None if c.get(m, *MAIN_RATE) is None else c.get(m, *MAIN_RATE) * 1e-6 for m in ms]) for c in cs]
    _bars(b, ms, rates, "M rays/s (primary, all threads)")
    a.legend(fontsize=8)
    fig.suptitle(f"Builders: {scene['name']}", fontsize=11)
    return _save(fig, out_dir, f"builders-{slug(si, scene['name'])}")


def plot_outside_inside(case: Case, out_dir):
    ms = [m for m in case.traversals if case.get(m, "outside") is not None or case.get(m, "inside") is not None]
    if not ms:
        return None
    if len(ms) > 6:  # many methods: the two panels one above the other, full width
        fig, (a, b) = _figure(12, 7.6, 2, 1, bottom=0.12, top=0.9, hspace=0.55)
    else:
        fig, (a, b) = _figure(12, 3.9, 1, 2, gridspec_kw={"width_ratios": [1, 1.6]}, top=0.78)
    _bars(a, ms, [("outside", [case.get(m, *BTO_OUT) for m in ms]), ("inside", [case.get(m, *BTO_IN) for m in ms])],
          "box tests / oracle", colours=["#90a4ae", "#37474f"])
    a.legend(fontsize=8)
    labels = [f"{m} {w}" for m in ms for w in ("out", "in")]
    series = [(s, [case.get(m, w, "shares", s) for m in ms for w in ("outside", "inside")]) for s in SHARES]
    _bars(b, labels, series, "share of box tests", colours=[SHARE_COLOURS[s] for s in SHARES], stacked=True)
    b.legend(fontsize=8, ncols=4, loc="lower center", bbox_to_anchor=(0.5, 1.0))
    fig.suptitle(f"Outside vs inside: {case.title}", fontsize=11)
    return _save(fig, out_dir, f"inside-{case.slug}")


def plot_naive(case: Case, out_dir):
    ms = case.traversals
    if not case.of(is_naive):
        return None
    fig, axes = _figure(12, 3.6, 1, 3)
    colours = ["#c62828" if is_naive(case.info(m)) else "#1565c0" for m in ms]
    for ax, (key, ylabel, scale) in zip(axes, ((BTO_OUT, "box tests / oracle (outside)", 1),
                                               (("outside", "node_visits"), "node visits / ray (outside)", 1),
                                               (MAIN_RATE, "M rays/s (primary, all threads)", 1e-6))):
        _bars(ax, ms, [("", [None if case.get(m, *key) is None else case.get(m, *key) * scale for m in ms])], ylabel)
        for patch, colour in zip(ax.patches, colours):
            patch.set_color(colour)
    fig.suptitle(f"Naive traversal (red) against the others: {case.title}", fontsize=11)
    return _save(fig, out_dir, f"naive-{case.slug}")


def rate_columns(case_list):
    """The (kind, threads) columns of the speed table, in order of appearance, then GPU ones."""
    cpu, gpu = [], []
    for c in case_list:
        for m in c.methods:
            for kind, v in (c.get(m, "rays_per_s") or {}).items():
                if kind == "gpu":
                    keys = [("gpu",)] if is_num(v) else [("gpu", k) for k, x in (v or {}).items() if is_num(x)]
                    gpu += [k for k in keys if k not in gpu]
                elif isinstance(v, dict):
                    cpu += [(kind, t) for t in v if (kind, t) not in cpu]
    order = {k: i for i, k in enumerate(("primary", "diffuse"))}
    cpu.sort(key=lambda col: order.get(col[0], len(order)))
    gpu.sort(key=lambda col: order.get(col[-1], len(order)))
    return cpu + gpu


def column_label(col):
    if col[0] == "gpu":
        return "GPU" + (f" {col[1]}" if len(col) > 1 else "")
    return f"{col[0]}, " + ("1 thread" if col[1] == "1" else "all threads" if col[1] == "all" else f"{col[1]} threads")


def plot_speed(case: Case, out_dir, embree=None):
    """Rays/s per method and column; `embree`: Embree's rates {kind: {threads: x}} as a last group."""
    ms = [m for m in case.methods if case.get(m, "rays_per_s")]
    columns = rate_columns([case])
    if not ms or not columns:
        return None
    fig, (ax,) = _figure(11, 3.8)
    labels = ms + (["Embree"] if embree else [])
    series = []
    for col in columns:
        vals = [case.get(m, "rays_per_s", *col) for m in ms]
        if embree:
            vals.append(dig(embree, *col))
        series.append((column_label(col), [x * 1e-6 if is_num(x) else None for x in vals]))
    _bars(ax, labels, series, "M rays/s")
    ax.legend(fontsize=8)
    fig.suptitle(f"Speed: {case.title}", fontsize=11)
    return _save(fig, out_dir, f"speed-{case.slug}")


# --- the jobs ---------------------------------------------------------------------------------

_DATA: dict = {}
_EMBREE: list = []


def _init(data, embree):
    _DATA.clear()
    _DATA.update(data)
    _EMBREE[:] = embree


def _draw(job: Job, out_dir: str):
    out = Path(out_dir)
    if job.kind == "builders":
        return job, plot_builders(_DATA, job.si, out)
    case = Case(_DATA, job.si, job.bi)
    if job.kind == "speed":
        return job, plot_speed(case, out, _EMBREE[job.si] if _EMBREE else None)
    draw = {"direction": plot_direction, "inside": plot_outside_inside, "naive": plot_naive}[job.kind]
    return job, draw(case, out)


def jobs(data):
    """Every plot of the page, the slowest kind first (so that the workers finish together)."""
    per_case = [(si, bi) for si, s in enumerate(data["scenes"]) for bi in range(len(s["builders"]))]
    out = [Job("direction", si, bi) for si, bi in per_case]
    out += [Job("builders", si, -1) for si in range(len(data["scenes"]))]
    for kind in ("inside", "naive", "speed"):
        out += [Job(kind, si, bi) for si, bi in per_case]
    return out


def draw_all(data, out_dir: Path, embree_rates, workers: int) -> dict:
    """{Job: relative path or None} of every plot, drawn by `workers` processes (1: here)."""
    (out_dir / "plots").mkdir(exist_ok=True)
    todo = jobs(data)
    done = {}
    _init(data, embree_rates)
    pyplot()  # imported before the workers fork, so that none imports it again
    with progress(len(todo), "plots") as bar:
        if workers <= 1 or len(todo) <= 1:
            for j in todo:
                done[j] = _draw(j, str(out_dir))[1]
                bar.update(1)
            return done
        import multiprocessing as mp

        ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else None
        init = () if ctx is not None else (data, embree_rates)
        with ProcessPoolExecutor(max_workers=min(workers, len(todo)), mp_context=ctx,
                                 initializer=None if ctx is not None else _init, initargs=init) as pool:
            futures = [pool.submit(_draw, j, str(out_dir)) for j in todo]
            for f in as_completed(futures):
                j, rel = f.result()
                done[j] = rel
                bar.update(1)
    return done
