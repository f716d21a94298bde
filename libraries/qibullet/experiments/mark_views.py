"""Can the camera see the mark with the arms at their start, through the sockets: for a few cube
positions, the most red pixels in any of 35 head orientations (yaw -0.6..0, pitch -0.3..0.5), with
both arms at the recipe's start and with both arms hanging down.

  ~/.cache/graspflow/qibullet-venv/bin/python mark_views.py
"""

import base64
import os
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
import grasp_recipe as recipe  # noqa: E402
import selftest  # noqa: E402

CUBES = [(0.253, -0.170), (0.256, -0.256), (0.25, -0.10)]
HANGING = {"right": [1.5, -0.1, 0.0, 0.1, 0.0], "left": [1.5, 0.1, 0.0, -0.1, 0.0]}


def red_pixels(image):
    rgb = np.frombuffer(base64.b64decode(image["data_b64"]), np.uint8).reshape(240, 320, 3).astype(int)
    return int(((rgb[:, :, 0] - np.maximum(rgb[:, :, 1], rgb[:, :, 2])) > 60).sum())


def arms(hanging):
    names, angles = [], []
    for side in ("right", "left"):
        prefix = side[0].upper()
        names += [prefix + joint for joint in recipe.ARM_JOINTS] + [prefix + "Hand"]
        angles += list(HANGING[side] if hanging else recipe.start_state(side)) + [recipe.HAND_START]
    return {"names": names, "angles": angles}


def most_red(robot):
    most = 0
    for yaw in np.linspace(-0.6, 0.0, 7):
        for pitch in np.linspace(-0.3, 0.5, 5):
            robot.ok("set_angles", names=["HeadYaw", "HeadPitch"], angles=[float(yaw), float(pitch)], fraction=0.5)
            time.sleep(0.6)
            most = max(most, red_pixels(robot.ok("image")))
    return most


def main():
    process, robot, world = selftest.start_world(tempfile.mkdtemp(prefix="graspflow-mark-views-"), 1)
    try:
        for label, hanging in (("arms at the start", False), ("arms hanging", True)):
            for x, y in CUBES:
                world.ok("reset", cube_x_m=x, cube_y_m=y, table_top_z_m=0.010, arm_start=arms(hanging), head={"yaw": 0.0, "pitch": 0.3})
                print(f"{label}, cube at ({x}, {y}): at most {most_red(robot)} red pixels", flush=True)
    finally:
        process.terminate()
        process.wait(timeout=10)


if __name__ == "__main__":
    main()
