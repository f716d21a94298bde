#!/usr/bin/env python3
"""Self-test of the qiBullet world: starts graspflow_qibullet.py, checks that bad requests get error
replies on both sockets, then drives grasp trials the way graspflow's robot side would (reset; a
joint-space cubic from the start above the table to the recipe's grasp pose with the hand opening;
close; lift) and prints each trial's verdict.

  ~/.cache/graspflow/qibullet-venv/bin/python libraries/qibullet/selftest.py            # 4 fixed cubes
  ... selftest.py --random 20 --seed 3 --json trials.jsonl                              # 20 random cubes
Exits non-zero when a check fails or a trial is not a success.
"""

import argparse
import json
import os
import socket
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import grasp_recipe as recipe  # noqa: E402

PROGRAM = os.path.join(HERE, "graspflow_qibullet.py")
FIXED = [(0.25, -0.15), (0.225, -0.05), (0.275, 0.25), (0.25, 0.1)]


class Client:
    """One connection to a socket, one JSON line each way."""

    def __init__(self, path):
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.sock.connect(path)
        self.file = self.sock.makefile("rwb")

    def raw(self, line):
        self.file.write(line if line.endswith(b"\n") else line + b"\n")
        self.file.flush()
        return json.loads(self.file.readline())

    def call(self, op, **fields):
        return self.raw(json.dumps(dict(op=op, **fields)).encode())

    def ok(self, op, **fields):
        reply = self.call(op, **fields)
        if not reply.get("ok"):
            raise AssertionError(f"{op} failed: {reply}")
        return reply


