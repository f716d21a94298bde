#!/usr/bin/env python3
"""graspflow's qiBullet world: SoftBank's own Pepper simulator behind the NAOqi sidecar's protocol.

A second simulated world that nobody in this project wrote: qibullet 1.4.6 (SoftBank's Pepper model and
meshes) on pybullet 3.2.7. It listens on two unix sockets (each 0600 in a folder 0700 of this user's),
newline-delimited JSON, one reply line per request, {"ok": false, "error": ...} on any failure:

  --sidecar PATH   exactly the NAOqi sidecar's protocol (libraries/naoqi/naoqi/graspflow_naoqi.py), so the
                   executor, gaze and joint-state nodes with `backend: naoqi` drive this world unchanged:
      execute {names, times_secs, positions}   follow the plan over time (like angleInterpolation)
      stop {names}                             the joints hold where they are
      angles {names}                           measured angles (hands: opening 0 closed .. 1 open)
      set_angles {names, angles, fraction}     non-blocking set-points at a fraction of the max speed
      image                                    the bottom camera, 320x240 rgb8, base64 (ALVideoDevice's)
      camera_info                              that camera's pinhole, from qiBullet's own projection
  --world PATH     the world side only (ground truth):
      reset {cube_x_m, cube_y_m, table_top_z_m, arm_start: {names, angles}, head: {yaw, pitch},
             timeout_secs}                     table, cube, arms and head placed at once; a trial starts
      cube_pose                                the cube in the NAOqi torso frame
      status                                   {"verdict": null | {...}}: this program judges each trial

Frames: everything on the sockets is in NAOqi's torso frame (x forward, y left, z up). qiBullet's
`torso` link sits at HipRoll, 139 mm below NAOqi's Torso; the robot stands at the origin of the floor.

Physics: a thread of this program steps pybullet at 240 Hz in real time (qiBullet's own auto_step
thread in DIRECT mode steps as fast as it can, not in real time), so the robot moves as commands arrive.

  graspflow_qibullet.py --sidecar /tmp/graspflow-qibullet/sidecar.sock --world /tmp/graspflow-qibullet/world.sock
      [--seed N] [--gui] [--urdf-check]
Set up once with: bash libraries/qibullet/setup.sh --accept-softbank-licence
"""

import argparse
import base64
import contextlib
import importlib.util
import io
import json
import math
import os
import signal
import socketserver
import sys
import threading
import time
import types

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, "..", ".."))
URDF = os.path.join(REPO, "models", "pepper", "pepper.urdf")
FIX = "bash libraries/qibullet/setup.sh --accept-softbank-licence"
PREFIX = "graspflow-qibullet"

sys.path.insert(0, HERE)
try:  # the venv's packages; a missing one is reported by main() with the fix
    import numpy as np
    import pybullet as pb
    import qibullet.tools as qitools
    from qibullet import Camera, PepperVirtual, SimulationManager

    import grasp_recipe  # kinematics of the project's URDF and the grasp found here
    IMPORT_ERROR = None
except ImportError as err:
    IMPORT_ERROR = err

# --- the scene (NAOqi torso frame, metres, kilograms) -------------------------------------------
RATE_HZ = 240.0
DT = 1.0 / RATE_HZ
NAOQI_TORSO_ABOVE_QI_TORSO = 0.139  # qiBullet's torso link is at HipRoll (pepper-facts.md)
TABLE_X = (0.12, 0.70)
TABLE_HALF_Y = 0.5
TABLE_THICKNESS = 0.030
CUBE_SIDE = 0.035
MARK_SIDE = 0.020
# A 35 mm cube of beech (about 0.65 g/cm3) weighs 28 g.
CUBE_MASS = 0.028
# Coulomb friction; Bullet multiplies the two bodies' coefficients. Wood on rubber-like finger pads
# is about 0.6: the cube 0.6, the finger links 1.0. The table (wood on wood) 0.5 x 0.6 = 0.3.
CUBE_FRICTION = 0.6
FINGER_FRICTION = 1.0
TABLE_FRICTION = 0.5
# Torque of each of the 14 finger joints of a hand: qibullet's URDF effort, not raised (FINDINGS.md).
FINGER_FORCE = 0.144
# Compliant finger pads (N/m, N s/m): with Bullet's rigid contacts the closing phalanges squeeze the
# cube out of the hand; a soft contact lets the pads sink in a few mm and hold (FINDINGS.md).
FINGER_CONTACT_STIFFNESS = 300.0
FINGER_CONTACT_DAMPING = 6.0
# pybullet's default position gain (0.1) leaves a joint under load well off its set-point (measured:
# HipPitch 12 mrad, KneePitch 15 mrad, RShoulderRoll 47 mrad); 1.0 holds them within 2 mrad, as
# Pepper's stiff position servos do.
POSITION_GAIN = 1.0
FINGER_MIMIC = 0.872665  # finger angle = hand opening x this (qibullet's _mimicHand)
HAND_OPEN, HAND_CLOSED = 0.6, 0.25  # a hand that opened past 0.6 and closes below 0.25 grasps
LIFT_MM, HOLD_SECS, KNOCK_MM = 20.0, 1.0, 10.0
LIFT_WAIT_SECS = 5.0  # after the hand closed, how long the cube may take to come up
CONTACT_GRACE_SECS = 0.05  # Bullet's contacts flicker for a step or two while holding
CLEARANCE_EVERY = 4  # ticks between two table-clearance measurements (0.6 ms each)
CLEARANCE_RANGE = 0.3  # clearance reported up to this distance
DEFAULT_TIMEOUT_SECS = 25.0
ARM_JOINTS = ["ShoulderPitch", "ShoulderRoll", "ElbowYaw", "ElbowRoll", "WristYaw"]
LEGS = ["HipRoll", "HipPitch", "KneePitch"]


