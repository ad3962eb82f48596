"""The paper's controller walking the biped in MuJoCo (issue 21; spec/07-interoperability.md
§7.7–§7.9).

MuJoCo integrates the exported model with feet that touch (`impactless export --format mjcf
--contact`); every control step (1 ms) the script reads q, v and the managed foot's contact
wrench at its ankle (from `mj_contactForce` of that foot's contacts, moved to the ankle),
calls `impactless.Controller.torque` and applies the torques to the six hinges until the next
control step. The run starts at rest in the start pose of `impactless simulate --scenario
NAME` (its first row) and the push, if any, is that scenario's (`impactless.scenario`).

    python examples/mujoco_walk.py [--out DIR] [--quick] [--set KEY=VALUE ...]

prints the results table (Markdown) and, with --out, writes `mujoco_walk.json` and the figure
`mujoco_walk.png` (φ* and hip height, ours against MuJoCo, as MuJoCo's step and contact
time constant are tightened). `--set KEY=VALUE` sets a config key for both sides (our plant's,
for example), so the comparison is against whatever plant `impactless simulate` is given.
"""

import argparse
import json
import math
import pathlib
import sys
import tempfile

import impactless
import mujoco
import numpy as np

JOINTS = ["hip_x", "hip_z", "trunk_angle",
          "R_hip", "R_knee", "R_ankle", "L_hip", "L_knee", "L_ankle"]
COORDS = ["x_H", "y_H", "th_R1", "th_R2", "th_R3", "th_L1", "th_L2", "th_L3", "th_T"]
LEGS = ("R", "L")
CONTROL_DT = 0.001  # s: the control step
FALL_HEIGHT = 0.3   # m: a fall is the hip below this (the closed loop's criterion, spec/06 §6.12)
SINK = 0.02         # m: ... or a sole this deep in the ground (MuJoCo's soft contact given way),
                    # or MuJoCo's own instability warning (it resets the state then)
G = 9.81
# MuJoCo's warnings (an unstable run: "Nan, Inf or huge value in QACC") are counted per run through
# `MjData.warning`, not written to MUJOCO_LOG.TXT in the working directory.
mujoco.set_mju_user_warning(lambda text: None)


def to_joint(y):
    """q = P y (spec/07 §7.3)."""
    q = np.empty(9)
    q[0], q[1], q[2] = y[0], y[1], -y[8]
    for row, first in ((3, 2), (6, 5)):
        q[row] = y[first] + y[8]
        q[row + 1] = y[first + 1] - y[first]
        q[row + 2] = y[first + 2] - y[first + 1]
    return q


def from_joint(q):
    """y = P⁻¹ q (spec/07 §7.3)."""
    y = np.empty(9)
    y[0], y[1], y[8] = q[0], q[1], -q[2]
    for row, first in ((3, 2), (6, 5)):
        y[first] = q[row] + q[2]
        y[first + 1] = y[first] + q[row + 1]
        y[first + 2] = y[first + 1] + q[row + 2]
    return y


class Biped:
    """The contact MJCF in MuJoCo, with the timestep and contact solref optionally replaced."""

    def __init__(self, xml, timestep=None, solref=None):
        self.model = m = mujoco.MjModel.from_xml_string(xml)
        if timestep is not None:
            m.opt.timestep = timestep
        self.sole = {leg: (m.geom(f"{leg}_heel").id, m.geom(f"{leg}_toe").id) for leg in LEGS}
        if solref is not None:
            for gid in [g for pair in self.sole.values() for g in pair] + [m.geom("ground").id]:
                m.geom_solref[gid] = solref
        self.data = mujoco.MjData(m)
        self.iq = np.array([m.joint(n).qposadr[0] for n in JOINTS])
        self.iv = np.array([m.joint(n).dofadr[0] for n in JOINTS])
        self.site = {leg: m.site(f"{leg}_ankle_frame").id for leg in LEGS}
        self.trunk = m.body("trunk").id
        self.owner = {}
        for leg, (heel, toe) in self.sole.items():
            self.owner[heel] = (leg, 0)
            self.owner[toe] = (leg, 1)
        self._f6 = np.zeros(6)

    def contacts(self):
        """Per foot: the ankle wrench [fx, fz, my] (N, N, N·m; world axes, at the ankle site),
        the vertical force of heel and toe, and the deepest penetration (m)."""
        m, d = self.model, self.data
        wrench = {leg: np.zeros(3) for leg in LEGS}
        ends = {leg: np.zeros(2) for leg in LEGS}
        depth = 0.0
        for i in range(d.ncon):
            c = d.contact[i]
            if c.geom2 in self.owner:
                gid, sign = c.geom2, 1.0   # the normal points from geom1 (ground) to geom2
            elif c.geom1 in self.owner:
                gid, sign = c.geom1, -1.0
            else:
                continue
            mujoco.mj_contactForce(m, d, i, self._f6)
            force = sign * (c.frame.reshape(3, 3).T @ self._f6[:3])
            leg, end = self.owner[gid]
            r = c.pos - d.site_xpos[self.site[leg]]
            wrench[leg] += [force[0], force[2], r[2] * force[0] - r[0] * force[2]]
            ends[leg][end] += force[2]
            depth = max(depth, -c.dist)
        return wrench, ends, depth


