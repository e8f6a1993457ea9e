"""The readings: sentences (lists of strings and Nums) built from one case's numbers by the rules
and thresholds below. Every speed comparison is a paired ratio of the interleaved speed samples
(raycode._ratio) with its interval and verdict; counters (box tests, spreads) are compared by
their margins."""
from __future__ import annotations

import statistics

from .model import (MAIN_RATE, MAIN_SPEED, Case, Derived, best, is_naive, is_ray_code, is_skip,
                    is_stack, is_stackless, pick_baseline, worst)
from .numbers import Num, dig, is_num, names

# Thresholds of the counter readings. Ratios within a margin of 1 count as a tie.
SPREAD_MARGIN = 0.05  # a spread is lower than another when at most (1 - margin) times it
BOX_MARGIN = 0.03  # box-test ratio: fewer below 1 - margin, more above 1 + margin
BEHIND_GROWTH_MIN = 0.02  # the behind share grows inside when it rises by this (absolute)
PROFIT_MARGIN = 0.03  # stackless profit: their inside/outside ratio <= (1 - margin) x stack's
NAIVE_MARGIN = 0.05  # naive order loses when it tests at least (1 + margin) x the best's boxes

SHARES = ("entered", "beside", "behind", "beyond")
DIR_KEY = ("direction", "spread")
BTO_OUT = ("outside", "box_tests_per_oracle")
BTO_IN = ("inside", "box_tests_per_oracle")


def median(values):
    values = [v for v in values if is_num(v)]
    return statistics.median(values) if values else None


def side(ratio, margin):
    """+1 above 1 + margin, -1 below 1 - margin, 0 within the margin or for None."""
    if ratio is None:
        return 0
    return 1 if ratio > 1 + margin else -1 if ratio < 1 - margin else 0


def label(where: str, kind="primary", threads="all") -> str:
    return f"{where} · {kind} rays, {'1 thread' if threads == '1' else threads + ' threads'}"


def compare_methods(derived: Derived, ca: Case, ma, cb: Case, mb, kind="primary", threads="all", tb=None):
    """Speed of (ca, ma) over (cb, mb) from their paired samples (tb: b's thread count)."""
    tb = tb or threads
    return derived.compare(ca.seconds(derived, ma, kind, threads), cb.seconds(derived, mb, kind, tb),
                           label(f"{ca.title} · {ma}", kind, threads), label(f"{cb.title} · {mb}", kind, tb))


def compare_embree(derived: Derived, case: Case, m, kind="primary", threads="all"):
    return derived.compare(case.seconds(derived, m, kind, threads),
                           derived.speed(case.si, "embree", kind, threads),
                           label(f"{case.title} · {m}", kind, threads),
                           label(f"{case.scene['name']} · Embree", kind, threads))


def direction_pair(case: Case):
    """(best ray-code method, best reference method, its group's label) by direction spread."""
    spread = lambda m: case.get(m, *DIR_KEY)  # noqa: E731
    rc = best(case.of(is_ray_code, DIR_KEY), spread)
    group, group_label = case.of(is_skip, DIR_KEY), "skip"
    if not group:
        group = [m for m in case.of(lambda i: not is_ray_code(i), DIR_KEY)]
        group_label = "other"
    return rc, best(group, spread), group_label


def reading_direction(case: Case, derived: Derived = None):
    ms = [m for m in case.traversals if is_num(case.get(m, *DIR_KEY))]
    if not ms:
        return [["No method has direction data here."]]
    spread = lambda m: case.get(m, *DIR_KEY)  # noqa: E731
    lo, hi = best(ms, spread), worst(ms, spread)

    def clause(m):
        return [f"{m}'s worst direction costs ", case.num(m, *DIR_KEY), "× its best (",
                case.num(m, "direction", "worst"), " against ", case.num(m, "direction", "best"),
                " box tests per oracle)"]

    s = clause(lo)
    if hi != lo:
        s += ["; "] + clause(hi)
    out = [s + [f": {lo} depends least on the direction" + (f", {hi} most." if hi != lo else ".")]]
    rc, ref, group = direction_pair(case)
    if rc is not None and ref is not None:
        a, b = case.num(rc, *DIR_KEY), case.num(ref, *DIR_KEY)
        if spread(rc) <= spread(ref) * (1 - SPREAD_MARGIN):
            out.append([f"Ray codes cut the spread from {ref}'s ", b, f"× (the best {group} method) to {rc}'s ", a, "×."])
        elif spread(rc) >= spread(ref) * (1 + SPREAD_MARGIN):
            out.append([f"Ray codes do not cut the spread here: {rc}'s ", a, f"× against {ref}'s ", b,
                        f"× (the best {group} method)."])
        else:
            out.append([f"Ray codes tie with the best {group} method here: {rc}'s ", a, f"× against {ref}'s ", b, "×."])
    return out


