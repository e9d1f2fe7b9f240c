#!/usr/bin/env python3
"""Regenerate docs/RESULTS.md and its pictures from scratch (`make results`).

Runs the `mps` binary on the paper's two-clip experiment, a method comparison (the paper
exactly, each improvement added alone, everything), and larger libraries on harder
routes; collects every `mps eval` / `mps inspect` / `mps plan` JSON under out/results/
and writes the page from those numbers only. Needs python3's standard library, the
release `mps` binary and, for the PNG renders, rsvg-convert. Without ../shared/mocap it
still does the sections the fixture library (fixtures/walks) allows and says what it
skipped.

Deterministic: the same binary and clips give the same page, except the one line marked
"machine/run" and the plan-time columns (marked machine-dependent).
"""

import argparse
import csv
import json
import math
import os
import pickle
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

sys.dont_write_bytecode = True  # results_page is imported from here; leave no __pycache__

# ---------------------------------------------------------------------------------------
# What is run

ROUTE_CIRCLE = "circle:radius=3"
ROUTE_SINE = "sine:amplitude=1,wavelength=8,length=40"
PAPER_FRAMES = {"circle": 477, "sine": 1020}
PAPER_TABLE1 = [("Normal Walk", 136, 7), ("Cat Walk", 121, 8)]
PAPER_CLIPS = ["bandai_namco_1/dataset-1_walk_normal_001.bvh",
               "bandai_namco_1/dataset-1_walk_feminine_001.bvh"]

# Graph variants: flags for `mps graph`. "preset" is the paper as written (`--paper`, on
# a library extracted with `--paper`); "paper" is the paper's method on our segmentation
# and sparse graph (20 successors, largest strongly connected component, −lg P costs), the
# base the one-change rows build on.
SPARSE_PAPER = ["--min-loop", "0", "--no-precedent", "0.5", "--costs", "paper", "--prune", "scc"]
GRAPHS = {
    "default": [],
    "preset": ["--paper"],
    "paper": SPARSE_PAPER,
    "minloop": ["--no-precedent", "0.5", "--costs", "paper", "--prune", "scc"],  # + min-loop
    "precedent": ["--min-loop", "0", "--costs", "paper", "--prune", "scc"],      # + no-precedent 0.05
    "junction": ["--min-loop", "0", "--no-precedent", "0.5", "--prune", "scc"],  # + junction costs
    "paperweights": ["--costs", "paper"],        # the defaults with the paper's −lg P costs
}
# Variants whose library is extracted with `--paper` (the paper's segmentation).
PRESET_VARIANTS = {"preset"}

# A method: (label, graph variant, search, sway, foot lock, what it adds).
METHODS = [
    ("paper", "preset", "paper", False, False,
     "the paper as written (`--paper`): segmentation threshold 0.35 (the paper's primitive "
     "length), every pair scored and every successor kept (rows normalised over all N), no "
     "pruning, −lg P transition costs, loops of any length, 0.5 connectivity to clip "
     "starts, adapted Dijkstra, pelvis pinned to the route, feet not locked, the motion stopping where its "
     "last primitive ends"),
    ("paper, our cut", "paper", "paper", False, False,
     "the paper's method on our segmentation (threshold 0.15: primitives half the paper's "
     "length) and our sparse graph (20 best successors, largest strongly connected "
     "component): the base of the one-change rows below"),
    ("+A*", "paper", "optimal", False, False, "optimal A* search (`--search optimal`)"),
    ("+sway", "paper", "paper", True, False, "natural pelvis sway kept (`--sway`, default)"),
    ("+foot lock", "paper", "paper", False, True, "planted feet locked with leg IK (default)"),
    ("+min-loop", "minloop", "paper", False, False,
     "graph: no loop back within a clip shorter than 1 s (`--min-loop` default vs 0)"),
    ("+no-precedent", "precedent", "paper", False, False,
     "graph: connectivity 0.05 instead of the paper's 0.5 to a clip's first primitive"),
    ("+junction costs", "junction", "paper", False, False,
     "graph: transitions priced by the visible junction, natural continuations free "
     "(`--costs junction`, default) instead of −lg P"),
    ("+junction smoothing", "paper", "paper", False, False,
     "assembly: only jumps smoothed, each frame of a window the Gaussian mean of the frames "
     "around it (default), instead of the paper's template at every step boundary "
     "(`--paper-smoothing`)"),
    ("everything", "default", "bounded", True, True,
     "all of the above (the defaults; the search the default bounded one, cost at most 1.5× "
     "A*'s and never above the paper search's)"),
]
GEN_METHODS = [m for m in METHODS if m[0] in ("paper", "everything")]
# The methods assembled with the default smoothing; the others, the paper's method and its
# one-change rows, with the paper's (`--paper-smoothing`).
DEFAULT_SMOOTHING = {"+junction smoothing", "everything", "paper weights", "junction costs"}
# The methods that end on the route's end (the default finish: the last clip played on or
# trimmed, the strides scaled by at most 2 %); the others stop where their last primitive
# ends, as the paper does (`--no-finish`).
DEFAULT_FINISH = {"everything", "paper weights", "junction costs"}
# The one-change rows (each the "paper, our cut" base with one change).
ONE_CHANGE = [m for m in METHODS if m[0].startswith("+")]

