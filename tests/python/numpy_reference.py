"""A plain NumPy implementation of ONE SAMPLE of the nominal walk, written from spec/ only.

Given the model (Table 1, spec/01-model.md §1.2), the gait (spec/02-program-of-motion.md §2.6)
and an instant t with its phase, `Walk.sample` computes what one row of `impactless walk`
holds: y, ẏ, ÿ (the program of motion, spec/02 §2.5–§2.8 and Eq. (8) as in §2.4), τ of
Eq. (9) (spec/03 §3.4) and the ground reactions λ_R, λ_L (Eq. (6), spec/03 §3.5; λ_b of
Eq. (19), §3.6). It never calls the crate: the crate is only the thing it is compared with
(tests/python/test_numpy_reference.py) and timed against (tests/python/time_numpy_reference.py).

It is written the way a researcher would write it in NumPy: the spec's matrices built as
`np.array`s per call, every linear system by `np.linalg.solve`, one sample per call. There is
NO vectorisation over samples (a loop over instants calls `sample` once per instant), which is
the per-sample cost the comparison of issue 23 is about.

Scope: the paper's force program (Eq. (19), `force_program = "paper"`), the knee-forward branch
and the default start pose (the pose that follows the gait, spec/02 §2.6). λ_b0 of Eq. (19)
(λ_c at the end of the preceding SS phase) is computed once per DS phase when the walk is laid
out, as the crate does, not per sample.
"""

from dataclasses import dataclass, field
from math import acos, atan2, cos, hypot, pi, sin

import numpy as np

# y = [x_H, y_H, th_R1, th_R2, th_R3, th_L1, th_L2, th_L3, th_T] (spec/01 §1.1); the first
# angle column of each leg.
LEG_COLUMN = {"R": 2, "L": 5}
OTHER = {"R": "L", "L": "R"}
COORDS = ["x_H", "y_H", "th_R1", "th_R2", "th_R3", "th_L1", "th_L2", "th_L3", "th_T"]
TAUS = ["tau_R1", "tau_R2", "tau_R3", "tau_L1", "tau_L2", "tau_L3"]
REACTIONS = ["F_Rx", "F_Ry", "M_R", "F_Lx", "F_Ly", "M_L"]


@dataclass
class Model:
    """Table 1 (spec/01 §1.2); J about the proximal joint, g = 9.81 (the crate's default)."""

    m1: float = 5.3
    m2: float = 2.25
    m3: float = 0.5
    J1: float = 0.08
    J2: float = 0.09
    J3: float = 0.006
    l1: float = 0.3
    l2: float = 0.35
    c1: float = 0.07
    c2: float = 0.145
    c3: float = 0.05
    mT: float = 14.8
    JT: float = 0.9
    cT: float = 0.2
    g: float = 9.81

    def derived(self):
        """μ1, μ2, μ3, μT and the total mass m (spec/01 §1.2)."""
        return (self.m1 * self.c1 + (self.m2 + self.m3) * self.l1, self.m2 * self.c2 + self.m3 * self.l2,
                self.m3 * self.c3, self.mT * self.cT, 2 * (self.m1 + self.m2 + self.m3) + self.mT)


@dataclass
class Gait:
    """The program's parameters (spec/02 §2.6)."""

    s: float = 0.25
    s0: float = 0.15
    s_d: float = 0.1
    v0: float = 0.5
    h0: float = 0.55
    h_A: float = 0.1
    steps: int = 6


@dataclass
class Phase:
    """One phase of the timeline (spec/02 §2.6, §2.7)."""

    name: str
    kind: str  # "SS" or "DS"
    start: float
    duration: float
    standing: str  # the leg under constraints (c)
    hip_start: float  # X: x_H at t* = 0
    footprints: dict  # ankle x of each leg on the ground at the phase start
    stop: bool = False  # the last SS (the stop step)
    first: bool = False  # SS0 (the first step)
    lambda_b0: np.ndarray = field(default=None)  # DS only: Eq. (19)'s λ_b0


def first_step(t, s0, T0):
    """x_first and its two derivatives (spec/02 §2.6, u = t/T0)."""
    u = t / T0
    return (s0 * (2 * u**3 - u**4), s0 / T0 * (6 * u**2 - 4 * u**3),
            12 * s0 / T0**2 * u * (1 - u))


