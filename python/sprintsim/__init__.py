"""sprintsim: muscle-driven sprint tracking. The compiled core is sprintsim._core;
this package adds pandas/numpy conveniences. Units: SI, radians inside; tables
read from OpenSim files keep the file's units (degrees where inDegrees=yes)."""
import pkgutil as _pkgutil

__path__ = _pkgutil.extend_path(__path__, __name__)  # the build tree holds _core

from ._core import ExternalLoad, InputError, Model  # noqa: E402
from ._core import read_storage as _read_storage  # noqa: E402
from ._core import filtfilt_butter, read_emg_csv, run_inverse_dynamics, run_inverse_kinematics  # noqa: E402
from ._core import trial_info as _trial_info  # noqa: E402
from ._core import drag_force, muscle_curves, smooth_contact, write_default_foot_layout  # noqa: E402
from ._core import run_study as _run_study  # noqa: E402
from ._core import synth as _synth  # noqa: E402
from ._core import diagnose as _diagnose  # noqa: E402

__version__ = "0.1.0"


def load_model(path):
    """Import an OpenSim .osim (3.x or 4.x) into a sprintsim Model."""
    return Model(str(path))


def read_storage(path, as_dataframe=False):
    """Read an OpenSim .mot/.sto. Returns a dict (time, labels, data, in_degrees),
    or a pandas DataFrame indexed by time when as_dataframe=True."""
    table = _read_storage(str(path))
    if not as_dataframe:
        return table
    import pandas as pd

    df = pd.DataFrame(table["data"], index=pd.Index(table["time"], name="time"), columns=table["labels"])
    df.attrs["in_degrees"] = table["in_degrees"]
    df.attrs["name"] = table["name"]
    return df


def trial_info(loads, kinematics="", foot="r"):
    """Stances, window, sample counts and ranges (as `track_sprint trial-info --json`), as a dict."""
    import json

    return json.loads(_trial_info(str(loads), str(kinematics), foot))


def run_study(study, mode="track", output="", force=False, parameters="", overrides=(), report=True):
    """Run a study file (docs/study.md) as `track_sprint MODE STUDY.toml` does; returns a dict
    (converged, status, output, iterations, wall_seconds, objective, max_pelvis_residual_bw,
    summary, report). `overrides`: "key=value" strings like the command line's --set.
    report=True also writes OUTPUT/report/report.md with its figures (its path under "report")."""
    r = _run_study(str(study), mode, str(output), bool(force), str(parameters), list(overrides))
    if report:
        from .report import make_report

        r["report"] = make_report(r["output"])
    return r


def diagnose(study, output, baseline="", candidates=(), confirm=3, resolves=2, null_threshold=0.02, force=False,
             overrides=(), mesh_check=2, probe_wrench=0.5, ablation=True):
    """The gap diagnosis of a one-trial study, as `track_sprint diagnose` (docs/diagnosis.md). Returns
    diagnosis.json as a dict, with two pandas DataFrames added: "candidates_table" (one row per
    candidate, by rank) and "where_table" (channel x phase: RMSD and relative RMSD); the figures
    where_heatmap.png and candidates.png are drawn into `output`."""
    import json
    import pathlib

    import pandas as pd

    _diagnose(str(study), str(output), str(baseline), list(candidates), int(confirm), int(resolves),
              float(null_threshold), bool(force), list(overrides), int(mesh_check), float(probe_wrench), bool(ablation))
    from .diagnosis_figures import main as _figures

    _figures(["diagnosis_figures", str(output)])
    d = json.loads((pathlib.Path(output) / "diagnosis.json").read_text())
    d["candidates_table"] = pd.DataFrame(d.get("candidates", []))
    d["where_table"] = pd.DataFrame(d.get("where", []))
    return d


def bundled_path(*parts):
    """A path inside the project's data folder, e.g. bundled_path("models", "sprintsim_sprinter.osim")."""
    import pathlib

    return str(pathlib.Path(__file__).resolve().parents[2].joinpath("data", *parts))


