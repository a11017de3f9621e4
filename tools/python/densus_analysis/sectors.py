"""Angular distributions of the pair microstructure in the shear plane (docs/model.md section 8; the paper's
section on distributions, Marzougui, Chareyre & Chauchat).

theta is the angle of the pair normal n in the x-y plane, theta = atan2(n_y, n_x). A pair is the same
pair read from either sphere (n -> -n, l -> -l, f -> -f, v_t -> -v_t leave every quantity below
unchanged), so theta is folded into [0, pi) and every pair lands in exactly one sector; the paper's
figures are pi-periodic for this reason. Sectors of width w tile [0, pi).

Two ways of selecting the pairs of a sector (argument `band`):
- band = None (default): every pair, by the direction of n projected on the x-y plane; the sector's
  measure is dS = w (radians). Then sum_sectors P w = N_c / N_s and sum_sectors sigma(theta) w equals the
  stress of all rows.
- band = beta (radians): only pairs within beta/2 of the x-y plane (|asin n_z| < beta/2): the paper's
  patches dS on the unit sphere around directions M in the plane; dS = w 2 sin(beta/2) (steradians).

Per sector (the paper's definitions, normalised as its figure):
- P = N_c / (dS N_s): contacts (h < eps, the `contact` flag) per sphere and per unit angle.
- h/(2a): mean over the sector's interactions (every row, contact or lubrication) of gap / (2a), a the
  pair's mean radius.
- v_n/(2a gammadot): mean of (v_j - v_i).n / (2a gammadot); positive when the spheres separate.
- v_s/(2a gammadot): mean of the signed sliding velocity v_t . s / (2a gammadot), s = (n x e_z)/|n x e_z|
  the in-plane tangent pointing along +x for n = +y. For spheres following the mean shear v_x = gammadot y
  and spinning at -gammadot/2 it is -(2a + h) gammadot cos(2 theta)/2 (levers a + h/2): positive on
  (pi/4, 3pi/4), largest at pi/2, the sign of the paper's figure.
- sigma_xy^part / T_y = (1 / (V dS T_y)) sum_sector f_x l_y, f the force on i of that part (contact,
  normal lubrication, shear lubrication) and l = x_j - x_i; T_y the scene's normal stress.
- f_n / <f_n>: the mean normal contact force of the sector's contacts, f_n = -f_contact . n (compressive
  positive: the contact force on i points from j to i), over its mean over every contact of the frame; the
  angular distribution of the contact forces (Rothenburg & Bathurst, Geotechnique 39 (1989) 601: 1 +
  a_n cos 2(theta - theta_n)). NaN where a sector has no contact.
"""
import numpy as np

QUANTITIES = ("P", "h_2a", "vn", "vs", "sxy_contact", "sxy_lub_normal", "sxy_lub_shear", "fn")
LABELS = {
    "P": r"$P(\theta)$",
    "h_2a": r"$\overline{h}/2a$",
    "vn": r"$\overline{v_n}/2a\dot\gamma$",
    "vs": r"$\overline{v_s}/2a\dot\gamma$",
    "sxy_contact": r"$\sigma^C_{xy}(\theta)/T_y$",
    "sxy_lub_normal": r"$\sigma^{L,n}_{xy}(\theta)/T_y$",
    "sxy_lub_shear": r"$\sigma^{L,s}_{xy}(\theta)/T_y$",
    "fn": r"$\overline{f_n}(\theta)/\langle f_n\rangle$",
}
STRESS_PARTS = {"sxy_contact": "contact", "sxy_lub_normal": "lub_normal", "sxy_lub_shear": "lub_shear"}


def sector_count(width):
    """Number of sectors of `width` radians tiling [0, pi); the width must divide pi."""
    n = int(round(np.pi / width))
    if n < 1 or abs(n * width - np.pi) > 1e-9 * np.pi:
        raise ValueError(f"sector width {np.degrees(width):g} deg does not divide 180 deg")
    return n


def centres(width):
    n = sector_count(width)
    return (np.arange(n) + 0.5) * (np.pi / n)


def folded_angle(normal):
    """theta in [0, pi) of n projected on the x-y plane (n and -n give the same theta)."""
    theta = np.mod(np.arctan2(normal[:, 1], normal[:, 0]), np.pi)
    return np.where(theta >= np.pi, 0.0, theta)  # mod can round up to pi itself


