import math, time, zlib, struct, numpy as np, pybullet as p, kin
from qibullet import SimulationManager
TORSO_Z = 0.139
def png(path, rgb):
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[r].tobytes() for r in range(h))
    def chunk(t, d): return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    open(path, "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
class World:
    def __init__(self):
        self.sm = SimulationManager(); self.cid = self.sm.launchSimulation(gui=False, auto_step=False)
        self.pep = self.sm.spawnPepper(self.cid, spawn_ground_plane=True); self.rid = self.pep.getRobotModel()
        for n in ["KneePitch", "HipPitch", "HipRoll"]:
            p.setJointMotorControl2(self.rid, self.pep.joint_dict[n].getIndex(), p.POSITION_CONTROL, targetPosition=0.0, force=self.pep.joint_dict[n].getMaxEffort(), positionGain=1.0)
        for _ in range(50): p.stepSimulation()
        ts = p.getLinkState(self.rid, self.pep.link_dict["torso"].getIndex(), computeForwardKinematics=True)
        self.T0 = p.multiplyTransforms(ts[4], ts[5], [0, 0, TORSO_Z], [0, 0, 0, 1])
        self.chain = {"R": kin.Chain(kin.URDF, "r_wrist"), "L": kin.Chain(kin.URDF, "l_wrist")}
        self.table = self.cube = None
    def w(self, pos, orn=(0,0,0,1)):  # torso -> world
        return p.multiplyTransforms(self.T0[0], self.T0[1], pos, orn)
    def t(self, pos, orn=(0,0,0,1)):  # world -> torso
        inv = p.invertTransform(*self.T0); return p.multiplyTransforms(inv[0], inv[1], pos, orn)
    def add_table(self, top=0.010, x0=0.12, x1=0.70, half_y=0.5, thick=0.03):
        he = [(x1-x0)/2, half_y, thick/2]
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=he); vis = p.createVisualShape(p.GEOM_BOX, halfExtents=he, rgbaColor=[0.6,0.45,0.3,1])
        self.table = p.createMultiBody(0, col, vis, self.w([(x0+x1)/2, 0, top - thick/2])[0])
        p.changeDynamics(self.table, -1, lateralFriction=0.5)
        self.top = top
    def add_cube(self, x, y, mass=0.028, friction=0.6, side=0.035, yaw=0.0):
        h = side/2
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=[h]*3)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=[h]*3, rgbaColor=[0.85,0.75,0.55,1])
        pos, orn = self.w([x, y, self.top + h], p.getQuaternionFromEuler([0,0,yaw]))
        self.cube = p.createMultiBody(mass, col, vis, pos, orn)
        mark = p.createVisualShape(p.GEOM_BOX, halfExtents=[0.01,0.01,0.0005], rgbaColor=[0.9,0.05,0.05,1])
        self.mark = p.createMultiBody(0, -1, mark, [0,0,-5])  # visual only; moved with cube on render
        p.changeDynamics(self.cube, -1, lateralFriction=friction, spinningFriction=0.001, rollingFriction=0.0)
        return self.cube
    def cube_torso(self):
        pos, orn = p.getBasePositionAndOrientation(self.cube); return self.t(pos, orn)
    def set_arm(self, side, q, hand=None):
        for n, v in zip(self.chain[side].names, q): p.resetJointState(self.rid, self.pep.joint_dict[n].getIndex(), v)
        self.pep.setAngles(self.chain[side].names, list(map(float, q)), 1.0)
        if hand is not None: self.set_hand(side, hand, reset=True)
    def set_hand(self, side, v, reset=False, frac=1.0):
        for n in self.pep.joint_dict:
            if n.startswith(side+"Finger") or n.startswith(side+"Thumb"):
                if reset: p.resetJointState(self.rid, self.pep.joint_dict[n].getIndex(), v*0.872665)
        self.pep.setAngles(side+"Hand", float(v), frac)
    def link_torso(self, name):
        ls = p.getLinkState(self.rid, self.pep.link_dict[name].getIndex(), computeForwardKinematics=True)
        return self.t(ls[4], ls[5])
    def contacts(self, body):
        names = {l.getIndex(): n for n, l in self.pep.link_dict.items()}
        return [(names.get(c[3], c[3]), c[9]) for c in p.getContactPoints(self.rid, body)]
    def snap(self, path, target, dist=0.35, yaw=40, pitch=-30, w=480, h=360):
        if self.cube is not None:
            pos, orn = p.getBasePositionAndOrientation(self.cube)
            mp = p.multiplyTransforms(pos, orn, [0,0,0.0178], [0,0,0,1])
            p.resetBasePositionAndOrientation(self.mark, mp[0], orn)
        view = p.computeViewMatrixFromYawPitchRoll(self.w(target)[0], dist, yaw, pitch, 0, 2)
        proj = p.computeProjectionMatrixFOV(50, w/h, 0.01, 5)
        img = p.getCameraImage(w, h, view, proj, renderer=p.ER_TINY_RENDERER)
        png(path, np.reshape(img[2], (h, w, 4))[:, :, :3].astype(np.uint8))
