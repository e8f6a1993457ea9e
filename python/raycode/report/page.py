"""The page: DIR/index.html from results.json, the findings and the plots, rendered by the Jinja2
template page.html.j2 with page.css (both package data; autoescape on). build() is the whole
job of `python -m raycode.report DIR`."""
from __future__ import annotations

import json
import os
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from markupsafe import Markup

from .findings import compute_findings, embree_rates, findings_document
from .model import MAIN_RATE, Case, Derived, cases, is_reference
from .numbers import FINDINGS_FILE, Num, is_num, json_path
from .plots import Job, column_label, draw_all, rate_columns
from .readings import (BTO_IN, BTO_OUT, SHARES, reading_builders, reading_direction,
                       reading_naive, reading_outside_inside, reading_pictures, reading_speed)
from .schema import load_results

SECTIONS = [
    ("direction", "1. Direction dependence"),
    ("builders", "2. BVH vs SBVH"),
    ("outside-inside", "3. Outside vs inside"),
    ("naive", "4. Naive traversal"),
    ("speed", "5. Speed and cost"),
    ("pictures", "6. Pictures"),
]

WHAT = {
    "direction": "Parallel rays through the scene from each sampled direction (a Fibonacci sphere and the octant "
    "diagonals); colour = box tests per oracle (1 is optimal: the oracle is the least number of boxes any correct "
    "closest-hit traversal tests). The sphere maps are equal-area (Mollweide; longitude atan2(x, z), latitude "
    "asin(y)), interpolated between the sampled directions (white dots). Spread = worst ÷ best direction.",
    "builders": "The same methods on the trees of each builder: tree statistics and layout bytes, box tests per "
    "oracle (outside rays) and rays/s. The oracle is computed on each tree, so box tests per oracle compare methods "
    "on one tree; the readings compare the builders by box tests per ray and by paired ratios of the interleaved "
    "timings (rays/s with a 95% interval: wins, loses or within noise).",
    "outside-inside": "Primary rays from the outside camera against rays from the inside points (all points "
    "together, then per point). Every box test is entered (the ray's [tmin, tmax] meets the box), beside (the ray's "
    "line misses it), behind (the box lies wholly before tmin: behind the origin) or beyond (it starts past the "
    "closest hit). The thesis: from inside, subtrees behind the camera get culled fast, and the stackless methods, "
    "which test their own boxes, profit.",
    "naive": "The naive child orders (child 0 first, a random child first) against the ordered methods: box tests "
    "per oracle and node visits (outside rays) and rays/s.",
    "speed": "Rays per second of the timed (non-counting) runs, 1 thread and all threads, primary and diffuse rays, "
    "and the GPU where one was used, with Embree on the same rays where raycode is built with it; the bytes of each "
    "method's layout and the build time. Every speed comparison is a paired ratio of interleaved rounds "
    "(A B A B …) with its 95% bootstrap interval.",
    "pictures": "The shaded picture and one heat map per method (the heat quantity per pixel, every map on the same "
    "scale; the legend is in each image).",
}


@dataclass(frozen=True)
class Code:
    """Text shown as code."""

    text: str

    def __html__(self):
        return Markup("<code>{}</code>").format(self.text)


@dataclass(frozen=True)
class Verdict:
    text: str

    def __html__(self):
        return Markup('<span class="verdict-{}">{}</span>').format(self.text.replace(" ", "-"), self.text)


def table(header, rows, css=None):
    """rows: [[str, Num or None]]; css: a class per row (or None)."""
    return {"kind": "table", "header": header,
            "rows": [{"cells": r, "css": (css or [None] * len(rows))[i]} for i, r in enumerate(rows)]}


def figure(rel, caption, caption_parts=None):
    return {"kind": "figure", "src": rel, "caption": caption, "caption_parts": caption_parts}


def para(parts, css=None):
    return {"kind": "p", "parts": parts, "css": css}


def h3(text):
    return {"kind": "h3", "text": text}


def reading(sentences):
    return {"kind": "reading", "sentences": sentences}


