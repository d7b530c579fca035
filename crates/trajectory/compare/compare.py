#!/usr/bin/env python3
"""Durations of this crate's time-parameterisation against the `toppra` Python package.

For each of a few random 7-DoF arm paths (5-10 waypoints inside the joint ranges of a 7-DoF
arm, seeded), with the arm's URDF velocity limits and acceleration limits of 1, 2 and 5 rad/s^2
(and one mixed set), it prints the durations of:

  stop    -- the exact polyline, stopping at every waypoint. Ours: Blend::None. toppra: TOPPRA
             run on each straight segment (a linear path class), durations summed.
  blend   -- the polyline with circular blends within 0.05 rad of each waypoint. Ours:
             Blend::Circular. toppra: TOPPRA on the same blended geometry, reimplemented here
             (lines and arcs, Kunz & Stilman's construction), grid points on every piece
             boundary.
  spline  -- toppra on its own cubic spline through the waypoints (SplineInterpolator over
             normalised chord length): a different, smooth path that passes through every
             waypoint without stopping but deviates between them. A reference only.

toppra's durations are read from its ParametrizeConstAccel output, the same constant-s-dot-dot
per stage that this crate samples. Both sides use the same number of grid stages per unit of
path length (1000 over the path by default, as this crate does).

Usage: python3 compare.py [--stages N]  (run from anywhere inside the workspace; it calls
`cargo run --release -p trajectory --example durations`).
"""

import argparse
import json
import logging
import os
import subprocess
import sys

import numpy as np
import toppra as ta
import toppra.algorithm as algo
import toppra.constraint as constraint

logging.getLogger("toppra").setLevel(logging.ERROR)

# A 7-DoF arm: the right arm of the robot model in the workspace's fixtures (shoulder pan,
# shoulder lift, upper-arm roll, elbow flex, forearm roll, wrist flex, wrist roll), URDF
# velocity limits (rad/s) and position ranges (continuous joints kept within +-pi).
JOINTS = [
    ("r_shoulder_pan_joint", 2.088, -2.2853981634, 0.714601836603),
    ("r_shoulder_lift_joint", 2.082, -0.5236, 1.3963),
    ("r_upper_arm_roll_joint", 3.27, -3.9, 0.8),
    ("r_elbow_flex_joint", 3.3, -2.3213, 0.0),
    ("r_forearm_roll_joint", 3.6, -np.pi, np.pi),
    ("r_wrist_flex_joint", 3.078, -2.18, 0.0),
    ("r_wrist_roll_joint", 3.6, -np.pi, np.pi),
]
VELOCITY = np.array([j[1] for j in JOINTS])
LOWER = np.array([j[2] for j in JOINTS])
UPPER = np.array([j[3] for j in JOINTS])
ACCELERATIONS = {
    "a=1": np.full(7, 1.0),
    "a=2": np.full(7, 2.0),
    "a=5": np.full(7, 5.0),
    "a=1..5": np.array([1.0, 1.0, 2.0, 2.0, 3.0, 4.0, 5.0]),
}
TOLERANCE = 0.05
MIN_SEGMENT = 1e-10


class Piecewise(ta.interpolator.AbstractGeometricPath):
    """Lines and circular arcs, parameterised by arc length: the same geometry as the crate's."""

    def __init__(self, pieces):
        self.pieces = pieces  # (kind, start_s, length, data)
        self.breaks = np.array([p[1] for p in pieces] + [pieces[-1][1] + pieces[-1][2]])

    @property
    def dof(self):
        return len(self.pieces[0][3][0])

    @property
    def path_interval(self):
        return np.array([self.breaks[0], self.breaks[-1]])

    def _one(self, s, order):
        k = min(max(np.searchsorted(self.breaks, s, side="right") - 1, 0), len(self.pieces) - 1)
        kind, start, _, data = self.pieces[k]
        ls = s - start
        if kind == "line":
            p0, d = data
            return [p0 + ls * d, d, np.zeros_like(d)][order]
        c, x, y, r = data
        th = ls / r
        if order == 0:
            return c + r * (x * np.cos(th) + y * np.sin(th))
        if order == 1:
            return y * np.cos(th) - x * np.sin(th)
        return -(x * np.cos(th) + y * np.sin(th)) / r

    def __call__(self, s, order=0):
        if np.isscalar(s):
            return self._one(s, order)
        return np.array([self._one(v, order) for v in s])


