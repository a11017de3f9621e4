"""The rheology of dense suspensions of Boyer, Guazzelli & Pouliquen, Phys. Rev. Lett. 107 (2011) 188301,
the law densus is compared with (docs/model.md section 9): fitted to pressure-imposed experiments,

    mu(Iv)  = mu_c(Iv) + mu_h(Iv),  mu_c = MU1 + (MU2 - MU1) / (1 + I0 / Iv),  mu_h = Iv + 5/2 PHI_M Iv^(1/2)
    phi(Iv) = PHI_M / (1 + Iv^(1/2))

mu_c is the contact part, mu_h the hydrodynamic one. Iv = eta gammadot / P (0 is the dry, quasi-static
limit: mu = MU1, phi = PHI_M). Scalars give floats, arrays give arrays.
"""
import numpy as np

MU1 = 0.32    # mu at Iv -> 0
MU2 = 0.7     # the contact part's limit at large Iv
I0 = 0.005    # the contact part's crossover viscous number
PHI_M = 0.585  # solid fraction at Iv -> 0


def _out(x):
    return float(x) if np.ndim(x) == 0 else x


def mu_contact(iv):
    """MU1 + (MU2 - MU1) / (1 + I0 / Iv), written as (MU2 - MU1) Iv / (Iv + I0) so that Iv = 0 gives MU1."""
    iv = np.asarray(iv, dtype=float)
    return _out(MU1 + (MU2 - MU1) * iv / (iv + I0))


def mu_hydro(iv):
    """Iv + 5/2 PHI_M Iv^(1/2)."""
    iv = np.asarray(iv, dtype=float)
    return _out(iv + 2.5 * PHI_M * np.sqrt(iv))


def mu(iv):
    """The effective friction T_x / T_y at viscous number Iv."""
    iv = np.asarray(iv, dtype=float)
    return _out(np.asarray(mu_contact(iv)) + np.asarray(mu_hydro(iv)))


def phi(iv):
    """The solid fraction at viscous number Iv."""
    iv = np.asarray(iv, dtype=float)
    return _out(PHI_M / (1 + np.sqrt(iv)))
