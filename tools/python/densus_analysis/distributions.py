"""Angular distributions of the pair microstructure in the shear plane (docs/model.md section 8).

  tools/analysis/distributions RUN.h5 [RUN.h5 ...] --out DIR [--width DEG] [--band DEG]
                               [--from-strain S] [--labels A,B,...] [--plot cartesian|polar|both]

Each RUN.h5 (a densus run with output.pairs_interval > 0) is one curve: its /pairs frames at strain >=
--from-strain (default: the scene's run.average_from_strain) are averaged, with the frame-to-frame
standard error as error bar. Writes DIR/distributions.csv, DIR/distributions.json and
DIR/distributions_<kind>.png. Definitions and normalisation: densus_analysis/sectors.py and
docs/pairs-format.md. Reads run.h5 only (h5py). Also `python3 -m densus_analysis.distributions`.
"""
import argparse
import os
import sys

import numpy as np

from . import figures, pairs, sectors


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="+", help="run.h5 files (or run directories holding one)")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--width", type=float, default=10.0, help="sector width in degrees (divides 180; default 10)")
    p.add_argument("--band", type=float, default=None,
                   help="keep pairs within BAND/2 degrees of the x-y plane (the paper's patches); default: all")
    p.add_argument("--from-strain", type=float, default=None, help="first strain used (default: the scene's)")
    p.add_argument("--plates", action="store_true",
                   help="include sphere-plate rows (id_j < 0): default sphere pairs only")
    p.add_argument("--labels", default="", help="comma-separated curve labels (default: the run paths)")
    p.add_argument("--plot", choices=["cartesian", "polar", "both", "none"], default="both")
    a = p.parse_args(argv)
    width = np.radians(a.width)
    band = None if a.band is None else np.radians(a.band)
    try:
        sectors.sector_count(width)
    except ValueError as e:
        p.error(str(e))
    labels = a.labels.split(",") if a.labels else []
    os.makedirs(a.out, exist_ok=True)
    results, meta = {}, {"width_deg": a.width, "band_deg": a.band, "plate_rows": a.plates, "runs": []}
    for k, run in enumerate(a.runs):
        path = os.path.join(run, "run.h5") if os.path.isdir(run) else run
        try:
            frames = pairs.read_frames(path, a.from_strain, a.plates)
        except ValueError as e:  # names the file already
            sys.exit(f"distributions: {e}")
        except (OSError, KeyError) as e:
            sys.exit(f"distributions: {path}: {e}")
        label = labels[k] if k < len(labels) else run
        results[label] = sectors.average(frames, width, band)
        meta["runs"].append({"label": label, "path": path, "frames": len(frames),
                             "strain": [frames[0].strain, frames[-1].strain], "spheres": frames[0].spheres,
                             "normal_stress": frames[0].normal_stress,
                             "mean_shear_rate": float(np.mean([f.shear_rate for f in frames])),
                             "totals_last_frame": sectors.totals(frames[-1])})
        print(f"distributions: {label}: {len(frames)} frames, strain {frames[0].strain:.3g}..{frames[-1].strain:.3g}")
    figures.write_csv(os.path.join(a.out, "distributions.csv"), results)
    figures.write_json(os.path.join(a.out, "distributions.json"), results, meta)
    kinds = {"both": ["cartesian", "polar"], "none": []}.get(a.plot, [a.plot])
    for kind in kinds:
        figures.plot(os.path.join(a.out, f"distributions_{kind}.png"), results, kind)
    print(f"distributions: wrote {a.out}/distributions.{{csv,json}}" + (" and PNG" if kinds else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
