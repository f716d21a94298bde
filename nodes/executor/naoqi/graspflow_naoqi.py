#!/usr/bin/env python3
"""graspflow's NAOqi sidecar: the executor's robot backend on a real Pepper.

It listens on loopback for newline-delimited JSON requests from the graspflow executor (or the
`naoqi_joint_states` node) and forwards them to NAOqi's ALMotion through libqi (`pip install qi`):

  {"op": "execute", "names": [...], "times_secs": [...], "positions": [[...], ...]}
      -> ALMotion.angleInterpolation(names, angle lists, time lists, True), asynchronously
  {"op": "stop", "names": [...]}
      -> ALMotion.killTasksUsingResources(names): the joints hold where they are
  {"op": "angles", "names": [...]}
      -> ALMotion.getAngles(names, True): the measured (sensor) angles
  {"op": "set_angles", "names": [...], "angles": [...], "fraction": f}
      -> ALMotion.setAngles(names, angles, f), non-blocking: the gaze node's head set-points

Every request gets one reply line: {"ok": true, ...} or {"ok": false, "error": "..."}.
Only trajectories the executor has validated reach this process; it checks their shape again and
refuses anything malformed rather than passing it on.

  python3 graspflow_naoqi.py --naoqi tcp://<pepper-ip>:9559 [--listen 127.0.0.1:7460] [--wake-up]
"""

import argparse
import json
import socketserver
import sys
import threading

import qi


def angle_lists(request):
    """NAOqi's per-joint angle and time lists; the point at t = 0 (the current state) is left out,
    because angleInterpolation's times must be positive and increasing."""
    names, times, rows = request["names"], request["times_secs"], request["positions"]
    if not names or len(rows) != len(times) or any(len(row) != len(names) for row in rows):
        raise ValueError("names, times_secs and positions do not match in size")
    keep = [i for i, t in enumerate(times) if t > 0.0]
    if not keep or any(times[a] >= times[b] for a, b in zip(keep, keep[1:])):
        raise ValueError("times_secs must increase and hold a positive time")
    angles = [[float(rows[i][j]) for i in keep] for j in range(len(names))]
    timings = [[float(times[i]) for i in keep] for _ in names]
    return [str(n) for n in names], angles, timings


class Robot:
    def __init__(self, url, wake_up):
        self.session = qi.Session()
        self.session.connect(url)
        self.motion = self.session.service("ALMotion")
        self.lock = threading.Lock()
        self.running = None
        if wake_up:
            self.motion.wakeUp()

    def handle(self, request):
        op = request.get("op")
        if op == "execute":
            names, angles, timings = angle_lists(request)
            with self.lock:
                self.running = self.motion.angleInterpolation(names, angles, timings, True, _async=True)
            return {"ok": True}
        if op == "stop":
            self.motion.killTasksUsingResources([str(n) for n in request["names"]])
            return {"ok": True}
        if op == "set_angles":
            names = [str(n) for n in request["names"]]
            angles = [float(a) for a in request["angles"]]
            fraction = float(request["fraction"])
            if len(names) != len(angles) or not 0.0 < fraction <= 1.0:
                raise ValueError("set_angles needs one angle per name and a fraction in (0, 1]")
            self.motion.setAngles(names, angles, fraction)
            return {"ok": True}
        if op == "angles":
            positions = self.motion.getAngles([str(n) for n in request["names"]], True)
            return {"ok": True, "positions": [float(p) for p in positions]}
        raise ValueError(f"unknown op {op!r}")


def serve(robot, host, port):
    class Handler(socketserver.StreamRequestHandler):
        def handle(self):
            for line in self.rfile:
                try:
                    reply = robot.handle(json.loads(line))
                except Exception as err:  # every failure goes back to the caller, named
                    reply = {"ok": False, "error": f"{type(err).__name__}: {err}"}
                self.wfile.write((json.dumps(reply) + "\n").encode())
                self.wfile.flush()

    socketserver.ThreadingTCPServer.allow_reuse_address = True
    with socketserver.ThreadingTCPServer((host, port), Handler) as server:
        print(f"graspflow-naoqi: listening on {host}:{port}", flush=True)
        server.serve_forever()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--naoqi", default="tcp://127.0.0.1:9559", help="NAOqi's URL")
    parser.add_argument("--listen", default="127.0.0.1:7460", help="loopback address for graspflow")
    parser.add_argument("--wake-up", action="store_true", help="call ALMotion.wakeUp() first")
    args = parser.parse_args()
    host, _, port = args.listen.rpartition(":")
    try:
        robot = Robot(args.naoqi, args.wake_up)
    except Exception as err:
        sys.exit(f"graspflow-naoqi: cannot reach ALMotion at {args.naoqi}: {err}")
    serve(robot, host, int(port))


if __name__ == "__main__":
    main()