def run(xml, scenario, feedback, config=None, timestep=None, solref=None, control_dt=CONTROL_DT):
    """One closed-loop run in MuJoCo; returns its traces and its report."""
    ctrl = impactless.Controller(config=config, feedback=feedback)
    pert = impactless.scenario(scenario, config=config)
    ours = impactless.simulate(scenario=scenario, feedback=feedback, config=config)
    y0 = np.array([ours["columns"][c][0] for c in COORDS])  # the closed loop's start pose, at rest
    b = Biped(xml, timestep, solref)
    m, d = b.model, b.data
    d.qpos[b.iq] = to_joint(y0)
    d.qvel[:] = 0.0
    mujoco.mj_forward(m, d)
    h = m.opt.timestep
    sub = max(1, round(control_dt / h))
    mass = m.body_mass.sum()
    end = ctrl.end
    n = int(round(end / control_dt))
    wrench, ends, depth = b.contacts()
    tr = {k: [] for k in ("t", "phi", "dy", "dy_at", "hip_z", "phase", "fz_R", "fz_L")}
    lift = {f"{leg}_{e}": 0.0 for leg in LEGS for e in ("heel", "toe")}
    first_lift = {}
    sub_fz = {leg: [] for leg in LEGS}  # vertical force per MuJoCo step, for impulses
    sub_z = {leg: [] for leg in LEGS}   # ankle height at each step's start
    sub_t = []
    peak_depth, fell = depth, None
    for k in range(n + 1):
        t = k * control_dt
        q, v = d.qpos[b.iq].copy(), d.qvel[b.iv].copy()
        ph = ctrl.phase(t)
        w = wrench[ph["managed_leg"]] if ph["kind"] == "double" else None
        tau = ctrl.torque(t, q, v, w)
        last = ctrl.last()
        nom = ctrl.nominal(t)
        tr["t"].append(t)
        tr["phi"].append(last["phi_star_max"])
        dy = np.abs(from_joint(q) - nom["y"])
        tr["dy"].append(dy.max())
        tr["dy_at"].append(int(dy.argmax()))
        tr["hip_z"].append(q[1])
        tr["phase"].append(ph["index"])
        tr["fz_R"].append(wrench["R"][1])
        tr["fz_L"].append(wrench["L"][1])
        unstable = d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0
        if unstable or not np.all(np.isfinite(q)) or q[1] < FALL_HEIGHT or peak_depth > SINK:
            fell = t
            break
        if k == n:
            break
        d.qfrc_applied[:] = 0.0
        d.qfrc_applied[b.iv[3:]] = tau
        d.xfrc_applied[:] = 0.0
        if pert["push_start"] is not None and pert["push_start"] <= t < pert["push_end"]:
            d.xfrc_applied[b.trunk, 0] = pert["push_force"]  # at the trunk's centre of mass
        loaded = {leg: nom[f"reaction_{leg}"][1] > 0.05 * mass * G for leg in LEGS}
        for _ in range(sub):
            for leg in LEGS:
                sub_z[leg].append(d.site_xpos[b.site[leg]][2])
            mujoco.mj_step(m, d)
            wrench, ends, depth = b.contacts()
            peak_depth = max(peak_depth, depth)
            sub_t.append(d.time - h)  # the forces of a step act from its start
            for leg in LEGS:
                sub_fz[leg].append(ends[leg].sum())
                for j, e in enumerate(("heel", "toe")):
                    if loaded[leg] and ends[leg][j] <= 0.0:
                        key = f"{leg}_{e}"
                        lift[key] += h
                        spans = first_lift.setdefault(key, [])
                        if spans and abs(spans[-1][1] - (d.time - h)) < h / 2:
                            spans[-1][1] = d.time
                        else:
                            spans.append([d.time - h, d.time])
    out = report(ctrl, tr, sub_t, (sub_fz, sub_z), h, lift, first_lift, peak_depth, fell, ours_run=ours)
    return out


