"""The series a run report draws, read from a run folder (docs/study.md, "Run folder").

Simulated states (coordinates q, activations a) come from solution.csv at every collocation point of
the flipped Radau mesh (docs/theory.md section 11: points 3i + j, j = 0..3, of N intervals, 3N + 1 per
trial); quantities only known where the dynamics are enforced (GRF, joint moments, reserves) from the
mesh-point tables NAME_grf.mot, NAME_moments.sto, NAME_actuators.sto. The experimental curves are
the processed data at their own sampling rate over the whole window (NAME_*_measured files), or,
for run folders written before those existed, the tracked data at the mesh points.

Units: rotational coordinates in degrees, translations (pelvis_tx, pelvis_ty, pelvis_tz) in m,
forces N, moments N m, activations and normalised EMG envelopes [-].
"""
import math
import os
import re

import numpy as np
import pandas as pd

from . import read_storage

TRANSLATIONS = ("pelvis_tx", "pelvis_ty", "pelvis_tz")

# One NLP variable: group[name]@trial.nodeK (states, controls) or group[name] (parameters).
_VARIABLE = re.compile(r"^(?P<group>[A-Za-z_]\w*)\[(?P<name>[^\]]+)\](?:@(?P<trial>.+)\.node(?P<node>\d+))?$")

# File suffixes of the measured data and of what older run folders hold instead (tracked data at the
# mesh points).
_MEASURED = {
    "kinematics": ("_kinematics_measured.mot", "_kinematics_experimental.mot"),
    "grf": ("_grf_measured.mot", "_grf_experimental.mot"),
    "moments": ("_moments_measured.sto", "_moments_experimental.sto"),
    "emg": ("_emg_measured.sto", "_emg.sto"),
}
_MESH = {"kinematics": "_kinematics.mot", "grf": "_grf.mot", "moments": "_moments.sto",
         "activations": "_activations.sto", "actuators": "_actuators.sto"}


class ReportInputError(ValueError):
    """A run folder file the report cannot read: names the file, the line and what was expected."""


def is_translation(coordinate):
    """True for the coordinates drawn in m (pelvis translations), False for rotations (degrees)."""
    return coordinate in TRANSLATIONS


def read_table(path):
    """An OpenSim .mot/.sto as a DataFrame indexed by time [s] in the file's units, or None when the
    file does not exist."""
    if not os.path.exists(path):
        return None
    return read_storage(path, as_dataframe=True)


def read_solution(folder):
    """solution.csv of a run folder as a DataFrame with columns group, name, trial, node (int, -1 for
    parameters), time [s] (NaN for parameters) and value (SI: rad, m, N, -); None when the folder
    has no solution.csv. Raises ReportInputError naming the first malformed row."""
    path = os.path.join(folder, "solution.csv")
    if not os.path.exists(path):
        return None
    raw = pd.read_csv(path, dtype={"variable": str}, keep_default_na=False)
    if list(raw.columns) != ["variable", "time", "value"]:
        raise ReportInputError(f"{path}:1: header {','.join(raw.columns)}; expected variable,time,value")
    parts = raw["variable"].str.extract(_VARIABLE)
    bad = parts["group"].isna()
    if bad.any():
        i = int(np.flatnonzero(bad.to_numpy())[0])
        raise ReportInputError(f"{path}:{i + 2}: variable '{raw['variable'].iloc[i]}'; expected "
                               "group[name]@trial.nodeK or group[name]")
    out = parts[["group", "name", "trial"]].copy()
    out["node"] = pd.to_numeric(parts["node"]).fillna(-1).astype(int)
    for column, empty_ok in (("time", True), ("value", False)):
        text = raw[column].astype(str).str.strip()
        number = pd.to_numeric(text.where(text != "", "nan"), errors="coerce")
        bad = number.isna() & ~text.str.lower().isin(["nan"] + ([""] if empty_ok else []))
        if bad.any():
            i = int(np.flatnonzero(bad.to_numpy())[0])
            raise ReportInputError(f"{path}:{i + 2}: {column} '{raw[column].iloc[i]}' of {raw['variable'].iloc[i]}; "
                                   "expected a number")
        inf = np.isinf(number.to_numpy(dtype=float))
        if inf.any():
            i = int(np.flatnonzero(inf)[0])
            raise ReportInputError(f"{path}:{i + 2}: {column} '{raw[column].iloc[i]}' of {raw['variable'].iloc[i]}; "
                                   "expected a finite number")
        out[column] = number
    return out


def find_groups(solution):
    """The distinct variable groups of a solution (q, v, activation, grf, parameters, ...)."""
    return sorted(solution["group"].unique())


def simulated(solution, trial, group):
    """One group of a trial's variables as a DataFrame indexed by time [s] (one row per node, in node
    order), one column per name, in SI units as solved. Empty when the trial has no such group."""
    part = solution[(solution["group"] == group) & (solution["trial"] == trial)]
    if part.empty:
        return pd.DataFrame()
    values = part.pivot(index="node", columns="name", values="value")
    times = part.groupby("node")["time"].first().reindex(values.index)
    values.index = pd.Index(times.to_numpy(), name="time")
    return values[list(dict.fromkeys(part["name"]))]


