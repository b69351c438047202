"""The bundled 37-DOF, 92-MTU sprinter (data/models/sprintsim_sprinter.osim, issue 7)."""
import pathlib

import numpy as np
import pytest

import sprintsim

ROOT = pathlib.Path(__file__).resolve().parents[2]
MODEL = ROOT / "data" / "models" / "sprintsim_sprinter.osim"

# Each MTU's action about the coordinates it mainly serves: +1 / -1 the sign of its moment arm
# (r = -dL/dq; positive = hip flexion, adduction; knee extension; ankle dorsiflexion; subtalar
# inversion; MTP extension; lumbar extension), from the anatomy textbooks.
ACTIONS = {
    "hip_flexion": {"iliacus": 1, "psoas": 1, "rect_fem": 1, "sar": 1, "tfl": 1, "pect": 1, "add_long": 1,
                    "glut_max1": -1, "glut_max2": -1, "glut_max3": -1, "semimem": -1, "semiten": -1,
                    "bifemlh": -1, "add_mag3": -1, "glut_med3": -1},
    "hip_adduction": {"add_long": 1, "add_brev": 1, "add_mag1": 1, "add_mag2": 1, "add_mag3": 1, "grac": 1,
                      "pect": 1, "glut_med1": -1, "glut_med2": -1, "glut_med3": -1, "glut_min1": -1,
                      "glut_min2": -1, "glut_min3": -1, "tfl": -1},
    "knee_angle": {"rect_fem": 1, "vas_med": 1, "vas_int": 1, "vas_lat": 1, "semimem": -1, "semiten": -1,
                   "bifemlh": -1, "bifemsh": -1, "med_gas": -1, "lat_gas": -1, "sar": -1, "grac": -1},
    "ankle_angle": {"tib_ant": 1, "ext_dig": 1, "ext_hal": 1, "per_tert": 1, "soleus": -1, "med_gas": -1,
                    "lat_gas": -1, "tib_post": -1, "flex_dig": -1, "flex_hal": -1, "per_brev": -1,
                    "per_long": -1},
    "subtalar_angle": {"tib_post": 1, "tib_ant": 1, "flex_hal": 1, "per_brev": -1, "per_long": -1,
                       "per_tert": -1},
    "mtp_angle": {"flex_dig": -1, "flex_hal": -1, "ext_dig": 1, "ext_hal": 1},
}


@pytest.fixture(scope="module")
def model():
    return sprintsim.load_model(str(MODEL))


def pose(m, **deg):
    q = np.array(m.default_q())
    for n, v in deg.items():
        q[m.coordinate_names.index(n)] = np.radians(v)
    return q


def test_size_mass_and_names(model):
    import json
    s = json.loads(model.summary_json())
    assert len(model.coordinate_names) == 37
    assert len(model.muscle_names) == 92
    assert s["total_mass"] == pytest.approx(72.2, abs=1e-3)
    for side in "rl":
        for body in ("calcn", "toes"):
            assert model.body_index(f"{body}_{side}") >= 0
    assert len(s["contact_forces"]) == 12
    # Muscle parameters as written: Delp 1990's vastus lateralis x 2.5 x (72.2 / 75)^(2/3).
    p = model.muscle_parameters()
    assert set(p) == set(model.muscle_names)
    assert p["vas_lat_r"]["max_isometric_force"] == pytest.approx(1871 * 2.5 * (72.2 / 75) ** (2 / 3), rel=1e-3)
    assert p["vas_lat_r"]["optimal_fiber_length"] > 0.05
    for key in ("max_isometric_force", "optimal_fiber_length", "pennation_angle"):
        assert p["vas_lat_l"][key] == p["vas_lat_r"][key]  # tendon slack: from each side's sprint poses


@pytest.mark.parametrize("side", ["r", "l"])
def test_moment_arm_signs_at_sprint_poses(model, side):
    names = model.coordinate_names
    muscles = model.muscle_names
    for q in (pose(model, **{f"hip_flexion_{side}": 20, f"knee_angle_{side}": -30}),
              pose(model, **{f"hip_flexion_{side}": 60, f"knee_angle_{side}": -90, f"ankle_angle_{side}": 10}),
              pose(model, **{f"hip_flexion_{side}": -10, f"knee_angle_{side}": -10, f"ankle_angle_{side}": -20})):
        R = np.array(model.muscle_paths(q)["moment_arms"])
        for coord, table in ACTIONS.items():
            j = names.index(f"{coord}_{side}")
            for mtu, sign in table.items():
                r = R[muscles.index(f"{mtu}_{side}"), j]
                assert sign * r > 0.002, f"{mtu}_{side} about {coord}_{side}: moment arm {r * 1000:.1f} mm"


def test_left_mirrors_right(model):
    q = pose(model, hip_flexion_r=30, hip_flexion_l=30, knee_angle_r=-60, knee_angle_l=-60,
             ankle_angle_r=10, ankle_angle_l=10)
    g = model.muscle_paths(q)
    L = np.array(g["length"])
    names = model.muscle_names
    for i, n in enumerate(names):
        if n.endswith("_r"):
            assert L[i] == pytest.approx(L[names.index(n[:-2] + "_l")], abs=1e-9), n


def test_knee_extensor_moment_arm_is_physiological(model):
    # Quadriceps moment arm of 3–6 cm over the knee's range (e.g. Buford et al. 1997).
    names, muscles = model.coordinate_names, model.muscle_names
    for knee in (0, -30, -60, -90, -120):
        R = np.array(model.muscle_paths(pose(model, knee_angle_r=knee))["moment_arms"])
        r = R[muscles.index("vas_int_r"), names.index("knee_angle_r")]
        assert 0.025 < r < 0.065, (knee, r)


def test_regenerated_bit_for_bit(tmp_path):
    import subprocess, sys
    out = tmp_path / "m.osim"
    subprocess.run([sys.executable, str(ROOT / "scripts" / "make_sprinter_model.py"), "--output", str(out)],
                   check=True, capture_output=True)
    assert out.read_bytes() == MODEL.read_bytes()


def test_polynomials_reproduce_the_paths_within_1mm(tmp_path):
    """Issue 3's check on the bundled model: every MTU's polynomial within 1 mm RMS (length and
    moment arms) on validation poses not used for the fit."""
    import subprocess
    exe = ROOT / "build" / "track_sprint"
    if not exe.exists():
        pytest.skip("build/track_sprint not built")
    report = tmp_path / "report.txt"
    subprocess.run([str(exe), "fit-polynomials", "--model", str(MODEL), "--output", str(tmp_path / "p.txt"),
                    "--report", str(report)], check=True, capture_output=True)
    rows = [line.split() for line in report.read_text().splitlines() if line.split() and
            line.split()[0] in sprintsim.load_model(str(MODEL)).muscle_names]
    assert len(rows) == 92
    for r in rows:
        # columns: name order Lrms / Lmax r_rms / r_max validL / validr coordinates...
        valid_l, valid_r = float(r[8]), float(r[10])
        assert valid_l < 1.0 and valid_r < 1.0, r[0]
