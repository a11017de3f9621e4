"""Read the /pairs frames of a densus run.h5 into plain numpy arrays (h5py only, no densus code).

The layout is described in docs/pairs-format.md. Everything a distribution needs is gathered per frame:
the rows (normal, branch, gap, velocities, forces, contact flag), the pair mean radius a, the sample
volume V = L_x H L_z, the number of spheres N_s, the shear rate and the normal stress of the scene.
"""
import tomllib
from dataclasses import dataclass, field

import h5py
import numpy as np


@dataclass
class Frame:
    """One /pairs frame. Vectors are (P, 3); scalars per row are (P,)."""
    step: int
    time: float
    strain: float
    normal: np.ndarray
    branch: np.ndarray
    gap: np.ndarray
    a: np.ndarray  # pair mean radius (a_i + a_j)/2, or the sphere radius for a plate row
    v_n: np.ndarray
    v_t: np.ndarray
    contact: np.ndarray  # bool
    forces: dict = field(default_factory=dict)  # "contact", "lub_normal", "lub_shear" -> (P, 3), force on i
    volume: float = 1.0
    spheres: int = 1
    shear_rate: float = 1.0
    normal_stress: float = 1.0
    source: str = ""


FORCE_PARTS = {"contact": "f_contact", "lub_normal": "f_lub_normal", "lub_shear": "f_lub_shear"}


def _edges(value):
    """box_edges: three float64 (L_x, H, L_z); runs written before the exact export have "Lx H Lz" text."""
    if isinstance(value, (bytes, str)):
        text = value.decode() if isinstance(value, bytes) else value
        return np.array([float(t) for t in text.split()]), False
    return np.asarray(value, dtype=float).reshape(3), True


def _series(f, name):
    g = f.get(f"observables/{name}")
    if g is None:
        return None
    return g["step"][:], g["time"][:], g["value"][:]


def scene(f):
    """The resolved scene stored in /parameters (a dict of TOML sections)."""
    text = f["parameters"].attrs["scene"]
    return tomllib.loads(text.decode() if isinstance(text, bytes) else text)


def _radius_by_id(f):
    g = f.get("particles/grains")
    if g is None or "radius" not in g:
        return {}
    return dict(zip(g["id/value"][0].tolist(), g["radius/value"][0].tolist()))


def read_frames(path, from_strain=None, plates=False):
    """The /pairs frames of run.h5 at strain >= from_strain (None: the scene's run.average_from_strain).

    Rows with a plate partner (id_j = -1 bottom, -2 top) are dropped unless plates=True:
    the paper's distributions are those of sphere pairs; with them the stress densities sum to the
    whole contact observable (they all land at theta = 90 deg).
    """
    frames = []
    with h5py.File(path, "r") as f:
        if "pairs" not in f or len(f["pairs"]) == 0:
            raise ValueError(f"{path}: no /pairs frames (set output.pairs_interval > 0 in the scene)")
        sc = scene(f)
        if from_strain is None:
            from_strain = float(sc.get("run", {}).get("average_from_strain", 0.0))
        normal_stress = float(sc.get("shear", {}).get("normal_stress", 1.0))
        spheres = int(f["particles/grains/radius/value"].shape[1])
        radius = _radius_by_id(f)
        H = _series(f, "H")
        box = f["particles/grains/box/edges/value"][0] if "particles/grains/box/edges/value" in f else None
        strain = _series(f, "strain")
        names = sorted(f["pairs"].keys())
        pstep = np.array([f["pairs"][n].attrs["step"] for n in names])
        ptime = np.array([f["pairs"][n].attrs["time"] for n in names], dtype=float)
        pstrain = np.array([f["pairs"][n].attrs["strain"] for n in names], dtype=float)
        rate = _shear_rates(strain, ptime, pstrain)
        for k, name in enumerate(names):
            if pstrain[k] < from_strain:
                continue
            g = f["pairs"][name]
            (Lx, Hf, Lz), exact = _edges(g.attrs["box_edges"])
            if not exact:  # 6-digit text of older runs: L_x, L_z from the box, H from the observable
                if box is not None:
                    Lx, Lz = box[0], box[2]
                if H is not None and pstep[k] in H[0]:
                    Hf = float(H[2][np.searchsorted(H[0], pstep[k])])
            fr = Frame(step=int(pstep[k]), time=float(ptime[k]), strain=float(pstrain[k]),
                       normal=g["normal"][:], branch=g["branch"][:], gap=g["gap"][:], a=None,
                       v_n=g["v_n"][:], v_t=g["v_t"][:], contact=g["contact"][:].astype(bool),
                       volume=float(Lx * Hf * Lz), spheres=spheres, shear_rate=float(rate[k]),
                       normal_stress=normal_stress, source=f"{path}:/pairs/{name}")
            fr.forces = {part: g[ds][:] for part, ds in FORCE_PARTS.items() if ds in g}
            fr.a = _pair_radius(g, fr, radius)
            if not plates:
                _keep(fr, g["id_j"][:] >= 0)
            frames.append(fr)
    if not frames:
        raise ValueError(f"{path}: no /pairs frame at strain >= {from_strain}")
    return frames


def _keep(fr, mask):
    if mask.all():
        return
    for name in ("normal", "branch", "gap", "a", "v_n", "v_t", "contact"):
        setattr(fr, name, getattr(fr, name)[mask])
    fr.forces = {k: v[mask] for k, v in fr.forces.items()}


def _pair_radius(g, fr, radius):
    """a = (|l| - h)/2 between two spheres (exact: |l| = a_i + a_j + h); a plate row (id_j < 0) uses a_i."""
    a = 0.5 * (np.linalg.norm(fr.branch, axis=1) - fr.gap)
    id_j = g["id_j"][:]
    plate = id_j < 0
    if plate.any():
        id_i = g["id_i"][:]
        a[plate] = [radius[int(i)] for i in id_i[plate]]
    return a


def _shear_rates(strain, ptime, pstrain):
    """gammadot = d strain / dt at each frame, from the strain observable (or the frames themselves)."""
    if strain is not None and len(strain[1]) >= 2:
        t, s = strain[1], strain[2]
        return np.interp(ptime, t, np.gradient(s, t))
    if len(ptime) >= 2:
        return np.interp(ptime, ptime, np.gradient(pstrain, ptime))
    return np.full(len(ptime), np.nan)  # one frame and no strain observable: velocities stay unnormalised
