"""A `graspflow run pipelines/grasp_qibullet.yaml` run folder's trials by band of |y| (inner
< 0.10 m, middle < 0.18 m, outer): how many held, and where the cube sat in the wrist as the hand
began to close (`cube_in_wrist_mm` of world.log's verdicts) against the recipe's (85, 5, -45).

  python3 graph_aim.py RUN_DIR        (the --run-dir given to graspflow run)
"""

import glob
import json
import re
import statistics
import sys

RECIPE_MM = (85.0, 5.0, -45.0)
BANDS = {"inner": (0.0, 0.10), "middle": (0.10, 0.18), "outer": (0.18, 1.0)}


def load(run):
    trials = {t["trial"]: t for t in map(json.loads, open(glob.glob(run + "/*/trials.jsonl")[0]))}
    for line in open(glob.glob(run + "/*/world.log")[0]):
        found = re.search(r"trial=(\d+).*?verdict=(\{.*\})", line)
        if found:
            trials[int(found.group(1))]["verdict"] = json.loads(found.group(2))
    return trials.values()


def main():
    trials = list(load(sys.argv[1]))
    for band, (low, high) in BANDS.items():
        rows = [t for t in trials if low <= abs(t["y_m"]) < high]
        aims = [t["verdict"]["cube_in_wrist_mm"] for t in rows if (t.get("verdict") or {}).get("cube_in_wrist_mm")]
        mean = [round(statistics.mean(a[i] for a in aims) - RECIPE_MM[i], 1) for i in range(3)] if aims else None
        spread = [round(statistics.pstdev(a[i] for a in aims), 1) for i in range(3)] if aims else None
        print(f"{band:7} {len(rows):3} trials, {sum(t['success'] for t in rows):3} held; aim offset mean {mean} sd {spread} mm")


if __name__ == "__main__":
    main()
