"""How far the camera chain alone puts the mark, from a recorded qiBullet run: for each /arm_choice
(the ready view's (Cx, Cy) in the reference camera and the head angles it was taken at), the ray
through that pixel (undistorted with /camera/camera_info's reference calibration) from the camera
pose by forward kinematics of our URDF (`yourdfpy`), met with the plane of the mark, against the
true mark (/world/cube_pose, the cube's bottom, plus its 35 mm). Prints the offset per view, mm.

  graspflow run pipelines/grasp_qibullet.yaml --set trials.count=12 --record run.mcap
  python3 ready_views.py run.mcap ../../../models/pepper/pepper.urdf
"""

import bisect
import json
import os
import sys

import numpy as np
import yourdfpy

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../../tests/python"))
from arm_over_table import decoded  # noqa: E402

CUBE_SIDE_M = 0.035


def seconds(header):
    return header.stamp.sec + header.stamp.nanosec * 1e-9


def undistort(calibration, u, v):
    """Normalised image coordinates of pixel (u, v) under the plumb-bob model, by fixed point."""
    k = np.array(calibration.k).reshape(3, 3)
    k1, k2, p1, p2, k3 = (list(calibration.d) + [0.0] * 5)[:5]
    x0, y0 = (u - k[0, 2]) / k[0, 0], (v - k[1, 2]) / k[1, 1]
    x, y = x0, y0
    for _ in range(50):
        r2 = x * x + y * y
        radial = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 ** 3
        x = (x0 - (2 * p1 * x * y + p2 * (r2 + 2 * x * x))) / radial
        y = (y0 - (p1 * (r2 + 2 * y * y) + 2 * p2 * x * y)) / radial
    return x, y


def main():
    recording, urdf = sys.argv[1], sys.argv[2]
    robot = yourdfpy.URDF.load(urdf, load_meshes=False, build_scene_graph=True)
    choices, poses, calibration = [], [], None
    for topic, message in decoded(recording, ["/arm_choice", "/world/cube_pose", "/camera/camera_info"]):
        if topic == "/arm_choice":
            choices.append(message)
        elif topic == "/world/cube_pose":
            poses.append(message)
        elif calibration is None:
            calibration = message
    stamps = [seconds(pose.header) for pose in poses]
    for choice in choices:
        bottom = poses[min(bisect.bisect(stamps, seconds(choice.header)), len(poses) - 1)].pose.position
        mark = np.array([bottom.x, bottom.y, bottom.z + CUBE_SIDE_M])
        robot.update_cfg({"HeadPitch": choice.head_pitch, "HeadYaw": choice.head_yaw})
        torso_from_camera = robot.get_transform("CameraBottom_optical_frame", "torso")
        ray = torso_from_camera[:3, :3] @ np.array([*undistort(calibration, choice.cx, choice.cy), 1.0])
        origin = torso_from_camera[:3, 3]
        seen = origin + ray * (mark[2] - origin[2]) / ray[2]
        print(json.dumps({"mark_m": [round(v, 3) for v in mark[:2]], "seen_minus_true_mm": [round(v, 1) for v in (seen - mark)[:2] * 1000.0],
                          "cx": round(choice.cx, 1), "cy": round(choice.cy, 1)}))


if __name__ == "__main__":
    main()