def naoqi_helpers():
    """The NAOqi sidecar's validation and socket helpers, imported from its file. That file imports
    libqi at the top, which only the real robot's sidecar needs; a stand-in module lets it load when
    `qi` is not installed (none of the helpers used here touches it)."""
    folder = os.path.join(REPO, "libraries", "naoqi", "naoqi")
    if importlib.util.find_spec("qi") is None:
        sys.modules.setdefault("qi", types.ModuleType("qi"))
    sys.path.insert(0, folder)
    sys.dont_write_bytecode = True  # leave no __pycache__ in a folder this program does not own
    import graspflow_naoqi
    return graspflow_naoqi


naoqi = naoqi_helpers()


def fail(message):
    sys.exit(f"{PREFIX}: {message}")


def check_environment():
    """Exits naming the set-up command when the venv's packages or SoftBank's meshes are missing."""
    if IMPORT_ERROR is not None:
        fail(f"cannot import the simulator ({IMPORT_ERROR}); set it up with `{FIX}` and run this "
             f"program with that venv's python (~/.cache/graspflow/qibullet-venv/bin/python)")
    with contextlib.redirect_stdout(io.StringIO()):  # qibullet prints its own notice
        installed = qitools._check_resources_installed()
    if not installed:
        fail(f"qiBullet's Pepper meshes are not installed in {qitools._get_resources_folder()}; "
             f"set them up with `{FIX}`")


# --- frames ---------------------------------------------------------------------------------------
class Frames:
    """NAOqi torso frame <-> Bullet's world frame, fixed once the robot stands (its legs are held)."""

    def __init__(self, origin, orientation):
        self.origin, self.orientation = list(origin), list(orientation)
        self.inverse = pb.invertTransform(self.origin, self.orientation)

    def to_world(self, pos, orn=(0, 0, 0, 1)):
        return pb.multiplyTransforms(self.origin, self.orientation, list(pos), list(orn))

    def to_torso(self, pos, orn=(0, 0, 0, 1)):
        return pb.multiplyTransforms(self.inverse[0], self.inverse[1], list(pos), list(orn))


# --- collision groups -----------------------------------------------------------------------------
BODY, ARM, FINGER, OBJECT, FLOOR = 1, 2, 4, 8, 16


def is_arm_link(name):
    parts = ("Shoulder", "Bicep", "Elbow", "ForeArm", "wrist", "Finger", "Thumb", "Hand", "hand", "gripper")
    return name[:1] in "RLrl" and any(part in name for part in parts)


def is_finger_link(name):
    return "Finger" in name or "Thumb" in name


def collision_groups(robot, links, floor):
    """Fingers collide only with the world and the body: the 14 phalanges of a hand touching each other
    cost 1.3 ms of each 2.4 ms step and never happen with one motor closing them together. The body
    does not collide with itself nor the robot with the floor (its base is held by qiBullet's
    constraint); the arms still hit the body and each other."""
    for name, link in links.items():
        index = link.getIndex()
        if is_finger_link(name):
            pb.setCollisionFilterGroupMask(robot, index, FINGER, BODY | OBJECT)
        elif is_arm_link(name):
            pb.setCollisionFilterGroupMask(robot, index, ARM, BODY | ARM | OBJECT)
        else:
            pb.setCollisionFilterGroupMask(robot, index, BODY, ARM | FINGER | OBJECT)
    pb.setCollisionFilterGroupMask(robot, -1, BODY, ARM | FINGER | OBJECT)
    pb.setCollisionFilterGroupMask(floor, -1, FLOOR, OBJECT)


