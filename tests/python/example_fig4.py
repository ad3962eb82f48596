"""Fig. 4 of Blajer & Schiehlen (1992), the joint torques of the nominal walk, drawn with
matplotlib from `impactless.walk()` (README "Python package").

    python tests/python/example_fig4.py [OUT.png]
"""

import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt

import impactless

# %% The walk: the paper's model and gait, K = 6 steps, every 0.01 s.
walk = impactless.walk()
t = walk["t"]

# %% One panel per leg: hip, knee, ankle torque in N·m.
fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
for ax, leg in zip(axes, ["R", "L"]):
    for joint, name in zip("123", ["hip", "knee", "ankle"]):
        ax.plot(t, walk[f"tau_{leg}{joint}"], label=f"{name} τ_{leg}{joint}")
    # Shade the double-support phases.
    for phase in sorted(set(walk["phase"])):
        if phase.startswith("DS"):
            span = t[walk["phase"] == phase]
            ax.axvspan(span.min(), span.max(), color="0.9")
    ax.set_ylabel(f"leg {leg} torque [N·m]")
    ax.legend(loc="upper right", fontsize=8)
axes[-1].set_xlabel("t [s]")
fig.suptitle("Nominal joint torques τ_n (Eq. 9), cf. Fig. 4")

# %% Save.
out = sys.argv[1] if len(sys.argv) > 1 else "fig4.png"
fig.savefig(out, dpi=100)
print(f"wrote {out}")
