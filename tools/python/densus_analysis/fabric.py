"""Fabric of the contact network: the second-order fabric tensor of the contact normals (Satake 1982; Oda,
Konishi & Nemat-Nasser 1982) and its anisotropy in the shear plane (Rothenburg & Bathurst, Geotechnique 39
(1989) 601).

F = sum_c w_c n_c (x) n_c / sum_c w_c over the contacts c (unit normals n_c, weights w_c, default 1): trace 1,
I/3 for isotropic normals. In the shear plane, the normals' angular density P(theta) = (1 + a cos 2(theta -
theta_a)) / pi has the x-y block of F with eigenvalues lambda_1 >= lambda_2, a = 2 (lambda_1 - lambda_2) /
(lambda_1 + lambda_2) and theta_a the direction of the major eigenvector: `planar_anisotropy`.
"""
import numpy as np


def fabric_tensor(normal, weight=None):
    """sum w n (x) n / sum w over the rows of `normal` (N, 3); NaN for no row."""
    n = np.asarray(normal, float)
    w = np.ones(len(n)) if weight is None else np.asarray(weight, float)
    total = w.sum()
    if len(n) == 0 or total == 0:
        return np.full((3, 3), np.nan)
    return (w[:, None, None] * n[:, :, None] * n[:, None, :]).sum(axis=0) / total


def planar_anisotropy(F):
    """(a, theta_a) of the x-y block of a fabric tensor: a = 2 (l1 - l2) / (l1 + l2), theta_a in [0, pi) the
    direction of the major principal axis (in a simple shear v_x = gammadot y the contacts gather along the
    compressive axis, theta_a near 3 pi/4)."""
    Fxx, Fyy, Fxy = F[0, 0], F[1, 1], F[0, 1]
    half = np.hypot(0.5 * (Fxx - Fyy), Fxy)
    trace = Fxx + Fyy
    theta = np.mod(0.5 * np.arctan2(2 * Fxy, Fxx - Fyy), np.pi)
    return float(4 * half / trace), float(theta)


def contact_fabric(frame, spheres_only=True):
    """The fabric tensor of a Run.pairs frame's contacts (contact flag 1): sphere pairs only by default (the
    plate rows' normals are all +-y)."""
    keep = frame["contact"].astype(bool)
    if spheres_only:
        keep &= frame["id_j"] >= 0
    return fabric_tensor(frame["normal"][keep])


def coordination(frame, spheres):
    """Mean number of sphere-sphere contacts per sphere, 2 C / N (C the contacts among the rows)."""
    keep = frame["contact"].astype(bool) & (frame["id_j"] >= 0)
    return 2.0 * float(keep.sum()) / spheres
