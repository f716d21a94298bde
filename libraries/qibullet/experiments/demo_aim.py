"""Where each demonstration of a model's dataset puts the cube in the wrist, by qiBullet's own URDF:
the recipe's grasp pose at the position gives the cube point, the demonstrated final angles the
wrist; printed as the offset (mm, the left arm mirrored to the right's) from the recipe's
CUBE_IN_WRIST.

  ~/.cache/graspflow/qibullet-venv/bin/python demo_aim.py ../../../models/pepper-qibullet/dataset.json
"""

import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
import grasp_recipe as recipe  # noqa: E402


def marked_position(index):
    """graspflow_sim::scene::marked_positions: 2 rows by 12 columns, row-major from the right."""
    return 0.225 + 0.05 * (index // 12), 0.025 + 0.05 * (index % 12 - 6)


def main():
    first = {}
    for sample in json.load(open(sys.argv[1]))["samples"]:
        first.setdefault(sample["position"], sample)
    right = recipe.chain("right")
    for index, sample in sorted(first.items()):
        x, y = marked_position(index)
        demo, wanted = np.array(sample["final_angles"][:5]), recipe.grasp_pose(sample["arm"], x, y)
        if sample["arm"] == "left":
            demo, wanted = recipe.mirror(demo), recipe.mirror(wanted)
        cube = right.fk(wanted) @ np.append(recipe.CUBE_IN_WRIST, 1.0)
        in_wrist = (np.linalg.inv(right.fk(demo)) @ cube)[:3]
        print(index, sample["arm"], f"({x:.3f}, {y:+.3f})", np.round((in_wrist - recipe.CUBE_IN_WRIST) * 1000.0, 1))


if __name__ == "__main__":
    main()
