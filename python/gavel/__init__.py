"""gavel from Python: read run files into pandas, run simulations in-process, and the analysis
estimators of `gavel analyze` on numpy arrays (docs/python.md).

    import gavel
    path = gavel.run("ci", out="ci.h5", set={"loading.until_strain": 0.001})
    with gavel.open(path) as run:
        run.catalog            # pandas.DataFrame, one row per avalanche
        run.timeseries         # pandas.DataFrame, one row per time-series sample
        run.units["catalog"]   # {"energy_drop": "J", ...}, also in run.catalog.attrs["units"]
        run.config["loading"]["strain_rate"]   # the resolved configuration, nested dicts
    gavel.analysis.fit_truncated_power_law(x, xmin, xmax)

The compiled module gavel._gavel binds the project's C++ libraries: gavel.run is `gavel run`
(host/run/RunCommand), gavel.analysis the estimators of analysis/. Every error those libraries
report is raised as gavel.Error, a subclass of ValueError, with their message.
"""
import atexit
import os

import h5py
import numpy as np
import pandas as pd

from . import _gavel
from . import analysis
from ._gavel import Error

Error.__module__ = "gavel"

__all__ = ["Error", "RunFile", "analysis", "backends", "open", "presets", "resume", "run"]
__version__ = _gavel.__version__

# Kokkos is initialised by the first run of the process and finalised once, at exit
atexit.register(_gavel.finalize)


def backends():
    """The Kokkos execution spaces compiled in, e.g. ['serial', 'openmp']."""
    return _gavel.backends().split()


def presets():
    """The names of the built-in presets (`gavel presets` describes them)."""
    return list(_gavel.preset_names())


def _plain(value):
    """An HDF5 attribute as a Python value: str for strings, int/float for numeric scalars."""
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.ndarray):
        return [_plain(v) for v in value.tolist()] if value.dtype.kind in "SO" else value
    if isinstance(value, np.generic):
        return value.item()
    return value


