#!/usr/bin/env python3
"""graspflow's NAOqi sidecar: the executor's robot backend on a real Pepper.

It listens on a unix socket that only its own user may open (the socket 0600 in a folder 0700 of
that user's) for newline-delimited JSON requests from the graspflow executor (or the
`naoqi_joint_states` and gaze nodes) and forwards them to NAOqi's ALMotion through libqi
(`pip install qi`):

  {"op": "execute", "names": [...], "times_secs": [...], "positions": [[...], ...]}
      -> ALMotion.angleInterpolation(names, angle lists, time lists, True), asynchronously
  {"op": "stop", "names": [...]}
      -> ALMotion.killTasksUsingResources(names): the joints hold where they are
  {"op": "angles", "names": [...]}
      -> ALMotion.getAngles(names, True): the measured (sensor) angles
  {"op": "set_angles", "names": [...], "angles": [...], "fraction": f}
      -> ALMotion.setAngles(names, angles, f), non-blocking: the gaze node's head set-points
  {"op": "image"}
      -> ALVideoDevice.getImageRemote on the bottom camera (id 1) at 320x240 (kQVGA) RGB:
         {"width", "height", "encoding": "rgb8", "data_b64"}
  {"op": "camera_info"}
      -> the bottom camera's calibration at 320x240: naoqi_driver's defaults (ALVideoDevice gives
         none; pass --calibration FILE, a JSON object of the same fields, for the robot's own)

Every request gets one reply line: {"ok": true, ...} or {"ok": false, "error": "..."}.
Only trajectories the executor has validated reach this process; as a second line of defence it
checks them again against the robot description's joint limits and velocities (`--urdf`) and
refuses anything malformed, out of range or too fast, naming the joint, rather than passing it on.

  python3 graspflow_naoqi.py --naoqi tcp://<pepper-ip>:9559 [--listen /tmp/graspflow-naoqi/sidecar.sock]
      [--urdf models/pepper/pepper.urdf] [--wake-up] [--calibration camera.json]
"""

import argparse
import base64
import json
import os
import socketserver
import stat
import sys
import threading
import xml.etree.ElementTree as ElementTree

import qi

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_URDF = os.path.join(HERE, "..", "..", "..", "models", "pepper", "pepper.urdf")
DEFAULT_SOCKET = "/tmp/graspflow-naoqi/sidecar.sock"
# Room for rounding between the executor's check and this one, radians.
SLACK_RAD = 1e-6
# ALVideoDevice: the bottom camera, kQVGA (320x240), RGB colour space, 30 fps.
BOTTOM_CAMERA, K_QVGA, K_RGB, FPS = 1, 1, 11, 30
# naoqi_driver's calibration of the bottom camera at 320x240 (not a per-robot one).
DEFAULT_CALIBRATION = {
    "width": 320, "height": 240, "fx": 278.236, "fy": 279.380, "cx": 156.194, "cy": 126.007,
    "distortion": [-0.0481870, 0.0201858, 0.0030362, -0.0017224, 0.0],
    "frame_id": "CameraBottom_optical_frame",
}


def joint_limits(urdf):
    """{joint: (lower, upper, max velocity)} of the URDF's revolute joints."""
    limits = {}
    for joint in ElementTree.parse(urdf).getroot().iter("joint"):
        limit = joint.find("limit")
        if joint.get("type") == "revolute" and limit is not None:
            bounds = (float(limit.get("lower")), float(limit.get("upper")), float(limit.get("velocity")))
            limits[joint.get("name")] = bounds
    return limits


def check_angle(limits, name, angle):
    if name not in limits:
        raise ValueError(f"joint {name}: not a joint of the robot description")
    lower, upper, _ = limits[name]
    if not lower - SLACK_RAD <= angle <= upper + SLACK_RAD:
        raise ValueError(f"joint {name}: {angle:.4f} rad is outside its limits [{lower:.4f}, {upper:.4f}]")


def check_plan(limits, names, times, rows):
    """Every point inside the limits, every segment within the joint's velocity."""
    for row in rows:
        for name, angle in zip(names, row):
            check_angle(limits, name, float(angle))
    for k in range(1, len(times)):
        dt = times[k] - times[k - 1]
        for j, name in enumerate(names):
            speed = abs(rows[k][j] - rows[k - 1][j]) / dt
            if speed > limits[name][2] + SLACK_RAD:
                raise ValueError(f"joint {name}: segment {k} at {speed:.2f} rad/s is faster than its {limits[name][2]:.2f} rad/s")


def angle_lists(request, limits):
    """NAOqi's per-joint angle and time lists, once the plan passed [`check_plan`]; the point at
    t = 0 (the current state) is left out, because angleInterpolation's times must be positive and
    increasing."""
    names, times, rows = request["names"], request["times_secs"], request["positions"]
    if not names or len(rows) != len(times) or any(len(row) != len(names) for row in rows):
        raise ValueError("names, times_secs and positions do not match in size")
    keep = [i for i, t in enumerate(times) if t > 0.0]
    if not keep or any(times[a] >= times[b] for a, b in zip(keep, keep[1:])) or times[0] < 0.0:
        raise ValueError("times_secs must increase and hold a positive time")
    check_plan(limits, [str(n) for n in names], [float(t) for t in times], [[float(a) for a in row] for row in rows])
    angles = [[float(rows[i][j]) for i in keep] for j in range(len(names))]
    timings = [[float(times[i]) for i in keep] for _ in names]
    return [str(n) for n in names], angles, timings