def blended_pieces(points, tolerance):
    """Kunz & Stilman's circular blends (as the crate builds them), one section, no reversals."""
    dirs, lens = [], []
    for a, b in zip(points[:-1], points[1:]):
        d = b - a
        lens.append(np.linalg.norm(d))
        dirs.append(d / lens[-1])
    pieces, s, start, trimmed = [], 0.0, points[0], 0.0

    def line(p0, d, length):
        nonlocal s
        if length > MIN_SEGMENT:
            pieces.append(("line", s, length, (p0, d)))
            s += length

    for i in range(len(dirs)):
        if i + 1 == len(dirs):
            line(start, dirs[i], lens[i] - trimmed)
            break
        a, b = dirs[i], dirs[i + 1]
        angle = np.arccos(np.clip(a @ b, -1.0, 1.0))
        half = angle / 2
        trim = min(lens[i] / 2, lens[i + 1] / 2, tolerance * np.sin(half) / (1 - np.cos(half)))
        r = trim / np.tan(half)
        bis = (b - a) / np.linalg.norm(b - a)
        c = points[i + 1] + bis * r / np.cos(half)
        arc0 = points[i + 1] - trim * a
        x = (arc0 - c) / np.linalg.norm(arc0 - c)
        line(start, a, lens[i] - trimmed - trim)
        pieces.append(("arc", s, r * angle, (c, x, a, r)))
        s += r * angle
        start = c + r * (x * np.cos(angle) + a * np.sin(angle))
        trimmed = trim
    return pieces


def toppra_duration(path, velocity, acceleration, gridpoints):
    vel = constraint.JointVelocityConstraint(np.vstack([-velocity, velocity]).T)
    acc = constraint.JointAccelerationConstraint(
        np.vstack([-acceleration, acceleration]).T,
        discretization_scheme=constraint.DiscretizationType.Interpolation,
    )
    instance = algo.TOPPRA(
        [vel, acc], path, gridpoints=gridpoints, parametrizer="ParametrizeConstAccel"
    )
    traj = instance.compute_trajectory(0, 0)
    if traj is None:
        raise RuntimeError("toppra failed")
    return float(traj.duration)


def grid_over(breaks, ds):
    pts = [breaks[0]]
    for a, b in zip(breaks[:-1], breaks[1:]):
        n = max(1, int(np.ceil((b - a) / ds)))
        pts.extend(a + (b - a) * np.arange(1, n + 1) / n)
    return np.array(pts)


def toppra_stop(points, acceleration, stages):
    total = sum(np.linalg.norm(b - a) for a, b in zip(points[:-1], points[1:]))
    out = 0.0
    for a, b in zip(points[:-1], points[1:]):
        length = np.linalg.norm(b - a)
        path = Piecewise([("line", 0.0, length, (a, (b - a) / length))])
        n = max(16, int(np.ceil(length / (total / stages))))
        out += toppra_duration(path, VELOCITY, acceleration, np.linspace(0.0, length, n + 1))
    return out


def toppra_blend(points, acceleration, stages):
    path = Piecewise(blended_pieces(points, TOLERANCE))
    # Arcs also get a stage per 1/64 rad, as in the crate.
    breaks = list(path.breaks)
    ds = breaks[-1] / stages
    grid = [breaks[0]]
    for (kind, start, length, data), end in zip(path.pieces, breaks[1:]):
        n = max(1, int(np.ceil(length / ds)))
        if kind == "arc":
            n = max(n, int(np.ceil((length / data[3]) * 64)), 2)
        grid.extend(start + length * np.arange(1, n + 1) / n)
    grid[-1] = breaks[-1]
    return toppra_duration(path, VELOCITY, acceleration, np.array(grid))


def toppra_spline(points, acceleration):
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    path = ta.SplineInterpolator(chord / chord[-1], points)
    return toppra_duration(path, VELOCITY, acceleration, np.linspace(0, 1, 1001))


def random_paths(seed=7, count=4):
    rng = np.random.default_rng(seed)
    paths = []
    for _ in range(count):
        m = int(rng.integers(5, 11))
        paths.append(LOWER + (UPPER - LOWER) * rng.random((m, 7)))
    return paths


def ours(cases):
    root = subprocess.run(
        ["cargo", "locate-project", "--workspace", "--message-format", "plain"],
        capture_output=True, text=True, check=True,
    ).stdout.strip()
    out = subprocess.run(
        ["cargo", "run", "-q", "--release", "-p", "trajectory", "--example", "durations"],
        input=json.dumps(cases), capture_output=True, text=True, check=True,
        cwd=os.path.dirname(root),
    )
    return json.loads(out.stdout)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--stages", type=int, default=1000)
    args = parser.parse_args()
    paths = random_paths()
    rows, cases = [], []
    for p, points in enumerate(paths):
        for name, acc in ACCELERATIONS.items():
            for mode, tol in (("stop", None), ("blend", TOLERANCE)):
                cases.append({
                    "waypoints": points.tolist(), "velocity": VELOCITY.tolist(),
                    "acceleration": acc.tolist(), "tolerance": tol, "stages": args.stages,
                })
                rows.append((p, len(points), name, mode, points, acc))
    mine = ours(cases)
    print("| path | waypoints | accel (rad/s²) | mode | this crate (s) | toppra (s) | diff | toppra spline (s) |")
    print("|---|---|---|---|---|---|---|---|")
    for (p, m, name, mode, points, acc), d in zip(rows, mine):
        if mode == "stop":
            t = toppra_stop(points, acc, args.stages)
            spline = f"{toppra_spline(points, acc):.3f}"
        else:
            t = toppra_blend(points, acc, args.stages)
            spline = ""
        print(f"| {p} | {m} | {name} | {mode} | {d:.4f} | {t:.4f} | {100 * (d - t) / t:+.2f}% | {spline} |")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