def header(data):
    scenes = []
    for si, s in enumerate(data["scenes"]):
        scenes += ([", "] if si else []) + [Code(s["name"]), " (", Num(json_path("scenes", si, "triangles"),
                                                                         s.get("triangles")), " triangles)"]
    gpu = data.get("gpu") or ("none: " + data["gpu_unavailable"] if data.get("gpu_unavailable") else "none")
    embree = data.get("embree")
    rows = [
        ("scenes", scenes),
        ("device", [data.get("device") or "n/a", ", ", Num("threads_all", data.get("threads_all")), " threads"]),
        ("GPU", [gpu]),
        ("Embree", [f"{embree['id']} ({embree['config']})" if embree else
                    "not built in: " + (data.get("embree_unavailable") or "no reason given")]),
        ("generated", [data.get("generated") or "n/a"]),
        ("command", [Code(data.get("command") or "n/a")]),
        ("mode", ["quick (small sizes: a smoke run, not a measurement)" if data.get("quick") else "full"]),
        ("methods", [x for i, m in enumerate(data["methods"]) for x in
                     ([", "] if i else []) + [Code(m), f" ({data['method_info'][m]['family']})"]]),
    ]
    settings = data.get("settings") or {}
    if settings:
        rows.append(("settings", [x for i, (k, v) in enumerate(settings.items()) for x in
                                  ([", "] if i else []) + [f"{k} = ", Num(json_path("settings", k), v) if is_num(v)
                                                           else (v if v is not None else "n/a")]]))
    points = [f"{s['name']}: {p.get('label') or '?'}" for s in data["scenes"] for p in s.get("inside_points") or []]
    if points:
        rows.append(("inside points", ["; ".join(points)]))
    return rows


def findings_view(found, derived: Derived):
    out = []
    for i, (f, parts) in enumerate(found):
        nums = [[k, Num(json_path("findings", i, "numbers", k), v, file=FINDINGS_FILE)] for k, v in f["numbers"].items()]
        cmps = [comparison_row(derived, k) for k in f["comparisons"]]
        out.append({"id": f["id"], "question": f["question"], "parts": parts,
                    "numbers": table(["number", "value"], nums) if nums else None,
                    "comparisons": table(["a", "over b", "speed ratio a ÷ b", "95% interval", "pairs", "verdict"],
                                         cmps) if cmps else None})
    return out


def comparison_row(derived: Derived, k):
    e = derived.comparisons[k]
    n = lambda key: Num(json_path("comparisons", k, key), e[key], file=FINDINGS_FILE)  # noqa: E731
    return [e["a"], e["b"], n("ratio"), [n("lo"), "–", n("hi")], n("pairs"), Verdict(e["verdict"])]


def section_direction(data, derived, plots):
    settings = data.get("settings") or {}
    blocks = []
    if is_num(settings.get("dir_count")):
        parts = [Num("settings.dir_count", settings["dir_count"]), " directions"]
        if is_num(settings.get("dir_rays")):
            parts += [", ", Num("settings.dir_rays", settings["dir_rays"]), " rays each"]
        blocks.append(para(parts + ["."]))
    for c in cases(data):
        ms = [m for m in c.traversals if c.get(m, "direction") is not None]
        blocks += [h3(c.title), figure(plots.get(Job("direction", c.si, c.bi)),
                                       f"Box tests per oracle by ray direction, {c.title}")]
        if ms:
            rows = [[m] + [c.num(m, "direction", k) for k in ("best", "median", "worst", "spread")] for m in ms]
            blocks.append(table(["method", "best", "median", "worst", "spread (worst ÷ best)"], rows))
        blocks.append(reading(reading_direction(c, derived)))
    return blocks


