"""Control (issue #19) for `make results`: one route in three styles and two speeds, the
style change per stretch, and the issue's measures. Drives the `mps` binary only; the page
text is `control_section` (called from results_page.write_page)."""

import csv
import json
from pathlib import Path

ROUTE_SINE = "sine:amplitude=1,wavelength=8,length=40"
STYLES = ["normal", "feminine", "tired"]
SPEEDS = [1.0, 1.3]
# The 24 m line of the issue: normal up to 12 m, feminine after.
LINE24 = {"points": [[0, 0], [0, 24]],
          "segments": [{"to_m": 12, "style": "normal"}, {"to_m": 24, "style": "feminine"}]}


def _case(st, graph, name, route, flags, pics=None, labels=None):
    """Plans, assembles (and draws, with pics) and evaluates one case."""
    out = st.out / f"control-{name}"
    code, p, err = st.r.json(["plan", graph, "--route", route, "-o", f"{out}.mpsplan", *flags],
                             ok=(0, 1))
    if code != 0:
        return {"ok": False, "error": err, "code": code}
    _, ins, _ = st.r.json(["inspect", f"{out}.mpsplan"])
    outs = ["-o", f"{out}.bvh"] + (["-o", str(pics / f"control-{name}.svg")] if pics else [])
    st.r.run(["assemble", f"{out}.mpsplan", "--graph", graph, *outs, "--quiet"])
    _, ev, _ = st.r.json(["eval", f"{out}.bvh", "--route", route])
    steps = ins["steps"]
    share = {}
    for label in set(STYLES) | {"run", "dash"}:
        share[label] = sum(label in labels[s["clip"]] for s in steps) / len(steps)
    return {"ok": True, "plan": p, "inspect": ins, "eval": ev, "share": share, "flags": flags}


def _window_shares(ins, labels, before_m=10.5, after_m=13.5):
    """Shares of normal steps starting before `before_m` and feminine ones after `after_m`."""
    b = [s for s in ins["steps"] if s["s_m"] < before_m]
    a = [s for s in ins["steps"] if s["s_m"] > after_m]
    nb = sum("normal" in labels[s["clip"]] for s in b)
    fa = sum("feminine" in labels[s["clip"]] for s in a)
    switch = [s["s_m"] for i, s in enumerate(ins["steps"])
              if i and labels[s["clip"]] != labels[ins["steps"][i - 1]["clip"]]]
    return {"before": (nb, len(b)), "after": (fa, len(a)), "switch_m": switch}


def control_study(st, mocap, pics):
    """Runs every control case; returns the state the page needs (or None without mocap)."""
    bandai = sorted(str(p) for d in ("bandai_namco_1", "bandai_namco_2")
                    for p in (mocap / d).glob("*.bvh"))
    if not st.library("bandai-all", bandai):
        return None
    graph = str(st.graph("bandai-all", "default")["path"])
    _, gins, _ = st.r.json(["inspect", graph])
    labels = {c["name"]: c["labels"] for c in gins["clip_labels"]}
    cases = {}
    cases["sine-none"] = _case(st, graph, "sine-none", ROUTE_SINE, [], labels=labels)
    for s in STYLES:
        cases[f"sine-{s}"] = _case(st, graph, f"sine-{s}", ROUTE_SINE, ["--style", s], pics, labels)
    for v in SPEEDS:
        cases[f"sine-{v}"] = _case(st, graph, f"sine-{v}", ROUTE_SINE, ["--speed", str(v)], pics,
                                   labels)
    for s in ("feminine", "normal"):
        cases[f"circle-{s}"] = _case(st, graph, f"circle-{s}", "circle:radius=3", ["--style", s],
                                     labels=labels)
    for v in SPEEDS:
        cases[f"line30-{v}"] = _case(st, graph, f"line30-{v}", "line:length=30",
                                     ["--speed", str(v)], labels=labels)
    line24 = st.out / "control-line24.json"
    line24.write_text(json.dumps(LINE24) + "\n")
    cases["line24"] = _case(st, graph, "line24", str(line24), [], pics, labels)
    if cases["line24"]["ok"]:
        cases["line24"]["windows"] = _window_shares(cases["line24"]["inspect"], labels)
    code, _, err = st.r.run(["plan", graph, "--route", "line:length=30", "--speed", "9",
                             "-o", str(st.out / "control-too-fast.mpsplan")], ok=(1,))
    too_fast = err.strip()
    code, _, err = st.r.run(["plan", graph, "--route", "line:length=30", "--style", "sneak",
                             "-o", str(st.out / "control-sneak.mpsplan")], ok=(2,))
    unknown = err.strip()
    # No target speed on CMU walks + runs (the library of section 3).
    cmu = {}
    if "cmu-walks-runs" in st.libs and "error" not in st.libs["cmu-walks-runs"]:
        cg = str(st.graph("cmu-walks-runs", "default")["path"])
        _, cins, _ = st.r.json(["inspect", cg])
        clabels = {c["name"]: c["labels"] for c in cins["clip_labels"]}
        with open(mocap / "MANIFEST.tsv") as f:
            desc = {Path(r["file"]).stem: r["description"] for r in csv.DictReader(f, delimiter="\t")}
        for rn, route in (("circle", "circle:radius=3"), ("zigzag", "polyline:0,0;2,3;0,6;2,9;0,12")):
            c = _case(st, cg, f"cmu-{rn}", route, [], labels=clabels)
            if c["ok"]:
                steps = c["inspect"]["steps"]
                c["run_steps"] = sum("run" in desc.get(s["clip"], "") for s in steps) / len(steps)
            cmu[rn] = c
    return {"cases": cases, "labels": gins["labels"], "too_fast": too_fast, "unknown": unknown,
            "cmu": cmu, "clips": len(bandai)}


