import os
import pathlib

import numpy as np
import pytest
import scipy.signal

import sprintsim

ROOT = pathlib.Path(__file__).resolve().parents[2]
DATA = pathlib.Path(os.environ.get("SPRINTSIM_DATA", ROOT.parent / "shared" / "data"))
DORN = DATA / "dorn2012_sprint"
needs_data = pytest.mark.skipif(not DORN.is_dir(), reason=f"real data not found at {DATA}")


def _signals():
    rng = np.random.default_rng(3)
    t = np.arange(2000) / 1000.0
    yield np.sin(2 * np.pi * 3 * t) + 0.2 * np.sin(2 * np.pi * 90 * t)
    yield rng.standard_normal(2000)
    yield np.where(t > 0.7, 2500.0, 0.0) + rng.standard_normal(2000)  # a step, like a GRF onset
    yield 5.0 + np.cumsum(rng.standard_normal(517))                   # odd length, drifting


@pytest.mark.parametrize("order,fc", [(4, 20.0), (4, 50.0), (2, 12.0), (3, 6.0)])
def test_zero_lag_lowpass_equals_scipy_butter_filtfilt(order, fc):
    for x in _signals():
        b, a = scipy.signal.butter(order, fc / 500.0)
        ref = scipy.signal.filtfilt(b, a, x)  # default padding: odd, 3*max(len(a), len(b))
        ours = sprintsim.filtfilt_butter(x, 1000.0, fc, order)
        assert np.max(np.abs(ours - ref)) <= 1e-9 * max(1.0, np.max(np.abs(ref)))


def test_zero_lag_highpass_equals_scipy():
    for x in _signals():
        b, a = scipy.signal.butter(4, 20.0 / 750.0, btype="high")
        ref = scipy.signal.filtfilt(b, a, x)
        ours = sprintsim.filtfilt_butter(x, 1500.0, 20.0, 4, "high")
        assert np.max(np.abs(ours - ref)) <= 1e-9 * max(1.0, np.max(np.abs(x)))


def test_filter_refuses_bad_cutoff():
    with pytest.raises(sprintsim.InputError, match="half the sampling rate"):
        sprintsim.filtfilt_butter(np.zeros(100), 100.0, 60.0)


@needs_data
def test_trial_info_json_lists_the_sprint_stances():
    info = sprintsim.trial_info(DORN / "sprint" / "sprint_grf.xml")
    got = [(s["foot"], s["touchdown"], s["takeoff"]) for s in info["stances"]]
    want = [("r", 0.359, 0.480), ("l", 0.589, 0.708), ("r", 0.821, 0.943), ("l", 1.044, 1.168)]
    assert len(got) == 4
    for (f, td, to), (wf, wtd, wto) in zip(got, want):
        assert f == wf and abs(td - wtd) <= 0.001 + 1e-9 and abs(to - wto) <= 0.001 + 1e-9
    assert info["window"]["start"] == pytest.approx(0.309)


