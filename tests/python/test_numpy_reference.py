"""The NumPy reference sample (tests/python/numpy_reference.py, written from spec/ only) against
the crate's walk CSV: y, ẏ, ÿ, τ (Eq. 9) and λ (Eqs. 6, 19) at 50 instants across every phase
of the default walk and of a faster gait, and at the cross-check values of spec/03 §3.12.
"""

import numpy as np
import pytest

from numpy_reference import COORDS, REACTIONS, TAUS, Gait, Model, Walk
from peers import read_csv
from test_peers import crate_dynamics, random_states

EPS = np.finfo(float).eps
COLUMNS = COORDS + ["d_" + c for c in COORDS] + ["dd_" + c for c in COORDS] + TAUS + REACTIONS
INSTANTS = 50


def instants(rows):
    """50 rows: the first and last row of every phase (both sides of each switch, t = 0, t_end),
    the rest evenly spaced through the walk."""
    phases = [r[1] for r in rows]
    ends = {i for i, p in enumerate(phases) if i == 0 or phases[i - 1] != p}
    ends |= {i for i, p in enumerate(phases) if i == len(rows) - 1 or phases[i + 1] != p}
    others = [i for i in range(len(rows)) if i not in ends]
    pick = np.linspace(0, len(others) - 1, INSTANTS - len(ends)).round().astype(int)
    chosen = sorted(ends | {others[k] for k in pick})
    assert len(chosen) == INSTANTS and set(phases) == {phases[i] for i in chosen}
    return chosen


def compare(text, walk):
    """Worst |reference − CSV| / (column peak) per column at the 50 instants, and the tolerance:
    the largest κ₂ of the solves (M's, over the instants) times ε."""
    header, rows = read_csv(text)
    idx = [header.index(n) for n in COLUMNS]
    csv = np.array([[float(r[i]) for i in idx] for r in rows])
    peak = np.abs(csv).max(axis=0)
    peak[peak == 0] = 1.0  # y_H's rates, th_T, the foot rates: exact zeros on both sides
    worst, kappa = np.zeros(len(COLUMNS)), 1.0
    for i in instants(rows):
        t, phase = float(rows[i][0]), rows[i][1]
        y, yd, ydd, tau, lam = walk.sample(t, phase)
        ref = np.concatenate([y, yd, ydd, tau, lam])
        worst = np.maximum(worst, np.abs(ref - csv[i]) / peak)
        M = walk.mass_matrix(y)
        cc = walk.leg_jacobian(y, walk.phase_named(phase).standing)
        kappa = max(kappa, np.linalg.cond(M), np.linalg.cond(cc @ np.linalg.solve(M, cc.T)))
    return dict(zip(COLUMNS, worst)), kappa * EPS


def assert_agrees(worst, tol):
    print(f"\nNumPy reference: worst {max(worst.values()):.2e} of a column's peak (tolerance {tol:.2e})")
    bad = {n: e for n, e in worst.items() if not e <= tol}
    assert not bad, f"columns beyond {tol:.2e} of their peak: {bad}"


@pytest.fixture(scope="module")
def faster_config(tmp_path_factory):
    path = tmp_path_factory.mktemp("numpy") / "v06.toml"
    path.write_text("[gait]\nv0 = 0.6\n")
    return path


# Tolerance: both sides round the same O(1)-conditioned formulas (IK, 2×2 solves) and then Eq. (9)
# (D_cBᵀ unimodular, no loss) and Eq. (6) through M (κ₂ ≤ 5.6e3 on the walk) and C_cM⁻¹C_cᵀ
# (κ₂ ≤ 7.7e2): a difference of κ·ε of each column's peak (1.2e-12) is rounding, more is a formula.
def test_default_walk_agrees_at_fifty_instants_of_every_phase(run):
    worst, tol = compare(run("walk"), Walk())
    assert tol < 1e-11  # the tolerance stays a rounding bound (κ ≤ 4.5e4)
    assert_agrees(worst, tol)


