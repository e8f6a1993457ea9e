"""The findings: one answer per seed question over every scene and builder of the run, each with
the numbers it states, the methods each of its rules took and the paired comparisons it rests
on. They go to DIR/findings.json with every comparison the page shows (results.json is the
measurements only)."""
from __future__ import annotations

import statistics

from .model import Case, Derived, best, cases, is_ray_code, is_skip, is_timed_on_cpu, pick_baseline
from .numbers import FINDINGS_FILE, Num, dig, is_num, json_path, names, plain
from .readings import (BEHIND_GROWTH_MIN, BTO_OUT, DIR_KEY, NAIVE_MARGIN, PROFIT_MARGIN, SPREAD_MARGIN,
                       compare_embree, compare_methods, direction_pair, median, naive_case, outside_inside_case, verdict_lists)

FINDINGS_FORMAT = "raycode-findings-1"

QUESTIONS = [
    ("direction", "Does the cost of a traversal depend on the ray direction, and do ray codes make it less dependent?"),
    ("bvh_vs_sbvh", "Does the SBVH (spatial splits) trace faster than the SAH BVH, and at what build cost?"),
    ("outside_inside", "From inside a scene, do subtrees behind the camera get culled fast (behind-origin tests), "
                       "and do the stackless methods, which test their own boxes, profit?"),
    ("naive", "How much do naive child orders (stack-naive, stack-random) cost against ordered traversal?"),
    ("embree", "Where does raycode stand against Embree (rtcIntersect1 on the same rays and thread count)?"),
]


class FindingBuilder:
    """A finding whose every number is in its `numbers` (the page points at them there), with the
    methods each rule took and the comparisons it rests on."""

    def __init__(self, index, fid, question, derived: Derived):
        self.index, self.id, self.question, self.derived = index, fid, question, derived
        self.numbers, self.methods, self.comparisons = {}, {}, []

    def n(self, name, value, scale="1"):
        assert "." not in name
        self.numbers[name] = value
        return Num(json_path("findings", self.index, "numbers", name), value, scale, file=FINDINGS_FILE)

    def ref(self, name):
        """The number `name` again."""
        return Num(json_path("findings", self.index, "numbers", name), self.numbers[name], file=FINDINGS_FILE)

    def took(self, role, methods):
        """Records that the rule `role` took these methods (in the table order of the run)."""
        have = set(self.methods.get(role, [])) | set(methods)
        self.methods[role] = [m for m in self.derived.data["methods"] if m in have]

    def rests_on(self, comparison):
        if comparison is not None and comparison.index not in self.comparisons:
            self.comparisons.append(comparison.index)
        return comparison

    def done(self, parts):
        return {"id": self.id, "question": self.question, "answer": plain(parts), "numbers": self.numbers,
                "methods": self.methods, "comparisons": self.comparisons}, parts


def _verdict(k, n, yes, partly, no):
    return yes if k == n else no if k == 0 else partly


def _tally(fb, by, noun):
    """'wins in 3, loses in 1 and is within noise in 2 of 6 <noun>' with the counts as numbers."""
    total = sum(len(v) for v in by.values())
    return ["faster in ", fb.n("comparisons_wins", len(by["wins"])), ", slower in ",
            fb.n("comparisons_loses", len(by["loses"])), " and within noise in ",
            fb.n("comparisons_within_noise", len(by["within noise"])), " of ", fb.n("comparisons", total), f" {noun}"]


def _overall(by):
    if by["wins"] and by["loses"]:
        return "is mixed"
    return "wins" if by["wins"] else "loses" if by["loses"] else "is within noise"


