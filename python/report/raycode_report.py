#!/usr/bin/env python3
"""The page of `raycode report`: reads DIR/results.json (written by `raycode report`; the schema
is in docs/report.md), draws the plots into DIR/plots/, writes the findings back into
DIR/results.json and writes DIR/index.html, a page that opens from disk (relative paths only,
inline CSS, no script, nothing fetched from the network).
    python3 python/report/raycode_report.py DIR
Exit 0 on success; bad input ends with one line `raycode_report: error: <message>` on stderr and
exit 1. Needs numpy and matplotlib (the Agg backend: no display).

Every number on the page is a <span class="num" data-json="PATH"> whose text is
fmt_num(value at PATH in results.json, data-scale); a ratio also names its divisor in
data-json-over. Every reading is built from the numbers by the rules and thresholds below."""

import argparse
import html
import json
import math
import os
import re
import statistics
import sys
from dataclasses import dataclass
from pathlib import Path

FORMAT = "raycode-report-1"
PROG = "raycode_report"

# Method families (results.json method_info.*.family). Ray-code methods take their child order
# from the ray code; stackless methods test each node's own box and keep no stack; naive methods
# ignore the ray when ordering children.
RAYCODE_FAMILIES = ("raycode", "automaton")
SKIP_FAMILIES = ("skip",)
STACKLESS_FAMILIES = ("skip", "raycode", "trail", "automaton")
STACK_FAMILIES = ("stack",)
NAIVE_FAMILIES = ("naive",)
REFERENCE_FAMILIES = ("reference",)  # brute: no boxes, left out of every comparison

# Thresholds of the readings. Ratios within a margin of 1 count as a tie.
SPREAD_MARGIN = 0.05  # a spread is lower than another when at most (1 - margin) times it
SPEED_MARGIN = 0.03  # rays/s ratio: faster above 1 + margin, slower below 1 - margin
BOX_MARGIN = 0.03  # box-test ratio: fewer below 1 - margin, more above 1 + margin
BEHIND_GROWTH_MIN = 0.02  # the behind share grows inside when it rises by this (absolute)
PROFIT_MARGIN = 0.03  # stackless profit: their inside/outside ratio <= (1 - margin) x stack's
NAIVE_MARGIN = 0.05  # naive order loses when it tests at least (1 + margin) x the best's boxes

SHARES = ("entered", "beside", "behind", "beyond")
SHARE_COLOURS = {"entered": "#2e7d32", "beside": "#9e9e9e", "behind": "#1565c0", "beyond": "#ef6c00"}
MAIN_RATE = ("rays_per_s", "primary", "all")  # the rate the readings compare


class ReportError(Exception):
    """Bad input: the message names the file or the field."""


# --- the page's helpers: one way each -------------------------------------------------------


def esc(text):
    """Text as HTML (also inside attribute values)."""
    return html.escape(str(text), quote=True)


def fmt_num(value, scale=1.0):
    """The one text of a number: an int (unscaled) as it is, thousands grouped with ','; any other
    number times `scale` to 3 significant digits, trailing zeros kept, values from 1000 on
    rounded to an integer and grouped, below 0.001 in exponent form; 'n/a' for null."""
    if value is None:
        return "n/a"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TypeError(f"not a number: {value!r}")
    if isinstance(value, int) and scale == 1:
        return f"{value:,}"
    x = float(value) * float(scale)
    if not math.isfinite(x):
        return "n/a"
    if x == 0:
        return "0"
    mag = math.floor(math.log10(abs(x)))
    if mag >= 3:
        return f"{round(x):,}"
    if mag < -3:
        return f"{x:.2e}"
    digits = 2 - mag
    text = f"{x:.{digits}f}"
    if abs(float(text)) >= 10 ** (mag + 1):  # rounding carried into the next decade (9.996)
        if mag + 1 >= 3:
            return f"{round(x):,}"
        text = f"{x:.{digits - 1}f}"
    return text


def json_path(*segments):
    """The dotted path of data-json: keys and list indices joined by '.'."""
    return ".".join(str(s) for s in segments)


def resolve(data, dotted):
    """The value at a dotted path of results.json (a list index is a number); KeyError if none."""
    node = data
    for seg in dotted.split("."):
        if isinstance(node, list):
            if not seg.isdigit() or int(seg) >= len(node):
                raise KeyError(dotted)
            node = node[int(seg)]
        elif isinstance(node, dict) and seg in node:
            node = node[seg]
        else:
            raise KeyError(dotted)
    return node


def num_value(data, dotted, over=None):
    """What a span.num shows before scaling: the value at `dotted`, divided by the one at `over`
    when it is a ratio (None when either is null or the divisor is 0)."""
    a = resolve(data, dotted)
    if over is None:
        return a
    b = resolve(data, over)
    if a is None or b is None or b == 0:
        return None
    return a / b


@dataclass(frozen=True)
class Num:
    """A number of results.json on the page: its path, value and display scale; `over` is the
    path of the divisor for a ratio."""

    path: str
    value: object
    scale: str = "1"
    over: str = None

    def text(self):
        return fmt_num(self.value, float(self.scale))

    def html(self):
        if self.value is None:
            return "n/a"
        attrs = f' data-json="{esc(self.path)}"'
        if self.over is not None:
            attrs += f' data-json-over="{esc(self.over)}"'
        if self.scale != "1":
            attrs += f' data-scale="{esc(self.scale)}"'
        return f'<span class="num"{attrs}>{esc(self.text())}</span>'


def plain(parts):
    """A sentence (strings and Nums) as plain text."""
    return "".join(p.text() if isinstance(p, Num) else p for p in parts)


def to_html(parts):
    """A sentence (strings and Nums) as HTML."""
    return "".join(p.html() if isinstance(p, Num) else esc(p) for p in parts)


def names(items):
    """'a', 'a and b', 'a, b and c'."""
    items = list(items)
    if len(items) <= 1:
        return "".join(items)
    return ", ".join(items[:-1]) + " and " + items[-1]