# Transition costs side by side: the defaults with the paper's −lg P against the junction
# costs, on these libraries and routes.
COST_METHODS = [
    ("paper weights", "paperweights", "bounded", True, True, "the defaults with −lg P costs"),
    ("junction costs", "default", "bounded", True, True, "the defaults (junction costs)"),
]
COST_LIBS = ["paper", "bandai-walks", "cmu-walks", "fixture"]

METRICS = ["route_mean_m", "pelvis_route_mean_m", "route_p95_m", "route_max_m", "route_end_m", "route_coverage",
           "foot_skate_m_per_s", "foot_skate_ratio", "max_root_step_m",
           "max_joint_jump_rad", "frames"]
SHORT = {"route_mean_m": "route mean m", "pelvis_route_mean_m": "pelvis mean m", "route_p95_m": "route p95 m",
         "route_max_m": "route max m", "route_end_m": "route end m",
         "route_coverage": "coverage", "foot_skate_m_per_s": "skate m/s",
         "foot_skate_ratio": "skate ratio", "max_root_step_m": "max root step m",
         "max_joint_jump_rad": "max joint jump rad", "frames": "frames"}

# A* budget for the generalisation runs (deterministic, unlike a wall-clock timeout).
GEN_BUDGET = 600_000


def figure_eight():
    """A figure-eight (x = 1.5 sin 2t, z = 4 sin t): two lobes 3 m wide and 4 m long,
    tightest radius ≈ 1.3 m at the lobes' sides, crossing itself at the origin."""
    n = 120
    pts = []
    for i in range(n):
        t = 2 * math.pi * i / n
        pts.append([round(1.5 * math.sin(2 * t), 4), round(4 * math.sin(t), 4)])
    return {"points": pts, "closed": True}


def wander(length_m=200.0, step_m=0.5):
    """A 200 m wandering path: heading integrated from a curvature made of three
    incommensurate sines (|κ| ≤ 0.4 /m, radius ≥ 2.5 m), starting at the origin along +z."""
    x, z, h = 0.0, 0.0, 0.0
    pts = [[0.0, 0.0]]
    n = int(length_m / step_m)
    for i in range(n):
        s = (i + 0.5) * step_m
        k = (0.2 * math.sin(2 * math.pi * s / 37.0) + 0.12 * math.sin(2 * math.pi * s / 23.0 + 1.0)
             + 0.08 * math.sin(2 * math.pi * s / 11.0 + 2.0))
        h += k * step_m
        x += step_m * math.sin(h)
        z += step_m * math.cos(h)
        pts.append([round(x, 4), round(z, 4)])
    return {"points": pts, "closed": False}


# ---------------------------------------------------------------------------------------
# Running mps

class Runner:
    def __init__(self, mps, out):
        self.mps = mps
        self.out = out
        self.log = open(out / "commands.log", "w")

    def run(self, args, ok=(0,)):
        """Runs mps with args; returns (exit code, stdout, stderr)."""
        cmd = [str(self.mps)] + [str(a) for a in args]
        self.log.write(" ".join(cmd) + "\n")
        self.log.flush()
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode not in ok:
            sys.exit(f"error: {' '.join(cmd)} exited {p.returncode}: {p.stderr.strip()}")
        return p.returncode, p.stdout, p.stderr

    def json(self, args, ok=(0,)):
        code, out, err = self.run(args + ["--json"], ok)
        return code, (json.loads(out) if code == 0 else None), err.strip()


