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
