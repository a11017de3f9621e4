"""Terzaghi 1D consolidation: densus's saturated packing under a step load against the series solution.

Usage: /usr/bin/python3 bench/sweeps/terzaghi.py OUT FIGURE.png
OUT: the directory of `tools/sweep grid terzaghi --out OUT` (or its runs/terzaghi: eq, dry, wet, k_eq.txt,
k_wet.txt). The load step is at the end of eq: the loaded runs either continue it (a restart: their time axis
goes on from eq's) or start afresh from its last frame (their time from 0).
M = d_sigma H0 / s_dry (the dry packing's settlement under the same step), k from the network under an
imposed pressure drop (densus_permeability, equilibrated packing), c_v = k M / eta, T_v = c_v t / H0^2
(one-sided drainage: the drainage length is the full height). Terzaghi (docs/pore_flow.md section 7):
U = 1 - sum 2/M_m^2 exp(-M_m^2 T_v), base pressure u(H)/u0 = sum 2/M_m sin(M_m) exp(-M_m^2 T_v),
M_m = (2m + 1) pi / 2, u0 = d_sigma (incompressible phases).
"""
import json
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "python"))
from densus_analysis import Run, series_dir  # noqa: E402

out, fig_path = series_dir(sys.argv[1], "terzaghi"), sys.argv[2]


def obs(run, names):
    """Rows of `run` on the time axis of H (a restart's coupled columns start at the restart: aligned by time)."""
    r = Run(f"{out}/{run}")
    t = r.series("H").time
    have = r.observable_names()
    cols = {}
    for n in names:
        if n in have:
            s = r.series(n)
            cols[n] = np.interp(t, s.time, s.value, left=np.nan)
    return t, cols


def k_of(state):
    text = open(f"{out}/k_{state}.txt").read()
    return float(re.search(r"k scene floor \S+: k = (\S+) m\^2", text).group(1)), text


# Load step: the end of the equilibration run (its last row), at 750 Pa -> 1500 Pa.
t_eq, eq = obs("eq", ["H", "T_y"])
summ = json.load(open(f"{out}/wet/summary.json"))
t0 = t_eq[-1] if summ.get("restart_from") else 0.0
sig0 = float(np.mean(eq["T_y"][-20:]))
H0 = float(eq["H"][-1])
sig1, eta = summ["normal_stress"], summ["viscosity"]
dsig = sig1 - 750.0

t_d, dry = obs("dry", ["H", "kinetic_energy"])
late = t_d > t_d[-1] - 0.3  # the last 0.3 s: the dry packing at rest under the new load
s_dry = H0 - float(np.mean(dry["H"][late]))
s_dry_err = float(np.std(dry["H"][late]))
M = dsig * H0 / s_dry
k, ktext = k_of("eq")
k_end, _ = k_of("wet")
cv = k * M / eta
tc = H0**2 / cv
last = Run(f"{out}/eq").frame(-1)
rad = last["radius"]
Lx, _, Lz = last.box
rho_s = 2500.0
phi = float(np.sum(4 / 3 * np.pi * rad**3) / (Lx * Lz * H0))
t_in = H0 / np.sqrt(M / (rho_s * phi))  # compression-wave transit time of the dry skeleton
m_max = float(np.max(4 / 3 * np.pi * rad**3 * rho_s))

t_w, wet = obs("wet", ["H", "pore_pressure_bottom", "pore_pressure", "T_y", "kinetic_energy"])
sel = t_w > t0
tv = cv * (t_w[sel] - t0) / H0**2
U_meas = (H0 - wet["H"][sel]) / s_dry
pb = wet["pore_pressure_bottom"][sel] / dsig

Mm = (2 * np.arange(200) + 1) * np.pi / 2


def U_th(T):
    T = np.atleast_1d(T)[:, None]
    return 1 - np.sum(2 / Mm**2 * np.exp(-(Mm**2) * T), axis=1)


def pb_th(T):
    T = np.atleast_1d(T)[:, None]
    return np.sum(2 / Mm * np.sin(Mm) * np.exp(-(Mm**2) * T), axis=1)


print(f"load step {750:.0f} -> {sig1:.0f} Pa at t0 = {t0:.4f} s, H0 = {H0:.5f} m, solid fraction {phi:.4f}")
print(f"dry settlement {s_dry * 1e3:.3f} mm (+- {s_dry_err * 1e3:.3f} mm over the last 0.3 s), M = {M:.4g} Pa")
print(f"k = {k:.4g} m^2 (equilibrated packing), {k_end:.4g} m^2 (consolidated), eta = {eta:g} Pa s")
print(f"c_v = k M / eta = {cv:.4g} m^2/s, t_c = H0^2 / c_v = {tc:.4g} s; inertial time H0 / sqrt(M / rho_b) = "
      f"{t_in:.4g} s, t_c / t_in = {tc / t_in:.0f}; steps per t_c {tc / summ['dt']:.0f}")
print("T_v | U measured | U Terzaghi | p_base/d_sigma measured | Terzaghi")
for T in (0.02, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0):
    if T > tv[-1]:
        break
    i = int(np.argmin(np.abs(tv - T)))
    print(f"{T:.2f} | {U_meas[i]:.3f} | {U_th(T)[0]:.3f} | {pb[i]:.3f} | {pb_th(T)[0]:.3f}")
m = tv > 0.05
print(f"over T_v 0.05-{tv[-1]:.2f}: rms(U - U_T) = {np.sqrt(np.mean((U_meas[m] - U_th(tv[m]))**2)):.3f}, "
      f"rms(p - p_T)/d_sigma = {np.sqrt(np.mean((pb[m] - pb_th(tv[m]))**2)):.3f}")
# Fitted c_v: the one that best matches the settlement (how far the measured k M / eta is from it).
cands = np.geomspace(cv / 4, cv * 4, 400)
err = [np.mean((U_meas[m] - U_th(c * (t_w[sel][m] - t0) / H0**2)) ** 2) for c in cands]
cv_fit = cands[int(np.argmin(err))]
print(f"c_v fitted to the settlement {cv_fit:.4g} m^2/s = {cv_fit / cv:.3f} x k M / eta")

fig, ax = plt.subplots(1, 2, figsize=(10, 4))
T = np.linspace(1e-4, max(tv[-1], 0.01), 400)
ax[0].plot(tv, U_meas, ".", ms=2, label="densus (settlement / dry settlement)")
ax[0].plot(T, U_th(T), "k-", label="Terzaghi")
ax[0].set_xlabel("T_v = c_v t / H^2")
ax[0].set_ylabel("degree of consolidation U")
ax[0].legend()
ax[1].plot(tv, pb, ".", ms=2, label="densus (pores at the bottom plate)")
ax[1].plot(T, pb_th(T), "k-", label="Terzaghi u(z = H)")
ax[1].set_xlabel("T_v")
ax[1].set_ylabel("base pore pressure / load step")
ax[1].legend()
fig.suptitle(f"Terzaghi 1D consolidation, N = 1000, c_v = kM/eta = {cv:.3g} m^2/s, t_c/t_in = {tc / t_in:.0f}")
fig.tight_layout()
fig.savefig(fig_path, dpi=120)
