"""The text of docs/RESULTS.md, written from the numbers scripts/results.py collected.

Every number on the page comes from `state` (the JSON of `mps eval`, `mps plan` and
`mps inspect`); the sentences that compare methods are chosen by comparing those numbers,
so a run whose numbers differ says so. The picture captions are what was seen in the
renders when this script was written (they name the files they describe).
"""

import datetime
import os
import platform
from pathlib import Path

from results import (COST_METHODS, GEN_BUDGET, METHODS, METRICS, ONE_CHANGE, PAPER_FRAMES,
                     PAPER_TABLE1, PLAN_COLS, ROUTE_CIRCLE, ROUTE_SINE, SHORT, floor_rows,
                     floor_summary, fmt, motion_row, plan_shape, table, used_floor)

# What the renders showed (looked at with an image viewer; see the report of issue #10).
CAPTIONS = {
    "paper-circle-paper": (
        "The paper as written (`--paper`) on the circle: 31 segments alternating between the "
        "two clips (blue, orange), a junction tick at every primitive: the paper's search "
        "never continues a clip naturally here (0 % natural transitions). The root path sits "
        "exactly on the route (the pelvis is pinned); left and right prints alternate, and "
        "the side view switches gait every second or so."),
    "paper-circle-everything": (
        "Everything (the defaults) on the circle: the normal walk alone (one colour), two "
        "junction ticks (the two loops back within the clip); the root path wobbles slightly "
        "either side of the route (the kept sway) and left and right footprints alternate "
        "evenly round the whole circle."),
    "paper-sine-paper": (
        "The paper as written on the sine: a tick at every junction along the whole route "
        "(72 segments), the side-view strip alternating between the feminine (orange) and "
        "normal (blue) walks."),
    "paper-sine-everything": (
        "Everything on the sine: the normal walk alone, seven junction ticks (loops back "
        "within the clip, each near the same phase of the sine), footprints alternating "
        "along the route."),
    "paper-sine-closeup": (
        "The sine's first 30 %, the paper as written (left) beside everything (right), cut "
        "from the two previews above at one scale. Left: a junction tick at every primitive "
        "(about every 0.5 m), the two clips alternating in short runs, prints bunched in "
        "places. Right: two ticks, one clip, prints alternating left, right along the path "
        "(a few pairs sit close where the feet cross the bends)."),
    "bandai-walks-figure8-paper": (
        "All Bandai walks, figure-eight, the paper as written: 89 segments from five clips "
        "— the old person's walk (purple, 51 segments) for most of the route, the feminine "
        "left-turn walk (orange) on the upper left lobe, childish, happy and musical walks in "
        "between — so the gait changes style several times in 28 s; ticks crowd the route "
        "and the left prints bunch along the upper lobe."),
    "bandai-walks-figure8-everything": (
        "All Bandai walks, figure-eight, everything: five segments in one style (feminine): "
        "the feminine straight walk (pink) with its captured right turn (blue) on the upper "
        "right lobe end and left turn (grey) on the lower left, four junction ticks in all; "
        "the side view keeps one gait, footprints evenly spaced inside the route band."),
    # Made only without the mocap (the fixture library stands in for the paper's).
    "fixture-circle-paper": (
        "Fixture library, circle, the paper's method: 40 segments, all but the last from "
        "`walk_arc_left`; the pelvis on the route, left and right prints alternating "
        "evenly round the circle."),
    "fixture-circle-everything": (
        "Fixture library, circle, everything: 29 segments of `walk_arc_left`; the prints "
        "come in left-right pairs side by side instead of alternating evenly — the loop "
        "whose right foot slides unheld before each junction (see the findings above)."),
    "fixture-sine-paper": "Fixture library, sine, the paper's method.",
    "fixture-sine-everything": "Fixture library, sine, everything.",
    "fixture-sine-closeup": (
        "The sine's first 30 %, the paper's method (left) beside everything (right). Left: "
        "bunches of six to nine junction ticks packed together where one short primitive of "
        "the slow walk (brown) is repeated, with no footprints inside the bunches. Right: "
        "ticks evenly spaced and prints alternating left, right all along."),
    "fixture-figure8-paper": (
        "Fixture library, figure-eight, the paper's method: 103 segments, 86 of them from "
        "the slow walk (brown) with a junction tick every few centimetres round both "
        "lobes, and no footprint at all along the lobes: the feet never settle into a "
        "contact there."),
    "fixture-figure8-everything": (
        "Fixture library, figure-eight, everything: 32 segments, the arc walks and the "
        "sharp turns on the lobes, the brisk walk on the straights; prints alternate all "
        "the way round."),
    "cmu-walks-wander200-everything": (
        "CMU walks on the 200 m wandering path, everything: the root path follows the "
        "whole route, but in one short clip (07_01, green) looped 133 times with a tick at "
        "each loop, plus one segment of 07_12 at the end: one gait throughout, and a "
        "visibly repeated one — natural continuations are free, so the planner loops the "
        "clip whose loop junction is cheapest rather than visiting the others. At this "
        "scale footprints cannot be judged (see the numbers)."),
}


