"""Which lift holds best when the grasp is aimed off the cube: the recipe's ShoulderPitch lift against
a straight-up (Cartesian) lift that keeps the hand's orientation, through the sockets, at random
cubes with a random aim error of a fixed size.

  ~/.cache/graspflow/qibullet-venv/bin/python lift.py out.jsonl MODE AIM_MM COUNT SEED [LIFT_SECS] [CLOSED_WAIT_SECS] [NAME=VALUE...]
MODE: pitch (ShoulderPitch - 0.15 rad) or straight (the grasp pose 40 mm higher, in 5 IK steps).
"""

import json
import os
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
import grasp_recipe as recipe  # noqa: E402
import selftest  # noqa: E402
from selftest import cubic_plan, wait  # noqa: E402


def lift_plan(arm, side, goal, aim_x, aim_y, mode, secs):
    if mode == "pitch":
        lifted = list(goal)
        lifted[0] -= recipe.LIFT_RAD
        return cubic_plan(arm, list(goal), lifted, secs)
    rows = [list(goal)]
    for k in range(1, 6):
        rows.append(list(recipe.grasp_pose(side, aim_x, aim_y, 0.010 + 0.040 * k / 5)))
    s = np.linspace(0.0, 1.0, len(rows))
    times = (3 * s ** 2 - 2 * s ** 3) * secs
    return {"names": arm, "times_secs": [float(t) for t in times], "positions": [[float(v) for v in r] for r in rows]}


def trial(robot, world, x, y, aim, mode, lift_secs, closed_wait):
    side = "left" if y > 0 else "right"
    prefix = side[0].upper()
    arm = [prefix + joint for joint in recipe.ARM_JOINTS]
    hand = prefix + "Hand"
    other = "right" if side == "left" else "left"
    names = arm + [hand] + [other[0].upper() + j for j in recipe.ARM_JOINTS] + [other[0].upper() + "Hand"]
    start = recipe.start_state(side)
    angles = list(start) + [recipe.HAND_START] + list(recipe.start_state(other)) + [recipe.HAND_START]
    world.ok("reset", cube_x_m=x, cube_y_m=y, table_top_z_m=0.010, arm_start={"names": names, "angles": angles},
             head={"yaw": 0.0, "pitch": 0.3})
    ax, ay = x + aim[0], y + aim[1]
    goal = recipe.grasp_pose(side, ax, ay)
    robot.ok("execute", **cubic_plan(arm + [hand], list(start) + [recipe.HAND_START], list(goal) + [recipe.HAND_OPEN], recipe.APPROACH_SECS))
    wait(recipe.APPROACH_SECS + recipe.SETTLE_SECS)
    here = robot.ok("angles", names=arm + [hand])["positions"]
    robot.ok("execute", **cubic_plan([hand], [here[-1]], [recipe.HAND_CLOSED], recipe.CLOSE_SECS, points=2))
    wait(recipe.CLOSE_SECS + closed_wait)
    robot.ok("execute", **lift_plan(arm, side, goal, ax, ay, mode, lift_secs))
    for _ in range(300):
        wait(0.1)
        verdict = world.ok("status")["verdict"]
        if verdict is not None:
            return verdict
    return {"success": False, "failure": "no verdict"}


def main():
    out, mode, aim_mm, count, seed = sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
    lift_secs = float(sys.argv[6]) if len(sys.argv) > 6 else recipe.LIFT_SECS
    closed_wait = float(sys.argv[7]) if len(sys.argv) > 7 else recipe.CLOSED_WAIT_SECS
    physics = sys.argv[8:]
    rng = np.random.default_rng(seed)
    process, robot, world = selftest.start_world(tempfile.mkdtemp(prefix="graspflow-lift-"), seed, [f"--physics={p}" for p in physics])
    held = 0
    try:
        for _ in range(count):
            x, y = float(rng.uniform(0.225, 0.275)), float(rng.choice([-1, 1]) * rng.uniform(0.025, 0.275))
            turn = float(rng.uniform(0.0, 2.0 * np.pi))
            aim = (aim_mm / 1000.0 * np.cos(turn), aim_mm / 1000.0 * np.sin(turn))
            verdict = trial(robot, world, x, y, aim, mode, lift_secs, closed_wait)
            verdict.update(mode=mode, aim_mm=[round(a * 1000.0, 1) for a in aim], cube_x_m=x, cube_y_m=y,
                           lift_secs=lift_secs, closed_wait_secs=closed_wait, physics=physics)
            held += bool(verdict.get("success"))
            print(json.dumps({k: verdict.get(k) for k in ("success", "failure", "lift_mm", "aim_mm", "cube_x_m", "cube_y_m")}), flush=True)
            with open(out, "a") as f:
                f.write(json.dumps(verdict) + "\n")
    finally:
        process.terminate()
        process.wait(timeout=10)
    print(f"{mode} aim {aim_mm} mm, lift {lift_secs} s, closed wait {closed_wait} s, {physics}: {held}/{count} held")


if __name__ == "__main__":
    main()