class Study:
    """Libraries, graphs, plans and motions, each made once and remembered."""

    def __init__(self, runner, out):
        self.r = runner
        self.out = out
        self.libs = {}        # name -> {"inspect", "clips", "path", "floor"}
        self.graphs = {}      # (lib, variant) -> {"path", "inspect"}
        self.plans = {}       # (lib, variant, search, route) -> dict
        self.motions = {}     # (plan key, sway, lock, paper smoothing) -> dict

    def library(self, name, clips, flags=()):
        path = self.out / f"{name}.mpslib"
        code, out, err = self.r.run(["extract", *clips, "-o", path, "--quiet", *flags], ok=(0, 2))
        if code != 0:
            self.libs[name] = {"error": err.strip(), "clips": clips}
            return False
        _, ins, _ = self.r.json(["inspect", path])
        # The sources measured at the library's frame rate, as extract resamples them:
        # per-frame figures (joint jump, root step, contact runs) depend on the rate, and a
        # synthesized motion is at the library's.
        floor = []
        for c in clips:
            _, ev, _ = self.r.json(["eval", c, "--fps", str(ins["fps"])])
            _, own, _ = self.r.json(["eval", c])
            ev["recorded_fps"] = own["fps"]
            floor.append(ev)
        self.libs[name] = {"path": path, "inspect": ins, "clips": clips, "floor": floor}
        return True

    def preset_library(self, lib):
        """The library `lib` extracted with `--paper` (made once, named `LIB@paper`)."""
        name = f"{lib}@paper"
        if name not in self.libs:
            self.library(name, self.libs[lib]["clips"], ["--paper"])
        return name

    def graph(self, lib, variant):
        if variant in PRESET_VARIANTS and not lib.endswith("@paper"):
            lib = self.preset_library(lib)
        key = (lib, variant)
        if key not in self.graphs:
            path = self.out / f"{lib}-{variant}.mpsgraph"
            _, g, _ = self.r.json(["graph", self.libs[lib]["path"], "-o", path, *GRAPHS[variant]])
            self.graphs[key] = {"path": path, "build": g}
        return self.graphs[key]

    def plan(self, lib, variant, search, route_name, route, budget=None):
        key = (lib, variant, search, route_name)
        if key not in self.plans:
            g = self.graph(lib, variant)
            path = self.out / f"{lib}-{variant}-{search}-{route_name}.mpsplan"
            extra = ["--max-expansions", str(budget)] if budget else []
            preset = ["--paper"] if variant in PRESET_VARIANTS else []
            code, p, err = self.r.json(["plan", g["path"], "--route", route, "--search", search,
                                        "-o", path, *extra, *preset], ok=(0, 1))
            entry = {"path": path, "ok": code == 0, "error": err, "budget": budget}
            if code == 0:
                _, ins, _ = self.r.json(["inspect", path])
                entry.update(plan=p, inspect=ins)
            self.plans[key] = entry
        return self.plans[key]

    def motion(self, lib, method, route_name, route, budget=None, svg=None):
        """Plans and assembles one method; an A* search that runs out of its budget falls
        back to the paper's search (recorded in the plan as `fallback`)."""
        label, variant, search, sway, lock, _ = method
        paper_smoothing = label not in DEFAULT_SMOOTHING
        finish = label in DEFAULT_FINISH
        p = self.plan(lib, variant, search, route_name, route, budget)
        if not p["ok"] and search in ("optimal", "bounded") and "--max-expansions" in p["error"]:
            failed = p
            search = "paper"
            p = self.plan(lib, variant, search, route_name, route, budget)
            p["fallback"] = failed["error"]
        pk = (lib, variant, search, route_name)
        key = (pk, sway, lock, paper_smoothing, finish)
        if key in self.motions:
            m = self.motions[key]
            if svg and p["ok"]:
                self._assemble(p, lib, variant, sway, lock, paper_smoothing, finish, [svg])
            return m
        if not p["ok"]:
            m = {"ok": False, "plan": p}
        else:
            stem = (f"{lib}-{variant}-{search}-{route_name}-{'sway' if sway else 'nosway'}-"
                    f"{'lock' if lock else 'nolock'}{'-papersmooth' if paper_smoothing else ''}"
                    f"{'' if finish else '-nofinish'}")
            bvh = self.out / f"{stem}.bvh"
            outs = [bvh] + ([svg] if svg else [])
            self._assemble(p, lib, variant, sway, lock, paper_smoothing, finish, outs)
            _, ev, _ = self.r.json(["eval", bvh, "--route", route])
            m = {"ok": True, "plan": p, "eval": ev, "bvh": bvh}
        self.motions[key] = m
        return m

    def _assemble(self, p, lib, variant, sway, lock, paper_smoothing, finish, outs):
        flags = (([] if sway else ["--no-sway"]) + ([] if lock else ["--no-foot-lock"])
                 + (["--paper-smoothing"] if paper_smoothing else [])
                 + ([] if finish else ["--no-finish"]))
        o = []
        for x in outs:
            o += ["-o", x]
        self.r.run(["assemble", p["path"], "--graph", self.graph(lib, variant)["path"],
                    *flags, *o, "--quiet"])


