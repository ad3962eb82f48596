"""Peer tests (spec/07-interoperability.md §7.6): the exported URDF in Pinocchio and MJCF in
MuJoCo against the crate's own M, h (`impactless dynamics`) and walk (`impactless walk
--coordinates joint`). The peers are imported at module level: a missing one fails the run.
"""

import re

import mujoco
import numpy as np
import pytest

from peers import (ANKLES, COORDS, JOINTS, P, P_INV, MuJoCo, Pinocchio, config_with,
                   numeric, read_csv)

G = 9.81  # the default config's g
# M and h: the peers and the crate each round a few dozen products of O(1) values, and the
# map P⁻ᵀ M P⁻¹ adds sums of up to nine terms; 1e-12 relative leaves ~1000 ulps for that
# and fails on any parameter or sign error (those are ≥ 1e-4 relative, see the m1 test).
TOL_MATRICES = 1e-12
# Replay: the walk's τ comes through Eqs. (8), (9), (6) with condition numbers up to ~1e3;
# the contract is agreement within 1e-9 of each torque's peak.
TOL_REPLAY = 1e-9

STATE_NAMES = COORDS + ["d_" + c for c in COORDS]


def random_states(rng, count):
    """States y, ẏ anywhere (M and h are defined for every y): angles over a full turn."""
    y = np.column_stack([
        rng.uniform(-1.0, 1.0, count), rng.uniform(0.2, 0.8, count),
        rng.uniform(-np.pi, np.pi, (count, 6)), rng.uniform(-0.6, 0.6, count),
    ])
    yd = rng.uniform(-3.0, 3.0, (count, 9))
    return y, yd


def crate_dynamics(run, tmp_path, y, yd, config=None):
    """The crate's M(y) and h(ẏ, y) at the states, through `impactless dynamics`."""
    states = tmp_path / "states.csv"
    lines = [",".join(STATE_NAMES)]
    lines += [",".join(repr(float(x)) for x in np.concatenate([a, b])) for a, b in zip(y, yd)]
    states.write_text("\n".join(lines) + "\n")
    args = ["dynamics", "--states", states] + (["--config", config] if config else [])
    text = run(*args)
    header, rows = read_csv(text)
    assert header[:18] == STATE_NAMES
    m_cols = [header.index(f"M_{i}_{j}") for i in range(9) for j in range(9)]
    h_cols = [header.index(f"h_{i}") for i in range(9)]
    ms = np.array([[float(r[c]) for c in m_cols] for r in rows]).reshape(-1, 9, 9)
    hs = np.array([[float(r[c]) for c in h_cols] for r in rows])
    # The states came back as sent (the CSV is read, not assumed).
    np.testing.assert_array_equal(numeric(text, STATE_NAMES), np.hstack([y, yd]))
    return ms, hs


def matrix_errors(peer, ms, hs, y, yd):
    """Worst relative differences of M_q = P⁻ᵀ M P⁻¹ and of the bias −P⁻ᵀ h (§7.4)."""
    worst_m = worst_h = 0.0
    for m_y, h_y, yy, yyd in zip(ms, hs, y, yd):
        m_q = P_INV.T @ m_y @ P_INV
        bias_q = -(P_INV.T @ h_y)
        m_peer, bias_peer = peer.mass_and_bias(P @ yy, P @ yyd)
        worst_m = max(worst_m, np.abs(m_peer - m_q).max() / np.abs(m_q).max())
        worst_h = max(worst_h, np.abs(bias_peer - bias_q).max() / np.abs(bias_q).max())
    return worst_m, worst_h


@pytest.fixture(scope="module")
def files(run):
    return run("export", "--format", "urdf"), run("export", "--format", "mjcf")


@pytest.fixture(scope="module")
def peers(files):
    urdf, mjcf = files
    return {"pinocchio": Pinocchio(urdf, G), "mujoco": MuJoCo(mjcf)}