def ours_figures(ours):
    """The same figures of `impactless simulate`'s run (its columns and summary)."""
    cols, summary = ours["columns"], ours["summary"]
    return {
        "t": list(map(float, cols["t"])),
        "phi": list(map(float, cols["phi_star"])),
        "hip_z": list(map(float, cols["y_H"])),
        "fell": summary["fell"]["t"] if summary["fell"] else None,
        "max_dy": summary["max_y_error"],
        "max_impulse": summary["max_impulse"],
    }


def report(ctrl, tr, sub_t, subs, h, lift, first_lift, peak_depth, fell, ours_run=None):
    """The per-run figures (spec/07 §7.9 defines them)."""
    sub_fz, sub_z = subs
    phi = np.array(tr["phi"])
    phases = [ctrl.phase(0.0)]
    while phases[-1]["end"] < ctrl.end:
        phases.append(ctrl.phase(phases[-1]["end"]))
    # Steps: SS_k with the DS that follows (the last SS alone); end of each step.
    step_ends = [p["end"] for p in phases if p["kind"] == "double"] + [ctrl.end]
    phi_end = []
    for te in step_ends:
        i = int(round(te / CONTROL_DT))
        phi_end.append(float(phi[i]) if i < len(phi) else None)
    # Touchdowns: the end of each SS but the last; the landing foot is its swing leg.
    st = np.array(sub_t)
    impulses = []
    for p in phases:
        if p["kind"] != "single" or p["end"] >= ctrl.end:
            continue
        leg, ttd = p["swing_leg"], p["end"]
        fz = np.array(sub_fz[leg])
        window = (st >= ttd - 0.05) & (st < ttd + 0.05) & (fz > 0.0)
        if not window.any():
            impulses.append({"t": ttd, "leg": leg, "contact": None, "impulse": None})
            continue
        i_c = int(np.nonzero(window)[0][0])
        t_c = st[i_c]
        first = (st >= t_c) & (st < t_c + 0.005)
        nominal = sum(ctrl.nominal(min(float(s), ctrl.end))[f"reaction_{leg}"][1] for s in st[first])
        excess = float(fz[first].sum() * h - nominal * h)
        z = sub_z[leg]
        speed = float((z[i_c] - z[i_c - 1]) / h) if i_c > 0 else 0.0
        impulses.append({"t": ttd, "leg": leg, "contact": float(t_c - ttd), "impulse": excess,
                         "speed": speed})
    return {
        "fell": fell,
        "walked": fell is None,
        "max_dy": float(np.max(tr["dy"])),
        "max_dy_coordinate": COORDS[tr["dy_at"][int(np.argmax(tr["dy"]))]],
        "max_dy_t": float(tr["t"][int(np.argmax(tr["dy"]))]),
        "phi_start": float(phi[0]),
        "phi_end_of_step": phi_end,
        "touchdowns": impulses,
        "lift_off_s": lift,
        "lift_off_spans": first_lift,
        "peak_penetration": peak_depth,
        "traces": {k: list(map(float, v)) for k, v in tr.items() if k in ("t", "phi", "hip_z")},
        "ours": ours_figures(ours_run) if ours_run is not None else None,
    }


# The walk in MuJoCo: the default walk with the ZMP-consistent force program (or the paper's),
# a sole that holds every centre of pressure of the nominal walk (heel 0.15 m, toe 0.2 m:
# `walk --feasibility` finds the CoP off the foot 0 times), and the blend loading the landing
# foot as s² (alpha_power = 1; the default 3 leaves it < 1 % of the weight for 80 ms, where a
# unilateral foot floats, spec/07 §7.9).
WALK_KEYS = {"heel": "0.15", "toe": "0.2", "alpha_power": "1"}