def test_faster_gait_agrees_at_fifty_instants_of_every_phase(run, faster_config):
    walk = Walk(gait=Gait(v0=0.6))
    assert walk.T0 == pytest.approx(0.5) and walk.Td == pytest.approx(1 / 6)
    worst, tol = compare(run("walk", "--config", faster_config), walk)
    assert_agrees(worst, tol)


def test_a_wrong_parameter_is_seen_beyond_the_tolerance(run):
    """The other side of the threshold: the foot's CoM 1e-6 relative off (c3 = 0.05000005)
    moves τ and λ by ~1e-8 of their peaks, four orders beyond κ·ε, and the check fails."""
    worst, tol = compare(run("walk"), Walk(model=Model(c3=0.05 * (1 + 1e-6))))
    assert max(worst[n] for n in TAUS + REACTIONS) > 100 * tol
    with pytest.raises(AssertionError):
        assert_agrees(worst, tol)


# Both sides round a few dozen products of O(1) values per entry: 1e-12 relative is ~1000 ulps and
# fails on any term or sign error (≥ 1e-4 relative at these states, as in test_peers.py).
TOL_MATRICES = 1e-12


def test_mass_matrix_and_bias_at_random_states(run, tmp_path):
    """M and h anywhere, not only on the walk: there θ_T = 0, θ̇_i3 = θ̈_i3 = 0 hide the terms they
    multiply (M's sin θ_T, h's θ̇_i3², the M_ii entries of column θ_i3) from the comparison above."""
    y, yd = random_states(np.random.default_rng(29), 64)
    ms, hs = crate_dynamics(run, tmp_path, y, yd)
    walk = Walk()
    worst_m = max(np.abs(walk.mass_matrix(a) - m).max() / np.abs(m).max() for a, m in zip(y, ms))
    worst_h = max(np.abs(walk.bias(a, b) - h).max() / np.abs(h).max() for a, b, h in zip(y, yd, hs))
    print(f"\nNumPy reference: M relative {worst_m:.2e}, h relative {worst_h:.2e} (64 states)")
    assert worst_m <= TOL_MATRICES and worst_h <= TOL_MATRICES, (worst_m, worst_h)


# spec/03 §3.12 prints 10–13 significant digits of an independent 40–50-digit implementation:
# 1e-9 of each vector's largest entry is within those digits and far above f64 rounding (1e-13).
CROSS_CHECK = 1e-9


def test_spec_cross_check_values():
    walk = Walk()
    _, _, _, tau, lam = walk.sample(0.0, "SS0")
    scale = np.abs(tau).max()
    np.testing.assert_allclose(tau, [-0.636042945669, -3.09768453088, 0.24525, 0.636042945669,
                                     53.5482023237, 17.2947732003], rtol=0, atol=CROSS_CHECK * scale)
    np.testing.assert_allclose(lam, [0, 0, 0, 0, 303.129, -17.0495232003],
                               rtol=0, atol=CROSS_CHECK * 303.129)
    for phase in walk.phases:
        if phase.kind == "DS":  # λ_b0: λ_c at the end of every SS but the last
            np.testing.assert_allclose(phase.lambda_b0, [-2.602540397081, 302.2193033811,
                                                         34.06853682597], rtol=0,
                                       atol=CROSS_CHECK * 303.129)
    _, _, _, tau, lam = walk.sample(walk.end, "SS5")
    np.testing.assert_allclose(tau, [-8.238846718965, 26.96042242576, -33.26081980434,
                                     8.238846718965, -0.3991868174646, 0.24525],
                               rtol=0, atol=CROSS_CHECK * 33.3)
    np.testing.assert_allclose(lam, [0, 303.129, 33.50606980434, 0, 0, 0],
                               rtol=0, atol=CROSS_CHECK * 303.129)