def is_num(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


# --- reading and checking results.json ------------------------------------------------------


def _no_constant(name):
    raise ValueError(f"{name} is not JSON")


def load_results(out_dir):
    """results.json of `out_dir`, checked against the schema; ReportError on bad input."""
    path = Path(out_dir) / "results.json"
    if not Path(out_dir).is_dir():
        raise ReportError(f"{out_dir}: not a directory")
    if not path.exists():
        raise ReportError(f"{path}: no such file (run `raycode report --out {out_dir}` first)")
    if not path.is_file():
        raise ReportError(f"{path}: not a regular file")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise ReportError(f"{path}: cannot read: {e}") from None
    try:
        data = json.loads(text, parse_constant=_no_constant)
    except json.JSONDecodeError as e:
        raise ReportError(f"{path}: not valid JSON: line {e.lineno} column {e.colno}: {e.msg}") from None
    except ValueError as e:
        raise ReportError(f"{path}: not valid JSON: {e}") from None
    try:
        check_results(data, Path(out_dir))
    except ReportError as e:
        raise ReportError(f"{path}: {e}") from None
    return data


_TYPE_NAMES = {dict: "an object", list: "a list", str: "a string", bool: "true or false", "num": "a number"}


def _is(value, kind):
    if kind == "num":
        return is_num(value)
    if kind is bool:
        return isinstance(value, bool)
    return isinstance(value, kind)


def _json_type(value):
    if value is None:
        return "null"
    for kind in (bool, "num", str, list, dict):
        if _is(value, kind):
            return _TYPE_NAMES[kind]
    return type(value).__name__


def field(obj, key, kind, where, null=True):
    """obj[key] if it has the kind (None for an absent or null optional field)."""
    here = json_path(where, key) if where else str(key)
    if key not in obj or obj[key] is None:
        if null:
            return None
        raise ReportError(f"{here}: missing" if key not in obj else f"{here}: null, expected {_TYPE_NAMES[kind]}")
    if not _is(obj[key], kind):
        raise ReportError(f"{here}: expected {_TYPE_NAMES[kind]}, got {_json_type(obj[key])}")
    return obj[key]


def _check_vec(value, where):
    if value is None:
        return
    if not (isinstance(value, list) and len(value) == 3 and all(is_num(c) for c in value)):
        raise ReportError(f"{where}: expected three numbers")


def _check_image(rel, where, out_dir):
    if rel is None:
        return
    p = Path(rel)
    if p.is_absolute() or ".." in p.parts or "\\" in rel or ":" in rel:
        raise ReportError(f"{where}: {rel!r} is not a relative path inside the report folder")
    if not (out_dir / p).is_file():
        raise ReportError(f"{where}: {rel} does not exist in {out_dir}")


def _check_counters(c, where):
    for k in ("rays", "box_tests", "oracle", "box_tests_per_oracle", "node_visits", "tri_tests", "parent_steps"):
        field(c, k, "num", where)
    shares = field(c, "shares", dict, where)
    if shares is not None:
        for k in SHARES:
            field(shares, k, "num", json_path(where, "shares"))


def check_results(data, out_dir):
    """Raises ReportError naming the first field that breaks the schema of docs/report.md."""
    if not isinstance(data, dict):
        raise ReportError(f"expected an object at the top, got {_json_type(data)}")
    fmt = field(data, "format", str, "", null=False)
    if fmt != FORMAT:
        raise ReportError(f"format is {fmt!r}, expected {FORMAT!r}")
    for k in ("generated", "command", "device", "gpu"):
        field(data, k, str, "")
    field(data, "threads_all", "num", "")
    field(data, "quick", bool, "")
    settings = field(data, "settings", dict, "")
    for k, v in (settings or {}).items():
        if v is not None and not (is_num(v) or isinstance(v, str)):
            raise ReportError(f"settings.{k}: expected a number or a string")
    methods = field(data, "methods", list, "", null=False)
    for i, m in enumerate(methods):
        if not isinstance(m, str) or not m or "." in m:
            raise ReportError(f"methods.{i}: expected a method id (a string without '.')")
    if len(set(methods)) != len(methods):
        raise ReportError("methods: a method is listed twice")
    info = field(data, "method_info", dict, "", null=False)
    for m in methods:
        mi = field(info, m, dict, "method_info", null=False)
        field(mi, "family", str, json_path("method_info", m), null=False)
        field(mi, "layout", str, json_path("method_info", m))
    scenes = field(data, "scenes", list, "", null=False)
    if not scenes:
        raise ReportError("scenes: empty")
    for si, scene in enumerate(scenes):
        sw = json_path("scenes", si)
        if not isinstance(scene, dict):
            raise ReportError(f"{sw}: expected an object")
        field(scene, "name", str, sw, null=False)
        field(scene, "triangles", "num", sw)
        points = field(scene, "inside_points", list, sw) or []
        for pi, p in enumerate(points):
            pw = json_path(sw, "inside_points", pi)
            if not isinstance(p, dict):
                raise ReportError(f"{pw}: expected an object")
            field(p, "label", str, pw)
            _check_vec(p.get("origin"), json_path(pw, "origin"))
        builders = field(scene, "builders", list, sw, null=False)
        if not builders:
            raise ReportError(f"{sw}.builders: empty")
        for bi, b in enumerate(builders):
            _check_builder(b, json_path(sw, "builders", bi), methods, out_dir)


def _check_builder(b, bw, methods, out_dir):
    if not isinstance(b, dict):
        raise ReportError(f"{bw}: expected an object")
    field(b, "builder", str, bw, null=False)
    for k in ("build_ms", "nodes", "leaves", "depth", "refs", "sah_cost"):
        field(b, k, "num", bw)
    for k, v in (field(b, "layout_bytes", dict, bw) or {}).items():
        if v is not None and not is_num(v):
            raise ReportError(f"{bw}.layout_bytes.{k}: expected a number")
    _check_image(field(b, "shaded_image", str, bw), json_path(bw, "shaded_image"), out_dir)
    heat = field(b, "heat", dict, bw)
    if heat is not None:
        hw = json_path(bw, "heat")
        field(heat, "quantity", str, hw)
        field(heat, "scale_max", "num", hw)
        for m, rel in (field(heat, "images", dict, hw) or {}).items():
            if rel is not None and not isinstance(rel, str):
                raise ReportError(f"{hw}.images.{m}: expected a string")
            _check_image(rel, json_path(hw, "images", m), out_dir)
    bm = field(b, "methods", dict, bw, null=False)
    for m, r in bm.items():
        mw = json_path(bw, "methods", m)
        if m not in methods:
            raise ReportError(f"{mw}: {m!r} is not in methods")
        if not isinstance(r, dict):
            raise ReportError(f"{mw}: expected an object")
        field(r, "layout", str, mw)
        field(r, "layout_bytes", "num", mw)
        d = field(r, "direction", dict, mw)
        if d is not None:
            dw = json_path(mw, "direction")
            dirs = field(d, "dirs", list, dw) or []
            for i, v in enumerate(dirs):
                _check_vec(v, json_path(dw, "dirs", i))
            for k in ("box_tests_per_oracle", "box_tests", "behind_share"):
                vals = field(d, k, list, dw)
                if vals is None:
                    continue
                if len(vals) != len(dirs):
                    raise ReportError(f"{dw}.{k}: {len(vals)} values for {len(dirs)} dirs")
                if not all(v is None or is_num(v) for v in vals):
                    raise ReportError(f"{dw}.{k}: expected numbers")
            for k in ("best", "median", "worst", "spread"):
                field(d, k, "num", dw)
            for k in ("best_dir", "worst_dir"):
                _check_vec(d.get(k), json_path(dw, k))
        for where in ("outside", "inside"):
            c = field(r, where, dict, mw)
            if c is not None:
                _check_counters(c, json_path(mw, where))
        inside = r.get("inside") or {}
        for pi, p in enumerate(field(inside, "points", list, json_path(mw, "inside")) or []):
            pw = json_path(mw, "inside", "points", pi)
            if not isinstance(p, dict):
                raise ReportError(f"{pw}: expected an object")
            field(p, "label", str, pw)
            _check_counters(p, pw)
        for kind, v in (field(r, "warp_model", dict, mw) or {}).items():
            if not isinstance(v, dict):
                raise ReportError(f"{json_path(mw, 'warp_model', kind)}: expected an object")
        rps = field(r, "rays_per_s", dict, mw)
        for kind, v in (rps or {}).items():
            kw = json_path(mw, "rays_per_s", kind)
            if v is None or is_num(v):
                continue
            if not isinstance(v, dict) or not all(x is None or is_num(x) for x in v.values()):
                raise ReportError(f"{kw}: expected null, a number or an object of numbers")


# --- the measurements, case by case ---------------------------------------------------------


def dig(obj, *keys):
    """obj[k0][k1]... or None where a key is absent or a value null."""
    for k in keys:
        if isinstance(obj, dict):
            obj = obj.get(k)
        elif isinstance(obj, list) and isinstance(k, int) and 0 <= k < len(obj):
            obj = obj[k]
        else:
            return None
        if obj is None:
            return None
    return obj


@dataclass
class Case:
    """One scene built by one builder, with the methods run on it (in the table order)."""

    data: dict
    si: int
    bi: int

    @property
    def scene(self):
        return self.data["scenes"][self.si]

    @property
    def builder(self):
        return self.scene["builders"][self.bi]

    @property
    def methods(self):
        return [m for m in self.data["methods"] if m in self.builder["methods"]]

    @property
    def traversals(self):
        """The methods the readings compare: all but the reference (brute)."""
        return [m for m in self.methods if self.family(m) not in REFERENCE_FAMILIES]

    @property
    def title(self):
        return f"{self.scene['name']} · {self.builder['builder']}"

    @property
    def slug(self):
        return re.sub(r"[^A-Za-z0-9]+", "_", f"s{self.si}-{self.scene['name']}-{self.builder['builder']}").strip("_")

    def path(self, *rest):
        return json_path("scenes", self.si, "builders", self.bi, *rest)

    def get(self, m, *rest):
        return dig(self.builder["methods"], m, *rest)

    def num(self, m, *rest, scale="1"):
        return Num(self.path("methods", m, *rest), self.get(m, *rest), scale)

    def bnum(self, *rest, scale="1"):
        return Num(self.path(*rest), dig(self.builder, *rest), scale)

    def ratio(self, ma, rest_a, mb, rest_b, other=None):
        """get(ma, rest_a) / (other or self).get(mb, rest_b) as a Num."""
        other = other or self
        a, b = self.get(ma, *rest_a), other.get(mb, *rest_b)
        value = a / b if is_num(a) and is_num(b) and b != 0 else None
        return Num(self.path("methods", ma, *rest_a), value, "1", other.path("methods", mb, *rest_b))

    def family(self, m):
        return self.data["method_info"][m]["family"]

    def of(self, families, key=None):
        """The methods of these families (with a value at `key` when given)."""
        return [m for m in self.traversals if self.family(m) in families and (key is None or is_num(self.get(m, *key)))]


def cases(data):
    return [Case(data, si, bi) for si, s in enumerate(data["scenes"]) for bi in range(len(s["builders"]))]


def best(items, key):
    """The item of smallest key (the first of equals), or None."""
    items = list(items)
    return min(items, key=key) if items else None


def worst(items, key):
    items = list(items)
    return max(items, key=key) if items else None


def main_rate_key(case, m):
    """The rays_per_s key the readings compare: primary rays on all threads, else the first rate."""
    if is_num(case.get(m, *MAIN_RATE)):
        return MAIN_RATE
    for kind, v in (case.get(m, "rays_per_s") or {}).items():
        if kind == "gpu":
            continue
        if isinstance(v, dict):
            for t, x in v.items():
                if is_num(x):
                    return ("rays_per_s", kind, t)
    return None


# --- the readings: sentences from the numbers -----------------------------------------------

DIR_KEY = ("direction", "spread")
BTO_OUT = ("outside", "box_tests_per_oracle")
BTO_IN = ("inside", "box_tests_per_oracle")


def reading_direction(case):
    ms = [m for m in case.traversals if is_num(case.get(m, *DIR_KEY))]
    if not ms:
        return [["No method has direction data here."]]
    spread = lambda m: case.get(m, *DIR_KEY)
    lo, hi = best(ms, spread), worst(ms, spread)
    out = []

    def clause(m):
        return [
            f"{m}'s worst direction costs ",
            case.num(m, *DIR_KEY),
            "× its best (",
            case.num(m, "direction", "worst"),
            " against ",
            case.num(m, "direction", "best"),
            " box tests per oracle)",
        ]

    s = clause(lo)
    if hi != lo:
        s += ["; "] + clause(hi)
    out.append(s + [f": {lo} depends least on the direction" + (f", {hi} most." if hi != lo else ".")])
    rc = best(case.of(RAYCODE_FAMILIES, DIR_KEY), spread)
    group = case.of(SKIP_FAMILIES, DIR_KEY)
    label = "skip"
    if not group:
        group, label = [m for m in ms if case.family(m) not in RAYCODE_FAMILIES], "other"
    ref = best(group, spread)
    if rc is not None and ref is not None:
        a, b = case.num(rc, *DIR_KEY), case.num(ref, *DIR_KEY)
        if spread(rc) <= spread(ref) * (1 - SPREAD_MARGIN):
            out.append(
                [f"Ray codes cut the spread from {ref}'s ", b, f"× (the best {label} method) to {rc}'s ", a, "×."]
            )
        elif spread(rc) >= spread(ref) * (1 + SPREAD_MARGIN):
            out.append(
                [
                    f"Ray codes do not cut the spread here: {rc}'s ",
                    a,
                    f"× against {ref}'s ",
                    b,
                    f"× (the best {label} method).",
                ]
            )
        else:
            tie = f"Ray codes tie with the best {label} method here: {rc}'s "
            out.append([tie, a, f"× against {ref}'s ", b, "×."])
    return out


def pick_baseline(scene):
    """(baseline builder index, [other builder indices]): sah when run, else the first builder."""
    ids = [b["builder"] for b in scene["builders"]]
    base = ids.index("sah") if "sah" in ids else 0
    return base, [i for i in range(len(ids)) if i != base]


def reading_builders(data, si):
    scene = data["scenes"][si]
    base_i, others = pick_baseline(scene)
    base = Case(data, si, base_i)
    if not others:
        return [[f"Only one builder ({base.builder['builder']}) was run on this scene: nothing to compare."]]
    out = []
    for oi in others:
        o = Case(data, si, oi)
        on, bn = o.builder["builder"], base.builder["builder"]

        def bratio(key):
            a, b = dig(o.builder, key), dig(base.builder, key)
            value = a / b if is_num(a) and is_num(b) and b != 0 else None
            return Num(o.path(key), value, "1", base.path(key))

        out.append(
            [
                f"{on} against {bn}: ",
                bratio("refs"),
                "× the references, ",
                bratio("sah_cost"),
                "× the SAH cost, ",
                bratio("build_ms"),
                "× the build time.",
            ]
        )
        common = [m for m in o.traversals if m in base.builder["methods"]]
        faster, slower, fewer, more = [], [], [], []
        for m in common:
            key = main_rate_key(o, m)
            r = o.ratio(m, key, m, key, base) if key else None
            if r is not None and side(r.value, SPEED_MARGIN):
                (faster if side(r.value, SPEED_MARGIN) > 0 else slower).append((m, r))
            bt = o.ratio(m, ("outside", "box_tests"), m, ("outside", "box_tests"), base)
            if side(bt.value, BOX_MARGIN):
                (more if side(bt.value, BOX_MARGIN) > 0 else fewer).append((m, bt))
        for lst, verb in ((fewer, "fewer"), (more, "more")):
            if lst:
                s = [f"With {on}, "]
                for j, (m, r) in enumerate(lst):
                    s += [(", " if j else "") + f"{m} makes ", r, "×"]
                out.append(s + [f" the box tests per outside ray ({verb})."])
        if not fewer and not more and common:
            out.append([f"Box tests per outside ray are within the tie margin for every method with {on}."])
        for lst, verb in ((faster, "faster"), (slower, "slower")):
            if lst:
                s = [f"{on} is {verb} for "]
                for j, (m, r) in enumerate(lst):
                    s += [(", " if j else "") + f"{m} (", r, "× the rays/s)"]
                out.append(s + ["."])
        if common and not faster and not slower:
            out.append([f"{on} and {bn} trace at the same speed within the tie margin."])
        if faster and not slower:
            out.append([f"Verdict: {on} wins on speed on this scene."])
        elif slower and not faster:
            out.append([f"Verdict: {on} loses on speed on this scene."])
        elif faster and slower:
            out.append(
                [
                    f"Verdict: mixed: {on} wins for {names(m for m, _ in faster)}, "
                    f"loses for {names(m for m, _ in slower)}."
                ]
            )
    return out


def side(ratio, margin):
    """+1 above 1 + margin, -1 below 1 - margin, 0 within the margin or for None."""
    if ratio is None:
        return 0
    return 1 if ratio > 1 + margin else -1 if ratio < 1 - margin else 0


def _median(values):
    values = [v for v in values if is_num(v)]
    return statistics.median(values) if values else None


def outside_inside_case(case):
    """The numbers of the thesis for one case: per method the behind shares and the inside/outside
    ratio of box tests per oracle; the case's medians; whether the thesis holds."""
    ms = [
        m
        for m in case.traversals
        if is_num(case.get(m, "outside", "shares", "behind")) and is_num(case.get(m, "inside", "shares", "behind"))
    ]
    if not ms:
        return None
    bo = _median(case.get(m, "outside", "shares", "behind") for m in ms)
    bi = _median(case.get(m, "inside", "shares", "behind") for m in ms)
    change = {m: case.ratio(m, BTO_IN, m, BTO_OUT) for m in case.traversals}
    sl = _median(change[m].value for m in case.of(STACKLESS_FAMILIES))
    st = _median(change[m].value for m in case.of(STACK_FAMILIES))
    grows = bi - bo >= BEHIND_GROWTH_MIN
    profits = None if sl is None or st is None else sl <= st * (1 - PROFIT_MARGIN)
    holds = grows and (profits is None or profits)
    return {
        "methods": ms,
        "behind_out": bo,
        "behind_in": bi,
        "change": change,
        "stackless": sl,
        "stack": st,
        "grows": grows,
        "profits": profits,
        "holds": holds,
    }


def reading_outside_inside(case):
    t = outside_inside_case(case)
    if t is None:
        return [["No method has both outside and inside counts here."]]
    out = []
    s = ["Behind-origin share of the box tests, outside → inside: "]
    for j, m in enumerate(t["methods"]):
        s += [
            (", " if j else "") + f"{m} ",
            case.num(m, "outside", "shares", "behind", scale="100"),
            "% → ",
            case.num(m, "inside", "shares", "behind", scale="100"),
            "%",
        ]
    out.append(s + ["."])
    up = [
        m
        for m in t["methods"]
        if case.get(m, "inside", "shares", "behind") - case.get(m, "outside", "shares", "behind") >= BEHIND_GROWTH_MIN
    ]
    out.append(
        [
            (
                "The behind share grows inside for " + names(up) + "; "
                if up
                else "The behind share grows inside for no method; "
            )
            + ("it grows for the methods' median: " if t["grows"] else "it does not grow for the methods' median: ")
            + ("culling behind the origin matters inside." if t["grows"] else "inside rays meet no more behind boxes.")
        ]
    )
    for fams, label in ((STACKLESS_FAMILIES, "stackless"), (STACK_FAMILIES, "stack")):
        ms = [m for m in case.of(fams) if t["change"][m].value is not None]
        if ms:
            s = [f"Box tests per oracle, inside ÷ outside ({label}): "]
            for j, m in enumerate(ms):
                s += [(", " if j else "") + f"{m} ", t["change"][m], "×"]
            out.append(s + ["."])
    if t["profits"] is None:
        out.append(["Stackless against stack methods: not measured (the run lacks one of the two)."])
    elif t["profits"]:
        out.append(
            ["The stackless methods' box tests per oracle drop further inside than the stack methods' (medians)."]
        )
    else:
        out.append(["The stackless methods do not profit more inside than the stack methods (medians)."])
    out.append(["Verdict: the thesis " + ("holds" if t["holds"] else "fails") + " on this case."])
    return out


def naive_case(case):
    """(best ordered method by box tests per oracle outside, fastest ordered method, naive methods)."""
    ordered = [m for m in case.traversals if case.family(m) not in NAIVE_FAMILIES and is_num(case.get(m, *BTO_OUT))]
    naive = [m for m in case.of(NAIVE_FAMILIES) if is_num(case.get(m, *BTO_OUT))]
    if not ordered or not naive:
        return None
    b = best(ordered, lambda m: case.get(m, *BTO_OUT))
    rated = [m for m in case.traversals if case.family(m) not in NAIVE_FAMILIES and is_num(case.get(m, *MAIN_RATE))]
    f = worst(rated, lambda m: case.get(m, *MAIN_RATE))
    return b, f, naive


def reading_naive(case):
    t = naive_case(case)
    if t is None:
        return [["The run has no naive method, or no other method, with outside counts here."]]
    b, f, naive = t
    out = []
    for n in naive:
        s = [
            f"{n} tests ",
            case.ratio(n, BTO_OUT, b, BTO_OUT),
            f"× the boxes per oracle of {b} (the best ordered method), makes ",
            case.ratio(n, ("outside", "node_visits"), b, ("outside", "node_visits")),
            "× its node visits",
        ]
        if f is not None and is_num(case.get(n, *MAIN_RATE)):
            s += [
                " and traces at ",
                case.ratio(n, MAIN_RATE, f, MAIN_RATE),
                f"× the rays/s of {f} (the fastest ordered method)",
            ]
        r = case.ratio(n, BTO_OUT, b, BTO_OUT).value
        out.append(s + ["." if r is None else ": naive order " + ("loses." if r >= 1 + NAIVE_MARGIN else "holds up.")])
    return out


def rate_columns(data, case_list):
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


def reading_speed(case):
    rated = [m for m in case.traversals if is_num(case.get(m, *MAIN_RATE))]
    if not rated:
        return [["No method has a primary-ray rate on all threads here."]]
    rate = lambda m: case.get(m, *MAIN_RATE)
    f, s = worst(rated, rate), best(rated, rate)
    out = [
        [f"{f} is fastest at ", case.num(f, *MAIN_RATE, scale="1e-6"), " M rays/s (primary rays, all threads)"]
        + ([", ", case.ratio(f, MAIN_RATE, s, MAIN_RATE), f"× the slowest, {s}."] if s != f else ["."])
    ]
    one = ("rays_per_s", "primary", "1")
    if is_num(case.get(f, *one)):
        out.append(
            [
                f"{f} scales ",
                case.ratio(f, MAIN_RATE, f, one),
                "× from one thread to all ",
                Num("threads_all", case.data.get("threads_all")),
                ".",
            ]
        )
    sized = [m for m in case.traversals if is_num(case.get(m, "layout_bytes"))]
    if sized:
        small, big = best(sized, lambda m: case.get(m, "layout_bytes")), worst(
            sized, lambda m: case.get(m, "layout_bytes")
        )
        s = [
            f"The smallest layout is {case.get(small, 'layout') or small}'s (",
            case.num(small, "layout_bytes"),
            f" bytes, {small})",
        ]
        if case.get(big, "layout_bytes") != case.get(small, "layout_bytes"):
            s += [
                f", the largest {case.get(big, 'layout') or big}'s (",
                case.num(big, "layout_bytes"),
                f" bytes, {big})",
            ]
        out.append(s + ["; the tree took ", case.bnum("build_ms"), " ms to build."])
    return out


def reading_pictures(case):
    heat = case.builder.get("heat") or {}
    q = heat.get("quantity")
    if not q:
        return []
    ms = [m for m in case.traversals if is_num(case.get(m, "outside", q))]
    s = ["Every heat map shares one scale, up to ", case.bnum("heat", "scale_max"), f" {q.replace('_', ' ')} per pixel"]
    if ms:
        lo, hi = best(ms, lambda m: case.get(m, "outside", q)), worst(ms, lambda m: case.get(m, "outside", q))
        s += [f"; on the outside rays {lo} makes the fewest per ray (", case.num(lo, "outside", q), ")"]
        if hi != lo:
            s += [f", {hi} the most (", case.num(hi, "outside", q), ")"]
    return [s + ["."]]


# --- the findings: one per seed question ----------------------------------------------------


class FindingBuilder:
    """A finding whose every number is in its `numbers` (the page points at them there)."""

    def __init__(self, index, fid, question):
        self.index, self.id, self.question, self.numbers = index, fid, question, {}

    def n(self, name, value, scale="1"):
        assert "." not in name
        self.numbers[name] = value
        return Num(json_path("findings", self.index, "numbers", name), value, scale)

    def ref(self, name):
        """The number `name` again."""
        return Num(json_path("findings", self.index, "numbers", name), self.numbers[name])

    def done(self, parts):
        return {"id": self.id, "question": self.question, "answer": plain(parts), "numbers": self.numbers}, parts


QUESTIONS = [
    ("direction", "Does the cost of a traversal depend on the ray direction, and do ray codes make it less dependent?"),
    ("bvh_vs_sbvh", "Does the SBVH (spatial splits) trace faster than the SAH BVH, and at what build cost?"),
    (
        "outside_inside",
        "From inside a scene, do subtrees behind the camera get culled fast (behind-origin tests), "
        "and do the stackless methods, which test their own boxes, profit?",
    ),
    ("naive", "How much do naive child orders (stack-naive, stack-random) cost against ordered traversal?"),
]


def _verdict(k, n, yes, partly, no):
    return yes if k == n else no if k == 0 else partly


def finding_direction(data, fb):
    rows = []
    for c in cases(data):
        spread = lambda m, c=c: c.get(m, *DIR_KEY)
        rc = best(c.of(RAYCODE_FAMILIES, DIR_KEY), spread)
        group = c.of(SKIP_FAMILIES, DIR_KEY) or [
            m for m in c.traversals if c.family(m) not in RAYCODE_FAMILIES and is_num(spread(m))
        ]
        ref = best(group, spread)
        lo = best([m for m in c.traversals if is_num(spread(m))], spread)
        if rc is not None and ref is not None:
            rows.append((spread(rc), spread(ref), lo, c.family(ref) in SKIP_FAMILIES))
    if not rows:
        return fb.done(
            ["Not measured: no scene and builder has direction data for both a ray-code method and another method."]
        )
    n = len(rows)
    k = sum(1 for r, s, _, _ in rows if r <= s * (1 - SPREAD_MARGIN))
    winners = [lo for _, _, lo, _ in rows]
    top = max(dict.fromkeys(winners), key=winners.count)
    label = "skip" if all(skip for *_, skip in rows) else "other"
    parts = [
        _verdict(k, n, "Yes: ", "Partly: ", "No: "),
        f"ray codes cut the direction spread (worst ÷ best box tests per oracle) below the {label} methods' in ",
        fb.n("cases_ray_codes_lower", k),
        " of ",
        fb.n("cases", n),
        " scene × builder cases: median spread ",
        fb.n("median_spread_best_ray_code", _median(r for r, *_ in rows)),
        "× for the best ray-code method against ",
        fb.n(f"median_spread_best_{label}", _median(s for _, s, *_ in rows)),
        f"× for the best {label} method; the lowest spread is {top}'s in ",
        fb.n(f"cases_lowest_spread_{top}", winners.count(top)),
        " of ",
        fb.ref("cases"),
        " cases (a spread counts as lower at ",
        fb.n("spread_margin", SPREAD_MARGIN, "100"),
        "% below).",
    ]
    return fb.done(parts)


def finding_builders(data, fb):
    speed, boxes, ratios, pairs, k = [], [], {"build_ms": [], "refs": [], "sah_cost": []}, [], 0
    for si, scene in enumerate(data["scenes"]):
        base_i, others = pick_baseline(scene)
        sb = [i for i in others if "sbvh" in scene["builders"][i]["builder"]]
        if not sb:
            continue
        o, base = Case(data, si, sb[0]), Case(data, si, base_i)
        pairs.append((o.builder["builder"], base.builder["builder"]))
        common = [m for m in o.traversals if m in base.builder["methods"]]
        sp = [o.ratio(m, MAIN_RATE, m, MAIN_RATE, base).value for m in common]
        speed += sp
        boxes += [o.ratio(m, ("outside", "box_tests"), m, ("outside", "box_tests"), base).value for m in common]
        for key, lst in ratios.items():
            a, b = dig(o.builder, key), dig(base.builder, key)
            lst.append(a / b if is_num(a) and is_num(b) and b != 0 else None)
        scene_speed = _median(sp)
        k += scene_speed is not None and scene_speed > 1 + SPEED_MARGIN
    if not pairs:
        built = sorted({b["builder"] for s in data["scenes"] for b in s["builders"]})
        return fb.done([f"Not measured: the run built only {names(built)}, not an SBVH beside another builder."])
    o_name, b_name = pairs[0] if len(set(pairs)) == 1 else ("the SBVH", "the SAH BVH")
    ms = _median(speed)
    parts = []
    if ms is None:
        parts += ["Not measured on speed (no rates of primary rays on all threads)."]
    else:
        verdict = "wins" if ms > 1 + SPEED_MARGIN else "loses" if ms < 1 - SPEED_MARGIN else "ties"
        parts += [
            f"{o_name} {verdict} on speed: it traces faster than {b_name} in ",
            fb.n("scenes_faster", k),
            " of ",
            fb.n("scenes", len(pairs)),
            " scenes, at ",
            fb.n("median_rays_per_s_ratio", ms),
            "× the rays/s (primary rays, all threads; median over methods and scenes; a tie within ",
            fb.n("speed_margin", SPEED_MARGIN, "100"),
            "%).",
        ]
    cost = [
        (fb.n(f"median_{key}_ratio", _median(lst)), label)
        for (key, lst), label in zip(ratios.items(), ("the build time", "the references", "the SAH cost"))
        if _median(lst) is not None
    ]
    mb = _median(boxes)
    if mb is not None or cost:
        parts += [f" {o_name} needs "]
        if mb is not None:
            parts += [
                fb.n("median_box_tests_ratio", mb),
                "× the box tests per outside ray" + (", for " if cost else ""),
            ]
        for j, (n, label) in enumerate(cost):
            parts += [("" if j == 0 else " and " if j == len(cost) - 1 else ", "), n, f"× {label}"]
        parts += [f" of {b_name}."]
    return fb.done(parts)


def finding_outside_inside(data, fb):
    ts = [t for t in (outside_inside_case(c) for c in cases(data)) if t is not None]
    if not ts:
        return fb.done(["Not measured: no method has both outside and inside counts."])
    n = len(ts)
    k = sum(t["holds"] for t in ts)
    g = sum(t["grows"] for t in ts)
    verdict = _verdict(k, n, "The thesis holds", "The thesis holds in part", "The thesis fails")
    parts = [
        f"{verdict}: it holds in ",
        fb.n("cases_thesis_holds", k),
        " of ",
        fb.n("cases", n),
        " scene × builder cases. Inside, the behind-origin share of the box tests is ",
        fb.n("median_behind_share_inside", _median(t["behind_in"] for t in ts), "100"),
        "% against ",
        fb.n("median_behind_share_outside", _median(t["behind_out"] for t in ts), "100"),
        "% outside (medians over methods and cases); it grows by at least ",
        fb.n("behind_growth_min", BEHIND_GROWTH_MIN, "100"),
        " points in ",
        fb.n("cases_behind_grows", g),
        " cases.",
    ]
    sl = _median(t["stackless"] for t in ts)
    st = _median(t["stack"] for t in ts)
    if sl is not None and st is not None:
        parts += [
            " Box tests per oracle change by ",
            fb.n("median_change_stackless", sl),
            "× from outside to inside for the stackless methods against ",
            fb.n("median_change_stack", st),
            "× for the stack methods: the stackless methods "
            + ("profit" if sl <= st * (1 - PROFIT_MARGIN) else "do not profit")
            + " (by the margin of ",
            fb.n("profit_margin", PROFIT_MARGIN, "100"),
            "%).",
        ]
    else:
        parts += [" Stackless against stack methods is not measured: the run lacks one of the two."]
    return fb.done(parts)


def finding_naive(data, fb):
    per = {}
    bests = []
    for c in cases(data):
        t = naive_case(c)
        if t is None:
            continue
        b, f, naive = t
        bests.append(b)
        for m in naive:
            ratio = c.ratio(m, BTO_OUT, b, BTO_OUT).value
            if ratio is None:
                continue
            r = per.setdefault(m, {"boxes": [], "speed": []})
            r["boxes"].append(ratio)
            if f is not None:
                r["speed"].append(c.ratio(m, MAIN_RATE, f, MAIN_RATE).value)
    if not per:
        return fb.done(["Not measured: the run has no naive method beside an ordered one with outside counts."])
    top = max(dict.fromkeys(bests), key=bests.count)
    loses = [m for m in per if _median(per[m]["boxes"]) >= 1 + NAIVE_MARGIN]
    holds = [m for m in per if m not in loses]
    verdict = (
        "Naive order loses"
        if not holds
        else (
            "Naive order holds up"
            if not loses
            else f"Naive order loses for {names(loses)} and holds up for {names(holds)}"
        )
    )
    parts = [f"{verdict}: "]
    for j, m in enumerate(per):
        parts += [
            ("; " if j else "") + f"{m} tests ",
            fb.n(f"{m}_box_tests_per_oracle_ratio", _median(per[m]["boxes"])),
            "× the boxes per oracle of the best ordered method",
        ]
        sp = _median(per[m]["speed"])
        if sp is not None:
            parts += [
                " and traces at ",
                fb.n(f"{m}_rays_per_s_ratio", sp),
                "× the rays/s of the fastest ordered method",
            ]
    parts += [
        " (medians over ",
        fb.n("cases", len(bests)),
        f" scene × builder cases; the best ordered method is {top} in ",
        fb.n(f"cases_best_{top}", bests.count(top)),
        "; naive order loses at ",
        fb.n("naive_margin", NAIVE_MARGIN, "100"),
        "% more box tests).",
    ]
    return fb.done(parts)


FINDERS = {
    "direction": finding_direction,
    "bvh_vs_sbvh": finding_builders,
    "outside_inside": finding_outside_inside,
    "naive": finding_naive,
}


def compute_findings(data):
    """[(finding dict for results.json, sentence parts for the page)], one per seed question."""
    return [FINDERS[fid](data, FindingBuilder(i, fid, q)) for i, (fid, q) in enumerate(QUESTIONS)]


def findings(data):
    """The findings list of results.json for `data` (a checked results dict)."""
    return [f for f, _ in compute_findings(data)]


# --- the plots ------------------------------------------------------------------------------


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, out_dir, name):
    rel = f"plots/{name}.png"
    (out_dir / "plots").mkdir(exist_ok=True)
    tmp = out_dir / f"plots/.{name}.tmp.png"
    fig.savefig(tmp, dpi=100)
    os.replace(tmp, out_dir / rel)
    _pyplot().close(fig)
    return rel


