"""Open a densus run (run.h5, summary.json beside it) into numpy arrays; h5py only, no densus code.

The layout is that of README.md (Outputs) and docs/pairs-format.md: H5MD 1.1 with `/parameters` (the
resolved scene as TOML), `/observables/<name>/{step,time,value}`, the particle frames
`/particles/grains/<element>/{step,time,value}`, the per-pair rows `/pairs/NNNNNN` and, in coupled runs, the
pore frames `/fluid/NNNNNN`. Every read opens the file, copies what it needs and closes it again: a Run holds
no HDF5 handle, so a run still being written can be read between its flushes.

    run = Run("out/dry")                 # the directory, or its run.h5
    obs = run.observables()              # {"strain": array, "mu": array, ...}; obs.step, obs.time
    frame = run.frame(-1, by_id=True)    # the last particle frame, rows sorted by particle id
    rows = run.pairs(-1)                 # the last /pairs frame: columns and attributes
"""
import json
import os
import tomllib

import h5py
import numpy as np

GRAINS = "particles/grains"
# The per-particle elements of a frame (docs/pairs-format.md, "Particles").
PARTICLE_ELEMENTS = ("position", "velocity", "angular_velocity", "force", "radius", "id", "body")


def _text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


class Series:
    """One observable: `step`, `time` and `value`, 1-D arrays of the same length."""

    def __init__(self, step, time, value):
        self.step, self.time, self.value = step, time, value

    def __len__(self):
        return len(self.value)

    def __iter__(self):  # step, time, value = run.series("mu")
        return iter((self.step, self.time, self.value))


class Observables(dict):
    """name -> values of every observable (1-D arrays). `step` and `time` are those of the `strain` series,
    which every column shares except those that start later (a column a restarted run adds): Run.series gives
    each column its own steps."""

    step = None
    time = None


class ParticleFrame(dict):
    """One particle frame: element -> array (position (N, 3), velocity, angular_velocity, force, radius (N,),
    id, body) with `step`, `time`, `index` (frame number) and `box` (L_x, H, L_z)."""

    step = time = index = None
    box = None


class PairsFrame(dict):
    """One /pairs frame: column -> array (docs/pairs-format.md: id_i, id_j, body, position_i, normal, branch,
    gap, v_n, v_t, f_contact, f_lub_normal, f_lub_shear, torque_i, torque_j, contact, lub_power, ...) with
    the attributes `step`, `time`, `strain`, `box_edges` (L_x, H, L_z), `volume` (L_x H L_z, the volume the
    observables of that step divide by), `force_time`, `plate_y`, `name` (the group) and `index`."""

    step = time = strain = volume = force_time = index = None
    box_edges = plate_y = None
    name = ""

    @property
    def spheres(self):
        """Mask of the sphere-pair rows (id_j >= 0); the others are sphere-plate rows."""
        return self["id_j"] >= 0


class FluidFrame(dict):
    """One /fluid frame of a coupled run: pressure (n_pores,) Pa, volume (n_pores,) m^3 and vertices
    (n_pores, 4): particle indices into the particle frame of the same step, -1 the bottom plate, -2 the top."""

    step = time = index = None