def set_angles_request(request, limits):
    """A `set_angles` request's names, angles and speed fraction, once checked against `limits`."""
    names = [str(n) for n in request["names"]]
    angles = [float(a) for a in request["angles"]]
    fraction = float(request["fraction"])
    if len(names) != len(angles) or not 0.0 < fraction <= 1.0:
        raise ValueError("set_angles needs one angle per name and a fraction in (0, 1]")
    for name, angle in zip(names, angles):
        check_angle(limits, name, angle)
    return names, angles, fraction


class Robot:
    def __init__(self, url, wake_up, limits, calibration):
        self.limits = limits
        self.calibration = calibration
        self.session = qi.Session()
        self.session.connect(url)
        self.motion = self.session.service("ALMotion")
        self.lock = threading.Lock()
        self.running = None
        self.camera = None
        if wake_up:
            self.motion.wakeUp()

    def image(self):
        """The bottom camera's latest frame; the camera is subscribed on first use."""
        with self.lock:
            if self.camera is None:
                self.video = self.session.service("ALVideoDevice")
                self.camera = self.video.subscribeCamera("graspflow", BOTTOM_CAMERA, K_QVGA, K_RGB, FPS)
        frame = self.video.getImageRemote(self.camera)
        if not frame:
            raise RuntimeError("ALVideoDevice gave no frame")
        width, height, raw = int(frame[0]), int(frame[1]), frame[6]
        # libqi hands a raw buffer to Python 3 as str or bytes, depending on its version.
        data = raw.encode("latin-1") if isinstance(raw, str) else bytes(raw)
        if len(data) != width * height * 3:
            raise RuntimeError(f"ALVideoDevice gave {len(data)} bytes for {width}x{height} RGB")
        return {"ok": True, "width": width, "height": height, "encoding": "rgb8",
                "data_b64": base64.b64encode(data).decode()}

    def handle(self, request):
        op = request.get("op")
        if op == "execute":
            names, angles, timings = angle_lists(request, self.limits)
            with self.lock:
                self.running = self.motion.angleInterpolation(names, angles, timings, True, _async=True)
            return {"ok": True}
        if op == "stop":
            self.motion.killTasksUsingResources([str(n) for n in request["names"]])
            return {"ok": True}
        if op == "set_angles":
            self.motion.setAngles(*set_angles_request(request, self.limits))
            return {"ok": True}
        if op == "angles":
            positions = self.motion.getAngles([str(n) for n in request["names"]], True)
            return {"ok": True, "positions": [float(p) for p in positions]}
        if op == "image":
            return self.image()
        if op == "camera_info":
            return {"ok": True, **self.calibration}
        raise ValueError(f"unknown op {op!r}")


def owner_only_socket(path):
    """Makes `path`'s folder this user's alone (0700) and clears a stale socket; refuses a folder
    another user owns or others may enter."""
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, mode=0o700, exist_ok=True)
    info = os.stat(folder)
    if info.st_uid != os.getuid() or stat.S_IMODE(info.st_mode) & 0o077:
        sys.exit(f"graspflow-naoqi: {folder} must belong to this user and be closed to others (chmod 700)")
    if os.path.exists(path):
        os.unlink(path)


def serve(robot, path):
    class Handler(socketserver.StreamRequestHandler):
        def handle(self):
            for line in self.rfile:
                try:
                    reply = robot.handle(json.loads(line))
                except Exception as err:  # every failure goes back to the caller, named
                    reply = {"ok": False, "error": f"{type(err).__name__}: {err}"}
                self.wfile.write((json.dumps(reply) + "\n").encode())
                self.wfile.flush()

    old_mask = os.umask(0o177)
    try:
        server = socketserver.ThreadingUnixStreamServer(path, Handler)
    finally:
        os.umask(old_mask)
    os.chmod(path, 0o600)
    with server:
        print(f"graspflow-naoqi: listening on {path}", flush=True)
        server.serve_forever()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--naoqi", default="tcp://127.0.0.1:9559", help="NAOqi's URL")
    parser.add_argument("--listen", default=DEFAULT_SOCKET, help="the unix socket graspflow connects to")
    parser.add_argument("--urdf", default=DEFAULT_URDF, help="the robot description whose limits it enforces")
    parser.add_argument("--wake-up", action="store_true", help="call ALMotion.wakeUp() first")
    parser.add_argument("--calibration", help="the bottom camera's calibration, JSON (naoqi_driver's defaults)")
    args = parser.parse_args()
    try:
        limits = joint_limits(args.urdf)
    except (OSError, ElementTree.ParseError, TypeError, ValueError) as err:
        sys.exit(f"graspflow-naoqi: cannot read the joint limits from {args.urdf}: {err}")
    try:
        calibration = dict(DEFAULT_CALIBRATION)
        if args.calibration:
            with open(args.calibration) as source:
                calibration.update(json.load(source))
    except (OSError, ValueError) as err:
        sys.exit(f"graspflow-naoqi: cannot read the calibration {args.calibration}: {err}")
    owner_only_socket(args.listen)
    try:
        robot = Robot(args.naoqi, args.wake_up, limits, calibration)
    except Exception as err:
        sys.exit(f"graspflow-naoqi: cannot reach ALMotion at {args.naoqi}: {err}")
    serve(robot, args.listen)


if __name__ == "__main__":
    main()