def synth(phase, output, seed=1, model="", polynomials="", intervals=30, tracking_intervals=10, force=False,
          overrides=()):
    """A synthetic sprint trial with known effects, as `track_sprint synth` makes it
    (docs/synthetic.md): phase "early-acceleration", "mid-acceleration" or "max-velocity".
    The model defaults to the bundled sprinter. Returns a dict (folder, converged, status, speed,
    contacts (runs of truth GRF samples loaded to 20 N; the times are the first's), contact_time, flight_time, step_length, peak_vertical_bw, peak_braking_bw,
    peak_propulsive_bw, outside_published_ranges, files)."""
    model = str(model) if model else bundled_path("models", "sprintsim_sprinter.osim")
    return _synth(phase, str(output), int(seed), model, str(polynomials), int(intervals), int(tracking_intervals),
                  bool(force), list(overrides))


class Run:
    """A run folder read back: `summary` (the summary.json dict) and, per trial, DataFrames
    indexed by time [s]: kinematics / kinematics_experimental (degrees, cm for translations
    converted from m), grf / grf_experimental [N, m, N m], moments / moments_experimental
    [N m], activations, tendon_forces (normalised), actuators [N m], emg (envelopes normalised to
    their maxima, when the study gave EMG); `rmsd(trial)` the RMSD table (columns variable, rmsd;
    units in the variable name); `emg(trial)` the EMG-activation comparison (channel, muscles,
    correlation)."""

    _TABLES = {
        "kinematics": "_kinematics.mot", "kinematics_experimental": "_kinematics_experimental.mot",
        "grf": "_grf.mot", "grf_experimental": "_grf_experimental.mot", "moments": "_moments.sto",
        "moments_experimental": "_moments_experimental.sto", "activations": "_activations.sto",
        "tendon_forces": "_tendon_forces.sto", "actuators": "_actuators.sto", "emg": "_emg.sto",
    }

    def __init__(self, folder):
        import json
        import os

        self.folder = str(folder)
        with open(os.path.join(self.folder, "summary.json")) as f:
            self.summary = json.load(f)
        self.trials = list(self.summary["trials"].keys())

    def table(self, trial, kind):
        """One result table of a trial as a DataFrame (see the class docstring for `kind`)."""
        import os

        if kind not in self._TABLES:
            raise KeyError(f"unknown table '{kind}'; expected one of {sorted(self._TABLES)}")
        path = os.path.join(self.folder, trial + self._TABLES[kind])
        df = read_storage(path, as_dataframe=True)
        if kind.startswith("kinematics"):
            for c in ("pelvis_tx", "pelvis_ty", "pelvis_tz"):
                if c in df.columns:
                    df[c] = df[c] * 100.0  # m -> cm, as the paper's tables
            df.attrs["units"] = "deg (rotations), cm (pelvis translations)"
        return df

    def rmsd(self, trial=None):
        """The RMSD table of a trial (default: the first) as a DataFrame with columns variable, rmsd."""
        import pandas as pd

        trial = trial or self.trials[0]
        items = self.summary["trials"][trial]["rmsd"].items()
        return pd.DataFrame(list(items), columns=["variable", "rmsd"])


    def emg(self, trial=None):
        """EMG channels compared with activations: DataFrame with columns channel, muscles (list of
        MTU names averaged), correlation (Pearson r of envelope and mean activation over the window).
        Empty when the study gave no EMG."""
        import pandas as pd

        trial = trial or self.trials[0]
        rows = [(ch, v["muscles"], v["correlation"]) for ch, v in self.summary["trials"][trial].get("emg", {}).items()]
        return pd.DataFrame(rows, columns=["channel", "muscles", "correlation"])


def read_run(folder):
    """Read a run folder written by track/calibrate/validate (docs/study.md, "Run folder")."""
    return Run(folder)