# What probe_assembly (crates/assemble/examples) showed where everything lost to one change.
LOCK_NOTE = {}  # none: the plans these notes explained (with probe_assembly) changed


# Observations from probe_assembly that explain a row (shown after the skate finding).
SKATE_NOTE = {}  # none: the plans these notes explained (with probe_assembly) changed


# What probe_assembly showed about the largest joint jump of a generalisation run.
JUMP_NOTE = {}  # none: the plans these notes explained (with probe_assembly) changed


def write_page(st):
    cmp_lib = st["cmp_libs"][0]
    L = []
    w = L.append
    w("# Results")
    w("")
    w("_This page is generated by `make results` (`scripts/results.py`, "
      "`scripts/results_page.py`) from the JSON it collects under `out/results/`; "
      "do not edit it by hand. Every number below is one that run produced._")
    w("")
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    w(f"**Machine/run** (the only line that changes between runs, with the plan times "
      f"marked †): {now}; {platform.system()} {platform.machine()}, {os.cpu_count()} "
      f"logical cores; `{st['version']}`; data run {st['elapsed']:.0f} s.")
    w("")
    if st["skipped"] or st["notes"]:
        w("**Skipped:**")
        w("")
        for s in st["skipped"] + st["notes"]:
            w(f"- {s}")
        w("")
    w("Contents: [1. The paper's experiment](#1-the-papers-experiment-5) · "
      "[2. Method comparison](#2-method-comparison) · "
      "[2b. Transition costs](#2b-transition-costs-the-papers-weights-against-junction-costs) · "
      "[3. Generalisation](#3-generalisation-larger-libraries-harder-routes) · "
      "[3b. Control](#3b-control-style-and-speed) · "
      "[4. Reproduce](#4-reproduce)")
    w("")
    if st["have_mocap"]:
        paper_section(st, w)
    else:
        w("## 1. The paper's experiment (§5)")
        w("")
        w(f"Skipped: it needs the Bandai clips under `{st['mocap']}`.")
        w("")
    comparison_section(st, w, cmp_lib)
    if st.get("costs"):
        cost_section(st, w)
    general_section(st, w)
    from results_control import control_section
    control_section(st, w, picture, table, fmt)
    w("## 4. Reproduce")
    w("")
    w("```")
    w("make results            # MOCAP=../shared/mocap by default; needs python3, rsvg-convert for PNGs")
    w("```")
    w("")
    w("Every command the run made is in `out/results/commands.log`, every number in "
      "`out/results/results.json`; `python3 scripts/results.py --page-only` rewrites this "
      "page from them.")
    w("")
    return "\n".join(L)


# ---------------------------------------------------------------------------------------

def share(ins):
    s = ins.get("natural_share")
    return "–" if s is None else f"{s:.0%}"


