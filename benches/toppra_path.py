"""TOPP-RA on a nanofeed toolpath, for `cargo bench --bench toppra`.

Reads a JSON file of cubic pieces {"pieces": [{"u0": u, "len": h, "c": [[x,y,z] x 4]}...],
"v": [vx, vy], "a": [ax, ay]} (P(u) = c0 + c1 s + c2 s^2 + c3 s^3, s = u - u0) and, for each
grid size on the command line and both of toppra's discretisations of the acceleration
constraint (collocation, interpolation), solves the time-optimal parameterisation with the
reachability solver (seidel), printing one JSON line per solve:
{"grid": N, "scheme": ..., "duration_s": T, "cpu_s": CPU seconds of the solve (best of 3),
"excess": E, "stretched_s": ..., "local_s": ...}: E is the largest excess max(U_v, √U_a) of the
solution between its grid points (> 1: over a limit), see `interval_excess`.
"""
import json
import sys
import time

import numpy as np
import toppra as ta
import toppra.algorithm as algo
import toppra.constraint as constraint

ta.setup_logging("WARNING")


class PiecewiseCubic(ta.interpolator.AbstractGeometricPath):
    def __init__(self, pieces):
        self.u0 = np.array([p["u0"] for p in pieces])
        self.len = np.array([p["len"] for p in pieces])
        self.c = np.array([p["c"] for p in pieces])[:, :, :2]  # (n, 4, 2): x, y
        self.end = self.u0[-1] + self.len[-1]

    def _locate(self, s):
        s = np.atleast_1d(np.asarray(s, dtype=float))
        i = np.clip(np.searchsorted(self.u0, s, side="right") - 1, 0, len(self.u0) - 1)
        return i, np.clip(s - self.u0[i], 0.0, self.len[i])[:, None]

    def __call__(self, s, order=0):
        i, x = self._locate(s)
        c = self.c[i]
        if order == 0:
            return c[:, 0] + x * (c[:, 1] + x * (c[:, 2] + x * c[:, 3]))
        if order == 1:
            return c[:, 1] + x * (2 * c[:, 2] + 3 * x * c[:, 3])
        if order == 2:
            return 2 * c[:, 2] + 6 * x * c[:, 3]
        return 6 * c[:, 3]

    @property
    def dof(self):
        return 2

    @property
    def path_interval(self):
        return np.array([self.u0[0], self.end])

    def eval(self, s):
        return self(s, 0)

    def evald(self, s):
        return self(s, 1)

    def evaldd(self, s):
        return self(s, 2)


def solve(path, v, a, n, scheme):
    grid = np.linspace(path.u0[0], path.end, n + 1)
    vlim = np.array([[-v[0], v[0]], [-v[1], v[1]]])
    alim = np.array([[-a[0], a[0]], [-a[1], a[1]]])
    pc_vel = constraint.JointVelocityConstraint(vlim)
    pc_acc = constraint.JointAccelerationConstraint(
        alim, discretization_scheme=getattr(constraint.DiscretizationType, scheme)
    )
    best = float("inf")
    for _ in range(3):
        t0 = time.process_time()
        inst = algo.TOPPRA([pc_vel, pc_acc], path, gridpoints=grid, solver_wrapper="seidel")
        sdd, sd, _ = inst.compute_parameterization(0, 0)
        best = min(best, time.process_time() - t0)
    if sd is None:
        return {"duration_s": float("nan"), "cpu_s": best}
    dt = 2 * np.diff(grid) / (sd[:-1] + sd[1:])
    excess = interval_excess(path, grid, sd, v, a)
    return {
        "duration_s": float(dt.sum()),
        "cpu_s": best,
        "excess": float(excess.max()),
        "stretched_s": float(dt.sum() * max(1.0, excess.max())),
        "local_s": float(np.sum(dt * np.maximum(1.0, excess))),
    }


def interval_excess(path, grid, sd, v, a, per_interval=16):
    """Per grid interval, the largest excess E = max(U_v, sqrt(U_a)) of the velocity and
    acceleration limits along the solution, with u_dot^2 linear (u_ddot constant) on the
    interval as ParametrizeConstAccel plays it (the solve checks the grid points only).
    Stretching time by max E makes the whole solution feasible ("stretched_s"); stretching each
    interval by its own E ("local_s") is an optimistic bound on a local repair."""
    n = len(grid) - 1
    x = sd**2
    # tau in (0, 1]: the interval's far end, where collocation does not check its u_ddot,
    # included
    tau = (np.arange(per_interval) + 1.0) / per_interval
    s = (grid[:-1, None] + np.diff(grid)[:, None] * tau[None, :]).ravel()
    xs = (x[:-1, None] + np.diff(x)[:, None] * tau[None, :]).ravel()
    udd = np.repeat(np.diff(x) / (2 * np.diff(grid)), per_interval)
    d1, d2 = path(s, 1), path(s, 2)
    vel = (np.abs(d1 * np.sqrt(np.maximum(xs, 0))[:, None]) / np.array(v)).max(axis=1)
    acc = (np.abs(d2 * xs[:, None] + d1 * udd[:, None]) / np.array(a)).max(axis=1)
    return np.maximum(vel, np.sqrt(acc)).reshape(n, per_interval).max(axis=1)


def main():
    spec = json.load(open(sys.argv[1]))
    path = PiecewiseCubic(spec["pieces"])
    for scheme in ["Collocation", "Interpolation"]:
        for n in map(int, sys.argv[2:]):
            line = {"grid": n, "scheme": scheme}
            line.update(solve(path, spec["v"], spec["a"], n, scheme))
            print(json.dumps(line), flush=True)


if __name__ == "__main__":
    main()
