"""The ratio tables of a run (Markdown): per ray set each method against the baseline method and
against Embree, the fastest raycode method against Embree, and each builder, instruction set or
binary against the first (the old binary with --against). Every ratio is
raycode._ratio.paired_ratio of two series of the same run.

Embree's baseline is the faster (lower median time) of its default and HIGH-quality builds in
each ray set (issue 19: the build a user would pick); its robust build is a row like any other."""
from __future__ import annotations

from typing import Iterable

import numpy as np

from .._ratio import MIN_PAIRS, paired_ratio
from ._record import KEY_FIELDS, values

#: The ids of `raycode bench`'s Embree rows (cli/cmd_bench.cpp), and the two its baseline is
#: the faster of.
EMBREE_ROWS = ("embree-default", "embree-high", "embree-robust")
EMBREE_BASELINE = ("embree-default", "embree-high")
#: The column heading of the Embree baseline.
EMBREE = "Embree (faster of default, high)"
#: The fields a method table is grouped by, and the ones compared value against value.
SET_FIELDS = tuple(f for f in KEY_FIELDS if f != "method")
COMPARED = ("binary", "builder", "isa")


def is_embree(method: str) -> bool:
    return method in EMBREE_ROWS


def embree_baseline(by_method: dict[str, dict]) -> dict | None:
    """The Embree series a set's methods are compared with: the faster of its default and HIGH
    builds by median time (either alone when the other is missing; None without both)."""
    rows = [by_method[m] for m in EMBREE_BASELINE if m in by_method]
    return min(rows, key=lambda s: float(np.median(s["seconds"]))) if rows else None


def _ratio(a: dict, b: dict):
    return paired_ratio(a["seconds"], b["seconds"])


def mrays(s: dict) -> float:
    return s["rays"] / float(np.median(s["seconds"])) * 1e-6


def cell(r) -> str:
    return f"{r.ratio:.3f} [{r.lo:.3f}, {r.hi:.3f}] {r.verdict}"


def _scene_label(scene: str) -> str:
    name = scene.rsplit("/", 1)[-1]
    for ext in (".gz", ".obj", ".ply", ".rcb"):
        name = name.removesuffix(ext)
    return name


def _set_title(s: dict, shown: Iterable[str]) -> str:
    return ", ".join(_scene_label(s[f]) if f == "scene" else
                     f"{f} {s[f]}" if f in ("binary", "isa") else str(s[f]) for f in shown)


def _varying(series: list[dict], fields: Iterable[str]) -> list[str]:
    """The fields worth naming in a title: scene, builder, kind and threads always, binary and
    isa only when the run has more than one."""
    always = ("scene", "builder", "kind", "threads")
    return [f for f in fields if f in always or len(values(series, f)) > 1]


def _groups(series: list[dict], fields: tuple[str, ...]) -> dict[tuple, list[dict]]:
    out: dict[tuple, list[dict]] = {}
    for s in series:
        out.setdefault(tuple(s[f] for f in fields), []).append(s)
    return out


def method_tables(run: dict, baseline: str | None = None) -> str:
    """Per ray set: each method's Mrays/s (rays over the median time), its speed over the
    baseline method and over Embree (when the set has Embree rows), and its counters."""
    series = run["series"]
    baseline = baseline or run["settings"].get("baseline") or "stack-dist"
    rounds = len(run["rounds"])
    shown = _varying(series, SET_FIELDS)
    out = []
    for _, rows in _groups(series, SET_FIELDS).items():
        by_method = {s["method"]: s for s in rows}
        base = by_method.get(baseline)
        embree = embree_baseline(by_method)
        counters = any(s.get("counters") for s in rows)
        first = rows[0]
        threads = "thread" if first["threads"] == 1 else "threads"
        out.append(f"\n### {_set_title(first, shown)} {threads} ({first['rays']} rays, "
                   f"{rounds} rounds)\n")
        head = ["method", "Mrays/s"]
        if base:
            head.append(f"× {baseline} [95%]")
        if embree:
            head.append(f"× {embree['method']} [95%]")
        if counters:
            head += ["box tests", "box / oracle"]
        out.append("| " + " | ".join(head) + " |")
        out.append("|" + "---|" * len(head))
        for s in rows:
            line = [s["method"], f"{mrays(s):.3f}"]
            if base:
                line.append("-" if s is base else cell(_ratio(s, base)))
            if embree:
                line.append("-" if s is embree else cell(_ratio(s, embree)))
            if counters:
                c = s.get("counters") or {}
                orc = c.get("box_tests_per_oracle")
                line += [f"{c['box_tests']:.1f}" if "box_tests" in c else "-",
                         f"{orc:.3f}" if orc is not None else "-"]
            out.append("| " + " | ".join(line) + " |")
    return "\n".join(out) + "\n"