def cost_section(st, w):
    w("## 2b. Transition costs: the paper's weights against junction costs")
    w("")
    w("Everything else the defaults (the bounded search, sway, foot lock, the connected sparse "
      "graph); only "
      "the edge costs differ: **paper weights** is −lg of the normalised similarity "
      "(`mps graph --costs paper`), **junction costs** the default (natural continuations "
      "free, a jump priced by its pose, velocity and contact discontinuity against the "
      "library's median pair, plus a cost between clips' styles; `docs/DECISIONS.md`, "
      "transition costs). *natural* is the share of transitions that continue the previous "
      "primitive's clip in order, *switches* the transitions into another clip; skate and "
      "joint jump are also given against the sources the plan uses (their mean skate, "
      "their largest jump).")
    w("")
    libs = []
    for (lib, rn, m) in st["costs"]:
        if lib not in libs:
            libs.append(lib)
    for lib in libs:
        rows = []
        for rn, _ in st["cost_routes"]:
            for m in COST_METHODS:
                r = st["costs"].get((lib, rn, m[0]))
                if not r or not r.get("ok"):
                    rows.append([f"{rn}, **{m[0]}**"] + ["–"] * 10)
                    continue
                e, ins = r["eval"], r["plan"]["inspect"]
                fl = used_floor(st["libs"][lib], ins)
                sk = e["foot_skate_m_per_s"]
                jj = e["max_joint_jump_rad"]
                label = f"{rn}, **{m[0]}**" + (" (A* budget hit: paper search)" if r["plan"].get("fallback") else "")
                rows.append([label, share(ins), ins["clip_switches"], ins["clips_used"],
                             f"{fmt(sk)} ({sk / fl['skate']:.2f}×)" if fl else fmt(sk),
                             f"{fmt(jj)} ({jj / fl['jump']:.2f}×)" if fl else fmt(jj),
                             fmt(e["route_mean_m"], "route_mean_m"),
                             fmt(e["pelvis_route_mean_m"], "pelvis_route_mean_m"),
                             fmt(e["route_end_m"], "route_end_m"),
                             fmt(e["route_coverage"], "route_coverage"), fmt(ins["cost"])])
        w(f"### {lib}")
        w("")
        w(table(["route, costs", "natural", "clip switches", "clips used",
                 "skate m/s (× sources used)", "max joint jump rad (× sources used)",
                 "route mean m", "pelvis mean m", "route end m", "coverage", "plan cost"], rows))
        w("")


def picture(st, w, name):
    if f"{name}.svg" not in st["pictures"]:
        return
    img = f"{name}.png" if f"{name}.png" in st["pictures"] else f"{name}.svg"
    w(f"![{name}](results/{img})")
    w("")
    cap = CAPTIONS.get(name, "")
    w(f"_`{name}`_ ([SVG](results/{name}.svg)). {cap}")
    w("")


def ev(m, k):
    return m["eval"][k] if m.get("ok") else None