def sliding_velocity(normal, v_t):
    """v_t . s with s = (n x e_z)/|n x e_z| = (n_y, -n_x, 0)/|.|: odd in n like v_t, so the product is even."""
    s = np.stack([normal[:, 1], -normal[:, 0], np.zeros(len(normal))], axis=1)
    norm = np.linalg.norm(s, axis=1)
    return np.where(norm > 0, (v_t * s).sum(1) / np.where(norm > 0, norm, 1), 0.0)


def frame_sectors(fr, width, band=None):
    """The distributions of one frame: dict quantity -> (nsec,) array (NaN for a mean over an empty sector)."""
    n = sector_count(width)
    theta = folded_angle(fr.normal)
    k = np.minimum((theta / (np.pi / n)).astype(int), n - 1)
    dS = width
    keep = np.ones(len(theta), dtype=bool)
    if band is not None:
        elevation = np.arcsin(np.clip(fr.normal[:, 2], -1, 1))
        keep = np.abs(elevation) < 0.5 * band
        dS = width * 2 * np.sin(0.5 * band)
    k = np.where(keep, k, n)  # bin n collects what the band leaves out; dropped below
    out = {}
    count = np.bincount(k, minlength=n + 1)[:n].astype(float)
    contacts = np.bincount(k, weights=fr.contact.astype(float), minlength=n + 1)[:n]
    out["P"] = contacts / (dS * fr.spheres)
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = 2 * fr.a
        out["h_2a"] = np.bincount(k, weights=fr.gap / scale, minlength=n + 1)[:n] / count
        vscale = scale * fr.shear_rate
        out["vn"] = np.bincount(k, weights=fr.v_n / vscale, minlength=n + 1)[:n] / count
        vs = sliding_velocity(fr.normal, fr.v_t)
        out["vs"] = np.bincount(k, weights=vs / vscale, minlength=n + 1)[:n] / count
    for q, part in STRESS_PARTS.items():
        f = fr.forces.get(part)
        if f is None:
            out[q] = np.zeros(n)
            continue
        w = f[:, 0] * fr.branch[:, 1]
        out[q] = np.bincount(k, weights=w, minlength=n + 1)[:n] / (fr.volume * dS * fr.normal_stress)
    fc = fr.forces.get("contact")
    with np.errstate(invalid="ignore", divide="ignore"):
        if fc is None:
            out["fn"] = np.full(n, np.nan)
        else:
            c = fr.contact.astype(float)
            fn = -(fc * fr.normal).sum(1) * c
            mean_all = fn.sum() / c.sum() if c.sum() > 0 else np.nan
            out["fn"] = np.bincount(k, weights=fn, minlength=n + 1)[:n] / contacts / mean_all
    out["count"] = count
    out["dS"] = dS
    return out


def average(frames, width, band=None):
    """Mean over frames and the frame-to-frame standard error std/sqrt(n_frames) (0 with one frame).

    Frames closer than the decorrelation strain are not independent: the error is then a lower bound.
    """
    per = [frame_sectors(fr, width, band) for fr in frames]
    res = {"theta": centres(width), "frames": len(per), "width": width, "band": band, "dS": per[0]["dS"]}
    for q in QUANTITIES + ("count",):
        stack = np.array([p[q] for p in per])
        with np.errstate(invalid="ignore"):
            ok = np.isfinite(stack).sum(0)
            mean = np.where(ok > 0, np.nansum(stack, 0) / np.maximum(ok, 1), np.nan)
            dev = np.where(np.isfinite(stack), stack - mean, 0.0)
            var = (dev ** 2).sum(0) / np.maximum(ok - 1, 1)
            err = np.where(ok > 1, np.sqrt(var / np.maximum(ok, 1)), 0.0)
        res[q] = mean
        res[q + "_err"] = err
    return res


def totals(fr):
    """Whole-sample figures of one frame the sector densities must integrate to (band = None)."""
    out = {"contacts_per_sphere": float(fr.contact.sum()) / fr.spheres, "rows": len(fr.gap)}
    for q, part in STRESS_PARTS.items():
        f = fr.forces.get(part)
        out[q] = 0.0 if f is None else float((f[:, 0] * fr.branch[:, 1]).sum() / (fr.volume * fr.normal_stress))
    return out