# --- the robot's joints ---------------------------------------------------------------------------
class Joints:
    """NAOqi joint names -> qiBullet's joints; a hand is its 14 mimic finger joints plus RHand/LHand."""

    def __init__(self, pepper, limits):
        self.pepper, self.robot = pepper, pepper.getRobotModel()
        self.limits = limits
        self.names = [name for name in limits if name in pepper.joint_dict]
        self.fingers = {hand: [n for n in pepper.joint_dict if n.startswith(hand[0] + "Finger") or n.startswith(hand[0] + "Thumb")]
                        for hand in ("LHand", "RHand")}

    def index(self, name):
        return self.pepper.joint_dict[name].getIndex()

    def measured(self, name):
        """Radians; a hand's opening (0 closed .. 1 open) is its fingers' mean angle over the mimic
        factor (qibullet's own getAnglesPosition scales it by the factor instead of dividing)."""
        if name in self.fingers:
            states = pb.getJointStates(self.robot, [self.index(n) for n in self.fingers[name]])
            return sum(s[0] for s in states) / len(states) / FINGER_MIMIC
        return pb.getJointState(self.robot, self.index(name))[0]

    def reset(self, name, angle):
        if name in self.fingers:
            for finger in self.fingers[name]:
                pb.resetJointState(self.robot, self.index(finger), angle * FINGER_MIMIC)
        pb.resetJointState(self.robot, self.index(name), angle)

    def command(self, name, angle, finger_force):
        """A position set-point with the URDF's effort as the motor's force, as qibullet's setAngles."""
        joint = self.pepper.joint_dict[name]
        if name in self.fingers:
            for finger in self.fingers[name]:
                pb.setJointMotorControl2(self.robot, self.index(finger), pb.POSITION_CONTROL,
                                         targetPosition=angle * FINGER_MIMIC, force=finger_force,
                                         maxVelocity=joint.getMaxVelocity())
        pb.setJointMotorControl2(self.robot, joint.getIndex(), pb.POSITION_CONTROL, targetPosition=angle,
                                 force=joint.getMaxEffort(), maxVelocity=joint.getMaxVelocity(),
                                 positionGain=POSITION_GAIN)


class Motion:
    """What ALMotion would do with the sidecar's requests: timed plans (angleInterpolation, linear
    between the plan's points), rate-limited set-points (setAngles) and holding."""

    def __init__(self, joints):
        self.joints = joints
        self.setpoint = {name: joints.measured(name) for name in joints.names}
        self.plans = {}  # name -> (start sim time, [times], [angles])
        self.goals = {}  # name -> (goal, rad/s)

    def execute(self, now, names, angle_lists, time_lists):
        for name, angles, times in zip(names, angle_lists, time_lists):
            self.goals.pop(name, None)
            self.plans[name] = (now, [0.0] + list(times), [self.setpoint[name]] + list(angles))

    def set_angles(self, names, angles, fraction):
        for name, angle in zip(names, angles):
            self.plans.pop(name, None)
            self.goals[name] = (angle, fraction * self.joints.pepper.joint_dict[name].getMaxVelocity())

    def hold(self, names, angles=None):
        for k, name in enumerate(names):
            self.plans.pop(name, None)
            self.goals.pop(name, None)
            self.setpoint[name] = self.joints.measured(name) if angles is None else angles[k]

    def step(self, now):
        for name, (start, times, angles) in list(self.plans.items()):
            self.setpoint[name] = interpolate(times, angles, now - start)
            if now - start >= times[-1]:
                del self.plans[name]
        for name, (goal, speed) in list(self.goals.items()):
            current = self.setpoint[name]
            move = max(-speed * DT, min(speed * DT, goal - current))
            self.setpoint[name] = current + move
            if abs(goal - self.setpoint[name]) < 1e-9:
                del self.goals[name]


def interpolate(times, values, t):
    if t <= times[0]:
        return values[0]
    for k in range(1, len(times)):
        if t <= times[k]:
            s = (t - times[k - 1]) / (times[k] - times[k - 1])
            return values[k - 1] + s * (values[k] - values[k - 1])
    return values[-1]