def test_both_files_load_with_the_configs_exact_decimals_and_no_collision(files, peers):
    urdf, mjcf = files
    pin_model, mj_model = peers["pinocchio"].model, peers["mujoco"].model
    # Total mass 2 (m1 + m2 + m3) + m_T = 30.9 kg, in both (no geometry adds any); a sum of
    # seven to twelve f64 decimals: 1e-12 is ~300 ulps of 30.9, a lost foot is 0.5.
    assert abs(sum(i.mass for i in pin_model.inertias) - 30.9) < 1e-12
    assert abs(mj_model.body_mass.sum() - 30.9) < 1e-12
    # The exact decimals: masses as in Table 1, J_c = J − m c² (0.08 − 5.3·0.07² = 0.05403).
    assert '<mass value="5.3"/>' in urdf and 'ixx="0.05403"' in urdf
    assert 'mass="14.8" diaginertia="0.308 0.308 0.308"' in mjcf
    assert "<collision" not in urdf
    assert (mj_model.geom_contype == 0).all() and (mj_model.geom_conaffinity == 0).all()
    for _, frame in ANKLES:
        assert f'name="{frame}"' in urdf and f'name="{frame}"' in mjcf


@pytest.mark.parametrize("peer_name", ["pinocchio", "mujoco"])
def test_mass_matrix_and_bias_at_random_states(run, tmp_path, peers, peer_name):
    y, yd = random_states(np.random.default_rng(13), 64)
    ms, hs = crate_dynamics(run, tmp_path, y, yd)
    worst_m, worst_h = matrix_errors(peers[peer_name], ms, hs, y, yd)
    print(f"\n{peer_name}: M relative {worst_m:.2e}, bias relative {worst_h:.2e} (64 states)")
    assert worst_m <= TOL_MATRICES and worst_h <= TOL_MATRICES


def test_joint_csv_is_the_spec_map_of_the_absolute_csv(run):
    absolute, joint = run("walk"), run("walk", "--coordinates", "joint")
    groups = [("", "q_"), ("d_", "v_"), ("dd_", "a_")]
    for ypre, qpre in groups:
        y = numeric(absolute, [ypre + c for c in COORDS])
        q = numeric(joint, [qpre + j for j in JOINTS])
        # Each q is one sum or difference of two y values, in the same f64 rounding.
        np.testing.assert_array_equal(q, y @ P.T)
    tau = numeric(absolute, ["tau_R1", "tau_R2", "tau_R3", "tau_L1", "tau_L2", "tau_L3"])
    np.testing.assert_array_equal(numeric(joint, ["tau_" + j for j in JOINTS[3:]]), tau)
    np.testing.assert_array_equal(numeric(joint, ["tau_" + j for j in JOINTS[:3]]), 0.0 * tau[:, :3])
    lam = numeric(absolute, ["F_Rx", "F_Ry", "M_R", "F_Lx", "F_Ly", "M_L"])
    wrench = numeric(joint, ["fx_R_ankle", "fz_R_ankle", "my_R_ankle",
                             "fx_L_ankle", "fz_L_ankle", "my_L_ankle"])
    np.testing.assert_array_equal(wrench, lam * np.array([1, 1, -1, 1, 1, -1]))
    assert len(read_csv(joint)[1]) == 351


def replay(peer, text):
    """Worst |τ_peer − τ_csv| over the walk, relative to each joint's peak |τ|."""
    q = numeric(text, ["q_" + j for j in JOINTS])
    v = numeric(text, ["v_" + j for j in JOINTS])
    a = numeric(text, ["a_" + j for j in JOINTS])
    tau = numeric(text, ["tau_" + j for j in JOINTS])
    w = numeric(text, ["fx_R_ankle", "fz_R_ankle", "my_R_ankle",
                       "fx_L_ankle", "fz_L_ankle", "my_L_ankle"]).reshape(-1, 2, 3)
    got = np.array([peer.inverse(*row) for row in zip(q, v, a, w)])
    peak = np.abs(tau).max(axis=0)
    err = np.abs(got - tau).max(axis=0)
    # The base rows carry no torque: their residual is relative to the largest joint peak.
    scale = np.where(peak > 0, peak, peak.max())
    return (err / scale).max(), err.max()