def verdict_lists(comparisons):
    """{"wins": [(m, cmp)], "loses": [...], "within noise": [...]} in the order given."""
    out = {"wins": [], "loses": [], "within noise": []}
    for m, c in comparisons:
        out[c.verdict].append((m, c))
    return out


def reading_builders(data, si, derived: Derived):
    scene = data["scenes"][si]
    base_i, others = pick_baseline(scene)
    base = Case(data, si, base_i)
    if not others:
        return [[f"Only one builder ({base.name}) was run on this scene: nothing to compare."]]
    out = []
    for oi in others:
        o = Case(data, si, oi)
        on, bn = o.name, base.name

        def bratio(key):
            a, b = dig(o.builder, key), dig(base.builder, key)
            return Num(o.path(key), a / b if is_num(a) and is_num(b) and b != 0 else None, "1", base.path(key))

        out.append([f"{on} against {bn}: ", bratio("refs"), "× the references, ", bratio("sah_cost"),
                    "× the SAH cost, ", bratio("build_ms"), "× the build time."])
        common = [m for m in o.traversals if m in base.builder["methods"]]
        fewer, more = [], []
        for m in common:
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
        cmps = [(m, c) for m in common if (c := compare_methods(derived, o, m, base, m)) is not None]
        by = verdict_lists(cmps)
        for v in ("wins", "loses", "within noise"):
            if by[v]:
                s = [f"{on} against {bn}, rays/s (primary rays, all threads), {v} for "]
                for j, (m, c) in enumerate(by[v]):
                    s += [(", " if j else "") + f"{m}: "] + c.parts()
                out.append(s + ["."])
        if by["wins"] and not by["loses"]:
            out.append([f"Verdict: {on} wins on speed on this scene."])
        elif by["loses"] and not by["wins"]:
            out.append([f"Verdict: {on} loses on speed on this scene."])
        elif by["wins"] and by["loses"]:
            out.append([f"Verdict: mixed: {on} wins for {names(m for m, _ in by['wins'])}, "
                        f"loses for {names(m for m, _ in by['loses'])}."])
        elif cmps:
            out.append([f"Verdict: {on} and {bn} trace at the same speed within noise."])
    return out


def outside_inside_case(case: Case):
    """The numbers of the thesis for one case: per method the behind shares and the inside/outside
    ratio of box tests per oracle; the case's medians; whether the thesis holds."""
    ms = [m for m in case.traversals
          if is_num(case.get(m, "outside", "shares", "behind")) and is_num(case.get(m, "inside", "shares", "behind"))]
    if not ms:
        return None
    bo = median(case.get(m, "outside", "shares", "behind") for m in ms)
    bi = median(case.get(m, "inside", "shares", "behind") for m in ms)
    change = {m: case.ratio(m, BTO_IN, m, BTO_OUT) for m in case.traversals}
    stackless, stack = case.of(is_stackless), case.of(is_stack)
    sl = median(change[m].value for m in stackless)
    st = median(change[m].value for m in stack)
    grows = bi - bo >= BEHIND_GROWTH_MIN
    profits = None if sl is None or st is None else sl <= st * (1 - PROFIT_MARGIN)
    return {"methods": ms, "behind_out": bo, "behind_in": bi, "change": change, "stackless": sl, "stack": st,
            "stackless_methods": stackless, "stack_methods": stack,
            "grows": grows, "profits": profits, "holds": grows and (profits is None or profits)}


def reading_outside_inside(case: Case, derived: Derived = None):
    t = outside_inside_case(case)
    if t is None:
        return [["No method has both outside and inside counts here."]]
    s = ["Behind-origin share of the box tests, outside → inside: "]
    for j, m in enumerate(t["methods"]):
        s += [(", " if j else "") + f"{m} ", case.num(m, "outside", "shares", "behind", scale="100"), "% → ",
              case.num(m, "inside", "shares", "behind", scale="100"), "%"]
    out = [s + ["."]]
    up = [m for m in t["methods"]
          if case.get(m, "inside", "shares", "behind") - case.get(m, "outside", "shares", "behind") >= BEHIND_GROWTH_MIN]
    out.append([("The behind share grows inside for " + names(up) + "; " if up
                 else "The behind share grows inside for no method; ")
                + ("it grows for the methods' median: " if t["grows"] else "it does not grow for the methods' median: ")
                + ("culling behind the origin matters inside." if t["grows"] else "inside rays meet no more behind boxes.")])
    for ms, group in ((t["stackless_methods"], "stackless"), (t["stack_methods"], "stack")):
        ms = [m for m in ms if t["change"][m].value is not None]
        if ms:
            s = [f"Box tests per oracle, inside ÷ outside ({group}): "]
            for j, m in enumerate(ms):
                s += [(", " if j else "") + f"{m} ", t["change"][m], "×"]
            out.append(s + ["."])
    if t["profits"] is None:
        out.append(["Stackless against stack methods: not measured (the run lacks one of the two)."])
    elif t["profits"]:
        out.append(["The stackless methods' box tests per oracle drop further inside than the stack methods' (medians)."])
    else:
        out.append(["The stackless methods do not profit more inside than the stack methods (medians)."])
    out.append(["Verdict: the thesis " + ("holds" if t["holds"] else "fails") + " on this case."])
    return out