# --- the judge ------------------------------------------------------------------------------------
class Trial:
    """Watches one trial from a reset to its verdict."""

    def __init__(self, start, cube_start, table_top, timeout):
        self.start, self.cube_start, self.table_top, self.timeout = start, cube_start, table_top, timeout
        self.opened = {"left": False, "right": False}
        self.arm = None
        self.closed_at = None
        self.lift_mm = 0.0
        self.moved_mm = 0.0
        self.clearance = (CLEARANCE_RANGE * 1000.0, None)  # (mm, link)
        self.moved_open_mm = 0.0  # before the hand began to close (the approach's push)
        # Where the cube's centre was in the grasping wrist's frame (mm, the left arm mirrored to the
        # right's) as the hand began to close: the aim, against the recipe's (85, 5, -45).
        self.cube_in_wrist_mm = None
        self.held_since = None
        self.lifted = False
        self.last_touch = -1.0
        self.verdict = None

    def finish(self, now, success, failure, reason):
        self.verdict = {
            "success": success, "failure": failure, "reason": reason, "arm": self.arm,
            "lift_mm": round(self.lift_mm, 1), "min_table_clearance_mm": round(self.clearance[0], 1),
            "min_table_clearance_link": self.clearance[1], "cube_moved_mm": round(self.moved_mm, 1),
            "cube_moved_open_mm": round(self.moved_open_mm, 1), "elapsed_secs": round(now - self.start, 3),
            "cube_in_wrist_mm": self.cube_in_wrist_mm,
        }

    def watch_hands(self, now, hands):
        """hands: {"left": commanded opening, "right": ...}; the first hand to open then close grasps."""
        for arm, opening in hands.items():
            if opening > HAND_OPEN:
                self.opened[arm] = True
            if self.closed_at is None and self.opened[arm] and opening < HAND_CLOSED:
                self.arm, self.closed_at = arm, now
                # Knocked is the approach's push: Pepper's closing fingers themselves slide the cube
                # 8-15 mm into the palm (cube_moved_mm), which is how this hand grasps.
                if self.moved_open_mm > KNOCK_MM:
                    self.finish(now, False, "knocked", f"the cube moved {self.moved_open_mm:.1f} mm before the {arm} hand began to close")

    def update(self, now, cube_bottom, touching, table_hit, hands):
        if self.verdict is not None:
            return
        height_mm = (cube_bottom[2] - self.table_top) * 1000.0
        self.lift_mm = max(self.lift_mm, height_mm)
        if self.closed_at is None:
            dx, dy = cube_bottom[0] - self.cube_start[0], cube_bottom[1] - self.cube_start[1]
            self.moved_mm = max(self.moved_mm, math.hypot(dx, dy) * 1000.0)
            if not any(self.opened[a] and hands[a] <= HAND_OPEN for a in hands):
                self.moved_open_mm = self.moved_mm
        if table_hit is not None:
            self.arm = "right" if table_hit[:1] in "Rr" else "left"  # the arm the touching link is on
            return self.finish(now, False, "collision", f"{table_hit} touched the table {now - self.start:.2f} s after the reset")
        self.watch_hands(now, hands)
        if self.verdict is not None or self.closed_at is None:
            if now - self.start > self.timeout and self.verdict is None:
                self.finish(now, False, "timeout", f"no hand closed within {self.timeout:.0f} s")
            return
        self.judge_hold(now, height_mm, touching, hands[self.arm])

    def judge_hold(self, now, height_mm, touching, opening):
        if touching:
            self.last_touch = now
        in_hand = now - self.last_touch <= CONTACT_GRACE_SECS
        if height_mm >= LIFT_MM and in_hand:
            self.lifted = True
            self.held_since = now if self.held_since is None else self.held_since
            if now - self.held_since >= HOLD_SECS:
                self.finish(now, True, None, f"held {height_mm:.0f} mm above the table for {HOLD_SECS:.0f} s")
            return
        if self.lifted:
            return self.finish(now, False, "dropped", f"lifted {self.lift_mm:.0f} mm, then lost after "
                               f"{now - self.held_since:.2f} s")
        if opening > HAND_OPEN or now - self.closed_at > LIFT_WAIT_SECS:
            self.finish(now, False, "missed", f"the cube never came {LIFT_MM:.0f} mm off the table "
                        f"(at most {self.lift_mm:.1f} mm)")
        elif now - self.start > self.timeout:
            self.finish(now, False, "timeout", f"no verdict within {self.timeout:.0f} s")