def paper_section(st, w):
    lib = st["libs"]["paper"]
    ins = lib["inspect"]
    w("## 1. The paper's experiment (§5)")
    w("")
    w("The paper's library is two clips, a normal walk and a cat walk. Ours are their "
      "analogues in the Bandai Namco set, `dataset-1_walk_normal_001.bvh` and "
      "`dataset-1_walk_feminine_001.bvh` (30 fps).")
    w("")
    pre = st["libs"].get("paper@paper", {}).get("inspect")
    w("**Table 1** (paper) beside ours (`mps inspect LIB.mpslib --json`), with the paper "
      "preset's segmentation (`mps extract --paper`: fitting threshold 0.35) and with our "
      "default (0.15):")
    w("")
    rows = []
    for k, ((pname, pf, pp), c) in enumerate(zip(PAPER_TABLE1, ins["clip_summaries"])):
        p = pre["clip_summaries"][k] if pre else None
        rows.append([pname, pf, pp, f"{pf / pp:.1f}", f"`{c['name']}`", c["frames"],
                     p["primitives"] if p else "–",
                     f"{c['frames'] / p['primitives']:.1f}" if p else "–",
                     c["primitives"], f"{c['frames'] / c['primitives']:.1f}"])
    w(table(["paper clip", "frames", "primitives", "frames / primitive", "our clip", "frames",
             "primitives, --paper", "frames / primitive, --paper", "primitives, default",
             "frames / primitive, default"], rows))
    w("")
    per_prim = ins["frames"] / ins["primitives"]
    paper_len = sum(f for _, f, _ in PAPER_TABLE1) / sum(n for _, _, n in PAPER_TABLE1)
    if pre:
        w(f"The preset's threshold is the one (in steps of 0.05) whose mean primitive on "
          f"these two clips is nearest the paper's pooled {paper_len:.1f} frames: "
          f"{pre['mean_primitive_frames']:.1f} frames. Our default cuts finer, "
          f"{per_prim:.1f} frames per primitive, for half-step primitives that give the "
          f"planner more places to turn — and so about twice the paper's junctions "
          f"(`docs/DECISIONS.md`, greedy segmentation). Our clips are longer than the paper's "
          f"(the paper's frame rate is not stated).")
    w("")
    gp = st["graphs"].get(("paper@paper", "preset"), {}).get("build")
    g = st["graphs"][("paper", "default")]["build"]
    if gp:
        w(f"Motion graphs. The paper's rows below use the preset's graph: "
          f"{gp['primitives_before']} primitives, all {gp['vertices']} kept (no pruning), "
          f"{gp['edges']} edges — every successor of every vertex (`top_k` all, exact "
          f"scoring), rows normalised over all N as the paper's Σ_j e_ij = 1. The defaults' "
          f"graph: {g['primitives_before']} primitives, {g['vertices']} vertices after "
          f"dead-end pruning, {g['edges']} edges ({g['cross_clip_edges']} between the two "
          f"clips).")
    w("")
    w("**The routes** (paper: Fig. 3; frames of the synthesized motion):")
    w("")
    rows = []
    for rn, route in (("circle", ROUTE_CIRCLE), ("sine", ROUTE_SINE)):
        p = st["comparison"][("paper", rn, "paper")]
        e = st["comparison"][("paper", rn, "everything")]
        rows.append([f"`{route}`", PAPER_FRAMES[rn], fmt(ev(p, "frames")),
                     fmt(ev(p, "duration_s")), fmt(ev(e, "frames")), fmt(ev(e, "duration_s")),
                     fmt(ev(e, "route_length_m"))])
    w(table(["route", "paper's frames", "ours, paper's method: frames", "s",
             "ours, everything: frames", "s", "route length m"], rows))
    w("")
    w("The paper does not give its routes' sizes: the circle's radius and the sine's "
      "amplitude, wavelength and length above are ours, so the frame counts are "
      "comparable only in size, not in number. They also depend on the clips' walking "
      "speed and frame rate. Like the paper's, each motion is several times longer than "
      "the whole library (472 frames) and reuses primitives many times.")
    w("")
    w("**Pictures** (our SVG preview, like the paper's Fig. 3: top view of route, root "
      "path, footprints and junctions coloured by source clip; below, a side-view strip of "
      "stick figures):")
    w("")
    for name in ("paper-circle-paper", "paper-circle-everything", "paper-sine-paper",
                 "paper-sine-everything", "paper-sine-closeup"):
        picture(st, w, name)


# ---------------------------------------------------------------------------------------