def _lonlat(dirs):
    """Longitude atan2(x, z) and latitude asin(y) of directions (y up)."""
    import numpy as np

    d = np.asarray(dirs, dtype=float)
    d = d / np.linalg.norm(d, axis=1, keepdims=True)
    return np.arctan2(d[:, 0], d[:, 2]), np.arcsin(np.clip(d[:, 1], -1, 1))


def sphere_field(dirs, values, n_lon=145, n_lat=73, width=0.25):
    """Values at directions spread over a lon/lat grid by a Gaussian kernel of angular width
    `width` (radians) on the sphere: a weighted mean, so it stays within the values' range."""
    import numpy as np

    d = np.asarray(dirs, dtype=float)
    v = np.asarray([np.nan if x is None else x for x in values], dtype=float)
    keep = np.isfinite(v)
    d, v = d[keep] / np.linalg.norm(d[keep], axis=1, keepdims=True), v[keep]
    lon, lat = np.meshgrid(np.linspace(-np.pi, np.pi, n_lon), np.linspace(-np.pi / 2, np.pi / 2, n_lat))
    g = np.stack([np.cos(lat) * np.sin(lon), np.sin(lat), np.cos(lat) * np.cos(lon)], axis=-1)
    w = np.exp((g @ d.T - 1.0) / (width * width))
    return lon, lat, (w @ v) / w.sum(axis=-1)


