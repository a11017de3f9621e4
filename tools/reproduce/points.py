"""The runs ("points") of the reproduction workflow and the scene file of each.

A point is (series, name, base scene, overrides). Its scene file is the base scene with the overrides
applied (the same rules as `densus run --set`: TOML values, bare words are strings, setting one of two
alternative keys drops the other), written only when its text changes, so that a point reruns only when
its scene (or the binary) changed. The paper's series are listed in `paper_points`; `tools/sweep run` builds
its own grid with `grid_points`, and the bench's named grids are in grids.py (`tools/sweep grid`).

A point (`Point`; a plain 6-tuple is one with the defaults) may also read another point's run: `needs` lists
the keys (series/name) whose files it reads (a particles.file given by `run_file`), `restart` continues one
(`densus run --restart`, its overrides as --set), `derive` names overrides that only the runs it needs can
give (computed when they have run, grids.DERIVE), and `may_fail` makes a failed run a result rather than a
failed job (its meta.json has the exit code).
"""
import itertools
import json
import math
import os
import re
import subprocess
import tempfile
import tomllib
from typing import NamedTuple

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ALTERNATIVES = [("shear.shear_rate", "shear.inertial_number"), ("run.strain", "run.steps"),
                ("fluid.viscosity", "fluid.viscous_number")]

# Iv values of the paper's figures (0 is the dry scene); quick mode keeps the two distribution cases.
IVS_FULL = [0.01, 0.025, 0.05, 0.1, 0.2, 0.3, 0.45]
IVS_QUICK = [0.025, 0.2]
VARIANTS = {  # the paper's model variants (label, overrides) on scenes/shear_lub.toml
    "N": ("normal only", {"lubrication.shear": False, "lubrication.rolling": False, "lubrication.twisting": False}),
    "NS": ("normal + shear", {"lubrication.rolling": False, "lubrication.twisting": False}),
    "NSRT": ("all terms (N+S+R+T)", {}),
}
# The full coupled model (scenes/shear_pfv.toml: all lubrication terms and the DEM-PFV pore fluid) at a few
# Iv, and the same scene uncoupled at TRANSIENT_IV: the coupled versus uncoupled start-up transient. Both
# prepare the same packing (same seed and confinement). Plotted with the variants (series "coupled").
COUPLED = ("full coupled model (N+S+R+T + DEM-PFV)", {})
COUPLED_IVS_FULL = [0.05, 0.21, 0.45]
COUPLED_IVS_QUICK = [0.21]
TRANSIENT_IV = 0.21
DISTRIBUTION_IVS = [0.025, 0.2]  # with the dry case: the paper's distribution figure
ROUGHNESS = [0.0175, 0.07]  # half and double eps/a; the reference 0.035 is the NSRT point at ROUGHNESS_IV
ROUGHNESS_IV = 0.2
QUICK = {"particles.count": 200, "run.strain": 2.0, "run.average_from_strain": 1.0, "run.snapshot_interval": 10 ** 9}
# Presets: "full" is the paper's (N = 1000, the scenes' strain 6, dry 5); "quick" N = 200 to strain 2 at two
# Iv; "reduced" N = 1000 to strain 4 (averaged from 1.5), all Iv for the full model, fewer for the
# other variants and one coupled point: what fits a shared 2-core machine in about an hour (bench/RESULTS.md).
# "viscous": the full model alone at the 8 Iv of the stopping-rule sweep in the viscous limit: rate control
# "rate" (the plates move at gammadot H(t), so the Iv and I run are the scene's) and I = VISCOUS_I instead of the
# paper's 0.14, where the Stokes number I^2/Iv is at most 0.08 and mu and phi_bulk no longer depend on I within
# their errors (bench/results/accuracy.md, "Viscous limit"); each point stops at a 2 % standard error of mu
# (strain cap VISCOUS_STRAIN). No dry, roughness, coupled or distribution points.
IVS_VISCOUS = [0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.45]
VISCOUS_I, VISCOUS_STRAIN = 0.02, 12.0
VISCOUS = {"shear.rate_control": "rate", "shear.inertial_number": VISCOUS_I, "run.target_mu_rel_err": 0.02,
           "run.strain": VISCOUS_STRAIN}
PRESETS = {
    "full": {"base": {}, "ivs": IVS_FULL, "variant_ivs": IVS_FULL, "coupled_ivs": COUPLED_IVS_FULL},
    "quick": {"base": QUICK, "ivs": IVS_QUICK, "variant_ivs": IVS_QUICK, "coupled_ivs": COUPLED_IVS_QUICK},
    "reduced": {"base": {"run.strain": 4.0, "run.average_from_strain": 1.5}, "ivs": IVS_FULL,
                "variant_ivs": [0.025, 0.2, 0.45], "coupled_ivs": [TRANSIENT_IV]},
    "viscous": {"base": VISCOUS, "ivs": IVS_VISCOUS, "variant_ivs": [], "coupled_ivs": [], "dry": False,
                "roughness": [], "distribution_ivs": []},
}
PAIR_FRAMES_PER_STRAIN = 10
# The start-up from the affine profile at high Iv presses contacts far beyond the steady overlaps: at
# N = 1000 the default overlap guard (run.guard_overlap 0.25) stopped NSRT at Iv = 0.3 (shear step 700,
# delta/a = 0.254) and eps/a = 0.0175 at Iv = 0.2 (step 1300, 0.2504), as the coupled transient does
# (scenes/shear_pfv.toml raises it to 0.4 itself). From Iv = 0.2 the lubricated points raise it; it still
# stops a run whose overlaps run away, and it changes nothing in a run it does not stop.
HIGH_IV, HIGH_IV_GUARD = 0.2, 0.5