def finding_direction(data, fb):
    rows = []
    for c in cases(data):
        rc, ref, group = direction_pair(c)
        fb.took("ray_code", c.of(is_ray_code, DIR_KEY))
        fb.took("skip", c.of(is_skip, DIR_KEY))
        lo = best([m for m in c.traversals if is_num(c.get(m, *DIR_KEY))], lambda m, c=c: c.get(m, *DIR_KEY))
        if rc is not None and ref is not None:
            rows.append((c.get(rc, *DIR_KEY), c.get(ref, *DIR_KEY), lo, group == "skip"))
    if not rows:
        return fb.done(["Not measured: no scene and builder has direction data for both a ray-code method and "
                        "another method."])
    n = len(rows)
    k = sum(1 for r, s, _, _ in rows if r <= s * (1 - SPREAD_MARGIN))
    winners = [lo for _, _, lo, _ in rows]
    top = max(dict.fromkeys(winners), key=winners.count)
    group = "skip" if all(skip for *_, skip in rows) else "other"
    return fb.done([
        _verdict(k, n, "Yes: ", "Partly: ", "No: "),
        f"ray codes cut the direction spread (worst ÷ best box tests per oracle) below the {group} methods' in ",
        fb.n("cases_ray_codes_lower", k), " of ", fb.n("cases", n), " scene × builder cases: median spread ",
        fb.n("median_spread_best_ray_code", median(r for r, *_ in rows)),
        "× for the best ray-code method against ", fb.n(f"median_spread_best_{group}", median(s for _, s, *_ in rows)),
        f"× for the best {group} method; the lowest spread is {top}'s in ",
        fb.n(f"cases_lowest_spread_{top}", winners.count(top)), " of ", fb.ref("cases"),
        " cases (a spread counts as lower at ", fb.n("spread_margin", SPREAD_MARGIN, "100"), "% below).",
    ])


def finding_builders(data, fb):
    cmps, boxes, ratios, pairs = [], [], {"build_ms": [], "refs": [], "sah_cost": []}, []
    for si, scene in enumerate(data["scenes"]):
        base_i, others = pick_baseline(scene)
        sb = [i for i in others if "sbvh" in scene["builders"][i]["builder"]]
        if not sb:
            continue
        o, base = Case(data, si, sb[0]), Case(data, si, base_i)
        pairs.append((o.name, base.name))
        common = [m for m in o.traversals if m in base.builder["methods"]]
        fb.took("compared", common)
        for m in common:
            c = fb.rests_on(compare_methods(fb.derived, o, m, base, m))
            if c is not None:
                cmps.append((m, c))
        boxes += [o.ratio(m, ("outside", "box_tests"), m, ("outside", "box_tests"), base).value for m in common]
        for key, lst in ratios.items():
            a, b = dig(o.builder, key), dig(base.builder, key)
            lst.append(a / b if is_num(a) and is_num(b) and b != 0 else None)
    if not pairs:
        built = sorted({b["builder"] for s in data["scenes"] for b in s["builders"]})
        return fb.done([f"Not measured: the run built only {names(built)}, not an SBVH beside another builder."])
    o_name, b_name = pairs[0] if len(set(pairs)) == 1 else ("the SBVH", "the SAH BVH")
    parts = []
    if not cmps:
        parts += ["Not measured on speed (no paired timings of primary rays on all threads)."]
    else:
        by = verdict_lists(cmps)
        parts += [f"{o_name} {_overall(by)} on speed against {b_name}: it traces "]
        parts += _tally(fb, by, "method × scene comparisons")
        parts += [", at a median ", fb.n("median_rays_per_s_ratio", statistics.median(c.ratio for _, c in cmps)),
                  "× the rays/s (primary rays, all threads; each comparison a paired ratio with its 95% interval)."]
    cost = [(fb.n(f"median_{key}_ratio", median(lst)), what)
            for (key, lst), what in zip(ratios.items(), ("the build time", "the references", "the SAH cost"))
            if median(lst) is not None]
    mb = median(boxes)
    if mb is not None or cost:
        parts += [f" {o_name} needs "]
        if mb is not None:
            parts += [fb.n("median_box_tests_ratio", mb), "× the box tests per outside ray" + (", for " if cost else "")]
        for j, (n, what) in enumerate(cost):
            parts += [("" if j == 0 else " and " if j == len(cost) - 1 else ", "), n, f"× {what}"]
        parts += [f" of {b_name}."]
    return fb.done(parts)


