"""Free-air hold test: the hand closes on a cube (no gravity), then gravity is switched on along each
of the cube's 6 face normals (in the wrist frame) from the same closed state; does the hand hold it?"""
import sys, json, itertools, numpy as np, pybullet as p, scene, trial
W = scene.World(); trial.setup_filters(W)
q = [-0.5, -0.3, 0.0, 0.3, 0.0]
W.set_arm("R", q, hand=0.9); trial.command(W, "R", q, 0.9, 0.144)
ws = p.getLinkState(W.rid, W.pep.link_dict["r_wrist"].getIndex(), computeForwardKinematics=True)
Rw = np.array(p.getMatrixFromQuaternion(ws[5])).reshape(3, 3)
hand_links = {l.getIndex(): n for n, l in W.pep.link_dict.items() if n == "r_wrist" or n.startswith("RFinger") or n.startswith("RThumb")}
col = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.0175]*3)
slab = p.createMultiBody(0, p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.3, 0.3, 0.01]), -1, [0, 0, -3])
p.setCollisionFilterGroupMask(slab, -1, trial.WORLD, trial.ARM | trial.FING)
DIRS = {"+x": (1,0,0), "-x": (-1,0,0), "+y": (0,1,0), "-y": (0,-1,0), "+z": (0,0,1), "-z": (0,0,-1)}
def wpt(off): return p.multiplyTransforms(ws[4], ws[5], list(off), [0,0,0,1])[0]
def group(n): return "W" if n == "r_wrist" else ("T" if "Thumb" in n else n[7])
def table_clear(off, u, hands=(0.9, 0.45, 0.02)):
    """Smallest distance of the hand to the table plane under the cube, over a few openings (mm)."""
    u = np.array(u, float); d = 1.0
    pos = wpt(np.array(off) - u * (0.0175 + 0.01)); 
    m = np.eye(3); 
    # slab axes: z along u (any x, y)
    z = Rw @ u; x = np.cross(z, [0.3, 0.5, 0.7]); x /= np.linalg.norm(x); y = np.cross(z, x)
    M = np.stack([x, y, z], 1)
    orn = quat(M)
    for h in hands:
        W.set_arm("R", q, hand=h)
        p.resetBasePositionAndOrientation(slab, pos, orn)
        d = min(d, min([c[8] for c in p.getClosestPoints(W.rid, slab, 0.02) if c[3] in hand_links], default=0.02))
    W.set_arm("R", q, hand=0.9)
    return d * 1000
def quat(M):
    t = np.trace(M)
    w = np.sqrt(max(1e-12, 1 + t)) / 2
    return [(M[2,1]-M[1,2])/(4*w), (M[0,2]-M[2,0])/(4*w), (M[1,0]-M[0,1])/(4*w), w]
FORCE = 0.144
def test(off, out):
    W.set_arm("R", q, hand=0.9); trial.command(W, "R", q, 0.9, 0.144)
    cube = p.createMultiBody(0.028, col, -1, wpt(off), ws[5])
    p.changeDynamics(cube, -1, lateralFriction=0.6)
    p.setCollisionFilterGroupMask(cube, -1, trial.WORLD, trial.BODY | trial.ARM | trial.FING)
    open_clear = min([c[8] for c in p.getClosestPoints(W.rid, cube, 0.02) if c[3] in hand_links], default=0.02) * 1000
    if open_clear < 2.0:
        p.removeBody(cube); return
    p.setGravity(0, 0, 0)
    for k in range(144):
        trial.command(W, "R", q, 0.9 + (0.02 - 0.9) * (k + 1) / 144, FORCE); p.stepSimulation()
    for k in range(48): trial.command(W, "R", q, 0.02, FORCE); p.stepSimulation()
    touching = sorted({group(hand_links[c[3]]) for c in p.getContactPoints(W.rid, cube) if c[3] in hand_links})
    c0 = np.array(p.getBasePositionAndOrientation(cube)[0])
    moved_close = np.linalg.norm(c0 - np.array(wpt(off))) * 1000
    if len(touching) < 2:
        p.removeBody(cube); p.setGravity(0, 0, -9.81); return
    state = p.saveState()
    res = {}
    for name, d in DIRS.items():
        p.restoreState(state)
        g = -9.81 * (Rw @ np.array(d, float)); p.setGravity(*g)
        held = 0
        for k in range(240):
            trial.command(W, "R", q, 0.02, FORCE); p.stepSimulation()
            if k % 24 == 23:
                c = np.array(p.getBasePositionAndOrientation(cube)[0])
                if np.linalg.norm(c - c0) > 0.01 or not p.getContactPoints(W.rid, cube): break
                held = (k + 1) / 240
        res[name] = held
    p.removeState(state); p.setGravity(0, 0, -9.81); p.removeBody(cube)
    held_dirs = [k for k, v in res.items() if v >= 1.0]
    tables = {k: round(table_clear(off, DIRS[k]), 1) for k in held_dirs}
    rec = dict(off=[round(v, 4) for v in off], open_clear=round(open_clear, 1), touching=touching, moved_close=round(moved_close, 1), held=res, table=tables)
    out.write(json.dumps(rec) + "\n"); out.flush()
    if held_dirs: print(rec, flush=True)
if __name__ == "__main__":
    out = open(sys.argv[1], "w"); FORCE = float(sys.argv[2])
    grid = itertools.product(np.arange(0.06, 0.1151, 0.005), np.arange(-0.02, 0.0451, 0.005), np.arange(-0.065, -0.0049, 0.005))
    for off in grid: test(off, out)
    print("done")