class Point(NamedTuple):
    series: str
    name: str
    base: str  # the scene file the overrides apply to (a restart point: its source's, for the record)
    overrides: dict
    label: str = ""
    pairs: bool = False  # /pairs frames, about PAIR_FRAMES_PER_STRAIN per unit strain
    needs: tuple = ()  # keys of the runs whose files it reads
    restart: str = ""  # the key of the run it continues
    derive: tuple = ()  # (name in grids.DERIVE, {arguments}): overrides computed once `needs` have run
    may_fail: bool = False  # the run's failure is its result (stability cases): the job succeeds
    info: tuple = ()  # (column, value) pairs for the grid's CSV: what the point stands for

    @property
    def key(self):
        return f"{self.series}/{self.name}"


def run_file(key):
    """particles.file of a point that starts from the last frame of run `key` (relative to its scene file,
    runs/<series>/<name>/scene.toml, so that the scene's text does not depend on where OUT is)."""
    return f"../../{key}/run.h5"


def guard(iv):
    return {"run.guard_overlap": HIGH_IV_GUARD} if iv >= HIGH_IV else {}


def parse_value(text):
    """A --set value: TOML syntax, else a bare string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def apply(scene, overrides):
    """The scene dict with overrides {"section.key": value} applied (alternatives dropped like --set)."""
    out = {s: dict(v) if isinstance(v, dict) else v for s, v in scene.items()}
    for key, value in overrides.items():
        section, _, name = key.partition(".")
        for a, b in ALTERNATIVES:
            other = b if key == a else a if key == b else None
            if other:
                out.get(other.split(".")[0], {}).pop(other.split(".")[1], None)
        out.setdefault(section, {})[name] = value
    return out


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "inf" if v == math.inf else "-inf" if v == -math.inf else "nan" if v != v else repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise ValueError(f"cannot write {v!r} as TOML")


def toml_text(scene, header=""):
    lines = [f"# {line}" for line in header.splitlines()]
    for section, keys in scene.items():
        lines += ["", f"[{section}]"] + [f"{k} = {toml_value(v)}" for k, v in keys.items()]
    return "\n".join(lines) + "\n"


def write_if_changed(path, text):
    """Write only when the content differs: an unchanged scene keeps its mtime and its run stays valid."""
    try:
        with open(path) as f:
            if f.read() == text:
                return False
    except OSError:
        pass
    os.makedirs(os.path.dirname(path), exist_ok=True)
    tmp = f"{path}.{os.getpid()}.tmp"  # Slurm jobs parse the workflow concurrently
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)
    return True


def expected_steps(densus, scene_path):
    """Shear steps `densus check` expects (to space the /pairs frames in strain)."""
    out = subprocess.run([densus, "check", scene_path], capture_output=True, text=True)
    m = re.search(r"about (\d+) steps", out.stdout)
    if out.returncode != 0 or not m:
        raise RuntimeError(f"densus check {scene_path} failed:\n{out.stdout}{out.stderr}")
    return int(m.group(1))


def paper_points(root, preset, coupled=True):
    """(series, name, base scene, overrides, label, pairs) of the paper's figures. preset: a name of
    PRESETS (True/False: quick/full); `coupled`: the DEM-PFV series too (the binary has fluid.coupling)."""
    pr = PRESETS[{True: "quick", False: "full"}.get(preset, preset)]
    lub, dry = os.path.join(root, "scenes/shear_lub.toml"), os.path.join(root, "scenes/shear_dry.toml")
    pfv = os.path.join(root, "scenes/shear_pfv.toml")
    base = dict(pr["base"])
    dist_ivs = pr.get("distribution_ivs", DISTRIBUTION_IVS)
    pts = [("dry", "iv0", dry, dict(base), "dry", True)] if pr.get("dry", True) else []
    for series, (label, over) in VARIANTS.items():
        for iv in pr["ivs"] if series == "NSRT" else pr["variant_ivs"]:
            pts.append((series, f"iv{iv:g}", lub, {**base, **over, **guard(iv), "fluid.viscous_number": iv}, label,
                        series == "NSRT" and iv in dist_ivs))
    for eps in pr.get("roughness", ROUGHNESS):
        over = {**base, **guard(ROUGHNESS_IV), "fluid.viscous_number": ROUGHNESS_IV, "contact.roughness": eps}
        pts.append(("roughness", f"eps{eps:g}", lub, over, f"eps/a = {eps:g}", False))
    if coupled and pr["coupled_ivs"]:
        for iv in pr["coupled_ivs"]:
            pts.append(("coupled", f"iv{iv:g}", pfv, {**base, "fluid.viscous_number": iv}, COUPLED[0], False))
        pts.append(("uncoupled", f"iv{TRANSIENT_IV:g}", pfv,
                    {**base, "fluid.viscous_number": TRANSIENT_IV, "fluid.coupling": False},
                    "same scene, no pore fluid", False))
    return pts


def grid_points(scene, grid, sets, label="sweep"):
    """tools/sweep: every combination of grid values {key: [v...]} on top of sets {key: v}."""
    keys = list(grid)
    pts = []
    for k, combo in enumerate(itertools.product(*(grid[key] for key in keys)) if keys else [()]):
        over = {**sets, **dict(zip(keys, combo))}
        pts.append(("sweep", f"{k:03d}", scene, over, label, False))
    return pts


def resolved_scene(point, densus, work_dir, extra=None):
    """(scene dict, overrides with scene.name first) of a point: its base scene with its overrides and
    `extra` (derived overrides) applied, and its /pairs interval when it has /pairs frames."""
    with open(point.base, "rb") as f:
        scene = tomllib.load(f)
    over = {k: parse_value(v) if isinstance(v, str) else v for k, v in {**point.overrides, **(extra or {})}.items()}
    over = {"scene.name": f"{point.series}-{point.name}", **over}
    resolved = apply(scene, over)
    if point.pairs:
        # ~PAIR_FRAMES_PER_STRAIN /pairs frames per unit strain: ask densus how many steps a strain is
        # a private probe file: every Slurm job parses the workflow again, concurrently
        os.makedirs(work_dir, exist_ok=True)
        with tempfile.NamedTemporaryFile("w", suffix=".toml", dir=work_dir, delete=False) as f:
            f.write(toml_text(resolved))
        strain = float(resolved.get("run", {}).get("strain", 5.0))
        try:
            steps = expected_steps(densus, f.name)
        finally:
            os.remove(f.name)
        interval = max(1, steps // max(1, round(strain * PAIR_FRAMES_PER_STRAIN)))
        resolved = apply(resolved, {"output.pairs_interval": interval})
    return resolved, over


def scene_text(point, densus, out, extra=None):
    """The text of OUT/runs/<series>/<name>/scene.toml: a header naming the base scene and the overrides,
    then the resolved scene; for a restart point, only the overrides (run_point gives them as --set)."""
    path = os.path.join(out, "runs", point.series, point.name, "scene.toml")
    if point.restart:
        over = {"scene.name": f"{point.series}-{point.name}",
                **{k: parse_value(v) if isinstance(v, str) else v for k, v in point.overrides.items()}}
        header = f"densus reproduce point {point.key}: restart of runs/{point.restart} with\n" + \
                 "\n".join(f"  {k} = {toml_value(v)}" for k, v in over.items())
        return toml_text(apply({}, over), header), over
    resolved, over = resolved_scene(point, densus, os.path.dirname(path), extra)
    header = f"densus reproduce point {point.key}: {os.path.relpath(point.base, ROOT)} with\n" + \
             "\n".join(f"  {k} = {toml_value(v)}" for k, v in over.items())
    return toml_text(resolved, header), over


def write_scenes(points, out, densus):
    """Write OUT/runs/<series>/<name>/scene.toml for every point (not the derived ones: their scene waits
    for the runs they need, write_derived); returns {series/name: metadata}."""
    table = {}
    for p in points:
        p = p if isinstance(p, Point) else Point(*p)
        if p.key in table:
            raise ValueError(f"point {p.key} listed twice")
        path = os.path.join(out, "runs", p.series, p.name, "scene.toml")
        if p.derive:
            over = {"scene.name": f"{p.series}-{p.name}", **p.overrides}
        else:
            text, over = scene_text(p, densus, out)
            write_if_changed(path, text)
        table[p.key] = {"series": p.series, "name": p.name, "label": p.label, "pairs": p.pairs,
                        "overrides": dict(over), "needs": list(p.needs), "restart": p.restart,
                        "derive": list(p.derive), "may_fail": p.may_fail, "info": dict(p.info), "point": p}
    for key, t in table.items():
        for k in t["needs"] + ([t["restart"]] if t["restart"] else []):
            if k not in table:
                raise ValueError(f"point {key} needs {k}, which is not a point of this workflow")
        if t["restart"] and (t["may_fail"] or t["derive"]):
            raise ValueError(f"point {key}: a restart point can neither fail nor derive overrides")
    return table


def write_derived(point, out, densus, extra):
    """Write the scene of a derived point with its derived overrides `extra` (always: it is the output of
    the job that derived them, and the runs it came from are newer)."""
    path = os.path.join(out, "runs", point.series, point.name, "scene.toml")
    text, _ = scene_text(point, densus, out, extra)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    tmp = f"{path}.{os.getpid()}.tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)
