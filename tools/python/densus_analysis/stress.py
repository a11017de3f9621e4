"""The stress of each part from the /pairs rows (docs/pairs-format.md, "What the rows sum to").

sigma_ab^part = (1/V) sum over every row (sphere pairs and sphere-plate rows) of f_a l_b, f the force of that
part on sphere i (columns f_contact, f_lub_normal, f_lub_shear), l the branch and V = L_x H L_z of the frame's
box_edges: tension-positive, the volume the observables of the same step divide by. Each part equals its
observable (sigma_{xy,yy,xx,zz}_contact, sigma_{xy,yy}_lub_normal, sigma_{xy,yy}_lub_shear) to round-off.
"""
import numpy as np

PARTS = {"contact": "f_contact", "lub_normal": "f_lub_normal", "lub_shear": "f_lub_shear"}
AXIS = {"x": 0, "y": 1, "z": 2}


def virial(force, branch, volume):
    """(1/V) sum_rows f (x) l as a 3x3 array: element [a, b] = (1/V) sum f_a l_b."""
    force, branch = np.asarray(force, float), np.asarray(branch, float)
    return (force[:, :, None] * branch[:, None, :]).sum(axis=0) / volume


def stress_parts(frame, rows=None):
    """{part: 3x3 stress} of a Run.pairs frame for the parts it has; rows: a mask or index of the rows to
    sum (default all, which is what the observables count)."""
    if frame.volume is None:
        raise ValueError(f"{frame.name}: box_edges is text (a run before the exact export); give the volume")
    sel = slice(None) if rows is None else rows
    return {part: virial(frame[col][sel], frame["branch"][sel], frame.volume)
            for part, col in PARTS.items() if col in frame}


def observable_name(part, component):
    """'sigma_xy_contact' for ("contact", "xy")."""
    return f"sigma_{component}_{part}"


def against_observables(run, frame, components=("xy", "yy", "xx", "zz")):
    """{observable name: (from the rows, the observable)} for every part and component that the run observed
    at the frame's step (observables are rows every run.observe_interval steps: a frame at another step
    has none)."""
    obs = run.observables()
    hit = np.nonzero(obs.step == frame.step)[0]
    if not len(hit):
        return {}
    r = int(hit[0])
    out = {}
    for part, s in stress_parts(frame).items():
        for c in components:
            name = observable_name(part, c)
            if name in obs:
                out[name] = (float(s[AXIS[c[0]], AXIS[c[1]]]), float(obs[name][r]))
    return out
