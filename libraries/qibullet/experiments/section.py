"""ASCII cross-sections of the right hand's collision shapes in the wrist frame."""
import sys, numpy as np, pybullet as p, scene, trial
W = scene.World(); trial.setup_filters(W)
q = [-0.5, -0.3, 0.0, 0.3, 0.0]
probe = p.createMultiBody(0, p.createCollisionShape(p.GEOM_SPHERE, radius=0.0005), -1, [0, 0, -3])
hand_links = {l.getIndex(): n for n, l in W.pep.link_dict.items() if n == "r_wrist" or n.startswith("RFinger") or n.startswith("RThumb")}
def sym(n): return "W" if n == "r_wrist" else ("T" if "Thumb" in n else n[7])
def section(hand, plane, fixed, ranges, step=0.0025):
    W.set_arm("R", q, hand=hand)
    ws = p.getLinkState(W.rid, W.pep.link_dict["r_wrist"].getIndex(), computeForwardKinematics=True)
    (a0, a1), (b0, b1) = ranges
    rows = []
    for b in np.arange(b1, b0 - 1e-9, -step):
        row = ""
        for a in np.arange(a0, a1 + 1e-9, step):
            pt = {"xz": [a, fixed, b], "xy": [a, b, fixed], "yz": [fixed, a, b]}[plane]
            pos = p.multiplyTransforms(ws[4], ws[5], pt, [0, 0, 0, 1])[0]
            p.resetBasePositionAndOrientation(probe, pos, [0, 0, 0, 1])
            hit = [hand_links[c[3]] for c in p.getClosestPoints(W.rid, probe, 0.0) if c[3] in hand_links]
            row += sym(hit[0]) if hit else "."
        rows.append(f"{b*1000:6.1f} " + row)
    return rows
hand, plane, fixed = float(sys.argv[1]), sys.argv[2], float(sys.argv[3])
ranges = {"xz": ((-0.03, 0.13), (-0.07, 0.04)), "xy": ((-0.03, 0.13), (-0.06, 0.07)), "yz": ((-0.06, 0.07), (-0.07, 0.04))}[plane]
print(f"hand {hand} plane {plane} at {fixed}; columns from {ranges[0][0]} step 2.5 mm")
print("\n".join(section(hand, plane, fixed, ranges)))
