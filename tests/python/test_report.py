"""The run report (python -m sprintsim.report) on a tiny synthetic run folder written here, so no
solve is needed: 4 mesh intervals of the flipped Radau mesh (13 collocation points), the files a
track run writes in OpenSim .mot/.sto format, solution.csv and summary.json."""
import json
import os
import re
import subprocess
import sys

import numpy as np
import pytest

from sprintsim import report
from sprintsim.report_data import TrialSeries, read_solution, simulated_coordinates

TRIAL = "demo"
WINDOW = (0.2, 0.4)
INTERVALS = 4
TAU = [0.0, 0.155051025721682, 0.644948974278318, 1.0]  # flipped Radau points of one interval
COORDS = ["pelvis_tilt", "pelvis_tx", "pelvis_ty", "hip_flexion_r", "knee_angle_r", "ankle_angle_r",
          "knee_angle_l", "lumbar_extension", "arm_flex_r"]
MTUS = ["soleus_r", "vas_lat_r", "vas_med_r", "tib_ant_r"]
STANCE = (0.25, 0.33)
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _collocation_times():
    h = (WINDOW[1] - WINDOW[0]) / INTERVALS
    return np.array([WINDOW[0] + (i + TAU[j]) * h for i in range(INTERVALS) for j in range(3)] + [WINDOW[1]])


def _q(c, t):
    """A smooth test trajectory in SI units (rad, m)."""
    if c == "pelvis_tx":
        return 1.0 + 9.0 * t
    if c == "pelvis_ty":
        return 0.95 + 0.03 * np.sin(20 * t)
    return 0.2 * np.sin(10 * t + len(c)) + 0.1


def _grf(t):
    vy = np.where((t >= STANCE[0]) & (t <= STANCE[1]), 2000.0 * np.sin(np.pi * (t - STANCE[0]) / 0.08), 0.0)
    vy = np.clip(vy, 0, None)
    return {"ground_force_r_vx": -0.1 * vy, "ground_force_r_vy": vy, "ground_force_r_vz": 0.01 * vy,
            "ground_force_r_px": np.where(vy > 0, 2.0 + 2.0 * (t - STANCE[0]), 0.0), "ground_force_r_py": 0 * t,
            "ground_force_r_pz": np.where(vy > 0, -0.02, 0.0), "ground_torque_r_x": 0 * t,
            "ground_torque_r_y": 0.001 * vy, "ground_torque_r_z": 0 * t}


def _write_storage(path, name, time, columns, in_degrees=False):
    labels = list(columns)
    with open(path, "w") as f:
        f.write(f"{name}\nversion=1\nnRows={len(time)}\nnColumns={len(labels) + 1}\n"
                f"inDegrees={'yes' if in_degrees else 'no'}\nendheader\n")
        f.write("\t".join(["time"] + labels) + "\n")
        for i, t in enumerate(time):
            f.write("\t".join([f"{t:.10g}"] + [f"{float(np.asarray(columns[c])[i]):.10g}" for c in labels]) + "\n")


def _kinematics(t):
    return {c: _q(c, t) if c.startswith("pelvis_t") else np.degrees(_q(c, t)) for c in COORDS}


def _moments(t):
    return {f"{c}_moment": 100 * np.sin(8 * t + k) for k, c in enumerate(COORDS) if not c.startswith("pelvis_t")}