def section_builders(data, derived, plots):
    blocks = []
    for si, scene in enumerate(data["scenes"]):
        cs = [Case(data, si, bi) for bi in range(len(scene["builders"]))]
        layouts = list(dict.fromkeys(k for c in cs for k in (c.builder.get("layout_bytes") or {})))
        rows = [[c.name] + [c.bnum(k) for k in ("build_ms", "nodes", "leaves", "depth", "refs", "sah_cost")]
                + [c.bnum("layout_bytes", lay) for lay in layouts] for c in cs]
        blocks += [h3(scene["name"]),
                   table(["builder", "build ms", "nodes", "leaves", "depth", "refs", "SAH cost"]
                         + [f"{lay} bytes" for lay in layouts], rows),
                   figure(plots.get(Job("builders", si, -1)),
                          f"Box tests per oracle and rays/s per method and builder, {scene['name']}")]
        ms = [m for m in data["methods"]
              if not is_reference(data["method_info"][m]) and any(m in c.builder["methods"] for c in cs)]
        rows = [[m] + [x for c in cs for x in (c.num(m, *BTO_OUT), c.num(m, "outside", "box_tests"),
                                               c.num(m, *MAIN_RATE, scale="1e-6"))] for m in ms]
        blocks.append(table(["method"] + [h for c in cs for h in (f"{c.name}: box tests / oracle", "box tests / ray",
                                                                    "M rays/s")], rows))
        blocks.append(reading(reading_builders(data, si, derived)))
    return blocks


def section_outside_inside(data, derived, plots):
    blocks = []
    for c in cases(data):
        blocks += [h3(c.title), figure(plots.get(Job("inside", c.si, c.bi)),
                                       f"Box tests per oracle and box-test outcomes outside and inside, {c.title}")]
        label = lambda i, p: p.get("label") or f"point {i}"  # noqa: E731
        labels = list(dict.fromkeys(label(i, p) for m in c.traversals
                                    for i, p in enumerate(c.get(m, "inside", "points") or [])))
        rows = []
        for m in c.traversals:
            row = [m, c.num(m, *BTO_OUT), c.num(m, *BTO_IN)]
            pts = c.get(m, "inside", "points") or []
            for lab in labels:
                i = next((i for i, p in enumerate(pts) if label(i, p) == lab), None)
                row.append(None if i is None else c.num(m, "inside", "points", i, "box_tests_per_oracle"))
            rows.append(row)
        blocks.append(table(["box tests / oracle", "outside", "inside (all points)"] + labels, rows))
        rows = [[m] + [c.num(m, w, "shares", s, scale="100") for w in ("outside", "inside") for s in SHARES]
                for m in c.traversals]
        blocks.append(table(["outcome shares %"] + [f"{w} {s}" for w in ("outside", "inside") for s in SHARES], rows))
        blocks.append(reading(reading_outside_inside(c, derived)))
    return blocks


def section_naive(data, derived, plots):
    blocks = []
    for c in cases(data):
        blocks += [h3(c.title), figure(plots.get(Job("naive", c.si, c.bi)), f"Naive traversal against the others, {c.title}")]
        rows = [[m, c.family(m), c.num(m, *BTO_OUT), c.num(m, "outside", "node_visits"), c.num(m, "outside", "box_tests"),
                 c.num(m, *MAIN_RATE, scale="1e-6")] for m in c.traversals]
        blocks.append(table(["method", "family", "box tests / oracle", "node visits / ray", "box tests / ray",
                             "M rays/s (primary, all threads)"], rows))
        blocks.append(reading(reading_naive(c, derived)))
    return blocks


