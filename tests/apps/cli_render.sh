#!/usr/bin/env bash
# `armxfer render` writes an episode of a checkpoint's policy as two well-formed SVG files, an
# animation and a strip, for an .svg --out and for a folder --out (the same bytes either way).
# What is drawn is checked against what the renderer promises (include/armxfer/env/render.hpp):
# one workspace circle of radius = reach; per frame the target, the ball (Push only), N links
# joined end to end from the base in the palette's colours and adding up to the reach, a joint
# circle at the start of each link, the end effector at the end of the last, the end-effector
# trace so far, and the step label; the episode ends on success or at max_steps. The Reach
# policy is trained with a large success radius (task.eps = 0.3, kept in its checkpoint, which
# render's environment takes), so that some of its episodes end in success.
#   cli_render.sh ARMXFER WORKDIR
set -euo pipefail
A=$(realpath "$1") W=$2
rm -rf "$W" && mkdir -p "$W" && cd "$W"
command -v python3 > /dev/null || { echo "python3 not installed"; exit 77; }
"$A" train --arm 2 --task reach --steps 65536 --seed 1 --set task.eps=0.3 --out r2 --quiet > /dev/null
"$A" train --arm 3 --task push --steps 65536 --seed 1 --out p3 --quiet > /dev/null
for s in $(seq 1 12); do
  "$A" render --arm 2 --task reach --checkpoint r2/checkpoint.bin --eval-seed "$s" --out "reach$s.svg" > "reach$s.txt"
done
"$A" render --arm 2 --task reach --checkpoint r2/checkpoint.bin --eval-seed 7 --out reach_dir > reach_dir.txt
"$A" render --arm 3 --task push --checkpoint p3/checkpoint.bin --eval-seed 5 --out push_dir/sub > push.txt
ls reach7.svg reach7.strip.svg reach_dir/episode.svg reach_dir/episode.strip.svg push_dir/sub/episode.svg push_dir/sub/episode.strip.svg > /dev/null
cmp reach7.svg reach_dir/episode.svg
cmp reach7.strip.svg reach_dir/episode.strip.svg
grep -qx "wrote reach_dir/episode.svg and reach_dir/episode.strip.svg ([0-9]* frames)" reach_dir.txt
python3 - <<'PY'
import math, re
import xml.etree.ElementTree as ET