class Walk:
    """The default walk's layout and the sample of any instant of it."""

    def __init__(self, model=None, gait=None):
        self.model = model or Model()
        self.gait = gait or Gait()
        self.phases = self._layout()
        # λ_b0 of each DS (spec/03 §3.6): λ_c at the end of the preceding SS phase.
        for before, phase in zip(self.phases, self.phases[1:]):
            if phase.kind == "DS":
                *_, lam = self.sample_in(before, before.duration)
                phase.lambda_b0 = lam[[0, 1, 2]] if before.standing == "R" else lam[[3, 4, 5]]

    # ----- the program of motion (spec/02) -----

    def _layout(self):
        g = self.gait
        T0, Td, Ts = 2 * g.s0 / g.v0, g.s_d / g.v0, (g.s - g.s_d) / g.v0
        self.T0, self.Td, self.Ts = T0, Td, Ts
        K = g.steps
        # Start pose: L (s - s_d)/2 ahead of the hip, R s behind L (spec/02 §2.6).
        feet = {"L": (g.s - g.s_d) / 2, "R": (g.s - g.s_d) / 2 - g.s}
        phases, t, hip = [], 0.0, 0.0
        for k in range(K):
            if k > 0:  # DS_k: the leg that just landed stands, hip at v0
                standing = "L" if k % 2 == 0 else "R"
                phases.append(Phase(f"DS{k}", "DS", t, Td, standing, hip, dict(feet)))
                t, hip = t + Td, hip + g.v0 * Td
            standing = "L" if k % 2 == 0 else "R"
            stop, first = k == K - 1, k == 0
            T = T0 if (stop or first) else Ts
            phases.append(Phase(f"SS{k}", "SS", t, T, standing, hip, dict(feet), stop, first))
            t += T
            hip += g.s0 if (stop or first) else g.v0 * Ts
            feet[OTHER[standing]] += 2 * g.s  # each swing moves its ankle by 2s (§2.7)
        self.end = t
        return phases

    def phase_named(self, name):
        return next(p for p in self.phases if p.name == name)

    def phase_at(self, t):
        """The phase of t (a switch instant goes to the phase it starts: the right limit)."""
        for phase in self.phases:
            if t < phase.start + phase.duration:
                return phase
        return self.phases[-1]

    def hip(self, phase, ts):
        """x_Hn, ẋ_Hn, ẍ_Hn at local time ts (spec/02 §2.6)."""
        g = self.gait
        if phase.first:
            x, v, a = first_step(ts, g.s0, self.T0)
            return phase.hip_start + x, v, a
        if phase.stop:
            x, v, a = first_step(self.T0 - ts, g.s0, self.T0)
            return phase.hip_start + g.s0 - x, v, -a
        return phase.hip_start + g.v0 * ts, g.v0, 0.0

    def ankle(self, phase, leg, ts):
        """Ankle position, velocity, acceleration of `leg` (footprint, or the swing §2.8)."""
        x_lift = phase.footprints[leg]
        if phase.kind == "DS" or leg == phase.standing:
            return np.array([x_lift, 0.0]), np.zeros(2), np.zeros(2)
        g, T = self.gait, phase.duration
        sg = ts / T
        x = x_lift + 2 * g.s * (10 * sg**3 - 15 * sg**4 + 6 * sg**5)
        xd = 60 * g.s / T * sg**2 * (1 - sg) ** 2
        xdd = 120 * g.s / T**2 * sg * (1 - sg) * (1 - 2 * sg)
        y = 64 * g.h_A * sg**3 * (1 - sg) ** 3
        yd = 192 * g.h_A / T * sg**2 * (1 - sg) ** 2 * (1 - 2 * sg)
        ydd = 384 * g.h_A / T**2 * sg * (1 - sg) * (1 - 5 * sg + 5 * sg**2)
        return np.array([x, y]), np.array([xd, yd]), np.array([xdd, ydd])

    def state(self, phase, ts):
        """y_n, ẏ_n, ÿ_n: inverse kinematics (§2.5) and Eq. (8) per leg (§2.4)."""
        mo, g = self.model, self.gait
        l1, l2 = mo.l1, mo.l2
        xh, xhd, xhdd = self.hip(phase, ts)
        H, Hd, Hdd = np.array([xh, g.h0]), np.array([xhd, 0.0]), np.array([xhdd, 0.0])
        y, yd, ydd = np.zeros(9), np.zeros(9), np.zeros(9)
        y[0:2], yd[0:2], ydd[0:2] = H, Hd, Hdd
        for leg in ("R", "L"):
            A, Ad, Add = self.ankle(phase, leg, ts)
            d = A - H
            r = hypot(d[0], d[1])
            alpha = atan2(d[0], -d[1])
            beta = acos((l1**2 + r**2 - l2**2) / (2 * l1 * r))
            gamma = acos((l2**2 + r**2 - l1**2) / (2 * l2 * r))
            th1, th2 = alpha + beta, alpha - gamma  # knee forward
            G = np.array([[l1 * cos(th1), l2 * cos(th2)], [l1 * sin(th1), l2 * sin(th2)]])
            w = np.linalg.solve(G, Ad - Hd)
            rhs = Add - Hdd + np.array([
                l1 * sin(th1) * w[0] ** 2 + l2 * sin(th2) * w[1] ** 2,
                -l1 * cos(th1) * w[0] ** 2 - l2 * cos(th2) * w[1] ** 2])
            wd = np.linalg.solve(G, rhs)
            j = LEG_COLUMN[leg]
            y[j:j + 3] = [th1, th2, pi / 2]
            yd[j:j + 3] = [w[0], w[1], 0.0]
            ydd[j:j + 3] = [wd[0], wd[1], 0.0]
        return y, yd, ydd

    # ----- the model (spec/01) -----

    def mass_matrix(self, y):
        """M(y) of Eq. (1), spec/01 §1.4."""
        mo = self.model
        mu1, mu2, mu3, muT, m = mo.derived()
        M = np.zeros((9, 9))
        M[0, 0] = M[1, 1] = m
        thT = y[8]
        M[0, 8] = M[8, 0] = muT * cos(thT)
        M[1, 8] = M[8, 1] = -muT * sin(thT)
        M[8, 8] = mo.JT
        for j in (2, 5):
            t1, t2, t3 = y[j], y[j + 1], y[j + 2]
            for k, (mu, th) in enumerate([(mu1, t1), (mu2, t2), (mu3, t3)]):
                M[0, j + k] = M[j + k, 0] = mu * cos(th)
                M[1, j + k] = M[j + k, 1] = mu * sin(th)
            block = np.array([
                [mo.J1 + (mo.m2 + mo.m3) * mo.l1**2, mu2 * mo.l1 * cos(t2 - t1), mu3 * mo.l1 * cos(t3 - t1)],
                [mu2 * mo.l1 * cos(t2 - t1), mo.J2 + mo.m3 * mo.l2**2, mu3 * mo.l2 * cos(t3 - t2)],
                [mu3 * mo.l1 * cos(t3 - t1), mu3 * mo.l2 * cos(t3 - t2), mo.J3]])
            M[j:j + 3, j:j + 3] = block
        return M

    def bias(self, y, yd):
        """h(ẏ, y) of Eq. (1), spec/01 §1.5 (the derived h, errata E1/E2)."""
        mo = self.model
        mu1, mu2, mu3, muT, m = mo.derived()
        g, l1, l2 = mo.g, mo.l1, mo.l2
        thT, wT = y[8], yd[8]
        h = np.zeros(9)
        h[0] = muT * wT**2 * sin(thT)
        h[1] = muT * wT**2 * cos(thT) - m * g
        for j in (2, 5):
            t1, t2, t3 = y[j:j + 3]
            w1, w2, w3 = yd[j:j + 3]
            for mu, th, w in [(mu1, t1, w1), (mu2, t2, w2), (mu3, t3, w3)]:
                h[0] += mu * w**2 * sin(th)
                h[1] -= mu * w**2 * cos(th)
            h[j] = mu2 * l1 * w2**2 * sin(t2 - t1) + mu3 * l1 * w3**2 * sin(t3 - t1) - g * mu1 * sin(t1)
            h[j + 1] = -mu2 * l1 * w1**2 * sin(t2 - t1) + mu3 * l2 * w3**2 * sin(t3 - t2) - g * mu2 * sin(t2)
            h[j + 2] = -mu3 * l1 * w1**2 * sin(t3 - t1) - mu3 * l2 * w2**2 * sin(t3 - t2) - g * mu3 * sin(t3)
        h[8] = g * muT * sin(thT)
        return h

    @staticmethod
    def input_matrix():
        """B of Eq. (1), spec/01 §1.6: rows τ_R1..τ_L3, columns in the order of y."""
        B = np.zeros((6, 9))
        for row, j in [(0, 2), (3, 5)]:
            B[row, j] = B[row, 8] = 1.0  # hip: +1 on θ_i1 and on θ_T (clockwise trunk)
            B[row + 1, j], B[row + 1, j + 1] = -1.0, 1.0  # knee
            B[row + 2, j + 1], B[row + 2, j + 2] = -1.0, 1.0  # ankle
        return B

    def leg_jacobian(self, y, leg):
        """C_i = ∂φ_i/∂y (3×9), spec/02 §2.2."""
        l1, l2 = self.model.l1, self.model.l2
        j = LEG_COLUMN[leg]
        C = np.zeros((3, 9))
        C[0, 0] = C[1, 1] = 1.0
        C[0, j], C[0, j + 1] = l1 * cos(y[j]), l2 * cos(y[j + 1])
        C[1, j], C[1, j + 1] = l1 * sin(y[j]), l2 * sin(y[j + 1])
        C[2, j + 2] = 1.0
        return C

    def leg_c0(self, y, yd, leg):
        """c_c0 (= Ċẏ of a leg on the ground; spec/02 §2.4, errata E9)."""
        l1, l2 = self.model.l1, self.model.l2
        j = LEG_COLUMN[leg]
        t1, t2, w1, w2 = y[j], y[j + 1], yd[j], yd[j + 1]
        return np.array([-l1 * sin(t1) * w1**2 - l2 * sin(t2) * w2**2,
                         l1 * cos(t1) * w1**2 + l2 * cos(t2) * w2**2, 0.0])

    def complement(self, y, leg):
        """D_c (6×9) of Eq. (17) for standing leg `leg`, spec/02 §2.3."""
        l1, l2 = self.model.l1, self.model.l2
        c, o = LEG_COLUMN[leg], LEG_COLUMN[OTHER[leg]]
        D = np.zeros((6, 9))
        D[0, 0], D[0, 1], D[0, c] = -l1 * cos(y[c]), -l1 * sin(y[c]), 1.0
        D[1, 0], D[1, 1], D[1, c + 1] = -l2 * cos(y[c + 1]), -l2 * sin(y[c + 1]), 1.0
        D[2, o], D[3, o + 1], D[4, o + 2], D[5, 8] = 1.0, 1.0, 1.0, 1.0
        return D

    # ----- inverse dynamics (spec/03) -----

    def sample_in(self, phase, ts):
        """(y, ẏ, ÿ, τ, λ) at local time ts of `phase`; λ = [F_Rx, F_Ry, M_R, F_Lx, F_Ly, M_L]."""
        y, yd, ydd = self.state(phase, ts)
        M = self.mass_matrix(y)
        h = self.bias(y, yd)
        B = self.input_matrix()
        c, b = phase.standing, OTHER[phase.standing]
        Cc, Cb = self.leg_jacobian(y, c), self.leg_jacobian(y, b)
        if phase.kind == "DS":  # Eq. (19)
            lam_b = phase.lambda_b0 / 2 * (1 + cos(pi * (ts / phase.duration)))
        else:
            lam_b = np.zeros(3)
        # Eq. (9): τ = (D_c Bᵀ)⁻¹ D_c (M ÿ − h − C_bᵀ λ_b)
        D = self.complement(y, c)
        tau = np.linalg.solve(D @ B.T, D @ (M @ ydd - h - Cb.T @ lam_b))
        # Eq. (6): λ_c = −(C_c M⁻¹ C_cᵀ)⁻¹ [c_c0 + C_c M⁻¹ (h + Bᵀτ + C_bᵀλ_b)]
        Minv_CcT = np.linalg.solve(M, Cc.T)
        Minv_f = np.linalg.solve(M, h + B.T @ tau + Cb.T @ lam_b)
        lam_c = -np.linalg.solve(Cc @ Minv_CcT, self.leg_c0(y, yd, c) + Cc @ Minv_f)
        lam = np.zeros(6)
        if c == "R":
            lam[0:3], lam[3:6] = lam_c, lam_b
        else:
            lam[3:6], lam[0:3] = lam_c, lam_b
        return y, yd, ydd, tau, lam

    def sample(self, t, phase_name=None):
        """The sample at walk time t; `phase_name` picks the side of a switch (the CSV's
        `phase`), else the phase that t lies in (a switch instant: the new phase)."""
        phase = self.phase_named(phase_name) if phase_name else self.phase_at(t)
        ts = min(max(t - phase.start, 0.0), phase.duration)
        return self.sample_in(phase, ts)
