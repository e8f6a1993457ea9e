"""The tables of a `peers` run (Markdown): per scene and thread count, raycode's rate per call and
input set and its speed over each peer (raycode._ratio.paired_ratio, paired by round), with the
Python call's overhead over the C++ call; then how every tool's answers agreed with the
reference's, and which tools ran how."""
from __future__ import annotations

from ._peers import CORE, RAYCODE, summary
from ._record import values
from ._tables import _scene_label, cell


def _ratio_tables(run: dict) -> list[str]:
    out = []
    peers = [pid for pid in run["tools"] if pid not in (RAYCODE, CORE)]
    ratios = {(r["scene"], r["call"], r["set"], r["threads"], r["tool"]): r for r in run["ratios"]}
    overhead = {(o["scene"], o["call"], o["set"], o["threads"]): o for o in run["overhead"]}
    ours = [s for s in run["series"] if s["tool"] == RAYCODE]
    rounds = len(run["rounds"])
    differ = {(a["scene"], a["call"], a["set"], a["tool"]) for a in run["agreement"]
              if not a["agrees"]}
    for scene in values(ours, "scene"):
        tri = run["inputs"][scene]["triangles"]
        for threads in values(ours, "threads"):
            rows = [s for s in ours if s["scene"] == scene and s["threads"] == threads]
            shown = [p for p in peers if any(k[0] == scene and k[3] == threads and k[4] == p
                                             for k in ratios)]
            word = "thread" if threads == 1 else "threads"
            out.append(f"\n### {_scene_label(scene)} ({tri} triangles), {threads} {word}, "
                       f"{rounds} rounds: raycode × peer [95%]\n")
            head = ["call", "set", "raycode M/s", *(f"× {p}" for p in shown),
                    "Python overhead % [95%]"]
            out.append("| " + " | ".join(head) + " |")
            out.append("|" + "---|" * len(head))
            for s in rows:
                k = (scene, s["call"], s["set"], threads)
                line = [s["call"], s["set"], f"{s['rays'] / s['median_s'] * 1e-6:.3f}"]
                line += [(cell(_Ratio(ratios[k + (p,)]))
                          + (" †" if (scene, s["call"], s["set"], p) in differ else ""))
                         if k + (p,) in ratios else "-" for p in shown]
                o = overhead.get(k)
                line.append(f"{o['overhead_pct']:.1f} [{o['lo_pct']:.1f}, {o['hi_pct']:.1f}]"
                            if o else "-")
                out.append("| " + " | ".join(line) + " |")
    if differ:
        out.append("\n† the peer's answers differ from the reference's beyond the limit (see the "
                   "answers table): that ratio compares different work.")
    return out


def _rate_tables(run: dict) -> list[str]:
    """Per scene and thread count: every tool's rate (queries over its median time), M/s."""
    out = []
    tools = list(run["tools"])
    for scene in values(run["series"], "scene"):
        for threads in values(run["series"], "threads"):
            rows = [s for s in run["series"] if s["scene"] == scene and s["threads"] == threads]
            if not rows:
                continue
            shown = [t for t in tools if any(s["tool"] == t for s in rows)]
            out.append(f"\n### {_scene_label(scene)}, {threads} thread(s): million queries/s "
                       "(median)\n")
            out.append("| call | set | " + " | ".join(shown) + " |")
            out.append("|---|---|" + "---|" * len(shown))
            for kind in values(rows, "kind"):
                by = {s["tool"]: s for s in rows if s["kind"] == kind}
                first = next(iter(by.values()))
                rates = [f"{by[t]['rays'] / by[t]['median_s'] * 1e-6:.3f}" if t in by else "-"
                         for t in shown]
                out.append(f"| {first['call']} | {first['set']} | " + " | ".join(rates) + " |")
    return out


class _Ratio:
    """A ratio row of run["ratios"] as tables.cell reads it."""

    def __init__(self, row: dict) -> None:
        self.ratio, self.lo, self.hi = row["ratio"], row["lo"], row["hi"]
        self.verdict = row["verdict"]


def _agreement_table(run: dict) -> list[str]:
    rows = [a for a in run["agreement"] if a["tool"] != a["reference"]]
    if not rows:
        return []
    out = ["\n### Answers against the reference tool (the warm-up call of each)\n",
           "| scene | call | set | tool | reference | queries that differ | agrees | detail |",
           "|---|---|---|---|---|---|---|---|"]
    for a in rows:
        detail = ", ".join(f"{k} {a[k]:.3g}" for k in ("t_rel_median", "t_rel_over_1e-4",
                                                       "sign_disagree") if k in a)
        out.append(f"| {_scene_label(a['scene'])} | {a['call']} | {a['set']} | {a['tool']} | "
                   f"{a['reference']} | {a['disagree']:.4%} | {'yes' if a['agrees'] else 'NO'} | "
                   f"{detail or '-'} |")
    return out


def _tools_table(run: dict) -> list[str]:
    out = ["\n### Tools\n", "| id | row | threads | calls | note |", "|---|---|---|---|---|"]
    how = {"threads": "its own knob", "pinned": "pinned to the cores (no knob)",
           "single": "1 only"}
    for pid, t in run["tools"].items():
        out.append(f"| {pid} | {t['method']} | {how[t['threading']]} | {', '.join(t['calls'])} | "
                   f"{t['note'] or '-'} |")
    gone = {(pid, why) for per_scene in run["left_out"].values() for pid, why in per_scene.items()}
    for pid, why in sorted(gone):
        out.append(f"| {pid} | left out | - | - | {why} |")
    failed = {(k, why) for per_scene in run.get("failed_calls", {}).values()
              for k, why in per_scene.items()}
    for what, why in sorted(failed):
        out.append(f"| - | {what}: left out | - | - | {why} |")
    return out


def peer_tables(run: dict) -> str:
    summary(run)
    return "\n".join(_ratio_tables(run) + _rate_tables(run) + _agreement_table(run)
                     + _tools_table(run)) + "\n"