def write_run(folder, converged=True):
    """A run folder with every file the report reads; returns its path."""
    os.makedirs(folder, exist_ok=True)
    tc = _collocation_times()
    mesh = tc[::3]
    data = np.round(np.arange(WINDOW[0], WINDOW[1] + 1e-9, 0.005), 6)  # 200 Hz
    act = lambda m, t: 0.1 + 0.8 * np.exp(-((t - 0.29 - 0.01 * MTUS.index(m)) / 0.04) ** 2)
    rows = ["variable,time,value"]
    tc, mesh = [float(t) for t in tc], [float(t) for t in mesh]
    for k, t in enumerate(tc):
        rows += [f"q[{c}]@{TRIAL}.node{k},{t!r},{float(_q(c, t))!r}" for c in COORDS]
        rows += [f"v[{c}]@{TRIAL}.node{k},{t!r},0.5" for c in COORDS]
        rows += [f"activation[{m}]@{TRIAL}.node{k},{t!r},{float(act(m, t))!r}" for m in MTUS]
    for k, t in enumerate(mesh[:-1]):
        rows += [f"grf[s1_{a}]@{TRIAL}.node{k},{t!r},{float(_grf(np.array([t]))['ground_force_r_v' + a][0])!r}" for a in "xyz"]
    rows += ["parameters[foot_contact.stiffness],,1000000", "parameters[foot_contact.s1_x],,0.05"]
    with open(os.path.join(folder, "solution.csv"), "w") as f:
        f.write("\n".join(rows) + "\n")

    tc, mesh = np.array(tc), np.array(mesh)
    p = lambda suffix: os.path.join(folder, TRIAL + suffix)
    _write_storage(p("_kinematics.mot"), "Coordinates (simulated)", mesh, _kinematics(mesh), True)
    _write_storage(p("_kinematics_experimental.mot"), "Coordinates (experimental)", mesh, _kinematics(mesh), True)
    _write_storage(p("_kinematics_measured.mot"), "Coordinates (processed data)", data, _kinematics(data), True)
    held = np.concatenate([mesh[:-1], mesh[-2:-1]])  # the last mesh point repeats the last interval's control
    _write_storage(p("_grf.mot"), "GRF (simulated)", mesh, _grf(held))
    _write_storage(p("_grf_experimental.mot"), "GRF (experimental, tracked)", mesh, _grf(mesh))
    _write_storage(p("_grf_measured.mot"), "GRF (processed data)", data, _grf(data))
    _write_storage(p("_moments.sto"), "Joint moments (simulated)", mesh, _moments(mesh + 0.01))
    _write_storage(p("_moments_experimental.sto"), "Joint moments (experimental)", mesh, _moments(mesh))
    _write_storage(p("_moments_measured.sto"), "Inverse Dynamics", data, _moments(data))
    _write_storage(p("_activations.sto"), "Activations", mesh, {m: act(m, mesh) for m in MTUS})
    _write_storage(p("_actuators.sto"), "Reserve and upper-limb actuators [N m]", mesh,
                   {"hip_flexion_r_reserve": 0.1 * mesh, "knee_angle_r_reserve": -2 * mesh,
                    "arm_flex_r_actuator": 5 + 0 * mesh})
    emg = lambda t: {"SOL": act("soleus_r", t), "VAS": act("vas_med_r", t), "TA": 1 - act("tib_ant_r", t)}
    _write_storage(p("_emg.sto"), "EMG envelopes (normalised to their maxima)", mesh, emg(mesh))
    _write_storage(p("_emg_measured.sto"), "EMG envelopes (normalised)", data, emg(data))
    with open(os.path.join(folder, "contact_layout.xml"), "w") as f:
        f.write('<?xml version="1.0" encoding="UTF-8"?>\n<ContactLayout><radius>0.02</radius>'
                "<stiffness><value>1000000</value></stiffness><dissipation><value>1</value></dissipation>"
                '<Sphere name="s1" body="calcn_r"><location>0.05 -0.01 0.0</location><lower>0 -0.05 -0.04</lower>'
                '<upper>0.08 0 0.04</upper></Sphere><Sphere name="s2" body="toes_r"><location>0.03 -0.01 0.01'
                "</location></Sphere></ContactLayout>\n")
    rmsd = {f"q.{c}_{'cm' if c.startswith('pelvis_t') else 'deg'}": 1.5 for c in COORDS}
    rmsd.update({"q.knee_angle_l_deg": None, "grf.fy_bw": 0.1, "moment.knee_angle_r_nm": 12.0})
    summary = {
        "converged": converged, "status": "solved" if converged else "maximum iterations", "mode": "track",
        "iterations": 42, "objective": 1.25, "variables": 1000, "constraints": 990, "body_weight_n": 700.0,
        "wall_seconds": 3.5, "max_pelvis_residual_bw": 1e-6,
        "constraint_violation": {"dynamics": {"scaled": 1e-7, "at": f"dynamics[pelvis_tx]@{TRIAL}.node2"}},
        "parameters": {"foot_contact.stiffness": 1e6},
        "trials": {TRIAL: {
            "window_s": list(WINDOW), "touchdown_s": STANCE[0], "takeoff_s": STANCE[1], "rmsd": rmsd,
            "categories": {"lower_limb_angles_deg": 1.5, "grf_bw": 0.1},
            "verdict": {"tracks_data": False, "text": "does not track the data: vertical GRF 33.4 % RMSD (limit 10 %)"},
            "emg": {"SOL": {"muscles": ["soleus_r"], "correlation": 0.9},
                    "VAS": {"muscles": ["vas_lat_r", "vas_med_r"], "correlation": 0.7},
                    "TA": {"muscles": ["tib_ant_r"], "correlation": None}}}},
    }
    with open(os.path.join(folder, "summary.json"), "w") as f:
        json.dump(summary, f)
    return folder


@pytest.fixture
def run_folder(tmp_path):
    return write_run(str(tmp_path / "run"))


def test_html_is_self_contained(run_folder, tmp_path):
    md = report.make_report(run_folder, str(tmp_path / "rep"))
    page = tmp_path / "rep" / "report.html"
    assert page.exists() and os.path.dirname(md) == str(tmp_path / "rep")
    text = page.read_text()
    figures = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", open(md).read())
    assert text.count('src="data:image/png;base64,') == len(figures) >= 8
    assert "http://" not in text and "https://" not in text
    assert not re.search(r"<(script|link)\b", text)
    assert re.search(r'\bsrc="(?!data:)', text) is None  # nothing loaded from a path
    assert "<table>" in text and "knee_angle_r" in text and "converged" in text