class RunFile:
    """A gavel run file opened for reading (gavel.open).

    While it is open the file holds a shared lock, the lock `gavel info` takes: a file a run is
    writing is refused with gavel.Error, and a run cannot write it until close(). Use it as a
    context manager, or call close().
    """

    def __init__(self, path):
        self.path = os.fspath(path)
        self._lock = _gavel.ReadLock(self.path)
        try:
            self._file = h5py.File(self.path, "r")
        except OSError as error:
            self._lock.release()
            raise Error(f"gavel.open: {self.path} is not an HDF5 file ({error})") from None
        if _plain(self._file.attrs.get("format", b"")) != "gavel-run":
            self.close()
            raise Error(f"gavel.open: {path} is not a gavel run file (no root attribute "
                        "format = 'gavel-run')")
        self._tables = {}

    # ---- life ----------------------------------------------------------------------------
    def close(self):
        """Closes the file and releases its lock."""
        if getattr(self, "_file", None) is not None:
            self._file.close()
            self._file = None
        if getattr(self, "_lock", None) is not None:
            self._lock.release()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        self.close()

    def __repr__(self):
        if self._file is None:
            return f"<gavel.RunFile {self.path} (closed)>"
        a = self.attrs
        return (f"<gavel.RunFile {self.path}: preset {a.get('preset', '')!r}, "
                f"{a.get('avalanches', 0)} avalanches, {a.get('steps', 0)} steps, "
                f"{self.snapshot_count} snapshots>")

    def _h5(self):
        if self._file is None:
            raise Error(f"gavel.RunFile: {self.path} is closed")
        return self._file

    # ---- contents ------------------------------------------------------------------------
    @property
    def attrs(self):
        """The root attributes (preset, seed, backend, steps, avalanches, finished, ...)."""
        return {k: _plain(v) for k, v in self._h5().attrs.items()}

    @property
    def sample(self):
        """The attributes of /sample: the prepared sample (N, porosity0, timestep, ...)."""
        f = self._h5()
        return {k: _plain(v) for k, v in f["sample"].attrs.items()} if "sample" in f else {}

    @property
    def config(self):
        """The resolved configuration of the run (/config/toml) as nested dicts:
        run.config["loading"]["until_strain"]; see docs/configuration.md for the keys."""
        try:
            import tomllib  # Python 3.11+
        except ImportError:  # older Pythons: the same parser as the package tomli
            import tomli as tomllib
        f = self._h5()
        if "config/toml" not in f:
            return {}
        return tomllib.loads(_plain(f["config/toml"][()]))

    @property
    def config_toml(self):
        """The resolved configuration as stored, TOML text (what `gavel run FILE` accepts)."""
        f = self._h5()
        return _plain(f["config/toml"][()]) if "config/toml" in f else ""

    def _table(self, group):
        if group not in self._tables:
            f = self._h5()
            columns, units, descriptions = {}, {}, {}
            if group in f:
                datasets = {k: v for k, v in f[group].items()
                            if isinstance(v, h5py.Dataset) and v.ndim == 1}
                # a run that stopped early may leave columns of unequal length: the rows all
                # columns have (as the C++ reader and gavel analyze read them)
                rows = min((d.shape[0] for d in datasets.values()), default=0)
                for name in sorted(datasets):
                    d = datasets[name]
                    columns[name] = d[:rows]
                    units[name] = _plain(d.attrs.get("unit", ""))
                    descriptions[name] = _plain(d.attrs.get("description", ""))
            frame = pd.DataFrame(columns)
            frame.attrs["units"] = units
            frame.attrs["descriptions"] = descriptions
            self._tables[group] = frame
        return self._tables[group]

    @property
    def catalog(self):
        """The avalanche catalog (/catalog), one row per avalanche, columns named as in the
        file; units in .attrs["units"] (and RunFile.units["catalog"])."""
        return self._table("catalog")

    @property
    def timeseries(self):
        """The loading time series (/timeseries), columns named as in the file; units in
        .attrs["units"] (and RunFile.units["timeseries"])."""
        return self._table("timeseries")

    @property
    def units(self):
        """{"catalog": {column: unit}, "timeseries": {column: unit}} (SI, as in the file)."""
        return {g: dict(self._table(g).attrs["units"]) for g in ("catalog", "timeseries")}

    # ---- snapshots -----------------------------------------------------------------------
    def _snapshot_names(self):
        f = self._h5()
        return sorted(f["snapshots"].keys(), key=int) if "snapshots" in f else []

    @property
    def snapshot_count(self):
        """The number of particle snapshots (/snapshots/0 ... , output.snapshot_strains)."""
        return len(self._snapshot_names())

    def __len__(self):
        return self.snapshot_count

    def snapshot(self, k):
        """Snapshot k's disks as a DataFrame sorted by particle (global) ID: columns id, x, y
        [m], vx, vy [m/s] (half-step velocities), angular_velocity [rad/s], radius [m]; its
        .attrs hold strain_y [1], step (loading steps) and the walls [m]."""
        names = self._snapshot_names()
        if str(k) not in names:
            raise Error(f"gavel.RunFile.snapshot: {self.path} has no snapshot {k} "
                        f"({len(names)} snapshots: 0 ... {len(names) - 1})" if names else
                        f"gavel.RunFile.snapshot: {self.path} has no snapshots")
        g = self._h5()["snapshots"][str(k)]
        position = g["position"][()]
        velocity = g["velocity"][()]
        frame = pd.DataFrame({
            "id": np.arange(position.shape[0], dtype=np.int64),  # stored by global ID
            "x": position[:, 0], "y": position[:, 1],
            "vx": velocity[:, 0], "vy": velocity[:, 1],
            "angular_velocity": g["angular_velocity"][()],
            "radius": g["radius"][()],
        })
        frame.attrs["strain_y"] = float(_plain(g.attrs["strain_y"]))
        frame.attrs["step"] = int(_plain(g.attrs["step"]))
        frame.attrs["walls"] = {w: float(_plain(g.attrs[f"wall_{w}"]))
                                for w in ("left", "right", "bottom", "top")
                                if f"wall_{w}" in g.attrs}
        frame.attrs["units"] = {"id": "1", "x": "m", "y": "m", "vx": "m/s", "vy": "m/s",
                                "angular_velocity": "rad/s", "radius": "m"}
        return frame

    def snapshot_contacts(self, k):
        """Snapshot k's touching pairs: columns i < j (global IDs), overlap [m] (F_n = k_n
        overlap) and tangential_force [N] (on disk i)."""
        self.snapshot(k)  # the same error for a missing snapshot
        g = self._h5()["snapshots"][str(k)]
        pairs = g["contacts"][()].reshape(-1, 2)
        return pd.DataFrame({"i": pairs[:, 0], "j": pairs[:, 1],
                             "overlap": g["contact_overlap"][()],
                             "tangential_force": g["contact_tangential_force"][()]})