# --- the world ------------------------------------------------------------------------------------
class World:
    def __init__(self, limits, gui, seed, encoder_noise_rad):
        self.lock = threading.RLock()
        self.rng = np.random.default_rng(seed)
        self.encoder_noise = encoder_noise_rad
        self.manager = SimulationManager()
        self.client = self.manager.launchSimulation(gui=gui, auto_step=False)
        pb.setTimeStep(DT)
        with contextlib.redirect_stdout(io.StringIO()):
            self.pepper = self.manager.spawnPepper(self.client, spawn_ground_plane=True)
        self.robot = self.pepper.getRobotModel()
        floor = next(b for b in range(pb.getNumBodies()) if b != self.robot)
        collision_groups(self.robot, self.pepper.link_dict, floor)
        self.joints = Joints(self.pepper, limits)
        self.link_names = {link.getIndex(): name for name, link in self.pepper.link_dict.items()}
        self.arm_links = {i for i, n in self.link_names.items() if is_arm_link(n)}
        self.hand_links = {side: {i for i, n in self.link_names.items() if n == side[0].lower() + "_wrist"
                                  or n.startswith(side[0].upper() + "Finger") or n.startswith(side[0].upper() + "Thumb")}
                           for side in ("left", "right")}
        self.motion = Motion(self.joints)
        self.motion.hold(LEGS, [0.0] * len(LEGS))
        self.sim_time = 0.0
        self.tick_count = 0
        self.table = self.cube = self.trial = None
        for _ in range(int(0.25 * RATE_HZ)):  # the legs take up the robot's weight
            self.tick()
        self.frames = self.torso_frame()
        self.camera = self.pepper.camera_dict[PepperVirtual.ID_CAMERA_BOTTOM]
        self.camera._setResolution(Camera.K_QVGA)

    def torso_frame(self):
        state = pb.getLinkState(self.robot, self.pepper.link_dict["torso"].getIndex(), computeForwardKinematics=True)
        origin, orientation = pb.multiplyTransforms(state[4], state[5], [0, 0, NAOQI_TORSO_ABOVE_QI_TORSO], [0, 0, 0, 1])
        return Frames(origin, orientation)

    def link_in_torso(self, name):
        state = pb.getLinkState(self.robot, self.pepper.link_dict[name].getIndex(), computeForwardKinematics=True)
        return self.frames.to_torso(state[4], state[5])

    # physics
    def tick(self):
        self.motion.step(self.sim_time)
        for name, angle in self.motion.setpoint.items():
            self.joints.command(name, angle, FINGER_FORCE)
        pb.stepSimulation()
        self.sim_time += DT
        self.tick_count += 1
        if self.trial is not None and self.trial.verdict is None:
            self.judge()

    def run(self, stop):
        """Steps in real time; after a stall (a camera frame takes ~0.1 s to render) it catches up by
        at most 0.25 s rather than racing."""
        next_time = time.monotonic()
        while not stop.is_set():
            with self.lock:
                self.tick()
            next_time += DT
            delay = next_time - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            elif delay < -0.25:
                next_time = time.monotonic()

    # the trial
    def judge(self):
        cube_bottom, _ = self.cube_bottom()
        touching = False
        if self.trial.arm is not None:
            touching = any(c[3] in self.hand_links[self.trial.arm] for c in pb.getContactPoints(self.robot, self.cube))
        table_hit = next((self.link_names[c[3]] for c in pb.getContactPoints(self.robot, self.table) if c[3] in self.arm_links), None)
        if self.tick_count % CLEARANCE_EVERY == 0:
            self.trial.clearance = min(self.trial.clearance, self.table_clearance(), key=lambda c: c[0])
        hands = {"left": self.motion.setpoint["LHand"], "right": self.motion.setpoint["RHand"]}
        if self.trial.cube_in_wrist_mm is None:
            closing = [arm for arm in hands if self.trial.opened[arm] and hands[arm] <= HAND_OPEN]
            if closing:
                self.trial.cube_in_wrist_mm = self.cube_in_wrist_mm(closing[0])
        self.trial.update(self.sim_time, cube_bottom, touching, table_hit, hands)

    def cube_in_wrist_mm(self, arm):
        """The cube's centre in `arm`'s wrist frame, mm; y mirrored for the left arm."""
        state = pb.getLinkState(self.robot, self.pepper.link_dict[arm[0] + "_wrist"].getIndex(), computeForwardKinematics=True)
        cube = pb.getBasePositionAndOrientation(self.cube)[0]
        inverse = pb.invertTransform(state[4], state[5])
        x, y, z = pb.multiplyTransforms(inverse[0], inverse[1], cube, [0, 0, 0, 1])[0]
        return [round(x * 1000.0, 1), round((-y if arm == "left" else y) * 1000.0, 1), round(z * 1000.0, 1)]

    def table_clearance(self):
        """(mm, link) of the arm link nearest the table."""
        points = pb.getClosestPoints(self.robot, self.table, CLEARANCE_RANGE)
        return min(((c[8] * 1000.0, self.link_names[c[3]]) for c in points if c[3] in self.arm_links),
                   default=(CLEARANCE_RANGE * 1000.0, None))

    def cube_bottom(self):
        """The cube's bottom-face centre and orientation in the torso frame (the point reset places)."""
        pos, orn = pb.getBasePositionAndOrientation(self.cube)
        bottom = pb.multiplyTransforms(pos, orn, [0, 0, -CUBE_SIDE / 2], [0, 0, 0, 1])[0]
        return self.frames.to_torso(bottom, orn)

    def place_scene(self, cube_x, cube_y, table_top):
        for body in (self.table, self.cube):
            if body is not None:
                pb.removeBody(body)
        self.table = make_table(self.frames, table_top)
        self.cube = make_cube(self.frames, cube_x, cube_y, table_top)
        # The torso's convex hull reaches x = 0.126 m, 6 mm into a table whose edge is at 0.12 m: the
        # belly resting on the table's edge is no part of a grasp.
        pb.setCollisionFilterPair(self.robot, self.table, self.pepper.link_dict["torso"].getIndex(), -1, 0)

    # requests
    def reset(self, request):
        x, y = float(request["cube_x_m"]), float(request["cube_y_m"])
        top = float(request.get("table_top_z_m", 0.010))
        timeout = float(request.get("timeout_secs", DEFAULT_TIMEOUT_SECS))
        check_cube(x, y, top)
        if not 0.0 < timeout <= 600.0:
            raise ValueError("timeout_secs must be in (0, 600]")
        start = request.get("arm_start", {"names": [], "angles": []})
        names, angles = [str(n) for n in start.get("names", [])], [float(a) for a in start.get("angles", [])]
        head = request.get("head", {})
        for name, key in (("HeadYaw", "yaw"), ("HeadPitch", "pitch")):
            if key in head:
                names.append(name)
                angles.append(float(head[key]))
        if len(names) != len(angles):
            raise ValueError("arm_start needs one angle per name")
        for name, angle in zip(names, angles):
            self.check_joint(name, angle)
        with self.lock:
            for name, angle in zip(names, angles):
                self.joints.reset(name, angle)
            self.motion.hold(names, angles)
            self.place_scene(x, y, top)
            self.trial = Trial(self.sim_time, (x, y), top, timeout)
        return {"ok": True}

    def check_joint(self, name, angle):
        naoqi.check_angle(self.joints.limits, name, angle)
        if name not in self.joints.names:
            raise ValueError(f"joint {name}: qiBullet's Pepper has no such joint")

    def cube_pose(self):
        with self.lock:
            if self.cube is None:
                raise ValueError("no cube yet: send reset first")
            position, orientation = self.cube_bottom()
        return {"ok": True, "stamp_secs": time.time(), "position": [round(v, 6) for v in position],
                "orientation": [round(v, 6) for v in orientation]}

    def status(self):
        with self.lock:
            verdict = None if self.trial is None else self.trial.verdict
            elapsed = None if self.trial is None else round(self.sim_time - self.trial.start, 3)
        return {"ok": True, "verdict": verdict, "elapsed_secs": elapsed}

    def execute(self, request):
        names, angles, timings = naoqi.angle_lists(request, self.joints.limits)
        for name in names:
            self.check_joint(name, angles[names.index(name)][0])
        with self.lock:
            self.motion.execute(self.sim_time, names, angles, timings)
        return {"ok": True}

    def known(self, request):
        """The request's joint names, each one of this Pepper's."""
        names = [str(n) for n in request["names"]]
        for name in names:
            if name not in self.joints.names:
                raise ValueError(f"joint {name}: not a joint of the robot description")
        return names

    def stop(self, request):
        names = self.known(request)
        with self.lock:
            self.motion.hold(names)
        return {"ok": True}

    def set_angles(self, request):
        self.known(request)
        names, angles, fraction = naoqi.set_angles_request(request, self.joints.limits)
        with self.lock:
            self.motion.set_angles(names, angles, fraction)
        return {"ok": True}

    def angles(self, request):
        names = self.known(request)
        with self.lock:
            positions = [self.joints.measured(name) for name in names]
        noise = self.rng.normal(0.0, self.encoder_noise, len(names)) if self.encoder_noise > 0 else [0.0] * len(names)
        return {"ok": True, "positions": [float(p + n) for p, n in zip(positions, noise)]}

    def image(self):
        """qiBullet's bottom camera rendered on request with the camera's own view and projection
        (Camera._getCameraImage). Its subscribe thread would render continuously in a busy loop; pybullet
        gives RGBA, which qiBullet's frames turn into BGR: here the RGB planes are kept as they are."""
        with self.lock:
            width, height, rgba = self.camera._getCameraImage()[:3]
            stamp = time.time()
        pixels = np.reshape(np.asarray(rgba, dtype=np.uint8), (height, width, 4))[:, :, :3]
        return {"ok": True, "width": int(width), "height": int(height), "encoding": "rgb8", "stamp_secs": stamp,
                "data_b64": base64.b64encode(np.ascontiguousarray(pixels).tobytes()).decode("ascii")}

    def camera_info(self):
        return dict(camera_intrinsics(self.camera), ok=True)


