"""The grasp this folder found for qiBullet's Pepper, and the kinematics it is computed with.

Kinematics: the arm chains of the project's own robot description (models/pepper/pepper.urdf), which
equal qiBullet's to 1e-6 m once the torso frames agree (`graspflow_qibullet.py --urdf-check`), in
NAOqi's torso frame. Plain numpy, so that the self-test and the experiments can use it without a
simulator.

The recipe (see FINDINGS.md for how it was found and what it does): RECIPE below.
"""

import math
import os
import xml.etree.ElementTree as ElementTree

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
URDF = os.path.normpath(os.path.join(HERE, "..", "..", "models", "pepper", "pepper.urdf"))
ARM_JOINTS = ["ShoulderPitch", "ShoulderRoll", "ElbowYaw", "ElbowRoll", "WristYaw"]
# NAOqi's hand (tool) point, the wrist frame (pepper-facts.md, definition 2).
NAOQI_HAND = np.array([0.0695, 0.0, -0.0303])
CUBE_SIDE = 0.035
# qibullet's URDF effort for each finger joint, N m.
FINGER_FORCE = 0.144


def rpy_matrix(roll, pitch, yaw):
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw))
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def axis_rotation(axis, angle):
    x, y, z = axis
    c, s = math.cos(angle), math.sin(angle)
    C = 1 - c
    return np.array([[c + x * x * C, x * y * C - z * s, x * z * C + y * s],
                     [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
                     [z * x * C - y * s, z * y * C + x * s, c + z * z * C]])


class Chain:
    """The joints from the torso to `tip` in a URDF; fk(angles) is the tip's 4x4 pose."""

    def __init__(self, urdf, tip, root="torso"):
        by_child = {}
        for joint in ElementTree.parse(urdf).getroot().iter("joint"):
            origin, axis = joint.find("origin"), joint.find("axis")
            xyz = [float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()]
            rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
            limit = joint.find("limit")
            by_child[joint.find("child").get("link")] = dict(
                name=joint.get("name"), parent=joint.find("parent").get("link"), xyz=np.array(xyz),
                rotation=rpy_matrix(*rpy), axis=[float(v) for v in axis.get("xyz").split()] if axis is not None else None,
                revolute=joint.get("type") == "revolute",
                limits=(float(limit.get("lower")), float(limit.get("upper"))) if limit is not None and limit.get("lower") else None)
        self.steps = []
        link = tip
        while link != root:
            self.steps.append(by_child[link])
            link = by_child[link]["parent"]
        self.steps.reverse()
        self.names = [s["name"] for s in self.steps if s["revolute"]]
        self.lower = np.array([s["limits"][0] for s in self.steps if s["revolute"]])
        self.upper = np.array([s["limits"][1] for s in self.steps if s["revolute"]])

    def fk(self, angles):
        pose, k = np.eye(4), 0
        for step in self.steps:
            link = np.eye(4)
            link[:3, :3], link[:3, 3] = step["rotation"], step["xyz"]
            if step["revolute"]:
                turn = np.eye(4)
                turn[:3, :3] = axis_rotation(step["axis"], angles[k])
                link = link @ turn
                k += 1
            pose = pose @ link
        return pose


_CHAINS = {}


def chain(side):
    """side "left" / "right": the arm to the wrist."""
    if side not in _CHAINS:
        _CHAINS[side] = Chain(URDF, ("l" if side == "left" else "r") + "_wrist")
    return _CHAINS[side]


def mirror(angles):
    """Right arm <-> left arm: every joint but ShoulderPitch changes sign (the arms mirror in y)."""
    return np.array([angles[0]] + [-a for a in angles[1:]])


def mirror_y(point):
    return np.array([point[0], -point[1], point[2]])


def ik(side, tool, target, up_in_wrist=None, seed=None, weight=0.1, iterations=100):
    """Joint angles putting `tool` (a point of the wrist frame) at `target` (torso frame) with the
    wrist-frame direction `up_in_wrist` pointing straight up (weighted: a soft constraint), by damped
    least squares from `seed`. Returns (angles, position error m, up error rad)."""
    arm = chain(side)
    q = np.clip(np.array(seed if seed is not None else [0.5, 0.3, 0.3, 0.8, 0.0], float), arm.lower, arm.upper)
    tool, target = np.asarray(tool, float), np.asarray(target, float)
    up = None if up_in_wrist is None else np.asarray(up_in_wrist, float) / np.linalg.norm(up_in_wrist)

    def residual(angles):
        pose = arm.fk(angles)
        r = [pose[:3, :3] @ tool + pose[:3, 3] - target]
        if up is not None:
            r.append(weight * (pose[:3, :3] @ up - [0.0, 0.0, 1.0]))
        return np.concatenate(r)

    for _ in range(iterations):
        r = residual(q)
        jacobian = np.stack([(residual(q + d) - r) / 1e-6 for d in np.eye(len(q)) * 1e-6], axis=1)
        step = -np.linalg.solve(jacobian.T @ jacobian + 1e-4 * np.eye(len(q)), jacobian.T @ r)
        q = np.clip(q + np.clip(step, -0.2, 0.2), arm.lower, arm.upper)
        if np.linalg.norm(step) < 1e-9:
            break
    pose = arm.fk(q)
    position_error = float(np.linalg.norm(pose[:3, :3] @ tool + pose[:3, 3] - target))
    up_error = 0.0 if up is None else float(math.acos(np.clip((pose[:3, :3] @ up)[2], -1.0, 1.0)))
    return q, position_error, up_error


def hand_point(side, angles, tool=NAOQI_HAND):
    pose = chain(side).fk(angles)
    return pose[:3, :3] @ np.asarray(tool) + pose[:3, 3]


# --- the recipe -----------------------------------------------------------------------------------
# Found by experiment (FINDINGS.md). For the right arm; the left arm mirrors it in y.
# World-up expressed in the right wrist frame at the grasp: the forearm horizontal (no x part) and the
# hand rolled 14.5 deg about the forearm, thumb side up (the open thumb is the hand's lowest point).
UP_IN_WRIST = np.array([0.0, 0.25, math.sqrt(1 - 0.25 ** 2)])
# Where the cube centre sits in the right wrist frame: under the palm, ahead of the thumb, 22 mm from
# NAOqi's hand point (wrist + (0.0695, 0, -0.0303)).
CUBE_IN_WRIST = np.array([0.085, 0.005, -0.045])
HAND_START, HAND_OPEN, HAND_CLOSED = 0.3, 0.9, 0.02  # the demonstrator's openings; the executor closes to 0.02
APPROACH_SECS = 3.0  # the pipeline's trajectory_generator duration_secs
SETTLE_SECS = 0.3
CLOSE_SECS = 0.6  # the executor's close_secs
CLOSED_WAIT_SECS = 0.3
LIFT_RAD = 0.15  # ShoulderPitch decreased by this over LIFT_SECS: the hand rises ~40 mm
LIFT_SECS = 1.0
START_ABOVE_M = 0.10  # the start: the grasp posture over the band's centre, this much higher
BAND_CENTRE = (0.25, 0.15)  # x, |y| of the marked band's centre
_SEEDS = [[0.3, -0.7, 0.4, 1.3, 0.0], [0.2, -0.4, 0.2, 1.2, 0.1], [0.5, -0.8, 0.6, 1.3, -0.2]]


def _right_pose(target, seed=None):
    best = None
    for start in ([seed] if seed is not None else []) + _SEEDS:
        q, position_error, up_error = ik("right", CUBE_IN_WRIST, target, UP_IN_WRIST, start, weight=0.3)
        if best is None or position_error + 0.01 * up_error < best[1] + 0.01 * best[2]:
            best = (q, position_error, up_error)
        if position_error < 1e-3 and up_error < 0.02:
            break
    if best[1] > 0.002 or best[2] > 0.05:
        raise ValueError(f"no grasp pose reaches ({target[0]:.3f}, {target[1]:.3f}, {target[2]:.3f}) m: "
                         f"{best[1] * 1000:.1f} mm, {math.degrees(best[2]):.1f} deg off")
    return best[0]


def grasp_pose(side, cube_x, cube_y, table_top=0.010):
    """The arm's 5 joint angles (ShoulderPitch .. WristYaw) that put the cube's centre at
    CUBE_IN_WRIST with the wrist's UP_IN_WRIST vertical; the left arm is the right arm's mirror."""
    mirrored = side == "left"
    target = np.array([cube_x, -cube_y if mirrored else cube_y, table_top + CUBE_SIDE / 2])
    q = _right_pose(target)
    return mirror(q) if mirrored else q


def start_state(side, table_top=0.010):
    """The arm's start: the grasp posture START_ABOVE_M above the band's centre on that side, so that
    the joint-space cubic to any grasp pose in the band ends coming down onto the cube."""
    centre = np.array([BAND_CENTRE[0], -BAND_CENTRE[1], table_top + CUBE_SIDE / 2])
    q = _right_pose(centre)
    for k in range(1, 6):  # climb in steps, staying on the grasp posture's branch
        q = _right_pose(centre + [0.0, 0.0, START_ABOVE_M * k / 5], seed=q)
    return mirror(q) if side == "left" else q
