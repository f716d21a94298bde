import sys, json, itertools, numpy as np, pybullet as p, scene, kin, trial
sys.path.insert(0, __import__("os").path.join(__import__("os").path.dirname(__import__("os").path.abspath(__file__)), ".."))
import grasp_recipe as gr
from vdesc import held_secs
W = scene.World(); trial.setup_filters(W)
fingers = [l.getIndex() for n, l in W.pep.link_dict.items() if n.startswith("RFinger") or n.startswith("RThumb")]
def soft(stiff, damp):
    for i in fingers: p.changeDynamics(W.rid, i, contactStiffness=stiff, contactDamping=damp)
SEEDS = [[0.3, -0.7, 0.4, 1.3, 0.0], [0.2, -0.4, 0.2, 1.2, 0.1], [0.5, -0.8, 0.6, 1.3, -0.2]]
def solve(tool, target, u, seed=None):
    best = None
    for s in ([seed] if seed is not None else []) + SEEDS:
        q, pe, ue = gr.ik("right", tool, target, u, s, weight=0.3)
        if best is None or pe + 0.01 * ue < best[1] + 0.01 * best[2]: best = (q, pe, ue)
        if pe < 1e-3 and ue < 0.02: break
    return best
def vpath(tool, cube, u, qg, height=0.06, n=10):
    qs = [qg]
    for k in range(1, n + 1):
        qs.append(gr.ik("right", tool, cube + [0, 0, height * k / n], u, qs[-1], weight=0.3, iterations=30)[0])
    qs = qs[::-1]
    def path(s):
        s = 3*s*s - 2*s*s*s; f = s * n; i = min(int(f), n - 1); return qs[i] + (qs[i+1] - qs[i]) * (f - i)
    return qs[0], path
def evaluate(u, tool, positions, force=0.144, mass=0.028):
    u = np.array(u, float); u /= np.linalg.norm(u); tool = np.array(tool); ok = 0; rows = []
    for x, y in positions:
        cube = np.array([x, y, 0.0275]); qg, pe, ue = solve(tool, cube, u)
        if pe > 0.002 or ue > 0.05: rows.append("unreach"); continue
        qp, path = vpath(tool, cube, u, qg)
        log = trial.run_trial(W, "R", qp, qg, (x, y), path=path, hold=1.2, finger_force=force, cube_mass=mass)
        h = held_secs(log); good = h >= 1.0 and not log["table_hits"] and log["knocked"] < 5
        ok += good; rows.append((h, round(float(log["max_lift"])), list(log["table_hits"])))
    return ok, rows
if __name__ == "__main__":
    soft(300, 6)
    positions = [(0.25, -0.15), (0.225, -0.1), (0.26, -0.05), (0.225, -0.025), (0.275, -0.275), (0.24, -0.2)]
    for ux, uy, tool in itertools.product([-0.1, 0.0, 0.1], [0.15, 0.25, 0.35], [(0.09, 0.005, -0.045), (0.085, 0.005, -0.045)]):
        u = (ux, uy, (1 - ux*ux - uy*uy) ** 0.5)
        ok, rows = evaluate(u, tool, positions)
        print("u", (ux, uy), tool, "ok", ok, "/", len(positions), rows, flush=True)
