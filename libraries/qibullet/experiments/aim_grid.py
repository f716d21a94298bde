"""How far from the cube the recipe's grasp may aim and still hold, through the sockets: a grid of
aim errors (mm, in the arm's own frame: y mirrored for the left arm) at a few cube positions.

  ~/.cache/graspflow/qibullet-venv/bin/python aim_grid.py out.jsonl [STEP_MM] [HALF_STEPS]
"""

import json
import os
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
import selftest  # noqa: E402

POSITIONS = [(0.25, -0.15), (0.235, -0.06), (0.265, 0.22)]


def main():
    out = sys.argv[1]
    step = float(sys.argv[2]) if len(sys.argv) > 2 else 3.0
    half = int(sys.argv[3]) if len(sys.argv) > 3 else 2
    folder = tempfile.mkdtemp(prefix="graspflow-aim-grid-")
    process, robot, world = selftest.start_world(folder, 1)
    try:
        for x, y in POSITIONS:
            side = 1.0 if y > 0 else -1.0
            for i in range(-half, half + 1):
                for j in range(-half, half + 1):
                    dx, dy = i * step / 1000.0, j * step / 1000.0
                    verdict = selftest.run_trial(robot, world, x, y, aim_error=(dx, -side * dy))
                    verdict.update(aim_arm_mm=[i * step, j * step])
                    print(json.dumps({k: verdict[k] for k in ("success", "failure", "lift_mm", "aim_arm_mm", "cube_x_m", "cube_y_m")}), flush=True)
                    with open(out, "a") as f:
                        f.write(json.dumps(verdict) + "\n")
    finally:
        process.terminate()
        process.wait(timeout=10)


if __name__ == "__main__":
    main()