def config_text(binary=None):
    import os
    import subprocess
    binary = binary or os.environ.get("IMPACTLESS_BIN", "impactless")
    return subprocess.run([binary, "config", "--default"], check=True, capture_output=True,
                          text=True).stdout


def variant(base, directory, name, **keys):
    """The config `base` (text) with `keys` set (commented-out keys are uncommented), written to
    `directory/name.toml`; returns (the contact MJCF, the file)."""
    import re
    text = base
    for key, value in keys.items():
        text, n = re.subn(rf"(?m)^#? ?{key} = \S+", f"{key} = {value}", text)
        if n != 1:
            raise SystemExit(f"the config has no single `{key}` line")
    path = pathlib.Path(directory) / f"{name}.toml"
    path.write_text(text)
    return impactless.export("mjcf", config=path, contact=True), path


def fmt(x, spec=".1e"):
    return "—" if x is None else format(x, spec)


def step_end_phi(o, step_ends):
    """φ* of our run at each step's end (its last row there)."""
    t, phi = np.array(o["t"]), np.array(o["phi"])
    out = []
    for te in step_ends:
        idx = np.nonzero(np.isclose(t, te, rtol=0, atol=1e-9))[0]
        out.append(float(phi[idx[-1]]) if len(idx) and (o["fell"] is None or te <= o["fell"]) else None)
    return out


