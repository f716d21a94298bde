#!/usr/bin/env python3
"""A fake NAOqi for tests: a libqi service directory with an `ALMotion` service that records every
call (as JSON lines in --record) and moves its joints as told, and an `ALVideoDevice` whose bottom
camera shows a gradient, so the sidecar can be tested without a robot.

  python3 fake_naoqi.py --listen tcp://127.0.0.1:19559 --record calls.jsonl
"""

import argparse
import json
import threading
import time

import qi


class ALMotion:
    def __init__(self, record):
        self.record = record
        self.angles = {}
        self.lock = threading.Lock()

    def log(self, call, **args):
        with self.lock, open(self.record, "a") as out:
            out.write(json.dumps({"call": call, **args}) + "\n")

    def wakeUp(self):
        self.log("wakeUp")

    def angleInterpolation(self, names, angles, times, absolute):
        self.log("angleInterpolation", names=list(names), angles=[list(a) for a in angles],
                 times=[list(t) for t in times], absolute=bool(absolute))
        for name, lst in zip(names, angles):
            self.angles[name] = lst[-1]

    def setAngles(self, names, angles, fraction):
        self.log("setAngles", names=list(names), angles=list(angles), fraction=float(fraction))
        for name, angle in zip(names, angles):
            self.angles[name] = angle

    def killTasksUsingResources(self, names):
        self.log("killTasksUsingResources", names=list(names))

    def getAngles(self, names, use_sensors):
        return [float(self.angles.get(name, 0.0)) for name in names]


class ALVideoDevice:
    """Frames as `getImageRemote` returns them: [width, height, layers, colour space, seconds,
    microseconds, bytes, camera id, ...]."""

    def subscribeCamera(self, name, camera, resolution, colour_space, fps):
        assert (camera, resolution, colour_space) == (1, 1, 11), "the bottom camera, kQVGA, RGB"
        return name + "_0"

    # The bytes as a Latin-1 string: libqi's Python binding would send a bytes object as its repr.
    FRAME = bytes((x + y) % 256 for y in range(240) for x in range(320) for _ in range(3)).decode("latin-1")

    def getImageRemote(self, handle):
        now = time.time()
        return [320, 240, 3, 11, int(now), int(now % 1 * 1e6), self.FRAME, 1]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--listen", default="tcp://127.0.0.1:19559")
    parser.add_argument("--record", required=True)
    args = parser.parse_args()
    session = qi.Session()
    session.listenStandalone(args.listen)
    session.registerService("ALMotion", ALMotion(args.record))
    session.registerService("ALVideoDevice", ALVideoDevice())
    print("fake-naoqi: ready", flush=True)
    while True:
        time.sleep(1)


if __name__ == "__main__":
    main()