def naive_case(case: Case):
    """(best ordered method by box tests per oracle outside, fastest ordered method, naive
    methods, ordered methods)."""
    ordered = case.of(lambda i: not is_naive(i), BTO_OUT)
    naive = case.of(is_naive, BTO_OUT)
    if not ordered or not naive:
        return None
    b = best(ordered, lambda m: case.get(m, *BTO_OUT))
    f = worst(case.of(lambda i: not is_naive(i), MAIN_RATE), lambda m: case.get(m, *MAIN_RATE))
    return b, f, naive, ordered


def reading_naive(case: Case, derived: Derived):
    t = naive_case(case)
    if t is None:
        return [["The run has no naive method, or no other method, with outside counts here."]]
    b, f, naive, _ = t
    out = []
    for n in naive:
        s = [f"{n} tests ", case.ratio(n, BTO_OUT, b, BTO_OUT),
             f"× the boxes per oracle of {b} (the best ordered method), makes ",
             case.ratio(n, ("outside", "node_visits"), b, ("outside", "node_visits")), "× its node visits"]
        c = compare_methods(derived, case, n, case, f) if f is not None else None
        if c is not None:
            s += [" and traces at "] + c.parts() + [f" the rays/s of {f} (the fastest ordered method)"]
        r = case.ratio(n, BTO_OUT, b, BTO_OUT).value
        out.append(s + ["." if r is None else ": naive order " + ("loses." if r >= 1 + NAIVE_MARGIN else "holds up.")])
    return out


def reading_speed(case: Case, derived: Derived):
    rated = [m for m in case.traversals if is_num(case.get(m, *MAIN_RATE))]
    if not rated:
        return [["No method has a primary-ray rate on all threads here."]]
    rate = lambda m: case.get(m, *MAIN_RATE)  # noqa: E731
    f, s = worst(rated, rate), best(rated, rate)
    first = [f"{f} is fastest at ", case.num(f, *MAIN_RATE, scale="1e-6"), " M rays/s (primary rays, all threads)"]
    c = compare_methods(derived, case, f, case, s) if s != f else None
    out = [first + ([", "] + c.parts() + [f" the slowest, {s}."] if c is not None else ["."])]
    scaling = compare_methods(derived, case, f, case, f, "primary", "all", tb="1")
    if scaling is not None:
        out.append([f"{f} scales "] + scaling.parts() + [" from one thread to all ",
                                                       Num("threads_all", case.data.get("threads_all")), "."])
    if case.data.get("embree") is not None:
        e = compare_embree(derived, case, f, *MAIN_SPEED)
        if e is not None:
            out.append([f"Against Embree on the same rays, {f} traces at "] + e.parts() + [" Embree's rays/s."])
    sized = [m for m in case.traversals if is_num(case.get(m, "layout_bytes"))]
    if sized:
        size = lambda m: case.get(m, "layout_bytes")  # noqa: E731
        small, big = best(sized, size), worst(sized, size)
        s = [f"The smallest layout is {case.get(small, 'layout') or small}'s (", case.num(small, "layout_bytes"),
             f" bytes, {small})"]
        if size(big) != size(small):
            s += [f", the largest {case.get(big, 'layout') or big}'s (", case.num(big, "layout_bytes"), f" bytes, {big})"]
        out.append(s + ["; the tree took ", case.bnum("build_ms"), " ms to build."])
    return out


def reading_pictures(case: Case, derived: Derived = None):
    heat = case.builder.get("heat") or {}
    q = heat.get("quantity")
    if not q:
        return []
    ms = [m for m in case.traversals if is_num(case.get(m, "outside", q))]
    s = ["Every heat map shares one scale, up to ", case.bnum("heat", "scale_max"), f" {q.replace('_', ' ')} per pixel"]
    if ms:
        per = lambda m: case.get(m, "outside", q)  # noqa: E731
        lo, hi = best(ms, per), worst(ms, per)
        s += [f"; on the outside rays {lo} makes the fewest per ray (", case.num(lo, "outside", q), ")"]
        if hi != lo:
            s += [f", {hi} the most (", case.num(hi, "outside", q), ")"]
    return [s + ["."]]