@needs_data
def test_c3d_import_matches_the_distributed_files(tmp_path):
    from sprintsim import c3d

    files, d = c3d.import_c3d(DORN / "c3d" / "JA1Gait35.c3d", tmp_path)
    # Axes: the .trc matches the distributed sprint.trc (OpenSim axes, mm).
    ref = open(DORN / "sprint" / "sprint.trc").read().splitlines()
    names = [n for n in ref[3].split("\t")[2:] if n.strip()]
    row = next(line for line in ref[5:] if line.strip()).split("\t")
    ours = d["markers"]
    for name in ("C7", "RHEEL", "LTOE"):
        i = names.index(name)
        want = np.array([float(v) for v in row[2 + 3 * i: 5 + 3 * i]])
        got = ours["xyz"][0, ours["names"].index(name)] * 1000
        np.testing.assert_allclose(got, want, atol=1e-3)
    # Plates per foot as PROVENANCE lists them.
    assert d["grf"]["r"]["plates"] == [2, 7] and d["grf"]["l"]["plates"] == [4, 8]
    # Contact timing: re-apply the distributed file's single-pass 4th-order 50 Hz filter
    # (PROVENANCE) to our vertical force; touchdowns then agree within 2 ms.
    info = sprintsim.trial_info(DORN / "sprint" / "sprint_grf.xml")
    b, a = scipy.signal.butter(4, 50.0 / 750.0)
    t = d["grf"]["time"]
    for side in ("r", "l"):
        fy = scipy.signal.lfilter(b, a, d["grf"][side]["force"][:, 1])
        rises = t[1:][(fy[:-1] < 20) & (fy[1:] >= 20)]
        ref_td = [s["touchdown"] for s in info["stances"] if s["foot"] == side]
        for td in ref_td:
            assert np.min(np.abs(rises - td)) <= 0.002
        # Unfiltered, our onsets come earlier, as PROVENANCE says (≈ 6 ms).
        raw = d["grf"][side]["force"][:, 1]
        raw_rises = t[1:][(raw[:-1] < 20) & (raw[1:] >= 20)]
        for td in ref_td:
            lead = td - raw_rises[np.argmin(np.abs(raw_rises - td))]
            assert 0.002 <= lead <= 0.010
    # EMG identical to the distributed CSV (written there with 6 significant digits).
    emg = sprintsim.read_emg_csv(str(files["emg_csv"]))
    ref_emg = sprintsim.read_emg_csv(str(DORN / "derived" / "JA1Gait35_emg_raw.csv"))
    assert emg["labels"] == ref_emg["labels"]
    np.testing.assert_allclose(emg["data"], ref_emg["data"], rtol=5e-6, atol=1e-9)
    np.testing.assert_allclose(emg["time"], ref_emg["time"], rtol=5e-6, atol=1e-9)
    # The GRF files read back through the C++ readers.
    info2 = sprintsim.trial_info(files["grf_xml"])
    assert [s["foot"] for s in info2["stances"]][:2] == ["r", "l"]
    with pytest.raises(c3d.C3dError, match="exists"):
        c3d.import_c3d(DORN / "c3d" / "JA1Gait35.c3d", tmp_path)


def test_grf_delay_recovers_a_known_delay_and_rejects_mismatched_columns():
    from sprintsim import c3d

    t = np.arange(0, 0.5, 0.001)
    f = np.where((t > 0.1) & (t < 0.22), np.sin(np.pi * (t - 0.1) / 0.12), 0.0) * 2000
    # The second record is the first delayed by 7 ms (sampled at another rate).
    t2 = np.arange(0, 0.5, 0.0004)
    f2 = np.interp(t2 - 0.007, t, f)
    d, e, e0 = c3d.grf_delay(t, f, t2, f2, max_delay=0.02, step=0.0005)
    assert d == pytest.approx(0.007, abs=1e-9)
    assert e < 0.01 * e0
    with pytest.raises(c3d.C3dError, match="2 columns against 1"):
        c3d.grf_delay(t, f, t2, np.column_stack([f2, f2]))
    with pytest.raises(c3d.C3dError, match="do not overlap"):
        c3d.grf_delay(t, f, t2 + 10, f2)


@needs_data
def test_the_distributed_sprint_grf_lags_the_force_plates_by_about_9_ms(capsys, tmp_path):
    from sprintsim import c3d

    assert c3d.main(["import", str(DORN / "c3d" / "JA1Gait21.c3d"), str(tmp_path)]) == 0
    assert (tmp_path / "JA1Gait21_grf.xml").is_file()
    assert c3d.main(["import", str(DORN / "c3d" / "JA1Gait21.c3d"), str(tmp_path)]) == 2  # exists
    assert "exists" in capsys.readouterr().err

    assert c3d.main(["delay", str(DORN / "c3d" / "JA1Gait35.c3d"), str(DORN / "sprint" / "sprint_grf.mot")]) == 0
    out = capsys.readouterr().out
    delays = {line.split(":")[0]: float(line.split("delay ")[1].split(" ms")[0]) for line in out.splitlines()}
    assert set(delays) == {f"ground_force_{s}_v{a}" for s in "rl" for a in "xyz"}
    assert all(8.0 <= v <= 10.0 for v in delays.values()), delays
    assert c3d.main(["delay", str(DORN / "c3d" / "JA1Gait35.c3d"), str(DORN / "nope.mot")]) == 2
