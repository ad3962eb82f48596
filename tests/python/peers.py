"""The exported biped in Pinocchio and MuJoCo, and the coordinate map of
spec/07-interoperability.md §7.3, written here from the spec (independently of the crate's
src/export/joint.rs, which the tests check against it).

Joints are always looked up by name: Pinocchio's URDF loader orders them differently from
the file (depth first, L before R here), MuJoCo by the file.
"""

import io
import re

import mujoco
import numpy as np
import pinocchio as pin

# q order of the joint-coordinate CSV (spec §7.3).
JOINTS = ["hip_x", "hip_z", "trunk_angle",
          "R_hip", "R_knee", "R_ankle", "L_hip", "L_knee", "L_ankle"]
ANKLES = [("R_ankle", "R_ankle_frame"), ("L_ankle", "L_ankle_frame")]
# y order of the crate (spec/01-model.md §1.1).
COORDS = ["x_H", "y_H", "th_R1", "th_R2", "th_R3", "th_L1", "th_L2", "th_L3", "th_T"]


def joint_map():
    """P with q = P y (spec §7.3): trunk -th_T, hip th_i1 + th_T, knee th_i2 - th_i1,
    ankle th_i3 - th_i2."""
    p = np.zeros((9, 9))
    p[0, 0] = p[1, 1] = 1.0
    p[2, 8] = -1.0
    for row, first in [(3, 2), (6, 5)]:
        p[row, first] = p[row, 8] = 1.0
        p[row + 1, first], p[row + 1, first + 1] = -1.0, 1.0
        p[row + 2, first + 1], p[row + 2, first + 2] = -1.0, 1.0
    return p


P = joint_map()
P_INV = np.linalg.inv(P)  # integer entries: exact
assert np.array_equal(P_INV @ P, np.eye(9))


def read_csv(text):
    """(header, rows as strings) of a CSV text."""
    lines = text.strip().splitlines()
    header = lines[0].split(",")
    return header, [line.split(",") for line in lines[1:]]


def numeric(text, names):
    """The columns `names` of CSV `text` as an (rows x len(names)) float array."""
    header, rows = read_csv(text)
    idx = [header.index(n) for n in names]
    return np.array([[float(r[i]) for i in idx] for r in rows])


class Pinocchio:
    """The URDF in Pinocchio, in the CSV's joint order."""

    def __init__(self, urdf_text, g):
        self.model = pin.buildModelFromXML(urdf_text)
        self.model.gravity.linear = np.array([0.0, 0.0, -g])
        self.data = self.model.createData()
        m = self.model
        assert m.nq == 9 and m.nv == 9, (m.nq, m.nv)
        jid = [m.getJointId(n) for n in JOINTS]
        assert all(j < m.njoints for j in jid), "a joint name is missing from the URDF"
        self.iq = np.array([m.joints[j].idx_q for j in jid])
        self.iv = np.array([m.joints[j].idx_v for j in jid])
        self.ankle = [m.getJointId(j) for j, _ in ANKLES]
        self.ankle_frame = [m.getFrameId(f) for _, f in ANKLES]

    def _q(self, x):
        out = np.zeros(9)
        out[self.iq] = x
        return out

    def _v(self, x):
        out = np.zeros(9)
        out[self.iv] = x
        return out

    def mass_and_bias(self, q, v):
        """M (crba, symmetrised) and the bias C v + g (nle), in the CSV's joint order."""
        qq, vv = self._q(q), self._v(v)
        m = pin.crba(self.model, self.data, qq)
        m = np.triu(m) + np.triu(m, 1).T
        b = pin.nonLinearEffects(self.model, self.data, qq, vv)
        return m[np.ix_(self.iv, self.iv)], b[self.iv]

    def inverse(self, q, v, a, wrenches):
        """rnea with the ground wrenches [fx, fz, my] (world axes, at the ankle) on each foot."""
        qq, vv, aa = self._q(q), self._v(v), self._v(a)
        pin.forwardKinematics(self.model, self.data, qq)
        fext = pin.StdVec_Force()
        for _ in range(self.model.njoints):
            fext.append(pin.Force.Zero())
        for jid, (fx, fz, my) in zip(self.ankle, wrenches):
            rot = self.data.oMi[jid].rotation  # joint frame at the ankle
            fext[jid] = pin.Force(rot.T @ np.array([fx, 0.0, fz]), rot.T @ np.array([0.0, my, 0.0]))
        return pin.rnea(self.model, self.data, qq, vv, aa, fext)[self.iv]

    def ankle_positions(self, q):
        pin.framesForwardKinematics(self.model, self.data, self._q(q))
        return [self.data.oMf[f].translation.copy() for f in self.ankle_frame]


class MuJoCo:
    """The MJCF in MuJoCo, in the CSV's joint order."""

    def __init__(self, mjcf_text):
        self.model = mujoco.MjModel.from_xml_string(mjcf_text)
        self.data = mujoco.MjData(self.model)
        m = self.model
        assert m.nq == 9 and m.nv == 9, (m.nq, m.nv)
        self.iq = np.array([m.joint(n).qposadr[0] for n in JOINTS])
        self.iv = np.array([m.joint(n).dofadr[0] for n in JOINTS])
        self.site = [m.site(f).id for _, f in ANKLES]
        self.site_body = [m.site_bodyid[s] for s in self.site]

    def _set(self, q, v, a=None):
        d = self.data
        d.qpos[self.iq] = q
        d.qvel[self.iv] = v
        if a is not None:
            d.qacc[self.iv] = a

    def mass_and_bias(self, q, v):
        """M (mj_fullM) and qfrc_bias = C v + g, in the CSV's joint order."""
        self._set(q, v)
        mujoco.mj_forward(self.model, self.data)
        m = np.zeros((9, 9))
        mujoco.mj_fullM(self.model, self.data, m)  # MuJoCo 4: (model, data, dst)
        return m[np.ix_(self.iv, self.iv)], self.data.qfrc_bias[self.iv].copy()

    def inverse(self, q, v, a, wrenches):
        """mj_inverse minus the generalized force of the ground wrenches (mj_applyFT at the
        ankle sites): the joint torques."""
        self._set(q, v, a)
        mujoco.mj_inverse(self.model, self.data)
        ground = np.zeros(9)
        for site, body, (fx, fz, my) in zip(self.site, self.site_body, wrenches):
            point = self.data.site_xpos[site].copy()
            mujoco.mj_applyFT(self.model, self.data, np.array([fx, 0.0, fz]),
                              np.array([0.0, my, 0.0]), point, body, ground)
        return (self.data.qfrc_inverse - ground)[self.iv]


def config_with(run, tmp_path, key, value):
    """The default config (`impactless config --default`) with `key = value` on its one line of
    `key`, written to tmp_path/KEY.toml."""
    text = run("config", "--default")
    changed, count = re.subn(rf"(?m)^{key} = \S+", f"{key} = {value}", text)
    assert count == 1, f"the default config has one `{key} = …` line"
    path = tmp_path / f"{key}.toml"
    path.write_text(changed)
    return path
