#!/usr/bin/python3
"""mu and phi against the Boyer et al. (2011) law at the viscous number actually run.

The plates keep the speed V = gammadot H0 set at the start of the shear, so the rate run is V/H and falls as
the packing dilates; Iv_run = Iv rate_run/rate. New runs have it in summary.json (`Iv_run`); for older ones it
is recovered from the observables over the summary's window: H0 from the first sheared row, or eta gammadot
from `sigma_xy_fluid_viscous` when the run has it (exact).

usage: iv_run.py RUN_DIR... (each with summary.json and run.h5)
"""
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "python"))
from densus_analysis import Run, boyer  # noqa: E402


def iv_run(d):
    s = json.load(open(os.path.join(d, "summary.json")))
    if s.get("Iv_run") is not None:
        return s, s["Iv_run"]
    o = Run(d).observables(["strain", "sigma_xy_fluid_viscous", "H"])
    strain = o["strain"]
    w = strain >= s["average_from_strain"]
    if "window_strain" in s:
        w &= strain <= s["window_strain"][1]
    if "sigma_xy_fluid_viscous" in o:
        return s, float(np.mean(o["sigma_xy_fluid_viscous"][w])) / s["normal_stress"]
    H = o["H"]
    return s, s["Iv"] * float(np.mean(H[0] / H[w]))


def main(dirs):
    print("| run | Iv set | Iv run | run/set | mu | mu_B(set) | dev | mu_B(run) | dev | phi_bulk | phi_B(set) | "
          "dev | phi_B(run) | dev |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for d in dirs:
        s, ivr = iv_run(d)
        iv, mu, pb = s["Iv"], s["mu"], s["phi_bulk"]
        row = [os.path.basename(d.rstrip("/")), f"{iv:.3g}", f"{ivr:.3g}", f"{ivr / iv:.3f}", f"{mu:.3f}"]
        for x in (iv, ivr):
            row += [f"{boyer.mu(x):.3f}", f"{100 * (mu / boyer.mu(x) - 1):+.1f} %"]
        for x in (iv, ivr):
            row += [f"{boyer.phi(x):.4f}", f"{pb - boyer.phi(x):+.4f}"]
        print("| " + " | ".join(row[:5] + row[5:9] + [f"{pb:.4f}"] + row[9:]) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
