#!/usr/bin/env python3
"""Writes squat_targets.csv: the identification experiment that MuJoCo plays (README, "MuJoCo plays
the robot"), as q_d every 10 ms.

    python3 problems/identify/make_squat_targets.py

A motion a person would dare to run on a real robot: from the sit-down's start posture (the first
row of sit_down_targets.csv), down to a deep squat in 1 s, held 0.3 s, up to a half squat with the
arms forward in 0.8 s, and back to the start in 0.6 s; cosine blends between the postures. The feet
stay flat and nothing else touches the ground, so that two engines with different contact models
still agree on it. Standard library only; the same script always writes the same bytes.
"""
import math
import os

here = os.path.dirname(os.path.abspath(__file__))
with open(os.path.join(here, "sit_down_targets.csv")) as f:
    header = f.readline().strip().split(",")
    first = [float(x) for x in f.readline().strip().split(",")]
names = header[1:]
start = dict(zip(names, first[1:]))


def posture(**joints):
    p = dict(start)
    for name, value in joints.items():
        p["qd_" + name] = value
    return p


legs = lambda hip, knee, ankle: dict(l_hip_p=hip, r_hip_p=hip, l_knee_p=knee, r_knee_p=knee, l_ankle_p=ankle, r_ankle_p=ankle)
deep = posture(**legs(-0.6, 1.2, -0.6))
half = posture(**legs(-0.35, 0.7, -0.35), l_shoulder_p=-0.5, r_shoulder_p=-0.5)
keys = [(0.0, start), (0.3, start), (1.3, deep), (1.6, deep), (2.4, half), (3.0, start)]

rows = [",".join(header)]
for k in range(301):
    t = 0.01 * k
    i = next(i for i in range(len(keys) - 1) if t <= keys[i + 1][0] + 1e-12)
    (t0, p0), (t1, p1) = keys[i], keys[i + 1]
    w = 0.5 - 0.5 * math.cos(math.pi * (t - t0) / (t1 - t0))
    rows.append("%.3f," % t + ",".join("%.6g" % (p0[n] + (p1[n] - p0[n]) * w) for n in names))
with open(os.path.join(here, "squat_targets.csv"), "w") as f:
    f.write("\n".join(rows) + "\n")
print("wrote %s (%d rows, %.1f s)" % (os.path.join(here, "squat_targets.csv"), len(rows) - 1, keys[-1][0]))
