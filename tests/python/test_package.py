"""The Python package (`pip install .`, README "Python package"): the same walk, files,
reports and error messages as the command line. `impactless` is imported at module level: a
package that is not installed fails the run (.ci/peers installs it)."""

import json

import impactless
import numpy as np
import pytest

from peers import read_csv


def test_the_default_walk_has_351_rows_and_the_clis_values(run):
    w = impactless.walk()
    assert len(w["t"]) == 351
    header, rows = read_csv(run("walk"))
    for k, name in enumerate(header):
        col = [r[k] for r in rows]
        if name in ("phase", "standing_leg"):
            assert list(w[name]) == col and w[name].dtype.kind == "U"
        else:
            # The CSV's f64 text is round-trip: the same doubles, bit for bit.
            np.testing.assert_array_equal(w[name], np.array([float(x) for x in col]))
    assert "text" not in w


def test_mpfr_precision_gives_the_exact_decimal_text_too(run):
    w = impactless.walk(steps=2, dt="0.1", precision=256)
    header, rows = read_csv(run("walk", "--steps", 2, "--dt", "0.1", "--precision", 256))
    assert len(w["text"]["tau_L2"][5]) > 70  # 79 significant digits at 256 bits
    for k, name in enumerate(header):
        col = [r[k] for r in rows]
        if name in ("phase", "standing_leg"):
            assert list(w[name]) == col
            continue
        assert list(w["text"][name]) == col
        # The nearest double of each value is that of its 79-digit text, bit for bit.
        np.testing.assert_array_equal(w[name], np.array([float(x) for x in col]))


def test_a_float_dt_is_read_as_the_decimal_it_prints_as(run):
    w = impactless.walk(steps=2, dt=0.05)
    _, rows = read_csv(run("walk", "--steps", 2, "--dt", "0.05"))
    assert len(w["t"]) == len(rows)
    assert w["t"][3] == float(rows[3][0])


def test_joint_coordinates_and_export_match_the_cli(run):
    w = impactless.walk(coordinates="joint")
    assert "q_trunk_angle" in w and len(w["my_L_ankle"]) == 351
    header, rows = read_csv(run("walk", "--coordinates", "joint"))
    assert list(w) == header
    for k, name in enumerate(header):
        col = [r[k] for r in rows]
        if name in ("phase", "standing_leg"):
            assert list(w[name]) == col
        else:
            np.testing.assert_array_equal(w[name], np.array([float(x) for x in col]))
    assert impactless.export("mjcf") == run("export", "--format", "mjcf")
    assert impactless.export() == run("export", "--format", "urdf")


def test_drift_and_compare_are_the_json_reports(run, tmp_path):
    d = impactless.drift(steps=2, dt="0.1")
    assert d == json.loads(run("drift", "--steps", 2, "--dt", "0.1", "--json"))
    csv = tmp_path / "w.csv"
    csv.write_text(run("walk", "--steps", 2, "--dt", "0.1"))
    c = impactless.compare(str(csv), steps=2, dt="0.1")
    assert c["pass"] is True and c["rows"] == 17
    bad = tmp_path / "bad.csv"
    bad.write_text(run("walk", "--steps", 2, "--dt", "0.1").replace(",SS0,L,0,0.55,", ",SS0,L,0,0.56,", 1))
    assert impactless.compare(str(bad), steps=2, dt="0.1")["pass"] is False


def test_errors_raise_with_the_command_lines_one_line_messages(binary):
    import subprocess
    cli = subprocess.run([str(binary), "walk", "--steps", "1"], capture_output=True, text=True)
    message = cli.stderr.strip().removeprefix("impactless: error: ")
    with pytest.raises(ValueError) as e:
        impactless.walk(steps=1)
    assert str(e.value) == message
    with pytest.raises(ValueError, match="expected `urdf` or `mjcf`, got `sdf`"):
        impactless.export("sdf")
    with pytest.raises(ValueError, match="precision"):
        impactless.walk(precision="f32")