def finding_outside_inside(data, fb):
    ts = []
    for c in cases(data):
        t = outside_inside_case(c)
        if t is not None:
            ts.append(t)
            fb.took("stackless", t["stackless_methods"])
            fb.took("stack", t["stack_methods"])
    if not ts:
        return fb.done(["Not measured: no method has both outside and inside counts."])
    n, k, g = len(ts), sum(t["holds"] for t in ts), sum(t["grows"] for t in ts)
    parts = [
        f"{_verdict(k, n, 'The thesis holds', 'The thesis holds in part', 'The thesis fails')}: it holds in ",
        fb.n("cases_thesis_holds", k), " of ", fb.n("cases", n),
        " scene × builder cases. Inside, the behind-origin share of the box tests is ",
        fb.n("median_behind_share_inside", median(t["behind_in"] for t in ts), "100"), "% against ",
        fb.n("median_behind_share_outside", median(t["behind_out"] for t in ts), "100"),
        "% outside (medians over methods and cases); it grows by at least ",
        fb.n("behind_growth_min", BEHIND_GROWTH_MIN, "100"), " points in ", fb.n("cases_behind_grows", g), " cases.",
    ]
    sl, st = median(t["stackless"] for t in ts), median(t["stack"] for t in ts)
    if sl is not None and st is not None:
        parts += [" Box tests per oracle change by ", fb.n("median_change_stackless", sl),
                  "× from outside to inside for the stackless methods against ", fb.n("median_change_stack", st),
                  "× for the stack methods: the stackless methods "
                  + ("profit" if sl <= st * (1 - PROFIT_MARGIN) else "do not profit") + " (by the margin of ",
                  fb.n("profit_margin", PROFIT_MARGIN, "100"), "%)."]
    else:
        parts += [" Stackless against stack methods is not measured: the run lacks one of the two."]
    return fb.done(parts)


def finding_naive(data, fb):
    per, bests = {}, []
    for c in cases(data):
        t = naive_case(c)
        if t is None:
            continue
        b, f, naive, ordered = t
        fb.took("naive", naive)
        fb.took("ordered", ordered)
        bests.append(b)
        for m in naive:
            ratio = c.ratio(m, BTO_OUT, b, BTO_OUT).value
            if ratio is None:
                continue
            r = per.setdefault(m, {"boxes": [], "speed": []})
            r["boxes"].append(ratio)
            cmp = fb.rests_on(compare_methods(fb.derived, c, m, c, f)) if f is not None else None
            if cmp is not None:
                r["speed"].append(cmp)
    if not per:
        return fb.done(["Not measured: the run has no naive method beside an ordered one with outside counts."])
    top = max(dict.fromkeys(bests), key=bests.count)
    loses = [m for m in per if median(per[m]["boxes"]) >= 1 + NAIVE_MARGIN]
    holds = [m for m in per if m not in loses]
    verdict = ("Naive order loses" if not holds else "Naive order holds up" if not loses
               else f"Naive order loses for {names(loses)} and holds up for {names(holds)}")
    parts = [f"{verdict}: "]
    for j, m in enumerate(per):
        parts += [("; " if j else "") + f"{m} tests ", fb.n(f"{m}_box_tests_per_oracle_ratio", median(per[m]["boxes"])),
                  "× the boxes per oracle of the best ordered method"]
        sp = per[m]["speed"]
        if sp:
            by = verdict_lists((m, c) for c in sp)
            parts += [" and traces at a median ", fb.n(f"{m}_rays_per_s_ratio", statistics.median(c.ratio for c in sp)),
                      "× the rays/s of the fastest ordered method (slower in ",
                      fb.n(f"{m}_comparisons_loses", len(by["loses"])), " of ", fb.n(f"{m}_comparisons", len(sp)),
                      " paired comparisons)"]
    parts += [" (medians over ", fb.n("cases", len(bests)), f" scene × builder cases; the best ordered method is {top} in ",
              fb.n(f"cases_best_{top}", bests.count(top)), "; naive order loses at ",
              fb.n("naive_margin", NAIVE_MARGIN, "100"), "% more box tests)."]
    return fb.done(parts)


