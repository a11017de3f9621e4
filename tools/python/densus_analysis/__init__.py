"""densus_analysis: reading densus runs and the analysis users otherwise write by hand (docs/python.md).

- Run / open_run (runfile): run.h5 into numpy arrays: the scene, summary.json, observables, particle frames,
  /pairs and /fluid frames; series_dir: where a workflow's directory keeps a series' runs.
- stress: the stress parts from the /pairs rows (equal to the observables to round-off).
- fabric: the fabric tensor of the contact normals and its anisotropy in the shear plane.
- sectors, pairs, figures, distributions: the angular distributions of contacts, gaps, velocities and
  forces in the shear plane (docs/model.md section 8), their tables and figures.
- steady: block averages, MSER-5 and the run's stopping rule, as the C++ computes them.
- boyer: the law of Boyer, Guazzelli & Pouliquen (2011), mu(Iv) and phi(Iv).

Needs numpy and h5py (matplotlib for the figures); Debian's python3-numpy, python3-h5py, python3-matplotlib.
"""
from . import boyer, fabric, stress, steady
from .fabric import contact_fabric, fabric_tensor, planar_anisotropy
from .runfile import Run, open_run, series_dir
from .steady import batch_means, block_average, mser5, steady_state, stop_index
from .stress import stress_parts

__version__ = "0.1"
__all__ = ["Run", "open_run", "series_dir", "boyer", "fabric", "stress", "steady", "stress_parts", "fabric_tensor",
           "contact_fabric", "planar_anisotropy", "block_average", "batch_means", "mser5", "steady_state",
           "stop_index"]
