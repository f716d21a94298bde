"""Palm-down grasp with a straight vertical descent (Cartesian waypoints by IK)."""
import sys, json, math, itertools, numpy as np, pybullet as p, scene, kin, trial
from search2 import zframe, solve, ch, W
def vertical_path(tool, cube, R, qg, height=0.06, n=12):
    qs = [qg]
    for k in range(1, n + 1):
        q, pe, _ = kin.ik(ch, tool, cube + [0, 0, height * k / n], R, qs[-1], w_rot=(0.0, 0.1), iters=40); qs.append(q)
    qs = qs[::-1]
    def path(s):
        s = 3*s*s - 2*s*s*s; f = s * n; i = min(int(f), n - 1); return qs[i] + (qs[i+1] - qs[i]) * (f - i)
    return qs[0], path
def held_secs(log):
    t_lift = None; last = None
    for t, ph, h, touch in log["hist"]:
        if ph in ("lift", "hold"):
            if h >= 20 and touch:
                if t_lift is None: t_lift = t
                last = t
            elif t_lift is not None: break
    return 0 if t_lift is None else round(last - t_lift, 2)
if __name__ == "__main__":
    x, y = float(sys.argv[1]), float(sys.argv[2]); cube = np.array([x, y, 0.0275])
    for a, b in [(0, 0), (15, 180), (15, 90), (15, -90), (15, 0)]:
        R = zframe(a, b)
        for ox, oy, oz in itertools.product([0.08, 0.085, 0.09], [0.0, 0.005], [-0.045, -0.0475, -0.05]):
            tool = np.array([ox, oy, oz]); qg, pe, ze = solve(tool, cube, R)
            if pe > 0.002 or ze > 5: continue
            qp, path = vertical_path(tool, cube, R, qg)
            log = trial.run_trial(W, "R", qp, qg, (x, y), path=path)
            print(a, b, tool, "held", held_secs(log), "lift", round(log["max_lift"],1), "knocked", round(log["knocked"],1), "table", log["table_hits"], "touch", [t[:-5] for t in log["touch"]], flush=True)