NS = "{http://www.w3.org/2000/svg}"
PALETTE = ["#d62728", "#1f77b4", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#bcbd22", "#e377c2", "#7f7f7f"]
SIZE, MARGIN = 360.0, 1.12
REACH_PX = SIZE / (2 * MARGIN)  # the reach, in pixels
TOL = 0.02                      # coordinates are written with two decimals


def near(a, b, tol=TOL):
    return abs(a - b) <= tol


def point(e, x="cx", y="cy"):
    return float(e.get(x)), float(e.get(y))


def dist(p, q):
    return math.hypot(p[0] - q[0], p[1] - q[1])


def of_class(parent, cls):
    return [e for e in parent if e.get("class") == cls]


def check_frame(g, dof, push, step, centre, trace_len):
    """One frame (a <g>) of an episode, drawn in the panel centred at `centre`."""
    target = of_class(g, "target")
    assert len(target) == 1 and target[0].get("fill") == "#2ca02c", "one green target"
    t = point(target[0])
    balls = of_class(g, "ball")
    assert len(balls) == (1 if push else 0), f"{len(balls)} balls"
    if push:  # at its true radius, task.ball_radius = 0.05 of the reach
        assert near(float(balls[0].get("r")), 0.05 * REACH_PX) and balls[0].get("fill") == "#1f77b4", balls[0].attrib
    links = of_class(g, "link")
    assert len(links) == dof and all(e.tag == NS + "line" for e in links), f"{len(links)} links for {dof} joints"
    assert [e.get("stroke") for e in links] == PALETTE[:dof], "link colours"
    ends = [(point(e, "x1", "y1"), point(e, "x2", "y2")) for e in links]
    assert near(dist(ends[0][0], centre), 0), f"the first link starts at {ends[0][0]}, not at the base {centre}"
    for (a, b), (c, d) in zip(ends, ends[1:]):
        assert near(dist(b, c), 0), f"links not joined: {b} -> {c}"
    lengths = [dist(a, b) for a, b in ends]
    assert near(sum(lengths), REACH_PX, 0.05 * dof), f"links add up to {sum(lengths)}, reach {REACH_PX}"
    assert all(near(l, REACH_PX / dof, 0.05) for l in lengths), f"uniform arm, links {lengths}"
    joints = of_class(g, "joint")
    assert len(joints) == dof and all(near(dist(point(j), a), 0) for j, (a, _) in zip(joints, ends)), "joint circles"
    ee = of_class(g, "end-effector")
    assert len(ee) == 1 and near(dist(point(ee[0]), ends[-1][1]), 0), "end effector at the tip"
    assert dist(t, centre) <= REACH_PX + TOL, "target outside the workspace"
    traces = of_class(g, "trace")
    if trace_len < 2:
        assert not traces, "a trace through one point"
    else:
        assert len(traces) == 1, f"{len(traces)} traces"
        pts = [tuple(map(float, p.split(","))) for p in traces[0].get("points").split()]
        assert len(pts) == trace_len, f"trace of {len(pts)} points at step {step}"
        assert near(dist(pts[-1], point(ee[0])), 0), "the trace ends at the end effector"
    labels = of_class(g, "label")
    assert len(labels) == 1 and labels[0].text == f"t = {step}", [l.text for l in labels]
    return t, (point(balls[0]) if push else None), point(ee[0])


def check(stem, dof, push, report, eps):
    m = re.fullmatch(r"wrote (\S+) and (\S+) \((\d+) frames\)\n", open(report).read())
    assert m and m.group(1) == stem + ".svg" and m.group(2) == stem + ".strip.svg", open(report).read()
    frames = int(m.group(3))
    # Reach and Push end after at most max_steps = 200 steps.
    assert 2 <= frames <= 201, frames
    # The animation: one panel, a static workspace circle, one <g> per frame (no subsampling
    # under 400 frames), the first visible, each switched on by its own <animate>.
    root = ET.parse(stem + ".svg").getroot()
    assert root.tag == NS + "svg" and root.get("width") == root.get("height") == "360.00", root.attrib
    centre = (SIZE / 2, SIZE / 2)
    ws = root.findall(f".//{NS}circle[@class='workspace']")
    assert len(ws) == 1 and near(dist(point(ws[0]), centre), 0) and near(float(ws[0].get("r")), REACH_PX), "workspace"
    gs = root.findall(f"{NS}g[@class='frame']")
    assert len(gs) == frames, (len(gs), frames)
    assert [g.get("visibility") for g in gs] == ["visible"] + ["hidden"] * (frames - 1)
    targets, balls, ees = [], [], []
    for k, g in enumerate(gs):
        assert len(g.findall(f"{NS}animate")) == 1, f"frame {k}: no <animate>"
        t, b, e = check_frame(g, dof, push, k, centre, k + 1)
        targets.append(t), balls.append(b), ees.append(e)
    assert all(near(dist(t, targets[0]), 0) for t in targets), "the target moved"
    assert len({e for e in ees}) > 1, "the arm never moved"
    eps *= REACH_PX  # task.eps: the success radius
    if push:
        done = dist(balls[-1], targets[-1]) < eps + TOL
    else:
        done = dist(ees[-1], targets[-1]) < eps + TOL
    # The episode ends when it succeeds (and not before: no step before the last succeeded) or
    # at max_steps.
    assert done or frames == 201, f"ended at step {frames - 1} without success"
    before = [dist(b if push else e, t) for b, e, t in zip(balls, ees, targets)][1:-1]
    assert all(d >= eps - TOL for d in before), "succeeded before the last frame"
    # The strip: 6 panels side by side, the first and last frames included, evenly spaced.
    strip = ET.parse(stem + ".strip.svg").getroot()
    k = min(6, frames)
    assert strip.get("width") == f"{SIZE * k:.2f}" and strip.get("height") == "360.00", strip.attrib
    panels = strip.findall(f"{NS}g[@class='panel']")
    assert len(panels) == k, len(panels)
    for p, g in enumerate(panels):
        i = (p * (frames - 1)) // (k - 1)
        c = (SIZE * p + SIZE / 2, SIZE / 2)
        ws = of_class(g, "workspace")
        assert len(ws) == 1 and near(dist(point(ws[0]), c), 0), f"panel {p}: workspace"
        t, b, e = check_frame(g, dof, push, i, c, i + 1)
        assert near(t[0] - SIZE * p, targets[i][0]) and near(t[1], targets[i][1]), f"panel {p}: target"
        assert near(e[0] - SIZE * p, ees[i][0]) and near(e[1], ees[i][1]), f"panel {p}: end effector of frame {i}"
    print(f"ok: {stem}: {frames} frames, {dof} links, {'success' if done else 'truncated'}; strip of {k} panels")
    return done


ends = [check(f"reach{s}", 2, False, f"reach{s}.txt", 0.3) for s in range(1, 13)]
print(f"reach: {sum(ends)} of {len(ends)} episodes ended in success")
check("push_dir/sub/episode", 3, True, "push.txt", 0.05)
PY
echo "cli_render: OK"