@pytest.mark.parametrize("peer_name", ["pinocchio", "mujoco"])
def test_replay_of_the_default_walk_gives_back_its_torques(run, peers, peer_name):
    worst, absolute = replay(peers[peer_name], run("walk", "--coordinates", "joint"))
    print(f"\n{peer_name}: replay τ within {worst:.2e} of peak ({absolute:.2e} N·m)")
    assert worst <= TOL_REPLAY


def test_ankle_frames_are_at_the_crates_ankles(run, peers):
    """The wrench point: Pinocchio's ankle frames and MuJoCo's sites where the walk's
    standing ankle is (y_A = 0 on the ground, spec/02-program-of-motion.md §2.1)."""
    text = run("walk", "--coordinates", "joint")
    header, rows = read_csv(text)
    q = numeric(text, ["q_" + j for j in JOINTS])
    pin_peer, mj_peer = peers["pinocchio"], peers["mujoco"]
    for row, qq in zip(rows[::25], q[::25]):
        leg = row[header.index("standing_leg")]
        k = 0 if leg == "R" else 1
        a_pin = pin_peer.ankle_positions(qq)[k]
        mj_peer._set(qq, np.zeros(9))
        mujoco.mj_kinematics(mj_peer.model, mj_peer.data)
        a_mj = mj_peer.data.site_xpos[mj_peer.site[k]]
        # Forward kinematics of a 0.65 m leg in f64: 1e-12 m is ~1000 ulps.
        assert abs(a_pin[2]) < 1e-12 and abs(a_pin[1]) < 1e-12
        np.testing.assert_allclose(a_mj, a_pin, rtol=0, atol=1e-12)


def changed_config(run, tmp_path, m1):
    text = run("config", "--default")
    changed, count = re.subn(r"(?m)^m1 = 5\.3\b", f"m1 = {m1}", text)
    assert count == 1, "the default config has one `m1 = 5.3` line"
    path = tmp_path / "m1.toml"
    path.write_text(changed)
    return path


@pytest.mark.parametrize("peer_name", ["pinocchio", "mujoco"])
def test_a_model_change_is_carried_by_the_export_and_the_crate(run, tmp_path, peers, peer_name):
    config = changed_config(run, tmp_path, "5.31")
    urdf = run("export", "--format", "urdf", "--config", config)
    mjcf = run("export", "--format", "mjcf", "--config", config)
    # 0.08 − 5.31·0.07² = 0.053981.
    assert '<mass value="5.31"/>' in urdf and 'ixx="0.053981"' in urdf
    assert 'mass="5.31" diaginertia="0.053981 0.053981 0.053981"' in mjcf
    changed = Pinocchio(urdf, G) if peer_name == "pinocchio" else MuJoCo(mjcf)
    y, yd = random_states(np.random.default_rng(531), 32)
    ms, hs = crate_dynamics(run, tmp_path, y, yd, config)
    worst_m, worst_h = matrix_errors(changed, ms, hs, y, yd)
    # Both sides of the threshold: the unchanged export is far off the changed crate.
    stale_m, stale_h = matrix_errors(peers[peer_name], ms, hs, y, yd)
    worst, _ = replay(changed, run("walk", "--coordinates", "joint", "--config", config))
    stale, _ = replay(peers[peer_name], run("walk", "--coordinates", "joint", "--config", config))
    print(f"\n{peer_name} m1 = 5.31: M {worst_m:.2e}, bias {worst_h:.2e}, replay {worst:.2e}; "
          f"unchanged export: M {stale_m:.2e}, bias {stale_h:.2e}, replay {stale:.2e}")
    assert worst_m <= TOL_MATRICES and worst_h <= TOL_MATRICES and worst <= TOL_REPLAY
    assert stale_m > 1e-4 and stale_h > 1e-4 and stale > 1e-4


