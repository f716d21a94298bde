"""In-process trial with the world program's World: the finger pads' penetration while holding."""
import sys, numpy as np
sys.path.insert(0, __import__("os").path.join(__import__("os").path.dirname(__import__("os").path.abspath(__file__)), ".."))
import graspflow_qibullet as g, grasp_recipe as r, pybullet as pb
w = g.World(g.naoqi.joint_limits(g.URDF), False, 0, 0.0); g.finger_pads(w)
def run(x, y):
    side = "right" if y < 0 else "left"; P = side[0].upper()
    arm = [P + j for j in r.ARM_JOINTS]; hand = P + "Hand"
    start = list(r.start_state(side)); goal = list(r.grasp_pose(side, x, y))
    w.reset({"cube_x_m": x, "cube_y_m": y, "table_top_z_m": 0.01, "arm_start": {"names": arm + [hand], "angles": start + [0.3]}})
    def do(names, a, b, secs):
        ts = list(np.linspace(secs / 20, secs, 20)); s = np.linspace(0, 1, 21)[1:]; bl = 3*s*s - 2*s**3
        w.motion.execute(w.sim_time, names, [[ai + (bi - ai) * k for k in bl] for ai, bi in zip(a, b)], [ts] * len(names))
    def steps(secs, record=False):
        pens = []
        for _ in range(int(secs * g.RATE_HZ)):
            w.tick()
            if record:
                d = [c[8] for c in pb.getContactPoints(w.robot, w.cube) if c[3] in w.hand_links[side]]
                if d: pens.append(min(d))
        return pens
    do(arm + [hand], start + [0.3], goal + [0.9], 3.0); steps(3.3)
    do([hand], [0.9], [0.02], 0.6); steps(0.9)
    lifted = goal[:]; lifted[0] -= 0.15; do(arm, goal, lifted, 1.0); pens = steps(2.2, True)
    print((x, y), w.trial.verdict["success"], w.trial.verdict["reason"], "deepest pad penetration %.1f mm, median %.1f mm" % (-1000 * min(pens), -1000 * float(np.median(pens))))
for x, y in [(0.25, -0.15), (0.23, 0.2), (0.27, -0.05)]: run(x, y)