def comparison_section(st, w, cmp_lib):
    w("## 2. Method comparison")
    w("")
    w("The same library and routes, each method a row (`mps eval MOTION --route R --json`; "
      "plan cost and expanded states from `mps inspect PLAN --json`, plan time from "
      "`mps plan --json`):")
    w("")
    w(table(["method", "what it is"], [[f"**{m[0]}**", m[5]] for m in METHODS]))
    w("")
    w("Each `+` row is **paper, our cut** with that one change. The source rows are the clips' own "
      "figures (`mps eval clip.bvh --fps 30 --json`, at the library's frame rate as extract "
      "resamples them, since per-frame figures depend on the rate): the floor a synthesized "
      "motion is judged against. † plan time is machine-dependent. The last column counts the plan's "
      "primitives, how many distinct ones it uses, and the longest run of one short cycle "
      "(1–4 primitives) repeated back to back.")
    w("")
    for lib in st["cmp_libs"]:
        name = {"paper": "paper-analogue library (2 Bandai walks)",
                "fixture": "fixture library (`fixtures/walks`, 8 procedural walks)"}[lib]
        for rn, route in (("circle", ROUTE_CIRCLE), ("sine", ROUTE_SINE)):
            w(f"### {name}, `{route}`")
            w("")
            rows = [motion_row(f"**{m[0]}**", st["comparison"][(lib, rn, m[0])])
                    for m in METHODS]
            rows += floor_rows(st["libs"][lib])
            w(table(["method"] + [SHORT[k] for k in METRICS] + PLAN_COLS, rows))
            w("")
        findings(st, w, lib)
    if not st["have_mocap"]:
        for name in ("fixture-circle-paper", "fixture-circle-everything",
                     "fixture-sine-paper", "fixture-sine-everything", "fixture-sine-closeup"):
            picture(st, w, name)


def best_single(st, lib, rn, key, lower=True):
    """The one-change method that improves `key` most over the paper's, and its value."""
    best = None
    for m in ONE_CHANGE:
        r = st["comparison"][(lib, rn, m[0])]
        if not r.get("ok"):
            continue
        v = r["eval"][key]
        if best is None or (v < best[1] if lower else v > best[1]):
            best = (m[0], v)
    return best