def simulated_coordinates(solution, trial):
    """The trial's coordinates q at every collocation point: degrees for rotations, m for the
    pelvis translations, indexed by time [s]."""
    q = simulated(solution, trial, "q")
    for c in q.columns:
        if not is_translation(c):
            q[c] = np.degrees(q[c])
    return q


def simulated_activations(solution, trial):
    """The trial's MTU activations a [-] at every collocation point, indexed by time [s]."""
    return simulated(solution, trial, "activation")


def mesh_table(folder, trial, kind):
    """A simulated table at the mesh points (kinematics, grf, moments, activations, actuators), or
    None when the run folder does not have it. Kinematics rotations in degrees, translations m."""
    return read_table(os.path.join(folder, trial + _MESH[kind]))


def measured(folder, trial, kind):
    """The experimental data of a trial (kind kinematics, grf, moments or emg) as (DataFrame, label):
    the processed data at their own rate when the run folder has them (label 'data (250 Hz)'),
    else the tracked data at the mesh points ('data (mesh points)'); (None, '') when neither exists."""
    own, fallback = _MEASURED[kind]
    df = read_table(os.path.join(folder, trial + own))
    if df is not None:
        return df, f"data ({sampling_rate(df.index):.0f} Hz)"
    df = read_table(os.path.join(folder, trial + fallback))
    return (df, "data (mesh points)") if df is not None else (None, "")


def sampling_rate(times):
    """The sampling rate [Hz] of a time index (1 / median step); NaN for fewer than two samples."""
    t = np.asarray(times, dtype=float)
    if t.size < 2:
        return math.nan
    return 1.0 / float(np.median(np.diff(t)))


def stance(summary, trial):
    """(touchdown, take-off) of a trial [s] from summary.json, or None when it has none."""
    info = summary["trials"][trial]
    td, to = info.get("touchdown_s"), info.get("takeoff_s")
    if td is None or to is None or not (td == td and to == to):
        return None
    return float(td), float(to)


def feet(grf):
    """The feet of a GRF table ('r', 'l'), from its ground_force_<foot>_vx columns, in file order."""
    return [c[len("ground_force_"):-len("_vx")] for c in grf.columns
            if c.startswith("ground_force_") and c.endswith("_vx")]


class TrialSeries:
    """Every series the figures of one trial draw, read once: q_sim / act_sim (collocation points from
    solution.csv, else the mesh-point tables; q_style / act_style says which), the measured data
    (q_data, grf_data, moments_data, emg_data, each None when absent) and the mesh-point tables
    (grf_sim, moments_sim, actuators). `output` is the report folder the figures go to."""

    def __init__(self, folder, summary, solution, trial, output):
        self.folder, self.summary, self.trial, self.output = folder, summary, trial, output
        self.stance = stance(summary, trial)
        self.body_weight_n = summary.get("body_weight_n")
        self._labels = {}
        for kind in _MEASURED:
            df, label = measured(folder, trial, kind)
            setattr(self, f"{'q' if kind == 'kinematics' else kind}_data", df)
            self._labels[kind] = label
        self.q_sim, self.q_style = self._states(solution, simulated_coordinates, "kinematics")
        self.act_sim, self.act_style = self._states(solution, simulated_activations, "activations")
        self.grf_sim = mesh_table(folder, trial, "grf")
        self.moments_sim = mesh_table(folder, trial, "moments")
        self.actuators = mesh_table(folder, trial, "actuators")
        mesh = next((df for df in (self.grf_sim, self.moments_sim, self.actuators) if df is not None), None)
        if mesh is not None:
            self.intervals = len(mesh) - 1
        elif self.q_sim is not None and self.q_style == "collocation":
            self.intervals = (len(self.q_sim) - 1) // 3
        else:
            self.intervals = 0

    def _states(self, solution, read, kind):
        if solution is not None:
            df = read(solution, self.trial)
            if not df.empty:
                return df, "collocation"
        return mesh_table(self.folder, self.trial, kind), "mesh"

    def data_label(self, kind):
        """The legend entry of a kind's data: 'data (250 Hz)' or 'data (mesh points)'."""
        return self._labels.get(kind, "")

    def rate_text(self, kind):
        """The caption's words for where a kind's data are given."""
        label = self._labels.get(kind, "")
        if "Hz" in label:
            return f"at the motion-capture rate, {label[len('data ('):-1]}"
        return "at the mesh points only: this run folder has no measured series"

    def sim_label(self, style):
        """The legend entry of the simulation drawn in `style`."""
        if style == "collocation":
            n = len(self.q_sim) if self.q_sim is not None else 0
            return f"simulation ({n} collocation points)"
        if style == "held":
            return f"simulation (held over each of {self.intervals} mesh intervals)"
        return f"simulation ({self.intervals + 1} mesh points)"

    def where(self, style):
        """The caption's words for where the simulation is drawn."""
        if style == "collocation":
            return (f"at every collocation point of the {self.intervals} mesh intervals, marked; read from "
                    "solution.csv")
        return f"at the {self.intervals + 1} mesh points"