def test_markdown_references_existing_figures(run_folder, tmp_path):
    md = report.make_report(run_folder, str(tmp_path / "rep"))
    text = open(md).read()
    assert "## demo" in text and "| q.knee_angle_r_deg | 1.5 |" in text and "| q.knee_angle_l_deg | – |" in text
    figures = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    for name in figures:
        assert (tmp_path / "rep" / name).stat().st_size > 5000, name
    for name in ("demo_pelvis.png", "demo_right_leg.png", "demo_left_leg.png", "demo_trunk.png", "demo_arms.png",
                 "demo_grf.png", "demo_moments.png", "demo_reserves.png", "demo_emg.png", "demo_activations.png",
                 "contact_layout.png"):
        assert name in figures, name
    assert "| SOL | soleus_r | 0.90 |" in text and "| TA | tib_ant_r | – |" in text
    assert "**Verdict: does not track the data: vertical GRF 33.4 % RMSD (limit 10 %).**" in text


def test_simulated_coordinates_are_at_every_collocation_point(run_folder):
    solution = read_solution(run_folder)
    q = simulated_coordinates(solution, TRIAL)
    n = sum(1 for line in open(os.path.join(run_folder, "solution.csv")) if line.startswith("q[knee_angle_r]@"))
    assert n == 3 * INTERVALS + 1 == len(q)
    tc = _collocation_times()
    np.testing.assert_allclose(q.index.to_numpy(), tc, atol=1e-12)
    np.testing.assert_allclose(q["knee_angle_r"], np.degrees(_q("knee_angle_r", tc)), rtol=1e-12)  # rad -> deg
    np.testing.assert_allclose(q["pelvis_tx"], _q("pelvis_tx", tc), rtol=1e-12)  # m stays m
    assert len(simulated_coordinates(solution, "no_such_trial")) == 0


def test_trial_series_reads_measured_data_at_their_rate(run_folder, tmp_path):
    s = json.load(open(os.path.join(run_folder, "summary.json")))
    t = TrialSeries(run_folder, s, read_solution(run_folder), TRIAL, str(tmp_path))
    assert t.q_style == "collocation" and len(t.q_sim) == 13 and len(t.act_sim) == 13
    assert t.data_label("kinematics") == "data (200 Hz)" and len(t.q_data) == 41
    assert t.intervals == INTERVALS and t.stance == STANCE
    assert t.sim_label("collocation") == "simulation (13 collocation points)"


def test_old_run_folder_falls_back_to_mesh_points(run_folder, tmp_path):
    for f in os.listdir(run_folder):
        if "_measured" in f or f == "solution.csv":
            os.remove(os.path.join(run_folder, f))
    s = json.load(open(os.path.join(run_folder, "summary.json")))
    t = TrialSeries(run_folder, s, read_solution(run_folder), TRIAL, str(tmp_path))
    assert t.q_style == "mesh" and len(t.q_sim) == INTERVALS + 1
    assert t.data_label("kinematics") == "data (mesh points)"
    md = report.make_report(run_folder, str(tmp_path / "rep"))
    assert "demo_right_leg.png" in open(md).read()


def test_not_converged_is_marked(tmp_path):
    folder = write_run(str(tmp_path / "run"), converged=False)
    md = report.make_report(folder, str(tmp_path / "rep"))
    assert "**NOT CONVERGED**" in open(md).read()
    assert '<span class="status bad">NOT CONVERGED</span>' in (tmp_path / "rep" / "report.html").read_text()


def test_cli_exit_codes(run_folder, tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    empty = tmp_path / "empty"
    empty.mkdir()
    r = subprocess.run([sys.executable, "-m", "sprintsim.report", str(empty)], capture_output=True, text=True, env=env)
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.strip().count("\n") == 0 and "is not a run folder (no summary.json)" in r.stderr
    r = subprocess.run([sys.executable, "-m", "sprintsim.report", run_folder, "--output", str(tmp_path / "rep")],
                       capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == [str(tmp_path / "rep" / "report.md"), str(tmp_path / "rep" / "report.html")]


def test_malformed_solution_names_the_line(run_folder, capsys):
    with open(os.path.join(run_folder, "solution.csv"), "a") as f:
        f.write("not a variable,0.2,1\n")
    n = sum(1 for _ in open(os.path.join(run_folder, "solution.csv")))
    assert report.main([run_folder]) == 2
    err = capsys.readouterr().err
    assert f"solution.csv:{n}: variable 'not a variable'" in err and err.count("\n") == 1