def camera_intrinsics(camera):
    """The pinhole qiBullet renders: its intrinsic matrix, computed from its own projection matrix
    (hfov 56.3 deg, vfov 43.7 deg); the render has no distortion."""
    fx, _, cx, _, fy, cy = camera._getCameraIntrinsics()[:6]
    resolution = camera.getResolution()
    return {"width": resolution.width, "height": resolution.height, "fx": fx, "fy": fy, "cx": cx, "cy": cy,
            "distortion": [0.0, 0.0, 0.0, 0.0, 0.0], "frame_id": "CameraBottom_optical_frame"}


def check_cube(x, y, top):
    half = CUBE_SIDE / 2
    if not (TABLE_X[0] + half <= x <= TABLE_X[1] - half and abs(y) <= TABLE_HALF_Y - half):
        raise ValueError(f"cube at ({x:.3f}, {y:.3f}) m is not on the table (x {TABLE_X[0]}..{TABLE_X[1]} m, |y| < {TABLE_HALF_Y} m)")
    if not -0.4 <= top <= 0.4:
        raise ValueError(f"table_top_z_m {top:.3f} m is out of reach (-0.4..0.4 m from the torso)")


def make_table(frames, top):
    length = TABLE_X[1] - TABLE_X[0]
    half = [length / 2, TABLE_HALF_Y, TABLE_THICKNESS / 2]
    shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half)
    look = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=[0.55, 0.42, 0.3, 1])
    position, orientation = frames.to_world([(TABLE_X[0] + TABLE_X[1]) / 2, 0.0, top - TABLE_THICKNESS / 2])
    table = pb.createMultiBody(0, shape, look, position, orientation)
    pb.changeDynamics(table, -1, lateralFriction=TABLE_FRICTION)
    pb.setCollisionFilterGroupMask(table, -1, OBJECT, BODY | ARM | FINGER | OBJECT | FLOOR)
    return table