def plot_direction(case, out_dir):
    ms = [
        m
        for m in case.traversals
        if case.get(m, "direction", "dirs")
        and any(is_num(x) for x in case.get(m, "direction", "box_tests_per_oracle") or [])
    ]
    if not ms:
        return None
    plt = _pyplot()
    vals = [x for m in ms for x in case.get(m, "direction", "box_tests_per_oracle") if is_num(x)]
    vmin, vmax = min(vals), max(vals)
    if vmax <= vmin:
        vmax = vmin + 1e-9
    cols = min(3, len(ms))
    rows = math.ceil(len(ms) / cols)
    fig = plt.figure(figsize=(4.4 * cols, 2.6 * rows + 0.9), layout="constrained")
    mesh = None
    axes = []
    for i, m in enumerate(ms):
        ax = fig.add_subplot(rows, cols, i + 1, projection="mollweide")
        axes.append(ax)
        dirs = case.get(m, "direction", "dirs")
        v = case.get(m, "direction", "box_tests_per_oracle")
        lon, lat, f = sphere_field(dirs, v)
        mesh = ax.pcolormesh(lon, lat, f, vmin=vmin, vmax=vmax, cmap="viridis", shading="gouraud")
        slon, slat = _lonlat(dirs)
        ax.scatter(slon, slat, s=3, c="white", linewidths=0)
        for key, marker, colour in (("best_dir", "o", "white"), ("worst_dir", "X", "red")):
            bd = case.get(m, "direction", key)
            if bd:
                bl, bt = _lonlat([bd])
                ax.scatter(
                    bl,
                    bt,
                    s=60,
                    marker=marker,
                    facecolors="none" if marker == "o" else colour,
                    edgecolors=colour,
                    linewidths=1.5,
                )
        ax.set_xticklabels([])
        ax.set_yticklabels([])
        ax.grid(True, alpha=0.3)
        ax.set_title(m, fontsize=10)
    cb = fig.colorbar(mesh, ax=axes, orientation="horizontal", shrink=0.6, aspect=40, pad=0.02)
    cb.set_label("box tests / oracle (one scale for every method; ○ best, ✕ worst direction)")
    fig.suptitle(f"Direction dependence: {case.title}", fontsize=11)
    return _save(fig, out_dir, f"direction-{case.slug}")


