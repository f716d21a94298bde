"""Grasps of the recipe through the sockets (as selftest.py drives them), at cubes drawn in a band of
|y|, with variants of the grasp and the lift set by environment variables, to find why cubes near
the body's midline fail more often than the rest (FINDINGS.md, "Cubes near the midline").

  ~/.cache/graspflow/qibullet-venv/bin/python inner_band.py N SEED Y_LOW Y_HIGH AIM_ERROR_MM
  UPY=0.35 ...            the wrist's up direction (0, UPY, .) instead of the recipe's (0, 0.25, .)
  BLEND=1 UPY_INNER=0.35  that up direction at |y| <= 0.05 m, blending to the recipe's at 0.12 m
  LIFT=0.25 ...           ShoulderPitch lift, radians (the recipe's 0.15)
  LIFTMODE=pitch DZ=0.04 PITCH=0.15
                          lift by IK instead: the cube point up DZ m with the hand pitched nose-up
                          PITCH rad about its horizontal lateral axis, its roll kept
Prints each trial's position, failure, cube_in_wrist_mm and reason, then held/N.
"""
import sys, os, math, tempfile, time
import numpy as np
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
import selftest as s
import grasp_recipe as r
def axis_rot(axis, angle):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K

def right_lift(q, dz, pitch):
    arm = r.chain("right")
    T = arm.fk(q)
    p = T[:3, :3] @ r.CUBE_IN_WRIST + T[:3, 3]
    f = T[:3, 0].copy(); f[2] = 0; f /= np.linalg.norm(f)
    lateral = np.cross([0, 0, 1.0], f)       # horizontal, left of the forearm
    best = None
    for sign in (1, -1):
        R2 = axis_rot(lateral, sign * pitch) @ T[:3, :3]
        if best is None or R2[2, 0] > best[2, 0]:
            best = R2
    up = best.T @ np.array([0, 0, 1.0])
    q2, pe, ue = r.ik("right", r.CUBE_IN_WRIST, p + [0, 0, dz], up, q, weight=0.3)
    assert pe < 2e-3 and ue < 0.05, (pe, ue)
    return q2

def lift_pose(side, q, dz=0.04, pitch=0.15):
    if side == "left":
        return r.mirror(right_lift(r.mirror(q), dz, pitch))
    return right_lift(q, dz, pitch)


E = os.environ
if "LIFT" in E: r.LIFT_RAD = float(E["LIFT"])
if "UPY" in E:
    uy = float(E["UPY"]); ux = float(E.get("UPX", "0")); r.UP_IN_WRIST = np.array([ux, uy, math.sqrt(1 - uy*uy - ux*ux)])
if "CIW" in E: r.CUBE_IN_WRIST = np.array([float(v) for v in E["CIW"].split(",")])
MODE = E.get("LIFTMODE", "shoulder")
if "BLEND" in E:  # uy from 0.25 (|y| >= 0.12 m) to UPY_INNER (|y| <= 0.05 m)
    _inner = float(E.get("UPY_INNER", "0.35"))
    _orig_pose = r._right_pose
    def _blended(target, seed=None):
        t = min(max((0.12 - abs(target[1])) / 0.07, 0.0), 1.0)
        uy = 0.25 + (_inner - 0.25) * t
        saved = r.UP_IN_WRIST
        r.UP_IN_WRIST = np.array([0.0, uy, math.sqrt(1 - uy * uy)])
        try:
            return _orig_pose(target, seed)
        finally:
            r.UP_IN_WRIST = saved
    r._right_pose = _blended

def run_trial(robot, world, x, y, table_top=0.010, aim_error=(0.0, 0.0)):
    side = "left" if y > 0 else "right"
    P = side[0].upper(); arm = [P + j for j in r.ARM_JOINTS]; hand = P + "Hand"
    start = r.start_state(side); other = "right" if side == "left" else "left"
    names = arm + [hand] + [other[0].upper() + j for j in r.ARM_JOINTS] + [other[0].upper() + "Hand"]
    angles = list(start) + [r.HAND_START] + list(r.start_state(other)) + [r.HAND_START]
    world.ok("reset", cube_x_m=x, cube_y_m=y, table_top_z_m=table_top, arm_start={"names": names, "angles": angles}, head={"yaw": 0.0, "pitch": 0.3})
    goal = r.grasp_pose(side, x + aim_error[0], y + aim_error[1], table_top)
    t0 = time.time()
    robot.ok("execute", **s.cubic_plan(arm + [hand], list(start) + [r.HAND_START], list(goal) + [r.HAND_OPEN], r.APPROACH_SECS))
    time.sleep(r.APPROACH_SECS + r.SETTLE_SECS)
    here = robot.ok("angles", names=arm + [hand])["positions"]
    robot.ok("execute", **s.cubic_plan([hand], [here[-1]], [r.HAND_CLOSED], r.CLOSE_SECS, points=2))
    time.sleep(r.CLOSE_SECS + r.CLOSED_WAIT_SECS)
    if MODE == "pitch":
        lifted = list(lift_pose(side, np.array(goal), float(E.get("DZ", "0.04")), float(E.get("PITCH", "0.15"))))
    else:
        lifted = list(goal); lifted[0] -= r.LIFT_RAD
    robot.ok("execute", **s.cubic_plan(arm, list(goal), lifted, r.LIFT_SECS))
    verdict = None
    while verdict is None and time.time() - t0 < 30:
        time.sleep(0.1); verdict = world.ok("status")["verdict"]
    return verdict or {"success": False, "failure": "no verdict"}

n, seed, lo, hi, aim_mm = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
rng = np.random.default_rng(seed)
folder = tempfile.mkdtemp(prefix="graspflow-inner-"); os.chmod(folder, 0o700)
p, robot, world = s.start_world(folder, seed)
held = 0
try:
    for _ in range(n):
        x = float(rng.uniform(0.225, 0.275)); y = float(rng.choice([-1, 1]) * rng.uniform(lo, hi))
        turn = float(rng.uniform(0, 2*np.pi))
        v = run_trial(robot, world, x, y, aim_error=(aim_mm/1000*np.cos(turn), aim_mm/1000*np.sin(turn)))
        held += bool(v.get("success"))
        print(round(x, 3), round(y, 3), v.get("failure"), v.get("cube_in_wrist_mm"), v.get("reason"), flush=True)
finally:
    p.terminate(); p.wait(timeout=10)
print(f"{held}/{n}")
