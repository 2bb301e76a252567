#!/usr/bin/env python3
"""Draws a Chrome trace of `contact-rrt plan --trace` (DIR/trace.json) as an SVG timeline:
one lane per thread, the spans nested within it (plan > batch > map > job > rollout ...),
time in ms from the plan's start. Gaps in a lane are waits: a thread looking for work, or
one the OS did not run.

    python3 benches/python/timeline.py TRACE.json OUT.svg [TITLE]
    python3 benches/python/timeline.py --predict TRACE.json [THREADS ...]

--predict bounds the plan's time on more threads from the trace (Brent's bound, per pool
map: the longest job, or all its jobs' time shared among the threads, whichever is more;
time outside maps stays serial). Jobs that wait on another job (the robust check's
members) make it optimistic; the threads' co-run slowdown is not in it.
"""
import json
import sys
from html import escape

# The work of a plan, by span name; the containers (plan, batch, map, job) are grey.
COLOURS = {
    "rollout": "#4e79a7",
    "member rollout": "#76b7b2",
    "rrt": "#f28e2b",
    "beside": "#e8e8e8",
    "verify: path and wait at p": "#59a14f",
    "verify: path": "#59a14f",
    "verify: wait at p": "#8cd17d",
    "member: path and wait at p": "#b6992d",
    "verify: contact phase and settle": "#e15759",
    "member: replay": "#ff9d9a",
}
CONTAINER = "#d7d7d7"
LANE_ROW = 16  # px per nesting level
LEFT, RIGHT, TOP = 110, 20, 40


def spans(events):
    """(thread id, depth, name, args, start us, end us) from B/E (or X) events."""
    names = {e["tid"]: e["args"]["name"] for e in events if e.get("ph") == "M"}
    open_, out = {}, []
    for e in sorted((e for e in events if e.get("ph") in "BEX"), key=lambda e: e["ts"]):
        tid = e["tid"]
        stack = open_.setdefault(tid, [])
        if e["ph"] == "B":
            stack.append(e)
        elif e["ph"] == "E" and stack:
            b = stack.pop()
            out.append((tid, len(stack), b["name"], b.get("args", {}), b["ts"], e["ts"]))
        elif e["ph"] == "X":
            out.append((tid, len(stack), e["name"], e.get("args", {}), e["ts"], e["ts"] + e["dur"]))
    return names, out


def draw(events, title):
    names, ss = spans(events)
    if not ss:
        raise SystemExit("no spans in the trace")
    plan = [s for s in ss if s[2] == "plan"]
    t0 = min(s[4] for s in (plan or ss))
    t1 = max(s[5] for s in (plan or ss))
    tids = sorted({s[0] for s in ss})
    depth = {t: 1 + max(s[1] for s in ss if s[0] == t) for t in tids}
    width = 1000
    scale = (width - LEFT - RIGHT) / max(t1 - t0, 1e-9)
    y, lane_y = TOP, {}
    for t in tids:
        lane_y[t] = y
        y += depth[t] * LANE_ROW + 14
    height = y + 40
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
           f'font-family="sans-serif" font-size="11">',
           f'<text x="{LEFT}" y="20" font-size="13">{escape(title)}</text>']
    for t in tids:
        out.append(f'<text x="4" y="{lane_y[t] + 12}">{escape(names.get(t, str(t)))}</text>')
    for tid, d, name, args, b, e in ss:
        x = LEFT + (b - t0) * scale
        w = max((e - b) * scale, 0.5)
        yy = lane_y[tid] + d * LANE_ROW
        fill = COLOURS.get(name, CONTAINER)
        label = name + "".join(f" {k}={v}" for k, v in args.items())
        tip = f"{label}: {(e - b) / 1000:.3f} ms from {(b - t0) / 1000:.3f} ms"
        out.append(f'<rect x="{x:.2f}" y="{yy}" width="{w:.2f}" height="{LANE_ROW - 2}" '
                   f'fill="{fill}" stroke="#555" stroke-width="0.3"><title>{escape(tip)}</title></rect>')
        if w > 6 * len(label):
            out.append(f'<text x="{x + 2:.2f}" y="{yy + 11}">{escape(label)}</text>')
    # A time axis in ms.
    total_ms = (t1 - t0) / 1000
    step = next(s for s in (0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1e3, 1e4)
                if total_ms / s <= 12)
    k = 0
    while k * step <= total_ms + 1e-9:
        x = LEFT + k * step * 1000 * scale
        out.append(f'<line x1="{x:.2f}" y1="{y}" x2="{x:.2f}" y2="{y + 5}" stroke="#000"/>')
        out.append(f'<text x="{x:.2f}" y="{y + 17}" text-anchor="middle">{k * step:g}</text>')
        k += 1
    out.append(f'<text x="{width - RIGHT}" y="{y + 32}" text-anchor="end">ms from the plan\'s start</text>')
    # A legend of the span kinds drawn.
    x, ly = LEFT, y + 48
    for name in [n for n in COLOURS if any(s[2] == n for s in ss)] + ["plan, batch, map, job"]:
        fill = COLOURS.get(name, CONTAINER)
        if x + 14 + 6.5 * len(name) > width - RIGHT:
            x, ly = LEFT, ly + 16
        out.append(f'<rect x="{x}" y="{ly - 10}" width="10" height="10" fill="{fill}" stroke="#555" stroke-width="0.3"/>')
        out.append(f'<text x="{x + 14}" y="{ly}">{escape(name)}</text>')
        x += 14 + 6.5 * len(name) + 16
    out[0] = out[0].replace(f'height="{height}"', f'height="{ly + 12}"')
    out.append("</svg>")
    return "\n".join(out) + "\n"


def predict(events, counts):
    """Plan time on each thread count of `counts`, bounded from the trace's maps."""
    _, ss = spans(events)
    plan = next(s for s in ss if s[2] == "plan")
    maps = [s for s in ss if s[2] == "map" and s[0] == plan[0]]
    jobs = [s for s in ss if s[2] == "job"]
    serial = (plan[5] - plan[4]) - sum(m[5] - m[4] for m in maps)
    out = {}
    for n in counts:
        t = serial
        for m in maps:
            inside = [j[5] - j[4] for j in jobs if m[4] <= j[4] <= m[5]]
            if inside:
                t += max(max(inside), sum(inside) / n)
        out[n] = t / 1000
    return out


def main():
    if len(sys.argv) >= 3 and sys.argv[1] == "--predict":
        with open(sys.argv[2]) as f:
            events = json.load(f)
        counts = [int(n) for n in sys.argv[3:]] or [1, 2, 4, 8, 16]
        p = predict(events, counts)
        print("| threads | plan time bound (ms) | / 1 thread |")
        print("|---|---|---|")
        for n in counts:
            print(f"| {n} | {p[n]:.2f} | {p[n] / p[counts[0]]:.2f} |")
        return
    if len(sys.argv) not in (3, 4):
        raise SystemExit(__doc__)
    with open(sys.argv[1]) as f:
        events = json.load(f)
    title = sys.argv[3] if len(sys.argv) == 4 else sys.argv[1]
    with open(sys.argv[2], "w") as f:
        f.write(draw(events, title))


if __name__ == "__main__":
    main()