def _bars(ax, labels, series, ylabel, colours=None, stacked=False):
    """Grouped (or stacked) bars: series = [(name, [value or None per label])]."""
    import numpy as np

    x = np.arange(len(labels))
    k = len(series)
    width = 0.8 / (1 if stacked else max(k, 1))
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


def plot_builders(data, si, out_dir):
    scene = data["scenes"][si]
    cs = [Case(data, si, bi) for bi in range(len(scene["builders"]))]
    ms = [
        m
        for m in data["methods"]
        if data["method_info"][m]["family"] not in REFERENCE_FAMILIES and any(m in c.builder["methods"] for c in cs)
    ]
    plt = _pyplot()
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 3.8), layout="constrained")
    _bars(a, ms, [(c.builder["builder"], [c.get(m, *BTO_OUT) for m in ms]) for c in cs], "box tests / oracle (outside)")
    _bars(
        b,
        ms,
        [
            (c.builder["builder"], [None if c.get(m, *MAIN_RATE) is None else c.get(m, *MAIN_RATE) * 1e-6 for m in ms])
            for c in cs
        ],
        "M rays/s (primary, all threads)",
    )
    a.legend(fontsize=8)
    fig.suptitle(f"Builders: {scene['name']}", fontsize=11)
    slug = re.sub(r"[^A-Za-z0-9]+", "_", f"s{si}-{scene['name']}").strip("_")
    return _save(fig, out_dir, f"builders-{slug}")


