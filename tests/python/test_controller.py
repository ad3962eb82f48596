"""The controller as a Python object (`impactless.Controller`, spec/07-interoperability.md
§7.7) against the crate's own closed loop: fed the states and reactions of an
`impactless simulate` run, it returns the torques that run applied. An independent path: the
closed loop computes τ inside its RK4 stages with the exact force loop; here the same state is
read back from the run's columns and handed to the object one row at a time, as MuJoCo does."""

import subprocess
import time

import impactless
import numpy as np
import pytest

from peers import COORDS, JOINTS, P, config_with

TORQUES = ["tau_R1", "tau_R2", "tau_R3", "tau_L1", "tau_L2", "tau_L3"]
# The closed loop and the object evaluate the same sums in a different order (the exact
# force loop adds G_f K_f λ_b last; the object forms K_f Δλ_b + K_f0 z first) and read t* as
# t − start in f64 instead of one rounding of a rational: a few ulps of terms up to ~10³ N·m,
# ~1e-13 N·m. 1e-9 of the peak torque leaves 4 orders for that; a state off by 1e-7 m
# moves τ by ~1e-3 N·m (checked below, the other side of the threshold).
TOL = 1e-9


def replay(ctrl, cols, coordinates, shift=0.0):
    """τ of the object at every row of the run but the left-limit rows of a switch (a call at
    a switch is in the new phase), and the closed loop's τ there; y_H shifted by `shift`."""
    t = cols["t"]
    y = np.column_stack([cols[c] for c in COORDS])
    yd = np.column_stack([cols["d_" + c] for c in COORDS])
    y[:, 1] += shift
    got, want, phi = [], [], []
    for i in range(len(t)):
        if i + 1 < len(t) and t[i + 1] == t[i]:
            continue  # left limit of a switch: the old phase's row
        managed = "L" if cols["standing_leg"][i] == "R" else "R"
        lam = np.array([cols[f"F_{managed}x"][i], cols[f"F_{managed}y"][i], cols[f"M_{managed}"][i]])
        if coordinates == "joint":
            q, v, w = P @ y[i], P @ yd[i], lam * np.array([1.0, 1.0, -1.0])
        else:
            q, v, w = y[i], yd[i], lam
        got.append(ctrl.torque(t[i], q, v, w))
        phi.append((ctrl.last()["phi_star_max"], cols["phi_star"][i]))
        want.append([cols[n][i] for n in TORQUES])
    return np.array(got), np.array(want), np.array(phi)


@pytest.mark.parametrize("coordinates", ["absolute", "joint"])
def test_the_object_gives_the_closed_loops_torques(run, tmp_path, coordinates):
    # K_f0 = 0: the force integral, which the closed loop integrates by RK4 inside its steps
    # and the object by its samples, drops out; everything else of Eq. (11) is compared.
    config = config_with(run, tmp_path, "K_f0", "0")
    cols = impactless.simulate(scenario="offset", config=config)["columns"]
    ctrl = impactless.Controller(config=config, coordinates=coordinates)
    got, want, phi = replay(ctrl, cols, coordinates)
    peak = np.abs(want).max()
    err = np.abs(got - want).max()
    print(f"\n{coordinates}: |τ_object − τ_closed loop| ≤ {err:.2e} N·m of peak {peak:.1f} "
          f"({len(got)} rows, offset scenario)")
    assert err <= TOL * peak
    # max |φ*| of the same state, as the run's column shows it (a max of the same values).
    # (t* differs by an ulp of t: φ* of a converged row, ~1e-8 m, then differs by ~1e-15 m.)
    np.testing.assert_allclose(phi[:, 0], phi[:, 1], rtol=1e-12, atol=1e-13)
    # The other side: a state 1e-7 m off is seen.
    ctrl.reset()
    off, _, _ = replay(ctrl, cols, coordinates, shift=1e-7)
    assert np.abs(off - want).max() > 100 * TOL * peak


def test_without_feedback_it_is_tau_n_and_the_walk_s_torques(run):
    ctrl = impactless.Controller(feedback=False)
    w = impactless.walk()
    for i in range(0, len(w["t"]), 7):
        if i + 1 < len(w["t"]) and w["t"][i + 1] == w["t"][i]:
            continue
        y = np.array([w[c][i] for c in COORDS])
        # Any state: without feedback τ is τ_n(t), the walk's own (t* = t − start in f64
        # instead of one rounding of a rational: a few ulps, as in TOL).
        tau = ctrl.torque(w["t"][i], P @ y + 0.01, np.zeros(9))
        want = np.array([w[n][i] for n in TORQUES])
        assert np.abs(tau - want).max() <= TOL * np.abs(want).max()


def test_phase_nominal_and_errors():
    ctrl = impactless.Controller()
    assert ctrl.joints == JOINTS and ctrl.end == pytest.approx(3.4, abs=0)
    # Right-continuous at a switch: SS0 ends at 0.6 s, DS1 starts there.
    assert ctrl.phase(0.6)["name"] == "DS1" and ctrl.phase(np.nextafter(0.6, 0))["name"] == "SS0"
    assert ctrl.phase(0.6)["managed_leg"] == "L" and ctrl.phase(0.3)["swing_leg"] == "R"
    assert ctrl.phase(3.4)["name"] == "SS5"
    n = ctrl.nominal(0.3)
    np.testing.assert_array_equal(n["q"], P @ n["y"])
    np.testing.assert_array_equal(n["wrench_L"], n["reaction_L"] * np.array([1, 1, -1]))
    with pytest.raises(ValueError, match="outside the walk"):
        ctrl.torque(3.5, n["q"], n["v"])
    with pytest.raises(ValueError, match="expected 9 values"):
        ctrl.torque(0.3, n["q"][:8], n["v"])
    with pytest.raises(ValueError, match="not finite"):
        ctrl.torque(0.3, n["q"] * np.nan, n["v"])
    ctrl.torque(0.3, n["q"], n["v"])
    with pytest.raises(ValueError, match="before the previous call"):
        ctrl.torque(0.2, n["q"], n["v"])
    ctrl.reset()
    ctrl.torque(0.2, n["q"], n["v"])
    with pytest.raises(ValueError, match="coordinates"):
        impactless.Controller(coordinates="polar")


def test_a_bad_config_raises_the_command_lines_message(run, binary, tmp_path):
    config = config_with(run, tmp_path, "K_f", "-2")
    with pytest.raises(ValueError) as e:
        impactless.Controller(config=config)
    done = subprocess.run([str(binary), "simulate", "--config", str(config)],
                          capture_output=True, text=True)
    assert done.returncode == 2
    assert str(e.value) in done.stderr


def test_one_call_costs_at_most_20_microseconds():
    ctrl = impactless.Controller()
    n = ctrl.nominal(0.7)  # DS1: the force term too
    q, v, w = n["q"], n["v"], n["wrench_L"]
    calls = 5000
    best = wall = np.inf
    for rep in range(3):  # the best of three: the machine is shared
        ctrl.reset()
        start, cpu = time.perf_counter(), time.process_time()
        for k in range(calls):
            ctrl.torque(0.61 + k * 1e-6, q, v, w)
        best = min(best, (time.process_time() - cpu) / calls)
        wall = min(wall, (time.perf_counter() - start) / calls)
    # CPU time: the code's (the wall time is the machine's, shared by other jobs).
    print(f"\nController.torque: {best * 1e6:.1f} µs CPU per call ({wall * 1e6:.1f} µs wall; "
          "DS, with wrench, the Python call included)")
    assert best <= 20e-6