def _pct(x):
    return f"{100 * x:.0f}%"


def control_section(st, w, picture, table, fmt):
    c = st.get("control")
    if not c:
        return
    cases = c["cases"]
    w("## 3b. Control: style and speed")
    w("")
    w(f"All {c['clips']} Bandai clips as one library (`bandai-all`: walks, turns, runs and the "
      "dash, 15 manners). Each clip's labels are the words of its file name (split on `_`, `-` "
      "and digits, `dataset` dropped; `mps extract --labels FILE` overrides them); the graph's "
      "labels and how many clips carry each: "
      + ", ".join(f"{k} {v}" for k, v in sorted(c["labels"].items())) + ". `--style L` keeps "
      "only the clips labelled L; `--speed V` adds a cost per metre on each primitive's pace "
      "(its clip's mean forward speed over the second around it) against V; route JSON "
      "`\"segments\"` set both per stretch (docs/DECISIONS.md, control).")
    w("")
    w(f"### One route (`{ROUTE_SINE}`) in three styles and two speeds")
    w("")
    rows = []
    for key, label in [("sine-none", "no control")] + [(f"sine-{s}", f"`--style {s}`") for s in STYLES] \
            + [(f"sine-{v}", f"`--speed {v}`") for v in SPEEDS]:
        m = cases[key]
        if not m["ok"]:
            rows.append([label, m["error"]] + [""] * 7)
            continue
        ins, ev = m["inspect"], m["eval"]
        style = next((s for s in STYLES if f"--style {s}" in label), None)
        rows.append([label, _pct(m["share"][style]) if style else "–",
                     fmt(ev["mean_speed_m_per_s"]), str(ins["clips_used"]),
                     share_text(ins), str(ins["clip_switches"]),
                     fmt(ev["foot_skate_m_per_s"]), fmt(ev["max_joint_jump_rad"]),
                     fmt(ev["route_mean_m"])])
    w(table(["control", "steps with the label", "mean speed m/s (eval)", "clips used", "natural",
             "clip switches", "skate m/s", "max joint jump rad", "route mean m"], rows))
    w("")
    for key in [f"sine-{s}" for s in STYLES] + [f"sine-{v}" for v in SPEEDS]:
        picture(st, w, f"control-{key}")
    w("### Style per stretch: the issue's 24 m line")
    w("")
    m = cases["line24"]
    if m["ok"]:
        win = m["windows"]
        (nb, b), (fa, a) = win["before"], win["after"]
        w(f"Route JSON `{json.dumps(LINE24)}`. Steps located by their `s_m` in `mps inspect PLAN "
          f"--json`: {nb} of {b} steps starting before 10.5 m are from clips labelled normal "
          f"({_pct(nb / b)}), {fa} of {a} starting after 13.5 m from clips labelled feminine "
          f"({_pct(fa / a)}); the style changes at "
          + ", ".join(f"{x:.2f} m" for x in win["switch_m"]) + f" (the window is 12 ± 1 m). "
          f"Natural share {share_text(m['inspect'])}, mean speed "
          f"{fmt(m['eval']['mean_speed_m_per_s'])} m/s.")
        w("")
        picture(st, w, "control-line24")
    w("### The issue's measures")
    w("")
    rows = []
    for s in ("feminine", "normal"):
        m = cases[f"circle-{s}"]
        rows.append([f"`circle:radius=3 --style {s}`", "≥ 90% steps labelled " + s,
                     _pct(m["share"][s]) if m["ok"] else m["error"]])
    for v in SPEEDS:
        m = cases[f"line30-{v}"]
        got = (f"{fmt(m['eval']['mean_speed_m_per_s'])} m/s "
               f"({100 * (m['eval']['mean_speed_m_per_s'] / v - 1):+.1f}%)") if m["ok"] else m["error"]
        rows.append([f"`line:length=30 --speed {v}`", "eval mean speed within ±10%", got])
    m = cases["sine-none"]
    rows.append([f"`{ROUTE_SINE}`, no target", "walked: mean speed ≤ 1.6 m/s",
                 f"{fmt(m['eval']['mean_speed_m_per_s'])} m/s, run/dash steps "
                 f"{_pct(m['share']['run'] + m['share']['dash'])}" if m["ok"] else m["error"]])
    for rn, m in c["cmu"].items():
        rows.append([f"CMU walks + runs, {rn}, no target", "walked, not run",
                     f"{fmt(m['eval']['mean_speed_m_per_s'])} m/s, steps from runs "
                     f"{_pct(m['run_steps'])}" if m["ok"] else m["error"]])
    w(table(["case", "asked", "measured"], rows))
    w("")
    w(f"A speed the clips cannot do exits 1 naming the range: `{c['too_fast']}`. An unknown "
      f"style exits 2 listing the labels: `{c['unknown']}`.")
    w("")


def share_text(ins):
    s = ins.get("natural_share")
    return "–" if s is None else f"{s:.0%}"