def plot_outside_inside(case, out_dir):
    ms = [m for m in case.traversals if case.get(m, "outside") is not None or case.get(m, "inside") is not None]
    if not ms:
        return None
    plt = _pyplot()
    if len(ms) > 6:  # many methods: the two panels one above the other, full width
        fig, (a, b) = plt.subplots(2, 1, figsize=(12, 7.6), layout="constrained")
    else:
        fig, (a, b) = plt.subplots(1, 2, figsize=(12, 3.9), layout="constrained", width_ratios=[1, 1.6])
    _bars(
        a,
        ms,
        [("outside", [case.get(m, *BTO_OUT) for m in ms]), ("inside", [case.get(m, *BTO_IN) for m in ms])],
        "box tests / oracle",
        colours=["#90a4ae", "#37474f"],
    )
    a.legend(fontsize=8)
    labels = [f"{m} {w}" for m in ms for w in ("out", "in")]
    series = [(s, [case.get(m, w, "shares", s) for m in ms for w in ("outside", "inside")]) for s in SHARES]
    _bars(b, labels, series, "share of box tests", colours=[SHARE_COLOURS[s] for s in SHARES], stacked=True)
    b.legend(fontsize=8, ncols=4, loc="lower center", bbox_to_anchor=(0.5, 1.0))
    fig.suptitle(f"Outside vs inside: {case.title}", fontsize=11)
    return _save(fig, out_dir, f"inside-{case.slug}")


def plot_naive(case, out_dir):
    ms = case.traversals
    if not case.of(NAIVE_FAMILIES):
        return None
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6), layout="constrained")
    colours = ["#c62828" if case.family(m) in NAIVE_FAMILIES else "#1565c0" for m in ms]
    for ax, (key, label, scale) in zip(
        axes,
        (
            (BTO_OUT, "box tests / oracle (outside)", 1),
            (("outside", "node_visits"), "node visits / ray (outside)", 1),
            (MAIN_RATE, "M rays/s (primary, all threads)", 1e-6),
        ),
    ):
        vals = [None if case.get(m, *key) is None else case.get(m, *key) * scale for m in ms]
        _bars(ax, ms, [("", vals)], label)
        for patch, colour in zip(ax.patches, colours):
            patch.set_color(colour)
    fig.suptitle(f"Naive traversal (red) against the others: {case.title}", fontsize=11)
    return _save(fig, out_dir, f"naive-{case.slug}")


def plot_speed(case, out_dir, columns):
    ms = [m for m in case.methods if case.get(m, "rays_per_s")]
    if not ms or not columns:
        return None
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(11, 3.8), layout="constrained")
    series = []
    for col in columns:
        key = ("rays_per_s",) + col
        series.append(
            (column_label(col), [None if not is_num(case.get(m, *key)) else case.get(m, *key) * 1e-6 for m in ms])
        )
    _bars(ax, ms, series, "M rays/s")
    ax.legend(fontsize=8)
    fig.suptitle(f"Speed: {case.title}", fontsize=11)
    return _save(fig, out_dir, f"speed-{case.slug}")


def column_label(col):
    if col[0] == "gpu":
        return "GPU" + (f" {col[1]}" if len(col) > 1 else "")
    return f"{col[0]}, " + ("1 thread" if col[1] == "1" else "all threads" if col[1] == "all" else f"{col[1]} threads")


# --- the page -------------------------------------------------------------------------------