def start_world(folder, seed, extra=()):
    sidecar, world = os.path.join(folder, "sidecar.sock"), os.path.join(folder, "world.sock")
    process = subprocess.Popen([sys.executable, PROGRAM, "--sidecar", sidecar, "--world", world, "--seed", str(seed), *extra],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.time() + 60
    while not (os.path.exists(sidecar) and os.path.exists(world)):
        if process.poll() is not None or time.time() > deadline:
            raise SystemExit(f"selftest: the world did not start:\n{process.stdout.read()}")
        time.sleep(0.1)
    time.sleep(0.2)
    return process, Client(sidecar), Client(world)


def expect_error(client, what, line):
    reply = client.raw(line.encode())
    if reply.get("ok") is not False or not reply.get("error"):
        raise AssertionError(f"{what}: expected an error reply, got {reply}")
    print(f"  refused as it should: {what}: {reply['error']}")


def check_bad_input(robot, world):
    print("bad input:")
    fast = {"op": "execute", "names": ["RShoulderPitch"], "times_secs": [0.0, 0.01], "positions": [[0.0], [1.0]]}
    expect_error(robot, "a plan faster than the joint's velocity", json.dumps(fast))
    outside = {"op": "set_angles", "names": ["RElbowRoll"], "angles": [-1.0], "fraction": 0.2}
    expect_error(robot, "an angle outside the joint's limits", json.dumps(outside))
    expect_error(robot, "a joint the robot does not have", json.dumps({"op": "angles", "names": ["RKnee"]}))
    ragged = {"op": "execute", "names": ["RShoulderPitch", "RShoulderRoll"], "times_secs": [0.0, 1.0], "positions": [[0.0], [0.1]]}
    expect_error(robot, "positions that do not match the names", json.dumps(ragged))
    expect_error(robot, "an unknown op", json.dumps({"op": "dance"}))
    expect_error(robot, "a line that is not JSON", "{not json")
    expect_error(world, "a cube off the table", json.dumps({"op": "reset", "cube_x_m": 0.9, "cube_y_m": 0.0, "table_top_z_m": 0.01}))
    expect_error(world, "a start angle outside the limits", json.dumps(
        {"op": "reset", "cube_x_m": 0.25, "cube_y_m": 0.1, "table_top_z_m": 0.01, "arm_start": {"names": ["LShoulderRoll"], "angles": [-0.5]}}))


def check_camera(robot):
    info = robot.ok("camera_info")
    image = robot.ok("image")
    size = len(__import__("base64").b64decode(image["data_b64"]))
    assert (image["width"], image["height"], image["encoding"]) == (320, 240, "rgb8") and size == 320 * 240 * 3, image.keys()
    print(f"camera: {image['width']}x{image['height']} {image['encoding']}, fx {info['fx']:.3f} fy {info['fy']:.3f} "
          f"cx {info['cx']:.1f} cy {info['cy']:.1f}, frame {info['frame_id']}")


def cubic_plan(names, start, goal, secs, points=21):
    """The project's trajectory_generator's shape: a joint-space cubic (zero end velocities)."""
    times = np.linspace(0.0, secs, points)
    s = times / secs
    blend = 3 * s ** 2 - 2 * s ** 3
    rows = [list(np.asarray(start) + (np.asarray(goal) - np.asarray(start)) * b) for b in blend]
    return {"names": names, "times_secs": [float(t) for t in times], "positions": [[float(v) for v in row] for row in rows]}


def wait(seconds):
    time.sleep(seconds)


def run_trial(robot, world, x, y, table_top=0.010, aim_error=(0.0, 0.0)):
    side = "left" if y > 0 else "right"
    prefix = side[0].upper()
    arm = [prefix + joint for joint in recipe.ARM_JOINTS]
    hand = prefix + "Hand"
    start = recipe.start_state(side)
    other = "right" if side == "left" else "left"
    other_names = [other[0].upper() + j for j in recipe.ARM_JOINTS] + [other[0].upper() + "Hand"]
    names = arm + [hand] + other_names
    angles = list(start) + [recipe.HAND_START] + list(recipe.start_state(other)) + [recipe.HAND_START]
    world.ok("reset", cube_x_m=x, cube_y_m=y, table_top_z_m=table_top, arm_start={"names": names, "angles": angles},
             head={"yaw": 0.0, "pitch": 0.3})
    # The hand aims at where a learned model might put it: aim_error (m, torso x and y) off the cube.
    goal = recipe.grasp_pose(side, x + aim_error[0], y + aim_error[1], table_top)
    t0 = time.time()
    robot.ok("execute", **cubic_plan(arm + [hand], list(start) + [recipe.HAND_START], list(goal) + [recipe.HAND_OPEN], recipe.APPROACH_SECS))
    wait(recipe.APPROACH_SECS + recipe.SETTLE_SECS)
    here = robot.ok("angles", names=arm + [hand])["positions"]
    robot.ok("execute", **cubic_plan([hand], [here[-1]], [recipe.HAND_CLOSED], recipe.CLOSE_SECS, points=2))
    wait(recipe.CLOSE_SECS + recipe.CLOSED_WAIT_SECS)
    lifted = list(goal)
    lifted[0] -= recipe.LIFT_RAD
    robot.ok("execute", **cubic_plan(arm, list(goal), lifted, recipe.LIFT_SECS))
    verdict = None
    while verdict is None and time.time() - t0 < 30:
        wait(0.1)
        verdict = world.ok("status")["verdict"]
    verdict = verdict or {"success": False, "failure": "no verdict"}
    verdict.update(cube_x_m=x, cube_y_m=y, wall_secs=round(time.time() - t0, 2), pose=world.ok("cube_pose")["position"])
    return verdict


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--random", type=int, default=0, help="this many random cube positions instead of the fixed four")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--json", help="append each verdict to this file, one JSON line each")
    parser.add_argument("--aim-error-mm", type=float, default=0.0,
                        help="aim each grasp this far (mm, a random direction on the table) from the cube")
    parser.add_argument("--physics", action="append", default=[], metavar="NAME=VALUE", help="passed on to the world")
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    cubes = FIXED if not args.random else [
        (float(rng.uniform(0.225, 0.275)), float(rng.choice([-1, 1]) * rng.uniform(0.025, 0.275))) for _ in range(args.random)]
    folder = tempfile.mkdtemp(prefix="graspflow-qibullet-selftest-")
    process, robot, world = start_world(folder, args.seed, [f"--physics={p}" for p in args.physics])
    failures = 0
    try:
        check_bad_input(robot, world)
        world.ok("reset", cube_x_m=0.25, cube_y_m=-0.1, table_top_z_m=0.01)
        check_camera(robot)
        for x, y in cubes:
            turn = float(rng.uniform(0.0, 2.0 * np.pi))
            aim = (args.aim_error_mm / 1000.0 * np.cos(turn), args.aim_error_mm / 1000.0 * np.sin(turn))
            verdict = run_trial(robot, world, x, y, aim_error=aim)
            verdict.update(aim_error_mm=[round(a * 1000.0, 1) for a in aim])
            failures += not verdict.get("success")
            print(json.dumps(verdict), flush=True)
            if args.json:
                with open(args.json, "a") as out:
                    out.write(json.dumps(verdict) + "\n")
    finally:
        process.terminate()
        process.wait(timeout=10)
    print(f"{len(cubes) - failures} passed, {failures} failed")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
