import sys, json, itertools, numpy as np, pybullet as p, scene, kin, trial
from search2 import zframe, solve, ch, W
from vdesc import vertical_path, held_secs
CANDS = [(0, 0, (0.085, 0.0, -0.045)), (30, -60, (0.085, 0.005, -0.05)), (15, -90, (0.09, 0.005, -0.045)), (0, 0, (0.08, 0.0, -0.04))]
VARIANTS = {
    "soft2000": dict(stiff=2000, damp=20),
    "soft500": dict(stiff=500, damp=10),
    "foam": dict(mass=0.002, stiff=500, damp=5),
    "foam_hard": dict(mass=0.002),
}
def patch(v):
    orig = scene.World.add_cube
    def add_cube(self, x, y, mass=0.028, friction=0.6, **k):
        c = orig(self, x, y, mass=v.get("mass", mass), friction=friction, **k)
        if "stiff" in v: p.changeDynamics(c, -1, contactStiffness=v["stiff"], contactDamping=v["damp"])
        return c
    scene.World.add_cube = add_cube; return orig
rng = np.random.default_rng(1)
perturb = [(0, 0)] + [tuple(rng.uniform(-0.003, 0.003, 2)) for _ in range(4)]
for vname in (sys.argv[1:] or list(VARIANTS)):
    v = VARIANTS[vname]; orig = patch(v)
    for a, b, tool in CANDS:
        R = zframe(a, b); tool = np.array(tool); ok = 0; rows = []
        nominal = np.array([0.25, -0.15, 0.0275])
        qg, pe, ze = solve(tool, nominal, R); qp, path = vertical_path(tool, nominal, R, qg)
        for dx, dy in perturb:
            log = trial.run_trial(W, "R", qp, qg, (0.25 + dx, -0.15 + dy), path=path, hold=1.2)
            h = held_secs(log); good = h >= 1.0 and not log["table_hits"] and log["knocked"] < 5
            ok += good; rows.append((h, round(float(log["max_lift"])), list(log["table_hits"])))
        print(vname, a, b, tuple(float(t) for t in tool), "ok", ok, "/", len(perturb), rows, flush=True)
    scene.World.add_cube = orig