def open(path):  # noqa: A001 (gavel.open, like h5py.File or io.open)
    """Opens a run file for reading; refuses (gavel.Error) a file that a run is writing."""
    return RunFile(path)


# ---- running -----------------------------------------------------------------------------

def _toml_value(key, value):
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return repr(float(value))  # round-trips the double
    if isinstance(value, str):
        return value
    if isinstance(value, (list, tuple, np.ndarray)):
        return "[" + ",".join(_toml_value(key, v) for v in value) + "]"
    raise TypeError(f"gavel.run: set[{key!r}] = {value!r}: expected a bool, number, string or "
                    "list of numbers")


def _assignments(overrides):
    if overrides is None:
        return []
    if isinstance(overrides, dict):
        return [f"{k}={_toml_value(k, v)}" for k, v in overrides.items()]
    if isinstance(overrides, str):
        return [overrides]
    return [str(s) for s in overrides]


def _finish(status, path):
    if status in (0, 75):  # done / stopped at max_wall_time with a checkpoint
        return path
    if status == 130:
        raise KeyboardInterrupt(f"gavel.run: interrupted; {path} keeps its checkpoint if loading "
                                f"had begun: continue with gavel.resume({path!r})")
    if status > 128:  # SIGTERM, SIGHUP: end the interpreter as `gavel run` ends
        raise SystemExit(status)
    raise Error(f"gavel.run: the run ended with status {status}")


def _check_progress(progress):
    if progress is not None and not callable(progress):
        raise TypeError(f"gavel.run: progress must be callable (it receives a dict), got "
                        f"{type(progress).__name__}")


def run(target, out=None, set=None, progress=None, overwrite=False, *, until_strain=None,
        stop_at_step=None, max_wall_time=None, quiet=False, progress_interval=0.5):
    """Runs `gavel run TARGET` in this process (the same C++ code path) and returns the path
    of the run file.

    target: a preset name (gavel.presets()) or a TOML file. out: the run file (default
        <preset or file stem>.h5, as gavel run). set: {"key": value} overrides (--set
        key=value), or a list of "key=value" strings. overwrite: replace an existing file.
    until_strain, stop_at_step, max_wall_time [s], quiet: as gavel run's options.
    progress: called about every progress_interval seconds [s] with a dict: stage
        ("loading" or a preparation stage), step, strain (eps_y; NaN while preparing),
        events (avalanches so far; -1 while preparing), steps_per_second, fraction (of the
        stage; NaN if unknown), elapsed [s].

    Ctrl-C (SIGINT), or a KeyboardInterrupt (any exception) raised by progress, stops the run
    as gavel run stops on SIGINT: while loading, after a checkpoint (continue with
    gavel.resume(path)); the exception is then raised here. Bad keys or values raise
    gavel.Error (a ValueError) with the configuration's message.
    """
    _check_progress(progress)
    target = os.fspath(target)
    if out is None:
        out = os.path.splitext(os.path.basename(target))[0] + ".h5"
    out = os.fspath(out)
    status = _gavel.run(target, out, _assignments(set), "", bool(overwrite), bool(quiet),
                        until_strain, -1 if stop_at_step is None else int(stop_at_step),
                        max_wall_time, progress, float(progress_interval))
    return _finish(status, out)


def resume(path, set=None, progress=None, *, until_strain=None, stop_at_step=None,
           max_wall_time=None, quiet=False, progress_interval=0.5):
    """Continues the run in `path` from its checkpoint (gavel run --resume); the arguments are
    those of gavel.run (set may change only loading.until_strain, loading.max_avalanches,
    run.backend and output.*)."""
    _check_progress(progress)
    path = os.fspath(path)
    status = _gavel.run("", "", _assignments(set), path, False, bool(quiet), until_strain,
                        -1 if stop_at_step is None else int(stop_at_step), max_wall_time,
                        progress, float(progress_interval))
    return _finish(status, path)