def make_cube(frames, x, y, top):
    """A wooden cube with a 20 mm red square on its top face (a visual-only plate 0.5 mm thick)."""
    half = CUBE_SIDE / 2
    shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[half] * 3)
    look = pb.createVisualShapeArray(
        shapeTypes=[pb.GEOM_BOX, pb.GEOM_BOX],
        halfExtents=[[half] * 3, [MARK_SIDE / 2, MARK_SIDE / 2, 0.00025]],
        rgbaColors=[[0.85, 0.72, 0.5, 1], [0.85, 0.05, 0.05, 1]],
        visualFramePositions=[[0, 0, 0], [0, 0, half]])
    position, orientation = frames.to_world([x, y, top + half])
    cube = pb.createMultiBody(CUBE_MASS, shape, look, position, orientation)
    pb.changeDynamics(cube, -1, lateralFriction=CUBE_FRICTION, spinningFriction=0.001, rollingFriction=0.0)
    pb.setCollisionFilterGroupMask(cube, -1, OBJECT, BODY | ARM | FINGER | OBJECT | FLOOR)
    return cube


def finger_pads(world):
    """The finger links' friction and compliance (the wrist's palm stays rigid, as qiBullet has it)."""
    for hand in world.joints.fingers.values():
        for finger in hand:
            index = world.joints.index(finger)
            pb.changeDynamics(world.robot, index, lateralFriction=FINGER_FRICTION)
            if FINGER_CONTACT_STIFFNESS > 0:  # 0: Bullet's rigid contacts, as qiBullet has them
                pb.changeDynamics(world.robot, index, contactStiffness=FINGER_CONTACT_STIFFNESS,
                                  contactDamping=FINGER_CONTACT_DAMPING)


def check_torso_frame(world):
    """The shoulders where pepper-facts.md puts them in NAOqi's torso frame: the 139 mm is right."""
    for name, y in (("RShoulder", -0.14974), ("LShoulder", 0.14974)):
        position = world.link_in_torso(name)[0]
        error = math.dist(position, (-0.057, y, 0.08682))
        if error > 0.001:
            fail(f"{name} is {error * 1000:.1f} mm from where the facts file puts it: the torso frame is wrong")


# --- --urdf-check ---------------------------------------------------------------------------------
def urdf_check(world, limits):
    """qiBullet's Pepper against models/pepper/pepper.urdf: limits, velocities and the arm chains."""
    worst = 0.0
    for name in world.joints.names:
        joint = world.pepper.joint_dict[name]
        lower, upper, velocity = limits[name]
        diff = max(abs(joint.getLowerLimit() - lower), abs(joint.getUpperLimit() - upper), abs(joint.getMaxVelocity() - velocity))
        worst = max(worst, diff)
        if diff > 1e-4:
            print(f"  {name}: qibullet [{joint.getLowerLimit():.5f}, {joint.getUpperLimit():.5f}] {joint.getMaxVelocity():.5f} rad/s, "
                  f"urdf [{lower:.5f}, {upper:.5f}] {velocity:.5f}")
    print(f"joint limits and velocities: largest difference {worst:.2e}")
    rng = np.random.default_rng(0)
    chain_error = 0.0
    with world.lock:
        for side in ("L", "R"):
            chain = grasp_recipe.Chain(URDF, side.lower() + "_wrist")
            for _ in range(20):
                q = [rng.uniform(*limits[n][:2]) for n in chain.names]
                for name, angle in zip(chain.names, q):
                    world.joints.reset(name, angle)
                position = world.link_in_torso(side.lower() + "_wrist")[0]
                chain_error = max(chain_error, math.dist(position, chain.fk(q)[:3, 3]))
            world.motion.hold(chain.names)
    print(f"wrist positions over 40 random arm postures: largest difference {chain_error * 1000:.3f} mm")
    for name, y in (("RShoulder", -0.14974), ("LShoulder", 0.14974)):
        p = world.link_in_torso(name)[0]
        print(f"{name} in the NAOqi torso frame: ({p[0]:.5f}, {p[1]:.5f}, {p[2]:.5f}) m, facts (-0.057, {y}, 0.08682)")
    print("camera:", json.dumps(camera_intrinsics(world.camera)))
    return worst < 1e-4 and chain_error < 0.001