def section_speed(data, derived, plots, embree_rates):
    blocks = []
    if data.get("embree") is None:
        blocks.append(para(["Embree was not built in, so there is no Embree row: "
                            + (data.get("embree_unavailable") or "no reason given") + "."], "note"))
    for c in cases(data):
        cols = rate_columns([c])
        blocks += [h3(c.title), figure(plots.get(Job("speed", c.si, c.bi)), f"Rays per second, {c.title}")]
        auto = c.builder.get("auto_method")
        if auto:
            blocks.append(para([f"--method auto (the default of trace, bench, render and the Python calls) "
                                f"picks {auto['method']} for this accel on {auto['isa']}: {auto['reason']}."]))
        rows = [[m] + [c.num(m, "rays_per_s", *col, scale="1e-6") for col in cols]
                + [c.get(m, "layout") or "n/a", c.num(m, "layout_bytes")] for m in c.methods]
        css = [None] * len(rows)
        rates = embree_rates[c.si] if data.get("embree") is not None else None
        if rates:
            # Embree's rates are rays / median(seconds) of its samples, like the methods' (findings.json).
            cells = [Num(json_path("embree_rays_per_s", c.si, *col), rates[col[0]][col[1]], "1e-6", file=FINDINGS_FILE)
                     if col[0] in rates and col[1] in rates[col[0]] else None for col in cols]
            rows.append([f"Embree ({data['embree']['id']})"] + cells + ["embree", None])
            css.append("embree")
        blocks.append(table(["method"] + [f"{column_label(col)} (M rays/s)" for col in cols] + ["layout", "layout bytes"],
                            rows, css))
        blocks.append(reading(reading_speed(c, derived)))
        # The warp model (raycode report --warp-model; docs/warp-model.md), when present.
        kinds = sorted({k for m in c.methods for k in (c.get(m, "warp_model") or {})})
        if kinds:
            wrows = [[f"{m} ({k})"] + [c.num(m, "warp_model", k, f) for f in ("simd_efficiency", "sectors_per_step")]
                     + [c.num(m, "warp_model", k, "stack", f) for f in ("peak_depth", "local_bytes_used")]
                     for m in c.methods for k in kinds if c.get(m, "warp_model", k) is not None]
            blocks.append(table(["warp model", "SIMD efficiency", "32-byte sectors / warp step", "stack peak",
                                 "local bytes"], wrows))
    return blocks


def section_pictures(data, derived, plots):
    blocks = []
    for c in cases(data):
        heat = c.builder.get("heat") or {}
        q = (heat.get("quantity") or "heat").replace("_", " ")
        figs = []
        if c.builder.get("shaded_image"):
            figs.append(figure(c.builder["shaded_image"], f"shaded, {c.title}"))
        for m in c.methods:
            rel = (heat.get("images") or {}).get(m)
            if rel:
                figs.append(figure(rel, f"{m}: {q}", [f"{m}: {q} (scale up to ", c.bnum("heat", "scale_max"), ")"]))
        blocks += [h3(c.title), {"kind": "grid", "figures": figs}, reading(reading_pictures(c, derived))]
    return blocks


def _template():
    import jinja2

    env = jinja2.Environment(loader=jinja2.PackageLoader(__package__, "templates"),
                             autoescape=True, undefined=jinja2.StrictUndefined, keep_trailing_newline=True)
    return env.get_template("page.html.j2")


def page_html(data, derived, found, plots, embree_rates) -> str:
    body = {"direction": section_direction, "builders": section_builders, "outside-inside": section_outside_inside,
            "naive": section_naive, "pictures": section_pictures,
            "speed": lambda d, dv, p: section_speed(d, dv, p, embree_rates)}
    sections = [{"id": sid, "title": title, "what": WHAT[sid], "blocks": body[sid](data, derived, plots)}
                for sid, title in SECTIONS]
    css = resources.files(__package__).joinpath("templates/page.css").read_text("utf-8")
    return _template().render(css=Markup(css), header=header(data), sections=sections,
                              findings=findings_view(found, derived))


def write_atomic(path: Path, text: str):
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def build(out_dir, workers: int = 1) -> Path:
    """Writes DIR/plots/*, DIR/findings.json and DIR/index.html from DIR/results.json (which it
    only reads); ReportError on bad input, before anything is written."""
    out_dir = Path(out_dir)
    data = load_results(out_dir)
    derived = Derived(data)
    found = compute_findings(data, derived)
    rates = embree_rates(data, derived)
    plots = draw_all(data, out_dir, rates, workers)
    html = page_html(data, derived, found, plots, rates)
    doc = findings_document(data, derived, found)
    write_atomic(out_dir / FINDINGS_FILE, json.dumps(doc, indent=1, ensure_ascii=False, allow_nan=False) + "\n")
    write_atomic(out_dir / "index.html", html)
    return out_dir / "index.html"