def odd_config(run, tmp_path, key, value):
    return config_with(run, tmp_path, key, value)


# Odd models validation accepts: a centre of mass on its joint (a link drawn to zero length,
# which MuJoCo refused as a capsule: "fromto points too close in geom").
ODD_MODELS = [("cT", "0"), ("c3", "0"), ("c1", "0"), ("c2", "0")]


@pytest.mark.parametrize("key,value", ODD_MODELS)
def test_odd_models_load_in_both_peers_and_agree_with_the_crate(run, tmp_path, key, value):
    config = odd_config(run, tmp_path, key, value)
    urdf = run("export", "--format", "urdf", "--config", config)
    mjcf = run("export", "--format", "mjcf", "--config", config)
    y, yd = random_states(np.random.default_rng(7), 8)
    ms, hs = crate_dynamics(run, tmp_path, y, yd, config)
    for peer in (Pinocchio(urdf, G), MuJoCo(mjcf)):
        worst_m, worst_h = matrix_errors(peer, ms, hs, y, yd)
        assert worst_m <= TOL_MATRICES and worst_h <= TOL_MATRICES, (key, value, worst_m, worst_h)


def test_the_contact_mjcf_keeps_m_and_h_and_touches_only_the_ground(run, tmp_path):
    """`export --format mjcf --contact` (spec/07 §7.8): the same M and bias as the crate at
    the same tolerance (the heel and toe spheres and the plane add no mass), the contact
    parameters as documented, and only sole–ground pairs can collide."""
    text = run("export", "--format", "mjcf", "--contact")
    peer = MuJoCo(text)
    y, yd = random_states(np.random.default_rng(13), 64)
    ms, hs = crate_dynamics(run, tmp_path, y, yd)
    worst_m, worst_h = matrix_errors(peer, ms, hs, y, yd)
    print(f"\nmujoco --contact: M relative {worst_m:.2e}, bias relative {worst_h:.2e} (64 states)")
    assert worst_m <= TOL_MATRICES and worst_h <= TOL_MATRICES
    m = peer.model
    assert abs(m.body_mass.sum() - 30.9) < 1e-12  # as in the file without contact
    assert m.opt.timestep == 0.0005 and m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    soles = {f"{leg}_{end}" for leg in "RL" for end in ("heel", "toe")}
    for g in range(m.ngeom):
        name = m.geom(g).name
        if name in soles:
            assert (m.geom_contype[g], m.geom_conaffinity[g]) == (1, 0)
            np.testing.assert_array_equal(m.geom_solref[g], [0.001, 1.0])
            assert m.geom_friction[g][0] == 0.8
        elif name == "ground":
            assert (m.geom_contype[g], m.geom_conaffinity[g]) == (0, 1)
        else:
            assert (m.geom_contype[g], m.geom_conaffinity[g]) == (0, 0), name
    # The sole's ends where [foot] says (left out: heel 0.05, toe 0.15), on the ankle's level,
    # with the foot flat: the nominal start pose.
    q0 = numeric(run("walk", "--coordinates", "joint", "--steps", 2), ["q_" + j for j in JOINTS])[0]
    peer._set(q0, np.zeros(9))
    mujoco.mj_kinematics(m, peer.data)
    for leg, k in (("R", 0), ("L", 1)):
        ankle = peer.data.site_xpos[peer.site[k]]
        r = 0.005
        for end, dx in (("heel", -0.05), ("toe", 0.15)):
            centre = peer.data.geom_xpos[m.geom(f"{leg}_{end}").id]
            # Forward kinematics of a 0.65 m leg in f64: 1e-12 m is ~1000 ulps.
            np.testing.assert_allclose(centre - [dx, 0.0, r], ankle, rtol=0, atol=1e-12)
    # [foot] and [ground] are read: a config with other values carries them.
    cfg = odd_config(run, tmp_path, "mu", "0.6")
    text = run("export", "--format", "mjcf", "--contact", "--config", cfg)
    assert 'friction="0.6 0 0"' in text and 'friction="0.8 0 0"' not in text