def test_the_fig4_example_draws_the_torques(tmp_path):
    import pathlib
    import subprocess
    import sys
    script = pathlib.Path(__file__).with_name("example_fig4.py")
    out = tmp_path / "fig4.png"
    done = subprocess.run([sys.executable, str(script), str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000


def test_simulate_is_the_cli_closed_loop(run):
    # The offset scenario (hip 1 cm, trunk 2°): with feedback the biped walks and |φ*| decays,
    # without it it falls (README "Closed loop"); the same summary as `impactless simulate --json`.
    on = impactless.simulate(scenario="offset")
    off = impactless.simulate(scenario="offset", feedback=False)
    assert on["summary"] == json.loads(run("simulate", "--scenario", "offset", "--json"))
    assert on["summary"]["fell"] is None
    assert off["summary"]["fell"] is not None
    phi = on["columns"]["phi_star"]
    assert phi[0] > 1e-2 and phi[-1] < 1e-2 * phi[0]
    assert list(on["columns"]["phase"][:1]) == ["SS0"]
    with pytest.raises(ValueError, match="unknown scenario"):
        impactless.simulate(scenario="sideways")


def test_simulate_columns_are_the_clis_csv(run, tmp_path):
    # The columns are computed values, not the CSV re-read; they equal what the command line's
    # `--out` CSV reads back as, bit for bit, in f64 and at 128 bits (with the text).
    for precision in ("f64", 128):
        out = tmp_path / f"sim-{precision}.csv"
        run("simulate", "--scenario", "push", "--steps", 2, "--precision", precision, "--out", out)
        s = impactless.simulate(scenario="push", steps=2, precision=precision)
        header, rows = read_csv(out.read_text())
        assert len(s["columns"]["t"]) == len(rows) > 100
        for k, name in enumerate(header):
            col = [r[k] for r in rows]
            if name in ("phase", "standing_leg"):
                assert list(s["columns"][name]) == col
                continue
            np.testing.assert_array_equal(s["columns"][name], np.array([float(x) for x in col]))
            if precision != "f64":
                assert list(s["columns"]["text"][name]) == col
        assert ("text" in s["columns"]) == (precision != "f64")


def test_argument_messages_are_the_command_lines_text(binary, tmp_path):
    # One source for each message (issue 25 item 29): Python says the command line's text
    # after the argument's name, where clap says "invalid value … for '--tol <TOL>': ".
    import subprocess
    walk = subprocess.run([str(binary), "walk", "--steps", "2"], capture_output=True, text=True, check=True)
    csv = tmp_path / "w.csv"
    csv.write_text(walk.stdout)
    cases = [
        (lambda: impactless.compare(str(csv), steps=2, tol=float("nan")),
         ["compare", str(csv), "--steps", "2", "--tol", "nan"], "tol"),
        (lambda: impactless.drift(precision=52), ["drift", "--precision", "52"], "precision"),
    ]
    for call, args, name in cases:
        cli = subprocess.run([str(binary), *args], capture_output=True, text=True)
        assert cli.returncode == 2, cli.stderr
        text = cli.stderr.strip().split("': ", 1)[1]
        with pytest.raises(ValueError) as e:
            call()
        assert str(e.value) == f"{name}: {text}"


def test_ctrl_c_stops_a_long_call():
    # Issue 25 item 28: Ctrl-C used to wait for the call to return. simulate at 4096 bits takes
    # about 70 s of CPU (1020 RK4 steps of ~66 ms); the worker checks the cancel flag every
    # step and the caller looks for signals every 50 ms, so the call stops within a second or
    # so. The bound, 20 s, leaves room for a loaded machine and is well under the whole call.
    import signal
    import subprocess
    import sys
    import time
    code = (
        "import impactless\n"
        "print('started', flush=True)\n"
        "try:\n"
        "    impactless.simulate(precision=4096)\n"
        "    print('finished', flush=True)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', flush=True)\n"
    )
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip() == "started"
    time.sleep(2)
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    out, _ = child.communicate(timeout=120)
    waited = time.monotonic() - sent
    assert out.strip() == "interrupted", out
    assert waited < 20, waited