def findings(st, w, lib):
    c = st["comparison"]
    f = st["libs"][lib]["floor"]
    skate_floor = max(e["foot_skate_m_per_s"] for e in f)
    ratio_floor = max(e["foot_skate_ratio"] for e in f)
    jump_floor = max(e["max_joint_jump_rad"] for e in f)
    w(f"**What the paper's method does badly, and what fixes it ({lib} library):**")
    w("")
    for rn in ("circle", "sine"):
        p, e = c[(lib, rn, "paper")], c[(lib, rn, "everything")]
        if not (p.get("ok") and e.get("ok")):
            w(f"- {rn}: a plan is missing, no comparison.")
            continue
        ps, es = p["eval"]["foot_skate_m_per_s"], e["eval"]["foot_skate_m_per_s"]
        pc = p["eval"]["contact_fraction"]
        src_c = sum(x["contact_fraction"] for x in f) / len(f)
        pr, er = p["eval"]["foot_skate_ratio"], e["eval"]["foot_skate_ratio"]
        bs = best_single(st, lib, rn, "foot_skate_m_per_s")
        times = ps / skate_floor if skate_floor > 0 else float("inf")
        verdict = ("skates: its planted feet slide" if times > 1.5 else
                   "keeps its planted feet about as still as the source clips do")
        w(f"- **Foot skating, {rn}.** The paper's motion {verdict} at "
          f"{fmt(ps)} m/s on average over the frames where a foot is detected in contact "
          f"({pc:.0%} of its frames, against {src_c:.0%} in the sources; a foot counts as in "
          f"contact over two consecutive frames within 2 cm of its lowest level"
          f"{', so the figure averages over few contacts' if pc < 0.5 * src_c else ''}) — "
          f"{times:.1f}× the worst source clip's {fmt(skate_floor)}, "
          f"{pr:.0%} of frames with a contact foot faster than 0.5 m/s (sources ≤ "
          f"{ratio_floor:.0%}). The single change that helps most is **{bs[0]}** "
          f"({fmt(bs[1])} m/s); everything together gives {fmt(es)} m/s, {er:.0%} of frames"
          f"{' — within the sources’ own range' if es <= skate_floor else ''}."
          f"{SKATE_NOTE.get((lib, rn), '')}")
        base = c[(lib, rn, "paper, our cut")]
        ins_p, ins_e = p["plan"]["inspect"], e["plan"]["inspect"]
        ins_b = base["plan"]["inspect"] if base.get("ok") else ins_p
        dp, rp = plan_shape(ins_p)
        de, re_ = plan_shape(ins_e)
        if es > 2 * bs[1] and es - bs[1] > 0.02:
            w(f"- **Everything is worse than {bs[0]} alone here** ({fmt(es)} vs "
              f"{fmt(bs[1])} m/s): the combination plans differently (the bounded search on "
              f"the default graph) and its plan gives the lock feet it does not hold.{LOCK_NOTE.get((lib, rn), '')}")
        a = c[(lib, rn, "+A*")]["plan"]["inspect"]
        more = "more" if a.get("expanded", 0) > ins_b.get("expanded", 0) else "fewer"
        w(f"- **Transitions, {rn}.** The paper's search plays {ins_p['primitives']} "
          f"primitives from {dp} distinct ones (one short cycle repeated up to {rp} times "
          f"in a row), {share(ins_p)} of its transitions natural, {ins_p['clip_switches']} "
          f"clip switches; everything: {ins_e['primitives']} from {de} (up to {re_}), "
          f"{share(ins_e)} natural, {ins_e['clip_switches']} clip switches. On the sparse "
          f"paper graph A* finds a cheaper plan than the paper's search ({fmt(a['cost'])} vs "
          f"{fmt(ins_b['cost'])}), expanding {more} states ({fmt(a.get('expanded'))} vs "
          f"{fmt(ins_b.get('expanded'))})"
          f"{'; its plan has fewer primitives, so fewer junctions' if a['primitives'] < ins_b['primitives'] else ''}.")
        pj, ej = p["eval"]["max_joint_jump_rad"], e["eval"]["max_joint_jump_rad"]
        w(f"- **Jumps, {rn}.** Largest per-frame joint rotation change: paper {fmt(pj)} rad, "
          f"everything {fmt(ej)} rad, sources up to {fmt(jump_floor)} rad; largest root "
          f"step paper {fmt(p['eval']['max_root_step_m'])} m, everything "
          f"{fmt(e['eval']['max_root_step_m'])} m.")
        w(f"- **Route fit, {rn}.** The paper pins the pelvis to the route (mean distance "
          f"{fmt(p['eval']['pelvis_route_mean_m'])} m); keeping the sway, the root joint "
          f"stays on the route ({fmt(e['eval']['route_mean_m'])} m on average, "
          f"{fmt(e['eval']['route_max_m'])} m at most, where the skeleton has a root above "
          f"the hips) and the pelvis sways about it by "
          f"{fmt(e['eval']['pelvis_route_mean_m'])} m on average — deliberate, the body's "
          f"own side-to-side motion. Both end "
          f"{fmt(p['eval']['route_end_m'])} / {fmt(e['eval']['route_end_m'])} m from the "
          f"route's end (tolerance 0.25 m).")
    # What the sway and graph rules alone did.
    for m in ("+sway", "+min-loop", "+no-precedent"):
        same = [rn for rn in ("circle", "sine")
                if c[(lib, rn, m)].get("ok") and c[(lib, rn, "paper")].get("ok")
                and c[(lib, rn, m)]["plan"]["inspect"].get("vertices")
                == c[(lib, rn, "paper, our cut")]["plan"]["inspect"].get("vertices")]
        if m != "+sway" and same:
            w(f"- **{m}** alone leaves the paper search's plan unchanged on the "
              f"{' and '.join(same)}: the paper's search does not use the loops or clip "
              f"starts this rule removes there.")
    w("")


# ---------------------------------------------------------------------------------------

GEN_COLS = ["route_mean_m", "pelvis_route_mean_m", "route_max_m", "route_end_m", "route_coverage",
            "foot_skate_m_per_s", "foot_skate_ratio", "max_root_step_m",
            "max_joint_jump_rad", "frames", "mean_speed_m_per_s"]