CSS = """
body{font:15px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:0;color:#1b1f24;background:#f6f7f9}
main{max-width:1180px;margin:0 auto;padding:18px 28px 60px;background:#fff;box-shadow:0 0 12px #0001}
h1{margin:.2em 0 .1em;font-size:28px}h2{margin-top:2em;border-bottom:2px solid #d0d7de;padding-bottom:.2em}
h3{margin:1.5em 0 .4em;font-size:18px}h4{margin:1.2em 0 .3em;color:#444}
table{border-collapse:collapse;margin:.5em 0 1em;font-size:13px}
th,td{border:1px solid #d0d7de;padding:3px 8px;text-align:right;white-space:nowrap}
th{background:#eef1f4;white-space:normal;vertical-align:bottom}.scroll{overflow-x:auto}
td:first-child,th:first-child{text-align:left}
table.meta td{text-align:left;white-space:normal}table.meta th{text-align:left}
.num{font-variant-numeric:tabular-nums}
p.what{color:#555;font-size:14px}p.reading{background:#f0f6ff;border-left:4px solid #1565c0;padding:8px 12px}
figure{margin:.6em 0}figure img{max-width:100%;border:1px solid #e1e4e8}
figcaption{font-size:12px;color:#555}
.grid{display:grid;grid-template-columns:repeat(auto-fill,minmax(340px,1fr));gap:12px}
.grid figure{margin:0}.grid img{width:100%}
ol.findings{padding-left:1.2em}li.finding{margin-bottom:1em}
p.question{font-weight:600;margin:.2em 0}p.answer{margin:.2em 0}
details{font-size:12px;color:#555}nav a{margin-right:1em}
code{background:#eef1f4;padding:1px 4px;border-radius:3px;font-size:13px}
"""

SECTIONS = [
    ("direction", "1. Direction dependence"),
    ("builders", "2. BVH vs SBVH"),
    ("outside-inside", "3. Outside vs inside"),
    ("naive", "4. Naive traversal"),
    ("speed", "5. Speed and cost"),
    ("pictures", "6. Pictures"),
]


def reading_html(sentences):
    if not sentences:
        return ""
    return '<p class="reading">' + " ".join(to_html(s) for s in sentences) + "</p>"


def figure_html(rel, caption):
    if rel is None:
        return ""
    return f'<figure><img src="{esc(rel)}" alt="{esc(caption)}"><figcaption>{esc(caption)}</figcaption></figure>'


