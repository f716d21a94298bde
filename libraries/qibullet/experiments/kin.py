"""URDF chain FK + IK over the project's pepper.urdf (NAOqi torso frame)."""
import math, xml.etree.ElementTree as ET, numpy as np
URDF = __import__("os").path.join(__import__("os").path.dirname(__import__("os").path.abspath(__file__)), "..", "..", "..", "models", "pepper", "pepper.urdf")
def rpy_matrix(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy*cp, cy*sp*sr - sy*cr, cy*sp*cr + sy*sr],
                     [sy*cp, sy*sp*sr + cy*cr, sy*sp*cr - cy*sr],
                     [-sp, cp*sr, cp*cr]])
def axis_angle(axis, a):
    x, y, z = axis; c, s = math.cos(a), math.sin(a); C = 1 - c
    return np.array([[c+x*x*C, x*y*C-z*s, x*z*C+y*s],[y*x*C+z*s, c+y*y*C, y*z*C-x*s],[z*x*C-y*s, z*y*C+x*s, c+z*z*C]])
class Chain:
    def __init__(self, urdf, tip, root="torso"):
        joints = {}
        for j in ET.parse(urdf).getroot().iter("joint"):
            o = j.find("origin"); a = j.find("axis")
            xyz = [float(v) for v in (o.get("xyz") if o is not None else "0 0 0").split()]
            rpy = [float(v) for v in (o.get("rpy") if o is not None else "0 0 0").split()]
            axis = [float(v) for v in a.get("xyz").split()] if a is not None else [0,0,0]
            joints[j.find("child").get("link")] = (j.get("name"), j.find("parent").get("link"), np.array(xyz), rpy_matrix(*rpy), np.array(axis), j.get("type"))
        self.steps = []
        link = tip
        while link != root:
            self.steps.append(joints[link]); link = joints[link][1]
        self.steps.reverse()
        self.names = [s[0] for s in self.steps if s[5] == "revolute"]
    def fk(self, q):
        T = np.eye(4); k = 0
        for name, _, xyz, R, axis, typ in self.steps:
            M = np.eye(4); M[:3,:3] = R; M[:3,3] = xyz
            if typ == "revolute":
                J = np.eye(4); J[:3,:3] = axis_angle(axis, q[k]); M = M @ J; k += 1
            T = T @ M
        return T

LIMITS = {}
for j in ET.parse(URDF).getroot().iter("joint"):
    l = j.find("limit")
    if l is not None: LIMITS[j.get("name")] = (float(l.get("lower")), float(l.get("upper")))
def rot_err(R, Rd):
    E = Rd @ R.T  # rotation taking R to Rd, as axis*angle (small-angle via skew part)
    return 0.5 * np.array([E[2,1]-E[1,2], E[0,2]-E[2,0], E[1,0]-E[0,1]])
def ik(chain, tool, p_des, R_des, q0, w_rot=0.3, iters=200, rot_mask=None):
    """Damped least squares: tool point (wrist frame) to p_des, wrist axes toward R_des."""
    lo = np.array([LIMITS[n][0] for n in chain.names]); hi = np.array([LIMITS[n][1] for n in chain.names])
    q = np.clip(np.array(q0, float), lo, hi); tool = np.asarray(tool)
    def resid(q):
        T = chain.fk(q); r = [T[:3,:3] @ tool + T[:3,3] - p_des]
        if R_des is not None:
            wx, wz = (w_rot if np.isscalar(w_rot) else w_rot[0]), (w_rot if np.isscalar(w_rot) else w_rot[1])
            r.append(wx * (T[:3,0] - R_des[:,0])); r.append(wz * (T[:3,2] - R_des[:,2]))
        return np.concatenate(r)
    for _ in range(iters):
        r = resid(q)
        Jm = np.stack([(resid(q + dq) - r) / 1e-6 for dq in np.eye(len(q)) * 1e-6], 1)
        step = -np.linalg.solve(Jm.T @ Jm + 1e-4*np.eye(len(q)), Jm.T @ r)
        q = np.clip(q + np.clip(step, -0.2, 0.2), lo, hi)
        if np.linalg.norm(step) < 1e-8: break
    T = chain.fk(q)
    return q, np.linalg.norm(T[:3,:3] @ tool + T[:3,3] - p_des), (angle_between(T[:3,:3], R_des) if R_des is not None else 0)
def angle_between(R, Rd):
    return float(np.arccos(np.clip((np.trace(Rd.T @ R) - 1) / 2, -1, 1)))
def frame(x_axis, z_axis):
    """Rotation with the given x axis and z as near z_axis as possible."""
    x = np.asarray(x_axis, float); x /= np.linalg.norm(x)
    z = np.asarray(z_axis, float); z = z - x * (x @ z); z /= np.linalg.norm(z)
    return np.stack([x, np.cross(z, x), z], 1)
