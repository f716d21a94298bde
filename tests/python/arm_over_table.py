"""Judges a graspflow recording with code this project did not write: `mcap` and `rosbags` decode
its /joint_states and the table marker of /sim/markers (ns "table"), and `yourdfpy` computes the
forward kinematics of the recorded joint angles from the URDF the recording was made with. Every
arm point (every 5 mm along shoulder, elbow, wrist and gripper, both arms) over the table must be
above the table top. Prints one JSON line: joint states judged, the lowest height of an arm point
over the table above its top (metres) and where, and how many states put a point inside the top;
exits 1 if any does, 2 if the recording lacks what is needed.

    python3 tests/python/arm_over_table.py recording.mcap models/pepper/pepper.urdf
"""

import json
import sys

import numpy as np
import yourdfpy
from mcap.reader import make_reader
from rosbags.typesys import Stores, get_typestore

from read_mcap import register

CHAINS = {
    "left": ["LShoulder", "LElbow", "LForeArm", "l_wrist", "l_gripper"],
    "right": ["RShoulder", "RElbow", "RForeArm", "r_wrist", "r_gripper"],
}
STEP_M = 0.005


def decoded(path, topics):
    typestore = get_typestore(Stores.ROS2_HUMBLE)
    registered = set()
    with open(path, "rb") as stream:
        for schema, channel, message in make_reader(stream).iter_messages(topics=topics):
            if schema.name not in registered:
                register(typestore, schema.name, schema.data.decode())
                registered.add(schema.name)
            yield channel.topic, typestore.deserialize_cdr(message.data, schema.name)


def table_of(marker):
    """(x range, y range, top z) of the table's box marker, in its frame (the torso)."""
    centre, size = marker.pose.position, marker.scale
    half = np.array([size.x, size.y, size.z]) / 2.0
    low = np.array([centre.x, centre.y, centre.z]) - half
    high = np.array([centre.x, centre.y, centre.z]) + half
    return (low[0], high[0]), (low[1], high[1]), high[2], low[2]


def arm_points(robot):
    """Points along each arm's bones in the torso frame, with the link each belongs to."""
    points = []
    for links in CHAINS.values():
        origins = [robot.get_transform(link, "torso")[:3, 3] for link in links]
        for link, a, b in zip(links, origins, origins[1:]):
            steps = max(1, int(np.ceil(np.linalg.norm(b - a) / STEP_M)))
            points.extend((link, a + (b - a) * k / steps) for k in range(steps + 1))
    return points


def judge(recording, urdf):
    robot = yourdfpy.URDF.load(urdf, load_meshes=False, build_scene_graph=True)
    movable = set(robot.actuated_joint_names)
    table, states = None, []
    for topic, message in decoded(recording, ["/sim/markers", "/joint_states"]):
        if topic == "/sim/markers" and message.ns == "table" and table is None:
            table = table_of(message)
        elif topic == "/joint_states":
            states.append(message)
    if table is None or not states:
        print(json.dumps({"error": "the recording needs /sim/markers (table) and /joint_states"}))
        return 2
    (x_range, y_range, top_z, bottom_z), lowest, inside = table, (np.inf, None), 0
    for state in states:
        angles = {n: p for n, p in zip(state.name, state.position) if n in movable}
        robot.update_cfg(angles)
        hit = False
        for link, point in arm_points(robot):
            over = x_range[0] <= point[0] <= x_range[1] and y_range[0] <= point[1] <= y_range[1]
            if not over:
                continue
            height = point[2] - top_z
            if height < lowest[0]:
                lowest = (height, link)
            hit |= bottom_z <= point[2] <= top_z
        inside += hit
    print(json.dumps({"joint_states": len(states), "lowest_over_table_m": float(lowest[0]),
                      "lowest_link": lowest[1], "states_inside_table": int(inside), "table_top_z_m": float(top_z)}))
    return 1 if inside else 0


if __name__ == "__main__":
    sys.exit(judge(sys.argv[1], sys.argv[2]))