def embree_table(run: dict) -> str:
    """One row per ray set: the fastest raycode method (lowest median time) over the Embree
    baseline, with the baseline's build named. Empty without Embree rows."""
    out = []
    shown = _varying(run["series"], SET_FIELDS)
    for _, rows in _groups(run["series"], SET_FIELDS).items():
        by_method = {s["method"]: s for s in rows}
        embree = embree_baseline(by_method)
        ours = [s for s in rows if not is_embree(s["method"])]
        if not embree or not ours:
            continue
        best = min(ours, key=lambda s: float(np.median(s["seconds"])))
        if not out:
            out.append(f"\n### Fastest raycode method × {EMBREE} ({len(run['rounds'])} rounds)\n")
            out.append("| set | fastest method | Mrays/s | Embree build | Mrays/s | × Embree [95%] |")
            out.append("|---|---|---|---|---|---|")
        out.append(f"| {_set_title(best, shown)} | {best['method']} | {mrays(best):.3f} | "
                   f"{embree['method']} | {mrays(embree):.3f} | {cell(_ratio(best, embree))} |")
    return "\n".join(out) + ("\n" if out else "")


def compare_tables(run: dict) -> str:
    """For each of binary, builder and isa with more than one value in the run: every series
    against the same series with the reference value (the first, or settings.reference)."""
    series = run["series"]
    out = []
    for field in COMPARED:
        vals = values(series, field)
        if len(vals) < 2:
            continue
        ref = run["settings"].get("reference", {}).get(field, vals[0])
        others = tuple(f for f in KEY_FIELDS if f != field)
        shown = [f for f in _varying(series, others) if f != "method"] + ["method"]
        for val in (v for v in vals if v != ref):
            out.append(f"\n### {field} {val} × {field} {ref} ({len(run['rounds'])} rounds)\n")
            head = [*shown, f"Mrays/s {ref}", f"Mrays/s {val}", f"× {ref} [95%]"]
            out.append("| " + " | ".join(head) + " |")
            out.append("|" + "---|" * len(head))
            ratios = []
            for _, rows in _groups(series, others).items():
                by = {s[field]: s for s in rows}
                if ref not in by or val not in by:
                    continue
                r = _ratio(by[val], by[ref])
                ratios.append(r.ratio)
                s = by[val]
                label = [_scene_label(s[f]) if f == "scene" else str(s[f]) for f in shown]
                out.append("| " + " | ".join([*label, f"{mrays(by[ref]):.3f}", f"{mrays(s):.3f}",
                                             cell(r)]) + " |")
            if ratios:
                geo = float(np.exp(np.mean(np.log(ratios))))
                out.append(f"\ngeometric mean of the {len(ratios)} ratios: {geo:.3f}\n")
    return "\n".join(out) + ("\n" if out else "")


def header(run: dict) -> str:
    m = run["machine"]
    load = m.get("load_average")
    end = m.get("load_average_end")
    fmt_load = lambda x: ", ".join(f"{v:.2f}" for v in x) if x else "?"
    return (f"# {run['name']} ({run['mode']}, {run['date']})\n\n"
            f"Machine: {m['cpu']}, {m['cores']} cores; load average {fmt_load(load)} at the "
            f"start, {fmt_load(end)} at the end. raycode commit: {run['raycode'].get('commit')}. "
            f"Ratios: speed of the row over the column's series, median of the per-round ratios "
            f"with its 95% bootstrap interval (raycode._ratio); a verdict needs {MIN_PAIRS} rounds "
            f"(fewer: within noise by rule).\n")


def tables(run: dict, baseline: str | None = None) -> str:
    if run["mode"] == "peers":
        from ._peer_tables import peer_tables
        return header(run) + peer_tables(run)
    return header(run) + method_tables(run, baseline) + embree_table(run) + compare_tables(run)
