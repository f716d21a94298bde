import itertools, json, math, sys, time, numpy as np, pybullet as p, scene, kin, trial
W = scene.World(); trial.setup_filters(W)
ch = W.chain["R"]
SEEDS = [[0.5,-0.6,0.6,1.2,0.0],[0.3,-0.3,1.5,1.0,1.0],[0.3,-0.3,-0.5,1.2,-1.0],[0.8,-0.1,1.8,0.5,1.5]]
def zframe(a, b):
    z = np.array([math.sin(math.radians(a))*math.cos(math.radians(b)), math.sin(math.radians(a))*math.sin(math.radians(b)), math.cos(math.radians(a))])
    R = np.eye(3); R[:, 2] = z; return R
def solve(tool, target, R):
    best = None
    for s in SEEDS:
        q, pe, _ = kin.ik(ch, tool, target, R, s, w_rot=(0.0, 0.1), iters=80)
        zerr = math.degrees(math.acos(np.clip(ch.fk(q)[:3, 2] @ R[:, 2], -1, 1)))
        if best is None or pe + 0.0005*zerr < best[1] + 0.0005*best[2]: best = (q, pe, zerr)
        if pe < 0.001 and zerr < 2: break
    return best
def main():
    x, y = float(sys.argv[1]), float(sys.argv[2])
    cube = np.array([x, y, 0.010 + 0.0175])
    out = open(sys.argv[3], "a")
    dirs = [(0, 0)] + [(a, b) for a in (30, 60, 90) for b in (-90, -45, 0, 45, 90, 180)]
    for (a, b), ox, oy, oz in itertools.product(dirs, [0.055, 0.07, 0.085], [-0.01, 0.0, 0.015], [-0.02, -0.03, -0.04]):
        R = zframe(a, b); tool = np.array([ox, oy, oz])
        qg, pe, ze = solve(tool, cube, R)
        if pe > 0.003 or ze > 10: continue
        qp, pe2, _ = kin.ik(ch, tool, cube + [0, 0, 0.06], R, qg, w_rot=(0.0, 0.1))
        t0 = time.time()
        log = trial.run_trial(W, "R", qp, qg, (x, y))
        held = [h for h in log["hist"] if h[1] == "hold"]
        ok = min(h[2] for h in held) >= 20.0 and all(h[3] for h in held)
        T = ch.fk(qg)
        rec = dict(x=x, y=y, a=a, b=b, tool=[ox, oy, oz], zerr=round(ze,1), q=[round(v,3) for v in qg], xaxis=[round(v,2) for v in T[:3,0]],
                   ok=bool(ok), min_hold=float(min(h[2] for h in held)), max_lift=round(float(log["max_lift"]),1), knocked=round(float(log["knocked"]),1), table=log["table_hits"], touch=log["touch"])
        out.write(json.dumps(rec) + "\n"); out.flush()
        print(ok, a, b, tool, rec["xaxis"], rec["min_hold"], rec["max_lift"], rec["knocked"], log["table_hits"], log["touch"], round(time.time()-t0,2), flush=True)
if __name__ == '__main__':
    main()