# --- sockets --------------------------------------------------------------------------------------
def sidecar_handler(world):
    ops = {"execute": world.execute, "stop": world.stop, "angles": world.angles, "set_angles": world.set_angles,
           "image": lambda request: world.image(), "camera_info": lambda request: world.camera_info()}
    return ops


def world_handler(world):
    return {"reset": world.reset, "cube_pose": lambda request: world.cube_pose(), "status": lambda request: world.status()}


def serve(ops, path, name):
    """A unix-socket server of newline JSON requests in a thread (the sidecar's own serve() blocks and
    names itself graspflow-naoqi, so this is its few lines again)."""
    class Handler(socketserver.StreamRequestHandler):
        def handle(self):
            for line in self.rfile:
                try:
                    request = json.loads(line)
                    if not isinstance(request, dict) or request.get("op") not in ops:
                        raise ValueError(f"unknown op {request.get('op') if isinstance(request, dict) else request!r}")
                    reply = ops[request["op"]](request)
                except Exception as err:  # every failure goes back to the caller, named
                    reply = {"ok": False, "error": f"{type(err).__name__}: {err}"}
                self.wfile.write((json.dumps(reply) + "\n").encode())
                self.wfile.flush()

    naoqi.owner_only_socket(path)
    old_mask = os.umask(0o177)
    try:
        server = socketserver.ThreadingUnixStreamServer(path, Handler)
    finally:
        os.umask(old_mask)
    os.chmod(path, 0o600)
    server.daemon_threads = True
    threading.Thread(target=server.serve_forever, daemon=True).start()
    print(f"{PREFIX}: {name} listening on {path}", flush=True)
    return server


PHYSICS = ["CUBE_MASS", "CUBE_FRICTION", "FINGER_FRICTION", "FINGER_FORCE", "FINGER_CONTACT_STIFFNESS", "FINGER_CONTACT_DAMPING"]


def override_physics(settings):
    for setting in settings:
        name, _, value = setting.partition("=")
        if name not in PHYSICS:
            fail(f"--physics {setting}: not one of {', '.join(PHYSICS)}")
        globals()[name] = float(value)
        print(f"{PREFIX}: {name} = {float(value)}", flush=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sidecar", default="/tmp/graspflow-qibullet/sidecar.sock", help="the robot side's unix socket (NAOqi sidecar protocol)")
    parser.add_argument("--world", default="/tmp/graspflow-qibullet/world.sock", help="the world side's unix socket")
    parser.add_argument("--seed", type=int, default=0, help="seeds the world's only randomness, the encoder noise")
    parser.add_argument("--encoder-noise-rad", type=float, default=0.0, help="Gaussian noise on `angles` readings")
    parser.add_argument("--gui", action="store_true", help="pybullet's GUI (needs a display)")
    parser.add_argument("--urdf-check", action="store_true", help="compare qiBullet's Pepper with models/pepper/pepper.urdf and exit")
    parser.add_argument("--urdf", default=URDF, help="the robot description whose limits are enforced")
    parser.add_argument("--physics", action="append", default=[], metavar="NAME=VALUE",
                        help=f"for experiments, override one of {', '.join(PHYSICS)}")
    args = parser.parse_args()
    check_environment()
    override_physics(args.physics)
    try:
        limits = naoqi.joint_limits(args.urdf)
    except (OSError, ValueError, TypeError) as err:
        fail(f"cannot read the joint limits from {args.urdf}: {err}")
    world = World(limits, args.gui, args.seed, args.encoder_noise_rad)
    finger_pads(world)
    check_torso_frame(world)
    if args.urdf_check:
        sys.exit(0 if urdf_check(world, limits) else 1)
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    servers = [serve(sidecar_handler(world), args.sidecar, "sidecar"), serve(world_handler(world), args.world, "world")]
    physics = threading.Thread(target=world.run, args=(stop,), daemon=True)
    physics.start()
    print(f"{PREFIX}: stepping at {RATE_HZ:.0f} Hz", flush=True)
    try:
        while not stop.is_set():
            stop.wait(0.5)
    except KeyboardInterrupt:
        stop.set()
    for server, path in zip(servers, (args.sidecar, args.world)):
        server.shutdown()
        with contextlib.suppress(OSError):
            os.unlink(path)
    physics.join(timeout=1.0)


if __name__ == "__main__":
    main()
