"""The bundled synthetic trials data/trials/ (issue 7; docs/synthetic.md)."""
import pathlib
import tomllib

import numpy as np
import pytest

import sprintsim

ROOT = pathlib.Path(__file__).resolve().parents[2]
TRIALS = {"max_velocity_1": "max-velocity", "max_velocity_2": "max-velocity",
          "mid_acceleration": "mid-acceleration", "early_acceleration": "early-acceleration"}
RANGES = {  # docs/synthetic.md, section 5 (the same numbers as sprint_phase() in src/synth/phase.cpp)
    "max-velocity": dict(speed=(8.5, 11.5), contact_time=(0.08, 0.12), flight_time=(0.10, 0.15),
                         peak_vertical_bw=(2.8, 4.8), peak_propulsive_bw=(0.1, 0.6)),
    "mid-acceleration": dict(speed=(7.0, 9.0), contact_time=(0.10, 0.15), flight_time=(0.08, 0.13),
                             peak_vertical_bw=(2.3, 3.6), peak_propulsive_bw=(0.2, 0.8)),
    "early-acceleration": dict(speed=(4.5, 7.0), contact_time=(0.13, 0.20), flight_time=(0.04, 0.10),
                               peak_vertical_bw=(1.8, 2.8), peak_propulsive_bw=(0.4, 1.1)),
}


BUNDLED = sorted(p.name for p in (ROOT / "data" / "trials").iterdir() if (p / "truth.toml").exists())


def test_the_maximum_velocity_trial_of_the_demo_is_bundled():
    assert "max_velocity_1" in BUNDLED
    assert set(BUNDLED) <= set(TRIALS)


@pytest.mark.parametrize("name", BUNDLED)
def test_bundled_trial_is_complete_and_in_its_phase(name):
    folder = ROOT / "data" / "trials" / name
    truth = tomllib.loads((folder / "truth.toml").read_text())
    assert truth["phase"] == TRIALS[name]
    assert truth["converged"] is True, truth["status"]
    assert truth["metrics"]["contacts"] == 1  # one stance: the foot does not leave the floor and land again
    assert truth["metrics"]["in_published_ranges"] is True
    for key, (lo, hi) in RANGES[truth["phase"]].items():
        assert lo <= truth["metrics"][key] <= hi, (key, truth["metrics"][key])
    # What a lab writes, readable and consistent with the truth file.
    kin = sprintsim.read_storage(folder / "sprint_kinematics.mot", as_dataframe=True)
    assert len(kin.columns) == 37
    assert np.allclose(np.diff(kin.index), 1 / 250, atol=1e-9)
    info = sprintsim.trial_info(str(folder / "sprint_grf.xml"), str(folder / "sprint_kinematics.mot"), "r")
    stance = info["stances"][0]
    assert stance["takeoff"] - stance["touchdown"] == pytest.approx(truth["metrics"]["contact_time"], abs=0.004)
    emg = sprintsim.read_emg_csv(str(folder / "sprint_emg.csv"))
    assert len(emg["labels"]) == 11
    for f in ("study.toml", "study_truth.toml", "study_no_drag.toml", "polynomials.txt", "truth/model.osim",
              "truth/contact_layout.xml"):
        assert (folder / f).exists(), f
    # Every study's model resolves from the trial's folder (a trial made elsewhere and copied in
    # once named the base model by a path relative to where it was made).
    for f in ("study.toml", "study_truth.toml", "study_no_drag.toml"):
        model = tomllib.loads((folder / f).read_text())["model"]["file"]
        assert (folder / model).resolve().is_file(), (f, model)
    assert (folder / tomllib.loads((folder / "truth.toml").read_text())["base_model"]).resolve().is_file()
    # Nothing withheld in the truth study: the record's delay is known, no further GRF filter.
    study_truth = tomllib.loads((folder / "study_truth.toml").read_text())
    assert study_truth["trial"][0]["grf_time_offset"] == truth["effects"]["grf_time_offset"]["seconds"]
    assert study_truth["trial"][0]["grf_cutoff"] == 0
    assert study_truth["effects"]["drag"]["enabled"] is True
    assert tomllib.loads((folder / "study_no_drag.toml").read_text())["effects"]["drag"]["enabled"] is False
    # ... and the truth's window, which the lab's kinematics span exactly: the truth studies'
    # mesh points fall on the truth solve's.
    w0, w1 = truth["truth_window_s"]
    for f in ("study_truth.toml", "study_no_drag.toml"):
        t = tomllib.loads((folder / f).read_text())["trial"][0]
        assert (t["start"], t["end"]) == (w0, w1), f
    assert kin.index[0] == pytest.approx(w0, abs=1e-9) and kin.index[-1] == pytest.approx(w1, abs=1e-9)