# ---------------------------------------------------------------------------------------
# Formatting

def fmt(v, key=None):
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return f"{v:,}"
    if key == "route_coverage":
        return f"{v:.3f}"
    if abs(v) < 0.0005:
        return "0.000"
    if abs(v) >= 100:
        return f"{v:.1f}"
    return f"{v:.3f}" if abs(v) < 10 else f"{v:.2f}"


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for r in rows:
        lines.append("| " + " | ".join(str(c) for c in r) + " |")
    return "\n".join(lines)


def used_floor(lib, ins):
    """The sources' own figures over the clips a plan uses: mean foot skate, largest
    joint jump, mean contact fraction."""
    by_name = {Path(c).stem: e for c, e in zip(lib["clips"], lib["floor"])}
    used = [by_name[s["clip"]] for s in ins.get("steps", []) if s["clip"] in by_name]
    used = list({id(e): e for e in used}.values())
    if not used:
        return None
    return {"skate": sum(e["foot_skate_m_per_s"] for e in used) / len(used),
            "jump": max(e["max_joint_jump_rad"] for e in used),
            "contact": sum(e["contact_fraction"] for e in used) / len(used)}


def plan_shape(ins):
    """Distinct primitives in a plan and the longest run repeating one short cycle."""
    v = ins.get("vertices", [])
    distinct = len(set(v))
    best = 1
    for period in range(1, 5):
        run = 0
        for i in range(period, len(v)):
            run = run + 1 if v[i] == v[i - period] else 0
            best = max(best, (run + period) // period)
    return distinct, best


def motion_row(label, m, with_plan=True):
    if not m["ok"]:
        p = m["plan"]
        reason = p["error"] or "no plan"
        return [label] + ["–"] * len(METRICS) + ([f"no plan: {reason}"] if with_plan else [])
    e = m["eval"]
    row = [label] + [fmt(e.get(k), k) for k in METRICS]
    if with_plan:
        ins = m["plan"]["inspect"]
        pl = m["plan"]["plan"]
        distinct, rep = plan_shape(ins)
        row += [fmt(ins["cost"]), fmt(ins.get("expanded", pl.get("expanded"))),
                f"{pl['search_time_s']:.3f}", f"{ins['primitives']} / {distinct} / {rep}"]
    return row


PLAN_COLS = ["plan cost", "expanded", "plan time s †", "prims / distinct / longest cycle repeat"]


def floor_rows(lib):
    rows = []
    for c, e in zip(lib["clips"], lib["floor"]):
        on_route = METRICS.index("route_coverage") + 1
        rows.append([f"source `{Path(c).stem}`"] + ["–"] * on_route +
                    [fmt(e[k], k) for k in METRICS[on_route:]] + ["", "", "", ""])
    return rows


def floor_summary(lib):
    f = lib["floor"]
    def rng(k):
        vals = [e[k] for e in f]
        return f"{fmt(min(vals), k)}–{fmt(max(vals), k)}"
    fps = sorted({round(e.get("recorded_fps", e["fps"])) for e in f})
    at = sorted({round(e["fps"]) for e in f})
    worst = max(f, key=lambda e: e["max_joint_jump_rad"])
    rate = "/".join(str(x) for x in fps)
    measured = "" if fps == at else f", measured at {'/'.join(str(x) for x in at)} fps"
    return (f"{len(f)} clips at {rate} fps{measured}; their own skate "
            f"{rng('foot_skate_m_per_s')} m/s, skate ratio {rng('foot_skate_ratio')}, "
            f"max root step {rng('max_root_step_m')} m, max joint jump "
            f"{rng('max_joint_jump_rad')} rad (largest: `{worst['name']}`, "
            f"{worst['max_joint_jump_joint']})")


# ---------------------------------------------------------------------------------------
# Pictures

def route_box(text, first, last, margin=10.0):
    """The box (x, y, w, h) around the route's points from fraction `first` to `last` of
    the way along, in the preview's own coordinates (`<polyline class="route">`)."""
    m = re.search(r'<polyline class="route" points="([^"]+)"', text)
    pts = [tuple(float(c) for c in p.split(",")) for p in m.group(1).split()]
    part = pts[int(first * len(pts)):max(int(last * len(pts)), int(first * len(pts)) + 2)]
    x0 = min(p[0] for p in part) - margin
    y0 = min(p[1] for p in part) - margin
    return (x0, y0, max(p[0] for p in part) + margin - x0, max(p[1] for p in part) + margin - y0)


def side_by_side(panels, out_svg, first, last, panel_w=260.0):
    """Close-ups of the project's SVG previews side by side: each panel is the same
    drawing with its viewBox cut down to the same stretch of route (each preview's own
    box around it: the previews of one route share a scale), with a title above."""
    texts = [(title, svg.read_text()) for title, svg in panels]
    _, _, w, h = route_box(texts[0][1], first, last)
    ph = panel_w * h / w
    W, H = panel_w * len(texts) + 20 * (len(texts) + 1), ph + 50
    body = []
    for i, (title, text) in enumerate(texts):
        inner = text[re.match(r"<svg [^>]*>", text).end():text.rindex("</svg>")]
        x0, y0, _, _ = route_box(text, first, last)
        px = 20 + i * (panel_w + 20)
        body.append(f'<text x="{px:.1f}" y="26" font-size="15" font-weight="bold">{title}</text>')
        body.append(f'<svg x="{px:.1f}" y="40" width="{panel_w:.1f}" height="{ph:.1f}" '
                    f'viewBox="{x0:.2f} {y0:.2f} {w:.2f} {h:.2f}">{inner}</svg>')
        body.append(f'<rect x="{px:.1f}" y="40" width="{panel_w:.1f}" height="{ph:.1f}" '
                    'fill="none" stroke="#999999"/>')
    out_svg.write_text(
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{W:.1f}" height="{H:.1f}" '
        f'viewBox="0 0 {W:.1f} {H:.1f}" font-family="Helvetica, Arial, sans-serif" '
        f'fill="#222222">\n<rect width="{W:.1f}" height="{H:.1f}" fill="#ffffff"/>\n'
        + "\n".join(body) + "\n</svg>\n")


def render_png(svg, png, have_rsvg, notes, width=1200):
    if not have_rsvg:
        notes.append(f"PNG `{png.name}` not rendered: rsvg-convert is not installed")
        return False
    subprocess.run(["rsvg-convert", "-w", str(width), str(svg), "-o", str(png)], check=True)
    return True


# ---------------------------------------------------------------------------------------
# The page

def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mps", default="target/release/mps")
    ap.add_argument("--mocap", default=os.environ.get("MOCAP", "../shared/mocap"))
    ap.add_argument("--out", default="out/results")
    ap.add_argument("--docs", default="docs")
    ap.add_argument("--page-only", action="store_true",
                    help="rewrite RESULTS.md from the numbers of the last run (out/results)")
    args = ap.parse_args()
    if args.page_only:
        with open(Path(args.out) / "state.pickle", "rb") as f:
            page(pickle.load(f), args)
        return

    t0 = time.time()
    out = Path(args.out)
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    pics = Path(args.docs) / "results"
    shutil.rmtree(pics, ignore_errors=True)
    pics.mkdir(parents=True)
    mocap = Path(args.mocap)
    have_mocap = (mocap / "MANIFEST.tsv").is_file()
    have_rsvg = shutil.which("rsvg-convert") is not None
    runner = Runner(Path(args.mps).resolve(), out)
    st = Study(runner, out)
    skipped, notes = [], []
    version = runner.run(["--version"])[1].strip()

    routes_json = {}
    for name, doc in (("figure8", figure_eight()), ("wander200", wander())):
        p = out / f"{name}.json"
        p.write_text(json.dumps(doc) + "\n")
        routes_json[name] = str(p)
    gen_routes = [("circle1.5", "circle:radius=1.5", "tight circle, radius 1.5 m (9.4 m)"),
                  ("zigzag", "polyline:0,0;2,3;0,6;2,9;0,12",
                   "zig-zag polyline 0,0;2,3;0,6;2,9;0,12 (≈ 14.4 m, corners of 67°)"),
                  ("figure8", routes_json["figure8"],
                   "figure-eight (JSON, closed; x = 1.5 sin 2t, z = 4 sin t)"),
                  ("wander200", routes_json["wander200"],
                   "200 m wandering path (JSON; curvature from three sines, radius ≥ 2.5 m)"),
                  ("line40", "line:length=40", "straight line, 40 m"),
                  ("outback", "polyline:0,0;0,6;0,0",
                   "out 6 m and back (a 180° reversal, turned by a 0.5 m keyhole loop; ≈ 14.7 m)")]

    # Libraries.
    fixture_clips = sorted(str(p) for p in Path("fixtures/walks").glob("*.bvh"))
    st.library("fixture", fixture_clips)
    gen_libs = [("fixture", "fixture library (`fixtures/walks`, 8 procedural walks by walkgen)")]
    if have_mocap:
        st.library("paper", [str(mocap / c) for c in PAPER_CLIPS])
        bandai = sorted(str(p) for d in ("bandai_namco_1", "bandai_namco_2")
                        for p in (mocap / d).glob("*walk*.bvh"))
        st.library("bandai-walks", bandai)
        with open(mocap / "MANIFEST.tsv") as f:
            man = list(csv.DictReader(f, delimiter="\t"))
        walks, runs = [], []
        for row in man:
            if row["folder"] != "cmu_cgspeed_mb":
                continue
            d = row["description"]
            path = str(mocap / row["folder"] / row["file"])
            # Every clip described as a walk, as issue #15 counts them (10): a walk with
            # backward and sideways stretches (09_12) is kept; no search uses a primitive
            # that carries the body no way forward.
            if "walk" in d:
                walks.append(path)
            elif "run" in d:
                runs.append(path)
        st.library("cmu-walks", sorted(walks))
        st.library("cmu-walks-runs", sorted(walks + runs))
        gen_libs = [("bandai-walks", f"all Bandai walks ({len(bandai)} clips with `walk` in "
                     "the name, bandai_namco_1 and 2)"),
                    ("cmu-walks", f"CMU walks ({len(walks)} `cmu_cgspeed_mb` clips described "
                     "as walks)"),
                    ("cmu-walks-runs", f"CMU walks + runs ({len(walks) + len(runs)} clips)")] + gen_libs
    else:
        skipped.append(f"no mocap folder at `{args.mocap}`: the paper's experiment, the method "
                       "comparison on the paper library, and the Bandai and CMU libraries were "
                       "skipped; only the fixture library's sections were made")

    # Method comparison on the paper library (if any) and the fixture library.
    cmp_libs = (["paper"] if have_mocap else []) + ["fixture"]
    comparison = {}
    for lib in cmp_libs:
        for rn, route in (("circle", ROUTE_CIRCLE), ("sine", ROUTE_SINE)):
            for m in METHODS:
                svg = None
                if m[0] in ("paper", "everything") and lib == cmp_libs[0]:
                    tag = "paper" if m[0] == "paper" else "everything"
                    svg = pics / f"{lib}-{rn}-{tag}.svg"
                comparison[(lib, rn, m[0])] = st.motion(lib, m, rn, route, svg=svg)

    # Generalisation.
    general = {}
    for lib, _ in gen_libs:
        if "error" in st.libs.get(lib, {}):
            continue
        for rn, route, _ in gen_routes:
            for m in GEN_METHODS:
                svg = None
                if (lib, rn, m[0]) in (("bandai-walks", "figure8", "everything"),
                                       ("bandai-walks", "figure8", "paper"),
                                       ("cmu-walks", "wander200", "everything")):
                    svg = pics / f"{lib}-{rn}-{m[0]}.svg"
                elif not have_mocap and (rn, m[0]) in (("figure8", "everything"),
                                                       ("figure8", "paper")):
                    svg = pics / f"{lib}-{rn}-{m[0]}.svg"
                general[(lib, rn, m[0])] = st.motion(lib, m, rn, route, budget=GEN_BUDGET,
                                                     svg=svg)

    # Transition costs side by side.
    cost_routes = [("circle", ROUTE_CIRCLE), ("sine", ROUTE_SINE),
                   ("figure8", routes_json["figure8"]), ("zigzag", gen_routes[1][1])]
    costs = {}
    for lib in COST_LIBS:
        if lib not in st.libs or "error" in st.libs[lib]:
            continue
        for rn, route in cost_routes:
            for m in COST_METHODS:
                costs[(lib, rn, m[0])] = st.motion(lib, m, rn, route, budget=GEN_BUDGET)

    # Control: style and speed (issue #19).
    from results_control import control_study
    control = control_study(st, mocap, pics) if have_mocap else None

    # Close-ups of the sine's start (footprints are too small in the whole route), then
    # PNG renders of every SVG made.
    panels = [(t, pics / f"{cmp_libs[0]}-sine-{t}.svg") for t in ("paper", "everything")]
    if all(p.exists() for _, p in panels):
        side_by_side(panels, pics / f"{cmp_libs[0]}-sine-closeup.svg", 0.0, 0.3)
    for svg in sorted(pics.glob("*.svg")):
        render_png(svg, svg.with_suffix(".png"), have_rsvg, notes,
                   width=800 if "closeup" in svg.name else 1200)

    # Collected numbers, for anyone who wants them.
    dump = {
        "libraries": {k: {kk: vv for kk, vv in v.items() if kk != "path"} for k, v in st.libs.items()},
        "graphs": {f"{k[0]}/{k[1]}": v["build"] for k, v in st.graphs.items()},
        "motions": [{"library": k[0], "route": k[1], "method": k[2],
                     "eval": v.get("eval"), "plan": v["plan"].get("plan"),
                     "plan_error": v["plan"].get("error"),
                     "fallback": v["plan"].get("fallback")}
                    for k, v in list(comparison.items()) + list(general.items())
                    + list(costs.items())],
    }
    (out / "results.json").write_text(json.dumps(dump, indent=1, default=str) + "\n")
    state = dict(libs=st.libs, graphs=st.graphs, comparison=comparison, general=general,
                 costs=costs, cost_routes=cost_routes, control=control,
                 gen_libs=gen_libs, gen_routes=gen_routes, cmp_libs=cmp_libs,
                 have_mocap=have_mocap, have_rsvg=have_rsvg, skipped=skipped, notes=notes,
                 version=version, elapsed=time.time() - t0,
                 mocap=args.mocap)
    with open(out / "state.pickle", "wb") as f:
        pickle.dump(state, f)
    page(state, args)


def page(state, args):
    pics = Path(args.docs) / "results"
    state["pictures"] = sorted(p.name for p in pics.iterdir())
    state["picture_bytes"] = sum(p.stat().st_size for p in pics.iterdir())
    from results_page import write_page  # the page's text, beside this file
    text = write_page(state)
    Path(args.docs, "RESULTS.md").write_text(text)
    print(f"results: wrote {args.docs}/RESULTS.md and {len(state['pictures'])} pictures "
          f"({state['picture_bytes'] / 1e6:.2f} MB) in {state['elapsed']:.0f} s; "
          f"intermediates in {args.out}/")
    for s in state["skipped"] + state["notes"]:
        print(f"note: {s}")


if __name__ == "__main__":
    main()