class Run:
    """A densus run: `Run(directory)` or `Run(path/to/run.h5)`."""

    def __init__(self, path):
        path = os.fspath(path)
        if os.path.isdir(path):
            path = os.path.join(path, "run.h5")
        if not os.path.exists(path):
            raise FileNotFoundError(f"{path}: no such run file")
        self.path = path
        self.dir = os.path.dirname(os.path.abspath(path))
        self._scene = None

    def __repr__(self):
        return f"Run({self.path!r})"

    def file(self):
        """The HDF5 file, opened read-only (use it in a `with` block for anything this class does not read)."""
        return h5py.File(self.path, "r")

    # --- the scene and the summary ---
    @property
    def scene(self):
        """The resolved scene stored in /parameters: {section: {key: value}} (every default filled in)."""
        if self._scene is None:
            with self.file() as f:
                self._scene = tomllib.loads(_text(f["parameters"].attrs["scene"]))
        return self._scene

    def setting(self, key, default=None):
        """One scene value by its dotted name, e.g. run.setting("shear.normal_stress")."""
        section, _, name = key.partition(".")
        return self.scene.get(section, {}).get(name, default)

    @property
    def summary(self):
        """summary.json beside run.h5 as a dict (null -> None), or None when there is none."""
        try:
            with open(os.path.join(self.dir, "summary.json")) as f:
                return json.load(f)
        except FileNotFoundError:
            return None

    # --- observables ---
    def observable_names(self):
        with self.file() as f:
            return sorted(f["observables"].keys()) if "observables" in f else []

    def series(self, name):
        """One observable with its own steps and times (KeyError names what the run has)."""
        with self.file() as f:
            g = f.get(f"observables/{name}")
            if g is None:
                have = sorted(f["observables"].keys()) if "observables" in f else []
                raise KeyError(f"{self.path}: no observable {name!r} (it has {', '.join(have)})")
            return Series(g["step"][:], g["time"][:], g["value"][:])

    def observables(self, names=None, skip_first=False):
        """The observables as {name: values}; `names` limits them (missing ones are left out).

        skip_first drops row 0 of every column, the state before the first shear step of a run started
        from a packing (no plate force yet: mu = 0 there).
        """
        out = Observables()
        with self.file() as f:
            o = f.get("observables")
            if o is None:
                return out
            keys = list(o.keys()) if names is None else [n for n in names if n in o]
            cut = slice(1, None) if skip_first else slice(None)
            for n in keys:
                out[n] = o[n]["value"][cut]
            ref = o["strain"] if "strain" in o else (o[keys[0]] if keys else None)
            if ref is not None:
                out.step, out.time = ref["step"][cut], ref["time"][cut]
        return out

    # --- particle frames ---
    def particle_steps(self):
        """Shear steps of the particle frames."""
        with self.file() as f:
            return f[f"{GRAINS}/position/step"][:] if f"{GRAINS}/position" in f else np.zeros(0, np.int64)

    def particle_frame_count(self):
        return len(self.particle_steps())

    def frame(self, k=-1, by_id=False):
        """Particle frame k (negative from the end). by_id=True sorts the rows by particle id (the run
        reorders its particles in memory: row r of two frames is not the same sphere unless sorted)."""
        with self.file() as f:
            g = f[GRAINS]
            count = len(g["position/step"])
            index = k + count if k < 0 else k
            if not 0 <= index < count:
                raise IndexError(f"{self.path}: particle frame {k} of {count}")
            fr = ParticleFrame()
            for e in PARTICLE_ELEMENTS:
                if e in g:
                    fr[e] = g[f"{e}/value"][index]
            fr.step = int(g["position/step"][index])
            fr.time = float(g["position/time"][index])
            fr.index = index
            if "box/edges/value" in g:
                fr.box = np.asarray(g["box/edges/value"][index], float)
        if by_id and "id" in fr:
            order = np.argsort(fr["id"], kind="stable")
            for e in list(fr):
                fr[e] = fr[e][order]
        return fr

    # --- /pairs frames ---
    def pairs_names(self):
        """The /pairs groups in frame order."""
        with self.file() as f:
            return sorted(f["pairs"].keys()) if "pairs" in f else []

    def pairs(self, k=-1, columns=None):
        """/pairs frame k (negative from the end; or a group name) with every column, or only `columns`."""
        names = self.pairs_names()
        if not names:
            raise ValueError(f"{self.path}: no /pairs frames (set output.pairs_interval > 0 in the scene)")
        name = k if isinstance(k, str) else names[k]
        with self.file() as f:
            g = f["pairs"][name]
            fr = PairsFrame()
            for c in (g.keys() if columns is None else columns):
                fr[c] = g[c][:]
            a = g.attrs
            fr.name, fr.index = name, names.index(name)
            fr.step, fr.time, fr.strain = int(a["step"]), float(a["time"]), float(a["strain"])
            if not isinstance(a["box_edges"], (bytes, str)):  # text "L_x H L_z" in runs before the exact export
                fr.box_edges = np.asarray(a["box_edges"], float).reshape(3)
                fr.volume = float(np.prod(fr.box_edges))
            fr.force_time = float(a["force_time"]) if "force_time" in a else None
            fr.plate_y = np.asarray(a["plate_y"], float) if "plate_y" in a else None
        return fr

    def pairs_frames(self, from_strain=None, columns=None):
        """Every /pairs frame at strain >= from_strain (None: all), in order."""
        for name in self.pairs_names():
            fr = self.pairs(name, columns)
            if from_strain is None or fr.strain >= from_strain:
                yield fr

    # --- /fluid frames ---
    def fluid_names(self):
        with self.file() as f:
            return sorted(f["fluid"].keys()) if "fluid" in f else []

    def fluid(self, k=-1):
        """/fluid frame k of a coupled run (negative from the end)."""
        names = self.fluid_names()
        if not names:
            raise ValueError(f"{self.path}: no /fluid frames (a run with fluid.coupling = true writes them)")
        name = k if isinstance(k, str) else names[k]
        with self.file() as f:
            g = f["fluid"][name]
            fr = FluidFrame(pressure=g["pressure"][:], volume=g["volume"][:],
                            vertices=g["vertices"][:].reshape(-1, 4))
            fr.step, fr.time, fr.index = int(g.attrs["step"]), float(g.attrs["time"]), names.index(name)
        return fr


def open_run(path):
    """Run(path): a run directory or its run.h5."""
    return Run(path)


def series_dir(out, series):
    """The directory of a series' runs: OUT/runs/<series> when OUT is a workflow's directory (tools/reproduce,
    `tools/sweep grid`), else OUT itself (a directory that holds the runs)."""
    d = os.path.join(out, "runs", series)
    return d if os.path.isdir(d) else out