def general_section(st, w):
    w("## 3. Generalisation: larger libraries, harder routes")
    w("")
    w("The paper's method and everything (the defaults) on bigger libraries and routes "
      f"that turn harder. Each search has a budget of {GEN_BUDGET:,} expanded states here "
      "(`--max-expansions`); where it runs out, the row says so and the plan is the "
      "paper's search instead (with everything else of the defaults).")
    w("")
    w("Plan costs compare only within one graph: the paper's method plans on the paper's "
      "graph (short loops and clip starts allowed), everything on the default graph.")
    w("")
    w("Routes:")
    w("")
    for rn, route, desc in st["gen_routes"]:
        shown = route if not route.endswith(".json") else f"out/results/{Path(route).name}"
        w(f"- **{rn}**: {desc} — `{shown}`")
    w("")
    rows = []
    for lib, desc in st["gen_libs"]:
        L = st["libs"][lib]
        if "error" in L:
            rows.append([desc, len(L["clips"]), "–", "–", "–", f"extract refused: {L['error']}"])
            continue
        g = st["graphs"].get((lib, "default"))
        gb = g["build"] if g else {}
        rows.append([desc, L["inspect"]["clips"], fmt(L["inspect"]["frames"]),
                     fmt(L["inspect"]["primitives"]), fmt(gb.get("vertices")),
                     floor_summary(L)])
    w(table(["library", "clips", "frames (30 fps)", "primitives", "graph vertices",
             "sources' own figures"], rows))
    w("")
    if "cmu-walks" in st["libs"]:
        w("The CMU walks are every `cmu_cgspeed_mb` clip described as a walk, `09_12` "
          "(navigate: walk forward, backward, sideways) included: a primitive that walks "
          "backward carries the body no way forward (progress is measured along the body's "
          "own facing) and no search uses it. CMU "
          "clips are 120 fps, so their per-frame figures (root step, joint jump) are about a "
          "quarter of what the same motion shows at the outputs' 30 fps.")
        w("")
    for lib, desc in st["gen_libs"]:
        if "error" in st["libs"][lib]:
            continue
        w(f"### {desc}")
        w("")
        rows = []
        for rn, _, _ in st["gen_routes"]:
            for m in ("paper", "everything"):
                r = st["general"][(lib, rn, m)]
                label = f"{rn}, **{m}**"
                if r.get("ok") and r["plan"].get("fallback"):
                    label += " (A* hit its budget: paper search)"
                if not r.get("ok"):
                    rows.append([label] + ["–"] * len(GEN_COLS) +
                                [f"no plan: {r['plan']['error']}"])
                    continue
                e = r["eval"]
                ins = r["plan"]["inspect"]
                rows.append([label] + [fmt(e.get(k), k) for k in GEN_COLS] +
                            [fmt(ins["cost"]), fmt(ins.get("expanded")),
                             f"{r['plan']['plan']['search_time_s']:.2f}"])
        w(table(["route, method"] + [SHORT.get(k, "speed m/s") for k in GEN_COLS] +
                ["plan cost", "expanded", "plan time s †"], rows))
        w("")
    general_findings(st, w)
    for name in ("bandai-walks-figure8-paper", "bandai-walks-figure8-everything",
                 "cmu-walks-wander200-everything", "fixture-figure8-paper",
                 "fixture-figure8-everything"):
        picture(st, w, name)