def table_html(header, rows):
    """header: [str]; rows: [[str or Num or None]] (a first cell str is a label)."""
    out = ["<table><tr>" + "".join(f"<th>{esc(h)}</th>" for h in header) + "</tr>"]
    for row in rows:
        cells = []
        for c in row:
            cells.append("<td>" + (c.html() if isinstance(c, Num) else "n/a" if c is None else esc(c)) + "</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    return '<div class="scroll">' + "".join(out) + "</table></div>"


def header_html(data):
    scenes = []
    for si, s in enumerate(data["scenes"]):
        t = Num(json_path("scenes", si, "triangles"), s.get("triangles"))
        scenes.append(f"<code>{esc(s['name'])}</code> (" + t.html() + " triangles)")
    rows = [
        ("scenes", ", ".join(scenes)),
        (
            "device",
            esc(data.get("device") or "n/a") + ", " + Num("threads_all", data.get("threads_all")).html() + " threads",
        ),
        (
            "GPU",
            esc(
                data.get("gpu")
                or ("none: " + data["gpu_unavailable"] if isinstance(data.get("gpu_unavailable"), str) else "none")
            ),
        ),
        ("generated", esc(data.get("generated") or "n/a")),
        ("command", f"<code>{esc(data.get('command') or 'n/a')}</code>"),
        ("mode", "quick (small sizes: a smoke run, not a measurement)" if data.get("quick") else "full"),
        (
            "methods",
            ", ".join(f"<code>{esc(m)}</code> ({esc(data['method_info'][m]['family'])})" for m in data["methods"]),
        ),
    ]
    settings = data.get("settings") or {}
    if settings:
        rows.append(
            (
                "settings",
                ", ".join(
                    f"{esc(k)} = "
                    + (Num(json_path("settings", k), v).html() if is_num(v) else esc(v if v is not None else "n/a"))
                    for k, v in settings.items()
                ),
            )
        )
    points = []
    for si, s in enumerate(data["scenes"]):
        for p in s.get("inside_points") or []:
            points.append(f"{esc(s['name'])}: {esc(p.get('label') or '?')}")
    if points:
        rows.append(("inside points", "; ".join(points)))
    body = "".join(f"<tr><th>{esc(k)}</th><td>{v}</td></tr>" for k, v in rows)
    nav = "".join(f'<a href="#{sid}">{esc(title)}</a>' for sid, title in [("findings", "Findings")] + SECTIONS)
    return f'<header><h1>raycode report</h1><table class="meta">{body}</table><nav>{nav}</nav></header>'


def findings_html(found):
    items = []
    for i, (f, parts) in enumerate(found):
        nums = "".join(
            f"<tr><td>{esc(k)}</td><td>" + Num(json_path("findings", i, "numbers", k), v).html() + "</td></tr>"
            for k, v in f["numbers"].items()
        )
        details = f"<details><summary>numbers</summary><table>{nums}</table></details>" if nums else ""
        items.append(
            f'<li class="finding" data-id="{esc(f["id"])}"><p class="question">{esc(f["question"])}</p>'
            f'<p class="answer">{to_html(parts)}</p>{details}</li>'
        )
    return (
        '<section id="findings"><h2>Findings</h2><p class="what">One answer per seed question, over every scene '
        'and builder of the run; the numbers each answer rests on are under "numbers" and in results.json '
        "(<code>findings</code>). The sections below give the measurements case by case.</p>"
        f'<ol class="findings">{"".join(items)}</ol></section>'
    )


WHAT = {
    "direction": "Parallel rays through the scene from each sampled direction (a Fibonacci sphere and the octant "
    "diagonals); colour = box tests per oracle (1 is optimal: the oracle is the least number of boxes "
    "any correct closest-hit traversal tests). The sphere maps are equal-area (Mollweide; longitude "
    "atan2(x, z), latitude asin(y)), interpolated between the sampled directions (white dots). "
    "Spread = worst ÷ best direction.",
    "builders": "The same methods on the trees of each builder: tree statistics and layout bytes, box tests per oracle "
    "(outside rays) and rays/s. The oracle is computed on each tree, so box tests per oracle compare methods "
    "on one tree; the readings compare the builders by box tests per ray and by rays/s.",
    "outside-inside": "Primary rays from the outside camera against rays from the inside points (all points together, "
    "then per point). Every box test is entered (the ray's [tmin, tmax] meets the box), beside (the "
    "ray's line misses it), behind (the box lies wholly before tmin: behind the origin) or beyond "
    "(it starts past the closest hit). The thesis: from inside, subtrees behind the camera get culled "
    "fast, and the stackless methods, which test their own boxes, profit.",
    "naive": "stack-naive (child 0 first) and stack-random (a random child first) against the ordered methods: box "
    "tests per oracle and node visits (outside rays) and rays/s.",
    "speed": "Rays per second of the timed (non-counting) runs, 1 thread and all threads, primary and diffuse rays, "
    "and the GPU where one was used; the bytes of each method's layout and the build time.",
    "pictures": "The shaded picture and one heat map per method (the heat quantity per pixel, every map on the same "
    "scale; the legend is in each image).",
}


def section_direction(data, out_dir):
    settings = data.get("settings") or {}
    parts = []
    if is_num(settings.get("dir_count")):
        parts.append(
            "<p>"
            + Num("settings.dir_count", settings["dir_count"]).html()
            + " directions"
            + (
                (", " + Num("settings.dir_rays", settings["dir_rays"]).html() + " rays each")
                if is_num(settings.get("dir_rays"))
                else ""
            )
            + ".</p>"
        )
    for c in cases(data):
        rel = plot_direction(c, out_dir)
        ms = [m for m in c.traversals if c.get(m, "direction") is not None]
        parts.append(f"<h3>{esc(c.title)}</h3>")
        parts.append(figure_html(rel, f"Box tests per oracle by ray direction, {c.title}"))
        if ms:
            rows = [[m] + [c.num(m, "direction", k) for k in ("best", "median", "worst", "spread")] for m in ms]
            parts.append(table_html(["method", "best", "median", "worst", "spread (worst ÷ best)"], rows))
        parts.append(reading_html(reading_direction(c)))
    return "".join(parts)


def section_builders(data, out_dir):
    parts = []
    for si, scene in enumerate(data["scenes"]):
        cs = [Case(data, si, bi) for bi in range(len(scene["builders"]))]
        layouts = list(dict.fromkeys(k for c in cs for k in (c.builder.get("layout_bytes") or {})))
        rows = []
        for c in cs:
            rows.append(
                [c.builder["builder"]]
                + [c.bnum(k) for k in ("build_ms", "nodes", "leaves", "depth", "refs", "sah_cost")]
                + [c.bnum("layout_bytes", l) for l in layouts]
            )
        parts.append(f"<h3>{esc(scene['name'])}</h3>")
        parts.append(
            table_html(
                ["builder", "build ms", "nodes", "leaves", "depth", "refs", "SAH cost"]
                + [f"{l} bytes" for l in layouts],
                rows,
            )
        )
        parts.append(
            figure_html(
                plot_builders(data, si, out_dir),
                f"Box tests per oracle and rays/s per method and builder, {scene['name']}",
            )
        )
        ms = [
            m
            for m in data["methods"]
            if data["method_info"][m]["family"] not in REFERENCE_FAMILIES and any(m in c.builder["methods"] for c in cs)
        ]
        rows = [
            [m]
            + [
                x
                for c in cs
                for x in (c.num(m, *BTO_OUT), c.num(m, "outside", "box_tests"), c.num(m, *MAIN_RATE, scale="1e-6"))
            ]
            for m in ms
        ]
        parts.append(
            table_html(
                ["method"]
                + [
                    h
                    for c in cs
                    for h in (f"{c.builder['builder']}: box tests / oracle", "box tests / ray", "M rays/s")
                ],
                rows,
            )
        )
        parts.append(reading_html(reading_builders(data, si)))
    return "".join(parts)


def section_outside_inside(data, out_dir):
    parts = []
    for c in cases(data):
        parts.append(f"<h3>{esc(c.title)}</h3>")
        parts.append(
            figure_html(
                plot_outside_inside(c, out_dir),
                f"Box tests per oracle and box-test outcomes outside and inside, {c.title}",
            )
        )
        labels = list(
            dict.fromkeys(
                p.get("label") or f"point {i}"
                for m in c.traversals
                for i, p in enumerate(c.get(m, "inside", "points") or [])
            )
        )
        rows = []
        for m in c.traversals:
            row = [m, c.num(m, *BTO_OUT), c.num(m, *BTO_IN)]
            pts = c.get(m, "inside", "points") or []
            for label in labels:
                i = next((i for i, p in enumerate(pts) if (p.get("label") or f"point {i}") == label), None)
                row.append(None if i is None else c.num(m, "inside", "points", i, "box_tests_per_oracle"))
            rows.append(row)
        parts.append(table_html(["box tests / oracle", "outside", "inside (all points)"] + labels, rows))
        rows = [
            [m] + [c.num(m, w, "shares", s, scale="100") for w in ("outside", "inside") for s in SHARES]
            for m in c.traversals
        ]
        parts.append(
            table_html(["outcome shares %"] + [f"{w} {s}" for w in ("outside", "inside") for s in SHARES], rows)
        )
        parts.append(reading_html(reading_outside_inside(c)))
    return "".join(parts)


def section_naive(data, out_dir):
    parts = []
    for c in cases(data):
        parts.append(f"<h3>{esc(c.title)}</h3>")
        parts.append(figure_html(plot_naive(c, out_dir), f"Naive traversal against the others, {c.title}"))
        rows = [
            [
                m,
                c.family(m),
                c.num(m, *BTO_OUT),
                c.num(m, "outside", "node_visits"),
                c.num(m, "outside", "box_tests"),
                c.num(m, *MAIN_RATE, scale="1e-6"),
            ]
            for m in c.traversals
        ]
        parts.append(
            table_html(
                [
                    "method",
                    "family",
                    "box tests / oracle",
                    "node visits / ray",
                    "box tests / ray",
                    "M rays/s (primary, all threads)",
                ],
                rows,
            )
        )
        parts.append(reading_html(reading_naive(c)))
    return "".join(parts)


def section_speed(data, out_dir):
    parts = []
    for c in cases(data):
        cols = rate_columns(data, [c])
        parts.append(f"<h3>{esc(c.title)}</h3>")
        parts.append(figure_html(plot_speed(c, out_dir, cols), f"Rays per second, {c.title}"))
        rows = [
            [m]
            + [c.num(m, "rays_per_s", *col, scale="1e-6") for col in cols]
            + [c.get(m, "layout") or "n/a", c.num(m, "layout_bytes")]
            for m in c.methods
        ]
        parts.append(
            table_html(
                ["method"] + [f"{column_label(col)} (M rays/s)" for col in cols] + ["layout", "layout bytes"], rows
            )
        )
        parts.append(reading_html(reading_speed(c)))
        # The warp model (raycode report --warp-model; docs/warp-model.md), when present.
        kinds = sorted({k for m in c.methods for k in (c.get(m, "warp_model") or {})})
        if kinds:
            wrows = [
                [f"{m} ({k})"]
                + [c.num(m, "warp_model", k, f) for f in ("simd_efficiency", "sectors_per_step")]
                + [c.num(m, "warp_model", k, "stack", f) for f in ("peak_depth", "local_bytes_used")]
                for m in c.methods
                for k in kinds
                if c.get(m, "warp_model", k) is not None
            ]
            parts.append(
                table_html(
                    ["warp model", "SIMD efficiency", "32-byte sectors / warp step", "stack peak", "local bytes"],
                    wrows,
                )
            )
    return "".join(parts)


def section_pictures(data, out_dir):
    parts = []
    for c in cases(data):
        heat = c.builder.get("heat") or {}
        q = (heat.get("quantity") or "heat").replace("_", " ")
        cells = []
        if c.builder.get("shaded_image"):
            cells.append(figure_html(c.builder["shaded_image"], f"shaded, {c.title}"))
        for m in c.methods:
            rel = (heat.get("images") or {}).get(m)
            if rel:
                cells.append(
                    f'<figure><img src="{esc(rel)}" alt="{esc(m)}: {esc(q)}"><figcaption>{esc(m)}: {esc(q)} '
                    f'(scale up to {c.bnum("heat", "scale_max").html()})</figcaption></figure>'
                )
        parts.append(f"<h3>{esc(c.title)}</h3>")
        parts.append(f'<div class="grid">{"".join(cells)}</div>' if cells else "<p>No pictures for this case.</p>")
        parts.append(reading_html(reading_pictures(c)))
    return "".join(parts)


BUILDERS = {
    "direction": section_direction,
    "builders": section_builders,
    "outside-inside": section_outside_inside,
    "naive": section_naive,
    "speed": section_speed,
    "pictures": section_pictures,
}


def page_html(data, found, out_dir):
    body = [header_html(data), findings_html(found)]
    for sid, title in SECTIONS:
        body.append(
            f'<section id="{sid}"><h2>{esc(title)}</h2><p class="what">{esc(WHAT[sid])}</p>'
            f"{BUILDERS[sid](data, out_dir)}</section>"
        )
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>raycode report</title>'
        f'<meta name="viewport" content="width=device-width, initial-scale=1"><style>{CSS}</style></head>'
        f'<body><main>{"".join(body)}</main></body></html>\n'
    )


def write_atomic(path, text):
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def run(out_dir):
    out_dir = Path(out_dir)
    data = load_results(out_dir)
    found = compute_findings(data)
    page = page_html(data, found, out_dir)
    write_atomic(out_dir / "index.html", page)
    data["findings"] = [f for f, _ in found]
    write_atomic(out_dir / "results.json", json.dumps(data, indent=2, ensure_ascii=False, allow_nan=False) + "\n")
    return out_dir / "index.html"


def main(argv=None):
    ap = argparse.ArgumentParser(prog=PROG, description="Write the report page of a `raycode report` folder.")
    ap.add_argument("dir", help="the folder of `raycode report --out` (holds results.json)")
    args = ap.parse_args(argv)
    try:
        page = run(args.dir)
    except ReportError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 1
    except OSError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 1
    print(page)
    return 0


if __name__ == "__main__":
    sys.exit(main())