def fastest(data, derived, si, kind, threads):
    """(case, method) of the smallest median time of scene si's speed samples among the methods
    timed on the CPU, or None."""
    timed = []
    for bi in range(len(data["scenes"][si]["builders"])):
        c = Case(data, si, bi)
        for m in c.of(is_timed_on_cpu):
            s = c.seconds(derived, m, kind, threads)
            if s is not None:
                timed.append((statistics.median(s[1]), bi, m))
    if not timed:
        return None
    _, bi, m = min(timed)
    return Case(data, si, bi), m


def finding_embree(data, fb):
    if data.get("embree") is None:
        why = data.get("embree_unavailable") or "no reason given"
        return fb.done([f"Not measured: raycode was built without Embree ({why})."])
    rows = []
    for si, scene in enumerate(data["scenes"]):
        for c in (Case(data, si, bi) for bi in range(len(scene["builders"]))):
            fb.took("candidates", [m for m in c.of(is_timed_on_cpu) if c.seconds(fb.derived, m) is not None])
        for kind, s in (dig(scene, "speed", "sets") or {}).items():
            for threads in (dig(scene, "speed", "threads") or {}):
                best_cm = fastest(data, fb.derived, si, kind, threads)
                if best_cm is None:
                    continue
                c, m = best_cm
                cmp = fb.rests_on(compare_embree(fb.derived, c, m, kind, threads))
                if cmp is not None:
                    rows.append((f"{c.name} {m}", cmp))
    if not rows:
        return fb.done(["Not measured: no scene has Embree's timings beside raycode's."])
    by = verdict_lists(rows)
    tops = [m for m, _ in rows]
    top = max(dict.fromkeys(tops), key=tops.count)
    parts = [f"raycode {_overall(by)} against Embree: its fastest method per scene × ray set × thread count traces "]
    parts += _tally(fb, by, "scene × set × thread cases")
    parts += [" at a median ", fb.n("median_rays_per_s_ratio", statistics.median(c.ratio for _, c in rows)),
              f"× Embree's rays/s; the fastest is {top} in ", fb.n("cases_fastest_top", tops.count(top)),
              " of them (each case a paired ratio with its 95% interval)."]
    return fb.done(parts)


FINDERS = {
    "direction": finding_direction,
    "bvh_vs_sbvh": finding_builders,
    "outside_inside": finding_outside_inside,
    "naive": finding_naive,
    "embree": finding_embree,
}


def compute_findings(data, derived: Derived):
    """[(finding dict, sentence parts for the page)], one per seed question."""
    return [FINDERS[fid](data, FindingBuilder(i, fid, q, derived)) for i, (fid, q) in enumerate(QUESTIONS)]


def embree_rates(data, derived: Derived):
    """Per scene Embree's rays/s = rays / median(seconds), per set and thread count (None without)."""
    out = []
    for si, scene in enumerate(data["scenes"]):
        rates = {}
        for kind, s in (dig(scene, "speed", "sets") or {}).items():
            for t in (dig(scene, "speed", "threads") or {}):
                got = derived.speed(si, "embree", kind, t)
                if got is not None:
                    rates.setdefault(kind, {})[t] = s["rays"] / statistics.median(got[1])
        out.append(rates or None)
    return out


def findings_document(data, derived: Derived, found) -> dict:
    """The content of DIR/findings.json."""
    return {"format": FINDINGS_FORMAT, "results": "results.json", "findings": [f for f, _ in found],
            "comparisons": derived.comparisons, "embree_rays_per_s": embree_rates(data, derived)}


def findings_of(data) -> list:
    """The findings of a checked results dict (without the page's readings)."""
    return [f for f, _ in compute_findings(data, Derived(data))]