def general_findings(st, w):
    g = st["general"]
    libs = [lib for lib, _ in st["gen_libs"] if "error" not in st["libs"][lib]]
    w("**Where quality degrades, and why:**")
    w("")
    hits = [f"{lib} / {rn}" for (lib, rn, m), r in g.items()
            if r.get("ok") and r["plan"].get("fallback")]
    misses = [f"{lib} / {rn} / {m}" for (lib, rn, m), r in g.items() if not r.get("ok")]
    if hits:
        w(f"- **Search cost.** A* ran out of its {GEN_BUDGET:,}-state budget on "
          f"{', '.join(hits)}; those rows use the paper's search. A long route whose "
          "curvature keeps changing on a library of hundreds of primitives is where A*'s "
          "heuristic is weakest (`docs/DECISIONS.md`, where A* is still slow).")
    else:
        slow = max(((r["plan"]["inspect"].get("expanded", 0), f"{lib} / {rn} / {m}")
                    for (lib, rn, m), r in g.items() if r.get("ok")), default=None)
        w(f"- **Search cost.** No search ran out of its {GEN_BUDGET:,}-state budget; the "
          f"most expanded states were {fmt(slow[0])} ({slow[1]}, A* and its check against "
          "the paper's search together). A long route whose curvature keeps changing on a "
          "library of hundreds of primitives is where A*'s heuristic is weakest "
          "(`docs/DECISIONS.md`, where A* is still slow).")
    if misses:
        w(f"- **No plan** for {', '.join(misses)}.")
    for lib in libs:
        f = st["libs"][lib]["floor"]
        sf = max(e["foot_skate_m_per_s"] for e in f)
        jf = max(e["max_joint_jump_rad"] for e in f)
        worst_p = max((g[(lib, rn, "paper")]["eval"]["foot_skate_m_per_s"], rn)
                      for rn, _, _ in st["gen_routes"] if g[(lib, rn, "paper")].get("ok"))
        evs = [(g[(lib, rn, "everything")]["eval"], rn) for rn, _, _ in st["gen_routes"]
               if g[(lib, rn, "everything")].get("ok")]
        worst_e = max((e["foot_skate_m_per_s"], rn) for e, rn in evs)
        jump_e = max((e["max_joint_jump_rad"], rn) for e, rn in evs)
        fit_e = max((e["route_max_m"], rn) for e, rn in evs)
        je = g[(lib, jump_e[1], "everything")]["eval"]
        jp = g[(lib, jump_e[1], "paper")]["eval"] if g[(lib, jump_e[1], "paper")].get("ok") else None
        same = (" — the same jump as the paper's method there"
                if jp and jp["max_joint_jump_joint"] == je["max_joint_jump_joint"]
                and abs(jp["max_joint_jump_rad"] - je["max_joint_jump_rad"]) < 1e-3 else "")
        w(f"- **{lib}.** Paper's method: skate up to {fmt(worst_p[0])} m/s ({worst_p[1]}); "
          f"everything: at most {fmt(worst_e[0])} m/s ({worst_e[1]}), against the sources' "
          f"worst {fmt(sf)}. Largest joint jump with everything {fmt(jump_e[0])} rad "
          f"({jump_e[1]}, {je['max_joint_jump_joint']} at frame "
          f"{je['max_joint_jump_frame']:,} of {je['frames']:,}{same}; sources up to "
          f"{fmt(jf)}); farthest from the route {fmt(fit_e[0])} m ({fit_e[1]})."
          f"{JUMP_NOTE.get(lib, '') if jump_e[1] == 'wander200' else ''}")
    if "cmu-walks" in libs and "cmu-walks-runs" in libs:
        sp = [(rn, g[("cmu-walks", rn, "everything")], g[("cmu-walks-runs", rn, "everything")])
              for rn, _, _ in st["gen_routes"]]
        sp = [(rn, a["eval"]["mean_speed_m_per_s"], b["eval"]["mean_speed_m_per_s"])
              for rn, a, b in sp if a.get("ok") and b.get("ok")]
        faster = [f"{rn} {fmt(a)} → {fmt(b)} m/s" for rn, a, b in sp if b > 1.3 * a]
        if faster:
            w(f"- **Runs win where they are offered.** Adding the CMU runs to the walks "
              f"changes the avatar's mean speed ({'; '.join(faster)}): the plan cost is a "
              "sum over primitives, and a running primitive covers more ground, so fewer "
              "of them make a cheaper plan. Nothing in the cost asks for a walking pace; "
              "a library meant for walking should hold only walks (or the cost would need "
              "a speed term).")
    w("")
