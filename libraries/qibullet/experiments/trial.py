import math, numpy as np, pybullet as p, scene, kin
from scene import World
BODY, ARM, FING, WORLD, FLOOR = 1, 2, 16, 4, 8
GAIN = 1.0
HP = np.array([0.0695, 0, -0.0303])
def setup_filters(W):
    ld = W.pep.link_dict
    arm = {l.getIndex() for n, l in ld.items() if n[0] in "RLrl" and any(k in n for k in ["Shoulder","Bicep","Elbow","ForeArm","wrist","Finger","Thumb","Hand","hand","gripper"])}
    fing = {l.getIndex() for n, l in ld.items() if "Finger" in n or "Thumb" in n}
    for l in range(-1, p.getNumJoints(W.rid)):
        if l in fing: p.setCollisionFilterGroupMask(W.rid, l, FING, BODY|WORLD)
        elif l in arm: p.setCollisionFilterGroupMask(W.rid, l, ARM, BODY|ARM|WORLD)
        else: p.setCollisionFilterGroupMask(W.rid, l, BODY, ARM|FING|WORLD)
    p.setCollisionFilterGroupMask(0, -1, FLOOR, WORLD)
    W.arm_links, W.fing_links = arm, fing
    W.names = {l.getIndex(): n for n, l in ld.items()}
def objects(W, table_top=0.010):
    W.add_table(top=table_top); p.setCollisionFilterGroupMask(W.table, -1, WORLD, BODY|ARM|FING|WORLD|FLOOR)
    p.setCollisionFilterPair(W.rid, W.table, W.pep.link_dict["torso"].getIndex(), -1, 0)
def arm_names(side): return [side + n for n in ["ShoulderPitch","ShoulderRoll","ElbowYaw","ElbowRoll","WristYaw"]]
def fingers(W, side): return [n for n in W.pep.joint_dict if n.startswith(side+"Finger") or n.startswith(side+"Thumb")]
def command(W, side, q, hand, finger_force, gain=GAIN):
    J = W.pep.joint_dict
    names = arm_names(side); fn = fingers(W, side)
    idx = [J[n].getIndex() for n in names + fn]
    tgt = list(map(float, q)) + [hand*0.872665]*len(fn)
    forces = [J[n].getMaxEffort() for n in names] + [finger_force]*len(fn)
    vel = [J[n].getMaxVelocity() for n in names + fn]
    for i, t, f, v in zip(idx, tgt, forces, vel):
        p.setJointMotorControl2(W.rid, i, p.POSITION_CONTROL, targetPosition=t, force=f, maxVelocity=v, positionGain=gain)
def cubic(a, b, s): s = min(max(s, 0.0), 1.0); return a + (b - a) * (3*s*s - 2*s*s*s)
def run_trial(W, side, q_pre, q_grasp, cube_xy, cube_mass=0.028, cube_fric=0.6, finger_fric=1.0, finger_force=0.144,
              hand_open=0.9, hand_closed=0.02, approach=1.0, close=0.6, lift=0.15, lift_secs=1.0, hold=1.0, dt=1/240., snap=None, verbose=False, path=None):
    for b in list(range(p.getNumBodies()))[::-1]:
        if b not in (0, W.rid): p.removeBody(b)
    objects(W); W.add_cube(*cube_xy, mass=cube_mass, friction=cube_fric)
    p.setCollisionFilterGroupMask(W.cube, -1, WORLD, BODY|ARM|FING|WORLD|FLOOR)
    for n in fingers(W, side): p.changeDynamics(W.rid, W.pep.joint_dict[n].getIndex(), lateralFriction=finger_fric)
    p.setTimeStep(dt)
    W.set_arm(side, q_pre, hand=hand_open); command(W, side, q_pre, hand_open, finger_force)
    c0 = np.array(W.cube_torso()[0]); top = W.top
    log = dict(table_hits={}, min_clear=1.0, max_lift=-1.0, knocked=0.0, touch=set())
    t = 0.0; phases = [("approach", approach), ("settle", 0.2), ("close", close), ("wait", 0.3), ("lift", lift_secs), ("hold", hold)]
    T_end = sum(d for _, d in phases); held_since = None; lift_start = None
    hist = []
    while t < T_end:
        acc = 0.0
        for name, d in phases:
            if t < acc + d: phase, s = name, (t - acc) / d; break
            acc += d
        q = np.array(q_grasp, float); hand = hand_open
        if phase == "approach":
            q = path(s) if path else cubic(np.array(q_pre), np.array(q_grasp), s)
        if phase == "close": hand = hand_open + (hand_closed - hand_open) * s
        if phase in ("wait", "lift", "hold"): hand = hand_closed
        if phase == "lift": q = q.copy(); q[0] -= lift * s
        if phase == "hold": q = q.copy(); q[0] -= lift
        command(W, side, q, hand, finger_force)
        p.stepSimulation(); t += dt
        cpos = np.array(W.cube_torso()[0]); h = cpos[2] - 0.0175 - top
        for c in p.getContactPoints(W.rid, W.table):
            if c[3] in W.arm_links: log["table_hits"].setdefault(W.names[c[3]], round(t, 3))
        if phase in ("approach", "settle"):
            log["knocked"] = max(log["knocked"], np.linalg.norm(cpos[:2] - c0[:2]) * 1000)
        if phase in ("hold",):
            log["max_lift"] = max(log["max_lift"], h * 1000)
        touch = {W.names[c[3]] for c in p.getContactPoints(W.rid, W.cube)}
        hist.append((round(t,3), phase, round(h*1000,1), sorted(touch)))
        if snap and any(abs(t - ts) < dt/2 for ts in snap[0]): snap[1](W, t)
    log["final_lift"] = h * 1000
    log["touch"] = sorted(touch)
    log["hist"] = hist
    return log