def table(results):
    rows = ["| program | scenario | feedback | MuJoCo: walked (fell at s) | ours | max \\|y − y_n\\| MuJoCo | ours | "
            "\\|φ*\\| at the step ends, MuJoCo | ours | landing load in the first 5 ms N·s, MuJoCo (first contact − nominal touchdown, ankle speed there) | ours: largest touchdown impulse N·s | "
            "heel/toe lift-off s | peak penetration m |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for (prog, sc, fb), r in results:
        o = r["ours"]
        walked = "yes" if r["walked"] else f"no ({r['fell']:.3f})"
        ours_w = "yes" if o["fell"] is None else f"no ({o['fell']:.3f})"
        phis = " ".join(fmt(p) for p in r["phi_end_of_step"])
        ours_phis = " ".join(fmt(p) for p in r["ours_phi_end"])
        tds = [x for x in r["touchdowns"] if x["impulse"] is not None]
        big = max(tds, key=lambda x: abs(x["impulse"])) if tds else None
        td = "—" if big is None else f"{big['impulse']:.2e} ({big['contact'] * 1e3:+.1f} ms, {big['speed']:+.1e} m/s)"
        lifts = ", ".join(f"{k} {v:.3f}" for k, v in r["lift_off_s"].items() if v > 0) or "none"
        rows.append(f"| {prog} | {sc} | {'on' if fb else 'off'} | {walked} | {ours_w} | {r['max_dy']:.1e} | "
                    f"{o['max_dy']:.1e} | {phis} | {ours_phis} | {td} | {o['max_impulse']:.1e} | {lifts} | "
                    f"{r['peak_penetration']:.1e} |")
    return "\n".join(rows)


def runs(base, directory, programs, scenarios, feedbacks=(True, False), extra=None, **kw):
    """Every (program, scenario, feedback) run; `extra` config keys (e.g. our plant's) on top
    of WALK_KEYS: the comparison takes our plant from the config, as `impactless simulate` does."""
    results = []
    for prog in programs:
        xml, config = variant(base, directory, prog, force_program=f'"{prog}"',
                              **{**WALK_KEYS, **(extra or {})})
        for sc in scenarios:
            for fb in feedbacks:
                r = run(xml, sc, fb, config, **kw)
                ends = [p["end"] for p in phases_of(impactless.Controller(config=config))
                        if p["kind"] == "double"]
                r["ours_phi_end"] = step_end_phi(r["ours"], ends + [ends[-1] + 0.6])
                results.append(((prog, sc, fb), r))
    return results


def phases_of(ctrl):
    out = [ctrl.phase(0.0)]
    while out[-1]["end"] < ctrl.end:
        out.append(ctrl.phase(out[-1]["end"]))
    return out


def agreement(r):
    """How far MuJoCo's hip height and φ* are from ours, on our rows (before a fall)."""
    o = r["ours"]
    t_mj, t_o = np.array(r["traces"]["t"]), np.array(o["t"])
    keep = t_o <= t_mj[-1]
    hip = np.interp(t_o[keep], t_mj, r["traces"]["hip_z"]) - np.array(o["hip_z"])[keep]
    phi = np.interp(t_o[keep], t_mj, r["traces"]["phi"]) - np.array(o["phi"])[keep]
    return float(np.abs(hip).max()), float(np.abs(phi).max())


def convergence(base, directory, scenario="offset", extra=None,
                settings=((0.0005, 0.001, CONTROL_DT), (0.00025, 0.0005, CONTROL_DT),
                          (0.000125, 0.00025, CONTROL_DT), (0.000125, 0.00025, 0.00025))):
    """The same run with MuJoCo's timestep and contact time constant tightened together."""
    xml, config = variant(base, directory, "zmp-blend", force_program='"zmp-blend"',
                          **{**WALK_KEYS, **(extra or {})})
    out = []
    for ts, tc, dt in settings:
        r = run(xml, scenario, True, config, timestep=ts, solref=[tc, 1.0], control_dt=dt)
        hip, phi = agreement(r)
        out.append({"timestep": ts, "timeconst": tc, "control": dt, "walked": r["walked"],
                    "hip": hip, "phi": phi,
                    "penetration": r["peak_penetration"], "run": r})
    return out


def figure(path, conv):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    o = conv[0]["run"]["ours"]
    a1.semilogy(o["t"], np.maximum(o["phi"], 1e-12), "k-", lw=2, label="ours (impactless simulate)")
    a2.plot(o["t"], o["hip_z"], "k-", lw=2, label="ours")
    for c in conv:
        tr = c["run"]["traces"]
        k = max(1, len(tr["t"]) // 1000)  # at most ~1000 points a line: a small SVG
        tr = {key: tr[key][::k] for key in ("t", "phi", "hip_z")}
        lab = (f"MuJoCo, step {c['timestep'] * 1e3:g} ms, solref {c['timeconst'] * 1e3:g} ms, "
               f"control {c['control'] * 1e3:g} ms")
        a1.semilogy(tr["t"], np.maximum(tr["phi"], 1e-12), lw=1, label=lab)
        a2.plot(tr["t"], tr["hip_z"], lw=1, label=lab)
    a1.set_ylabel("max |φ*|, m or rad")
    a2.set_ylabel("hip height y_H, m")
    a2.set_xlabel("t, s")
    a1.set_title("offset scenario, feedback on, zmp-blend: ours against MuJoCo")
    a1.legend(fontsize=7)
    a2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=pathlib.Path, help="write mujoco_walk.json and mujoco_walk.png here")
    ap.add_argument("--quick", action="store_true", help="zmp-blend, nominal and offset only")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a config key for both runs, e.g. our plant's (repeatable)")
    args = ap.parse_args(argv)
    extra = dict(kv.split("=", 1) for kv in args.set)
    base = config_text()
    programs = ["zmp-blend"] if args.quick else ["zmp-blend", "paper"]
    scenarios = ["nominal", "offset"] if args.quick else ["nominal", "offset", "push"]
    with tempfile.TemporaryDirectory() as tmp:
        results = runs(base, tmp, programs, scenarios, extra=extra)
        print(table(results))
        conv = [] if args.quick else convergence(base, tmp, extra=extra)
    if conv:
        print("\n| MuJoCo timestep ms | solref time constant ms | control step ms | walked | max \\|Δ hip height\\| m | "
              "max \\|Δ φ*\\| | peak penetration m |\n|---|---|---|---|---|---|---|")
        for c in conv:
            print(f"| {c['timestep'] * 1e3:g} | {c['timeconst'] * 1e3:g} | {c['control'] * 1e3:g} | "
                  f"{'yes' if c['walked'] else 'no'} | "
                  f"{c['hip']:.1e} | {c['phi']:.1e} | {c['penetration']:.1e} |")
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "mujoco_walk.json").write_text(json.dumps(
            {"runs": [{"program": p, "scenario": s, "feedback": f,
                       **{k: v for k, v in r.items() if k not in ("traces", "ours")}}
                      for (p, s, f), r in results],
             "convergence": [{k: v for k, v in c.items() if k != "run"} for c in conv]}, indent=1))
        if conv:
            figure(args.out / "mujoco_walk.png", conv)
    return results, conv


if __name__ == "__main__":
    main(sys.argv[1:])
