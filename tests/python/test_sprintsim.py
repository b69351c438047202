import os
import pathlib

import numpy as np
import pytest

import sprintsim

ROOT = pathlib.Path(__file__).resolve().parents[2]
MODEL = ROOT / "data" / "models" / "sprintsim_demo.osim"
DATA = pathlib.Path(os.environ.get("SPRINTSIM_DATA", ROOT.parent / "shared" / "data"))
needs_data = pytest.mark.skipif(not (DATA / "dorn2012_sprint").is_dir(), reason=f"real data not found at {DATA}")


def _random_state(m, seed):
    rng = np.random.default_rng(seed)
    q = m.default_q() + 0.2 * rng.standard_normal(m.nq)
    return q, rng.standard_normal(m.nq), rng.standard_normal(m.nq)


def test_model_loads_with_names_and_mass():
    m = sprintsim.load_model(MODEL)
    assert m.nq == 18
    assert "knee_angle_r" in m.coordinate_names
    assert m.total_mass == pytest.approx(70.2)


def test_bad_path_raises_input_error_naming_the_file():
    with pytest.raises(sprintsim.InputError, match="nope.osim: cannot open"):
        sprintsim.load_model("nope.osim")


def test_inverse_dynamics_is_linear_in_acceleration_with_mass_matrix():
    m = sprintsim.load_model(MODEL)
    q, v, a = _random_state(m, 0)
    tau0 = m.inverse_dynamics(q, v, np.zeros(m.nq))
    tau1 = m.inverse_dynamics(q, v, a)
    np.testing.assert_allclose(tau1 - tau0, m.mass_matrix(q) @ a, rtol=1e-9, atol=1e-9)


def test_derivatives_match_finite_differences():
    m = sprintsim.load_model(MODEL)
    q, v, a = _random_state(m, 1)
    load = sprintsim.ExternalLoad()
    load.body = m.body_index("calcn_r")
    load.point = np.array([0.2, 0.0, 0.1])
    load.force = np.array([100.0, 1500.0, 10.0])
    d = m.inverse_dynamics_derivatives(q, v, a, [load])
    h = 6e-6
    fd = np.empty((m.nq, m.nq))
    for i in range(m.nq):
        e = np.zeros(m.nq)
        e[i] = h
        fd[:, i] = (m.inverse_dynamics(q + e, v, a, [load]) - m.inverse_dynamics(q - e, v, a, [load])) / (2 * h)
    assert np.max(np.abs(fd - d["dtau_dq"])) < 1e-6 * np.max(np.abs(fd))


def test_station_position_matches_body_origin_and_station_jacobian():
    m = sprintsim.load_model(MODEL)
    q, _, _ = _random_state(m, 2)
    b = m.body_index("calcn_r")
    np.testing.assert_allclose(m.station_position(q, "calcn_r", np.zeros(3)), m.body_positions(q)[b], atol=1e-12)
    point = np.array([0.04, -0.02, 0.01])
    h = 1e-6
    fd = np.empty((3, m.nq))
    for i in range(m.nq):
        e = np.zeros(m.nq)
        e[i] = h
        fd[:, i] = (m.station_position(q + e, "calcn_r", point) - m.station_position(q - e, "calcn_r", point)) / (2 * h)
    np.testing.assert_allclose(fd, m.station_jacobian(q, b, point), atol=1e-7)
    with pytest.raises(Exception, match="no body named 'calcn_x'"):
        m.station_position(q, "calcn_x", point)


def test_storage_reads_as_dataframe(tmp_path):
    p = tmp_path / "k.mot"
    p.write_text("Coordinates\nversion=1\ninDegrees=yes\nendheader\ntime\tknee_angle_r\n0\t-10\n0.01\t-12\n")
    df = sprintsim.read_storage(p, as_dataframe=True)
    assert list(df.columns) == ["knee_angle_r"]
    assert df.attrs["in_degrees"]
    assert df["knee_angle_r"].iloc[1] == -12


@needs_data
def test_real_id_reproduces_opensim():
    d = DATA / "dorn2012_sprint"
    m = sprintsim.load_model(d / "model" / "JA1_SCALED_Osim40.osim")
    out = sprintsim.run_inverse_dynamics(m, str(d / "sprint" / "sprint_ik.mot"), str(d / "sprint" / "sprint_grf.xml"), 12.0)
    ref = sprintsim.read_storage(d / "sprint" / "sprint_id.sto")
    col = out["labels"].index("pelvis_ty_force")
    rcol = ref["labels"].index("pelvis_ty_force")
    err = out["data"][:, col] - ref["data"][:, rcol]
    assert np.sqrt(np.mean(err**2)) < 0.02 * np.max(np.abs(ref["data"][:, rcol]))
