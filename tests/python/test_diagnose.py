"""The gap diagnosis on the small demo study: the command's outputs, the Python API, bad input."""
import json
import pathlib
import subprocess

import pytest

import sprintsim

ROOT = pathlib.Path(__file__).resolve().parents[2]
MODEL = ROOT / "data" / "models" / "sprintsim_demo.osim"
TRACK_SPRINT = ROOT / "build" / "track_sprint"


@pytest.fixture(scope="module")
def demo_study(tmp_path_factory):
    d = tmp_path_factory.mktemp("diagnose")
    if not TRACK_SPRINT.exists():
        pytest.skip("build/track_sprint not built")
    subprocess.run([str(TRACK_SPRINT), "demo", "--output", str(d / "demo")], check=True, capture_output=True)
    study = d / "study.toml"
    study.write_text(
        f'[model]\nfile = "{MODEL}"\nmuscles = false\n\n'
        '[[trial]]\nname = "demo"\nkinematics = "demo/demo_truth.mot"\nloads = "demo/demo_grf.xml"\nintervals = 4\n\n'
        "[solver]\nmax_iterations = 500\n"
    )
    return study


def test_diagnose_writes_its_json_and_markdown_and_ranks_the_candidates(demo_study, tmp_path):
    out = tmp_path / "dg"
    r = subprocess.run([str(TRACK_SPRINT), "diagnose", str(demo_study), "--output", str(out),
                        "--candidates", "drag.drag_area,drag.wind,grf_time_offset.seconds", "--resolves", "1"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    d = json.loads((out / "diagnosis.json").read_text())
    assert d["verdict"] in ("effect found", "no effect found")
    assert d["reference"]["converged"] and d["kkt"]["factorised"]
    assert d["kkt"]["stationarity"] < 1e-3
    names = [c["effect"] + "." + c["parameter"] for c in d["candidates"]]
    assert sorted(names) == ["drag.drag_area", "drag.wind", "grf_time_offset.seconds"]
    assert [c["rank"] for c in d["candidates"]] == [1, 2, 3]
    decreases = [c["predicted_decrease"] for c in d["candidates"]]
    assert decreases == sorted(decreases, reverse=True)
    wind = next(c for c in d["candidates"] if c["parameter"] == "wind")
    # Without drag the wind changes nothing: said so, never re-solved, never accepted.
    assert wind["predicted_slope"] == 0 and not wind["resolved"] and not wind["accepted"]
    assert "no effect in this study" in wind["note"]
    for c in d["candidates"]:
        if c["resolved"]:
            assert (out / "resolves" / f'{c["effect"]}.{c["parameter"]}_1' / "summary.json").exists()
            assert len(c["resolved_values"]) == len(c["resolved_objectives"]) == 1
    phases = {w["phase"] for w in d["where"]}
    assert phases == {"flight_before", "impact", "mid_stance", "push_off", "flight_after"}
    assert {w["channel"] for w in d["where"]} >= {"q.pelvis_tx", "grf.fy", "moment.knee_angle_r"}
    for png in ("where_heatmap.png", "candidates.png"):
        assert (out / png).stat().st_size > 10000
    assert not any(w["channel"].startswith("moment.pelvis") for w in d["where"])  # residuals: not tracked
    md = (out / "diagnosis.md").read_text()
    assert "Verdict: " + d["verdict"] in md and "grf_time_offset.seconds" in md
    # The folder is not replaced without --force.
    again = subprocess.run([str(TRACK_SPRINT), "diagnose", str(demo_study), "--output", str(out)], capture_output=True, text=True)
    assert again.returncode == 2 and "--force" in again.stderr.strip().splitlines()[-1]


def test_the_python_api_returns_the_json_with_tables(demo_study, tmp_path):
    d = sprintsim.diagnose(demo_study, tmp_path / "py", candidates=["drag.drag_area"], confirm=0)
    assert list(d["candidates_table"]["parameter"]) == ["drag_area"]
    assert set(d["where_table"].columns) >= {"channel", "phase", "rmsd", "relative"}
    assert d["verdict"] == "no effect found"  # nothing re-solved (confirm=0 and a null prediction): nothing accepted


def test_an_unknown_candidate_is_one_clear_error(demo_study, tmp_path):
    r = subprocess.run([str(TRACK_SPRINT), "diagnose", str(demo_study), "--output", str(tmp_path / "x"),
                        "--candidates", "drag.dragarea"], capture_output=True, text=True)
    assert r.returncode == 2
    last = r.stderr.strip().splitlines()[-1]
    assert "drag.dragarea" in last and "drag.drag_area" in last


def test_segment_mass_keys_scale_the_groups_masses(demo_study, tmp_path):
    def weight(*sets):
        out = tmp_path / f"w{len(list(tmp_path.iterdir()))}"
        args = [str(TRACK_SPRINT), "track", str(demo_study), "--output", str(out), "--no-report",
                "--set", "solver.max_iterations=0"]
        for s in sets:
            args += ["--set", s]
        subprocess.run(args, capture_output=True, text=True)
        return json.loads((out / "summary.json").read_text())["body_weight_n"]

    info = json.loads(subprocess.run([str(TRACK_SPRINT), "model-info", str(MODEL), "--json"], capture_output=True,
                                     text=True, check=True).stdout)
    masses = {b["name"]: b["mass"] for b in info["bodies"]}
    w0 = weight()
    w1 = weight("model.mass_scale={trunk = 1.5}")
    w2 = weight("model.mass_scale={trunk = 1.5, feet = 1}", "model.trunk_com_shift=0.02")
    assert w1 > w0 and w2 == pytest.approx(w1)
    trunk = masses["torso"]  # the demo model's trunk branch is its torso alone
    assert w1 - w0 == pytest.approx(0.5 * trunk * 9.80665, rel=1e-6)
    r = subprocess.run([str(TRACK_SPRINT), "track", str(demo_study), "--output", str(tmp_path / "bad"), "--no-report",
                        "--set", "model.mass_scale={arms = 2}"], capture_output=True, text=True)
    assert r.returncode == 2 and "model.mass_scale names group 'arms'" in r.stderr.strip().splitlines()[-1]


@pytest.fixture(scope="module")
def withheld_drag_trial(tmp_path_factory):
    """The suite's small case: a trial whose truth has drag (on 15 intervals), tracked by a study
    without it (on 5)."""
    if not TRACK_SPRINT.exists():
        pytest.skip("build/track_sprint not built")
    d = tmp_path_factory.mktemp("withheld")
    effects = d / "effects.toml"
    effects.write_text("[effects.drag]\ndrag_coefficient = 0.8295\n")
    trial = d / "trial"
    subprocess.run([str(TRACK_SPRINT), "synth", "--phase", "max-velocity", "--model", str(MODEL), "--output", str(trial),
                    "--effects", str(effects), "--intervals", "15", "--tracking-intervals", "5"],
                   check=True, capture_output=True)
    return trial


def test_a_withheld_drag_is_seen_by_the_sensitivities(withheld_drag_trial, tmp_path):
    """The optimal objective's slope in the drag area is negative (adding the drag helps the fit)."""
    trial = withheld_drag_trial
    truth = (trial / "truth.toml").read_text()
    assert "drag_coefficient = 0.8295" in truth and "effects_file" in truth
    assert "enabled = false" in (trial / "study.toml").read_text().split("[effects.drag]")[1].split("[")[0]
    out = tmp_path / "dg"
    r = subprocess.run([str(TRACK_SPRINT), "diagnose", str(trial / "study.toml"), "--output", str(out),
                        "--candidates", "drag.drag_area,drag.wind", "--confirm", "0"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    d = json.loads((out / "diagnosis.json").read_text())
    drag = next(c for c in d["candidates"] if c["parameter"] == "drag_area")
    assert drag["null_value"] == 0 and drag["predicted_slope"] < 0 and drag["predicted_value"] > 0


def test_an_accepted_effect_is_confirmed_again_on_a_finer_mesh(withheld_drag_trial, tmp_path):
    """On 5 intervals the GRF time offset passes every acceptance rule; the mesh check re-solves the
    reference and the candidate on 10 and keeps it only where its estimate extrapolated to h -> 0
    stays off the null value (docs/theory.md eq. 165a)."""
    out = tmp_path / "mc"
    r = subprocess.run([str(TRACK_SPRINT), "diagnose", str(withheld_drag_trial / "study.toml"), "--output", str(out),
                        "--candidates", "grf_time_offset.seconds", "--confirm", "1", "--null-threshold", "0.01"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    d = json.loads((out / "diagnosis.json").read_text())
    assert d["mesh_check"]["intervals"] == 10 and d["mesh_check"]["reference"]["converged"]
    t = d["timing"]
    assert set(t) == {"baseline", "reference", "predictions", "confirmations", "probe", "ablation", "mesh_check", "total"}
    assert t["total"] == pytest.approx(sum(v for k, v in t.items() if k != "total"), rel=1e-9) and t["mesh_check"] > 0
    assert (out / "mesh_check" / "null" / "solution.csv").exists()
    c = d["candidates"][0]
    m = c["mesh_check"]
    assert m["intervals"] == 10 and len(c["resolved_values"]) >= 1
    assert m["extrapolated"] == pytest.approx(m["estimate"] + (m["estimate"] - c["estimate"]))
    half = 0.5 * (m["interval"][1] - m["interval"][0])
    kept = m["accepted_there"] and m["extrapolated"] * m["estimate"] > 0 and abs(m["extrapolated"]) > half
    assert c["accepted"] == kept and d["verdict"] == ("effect found" if kept else "no effect found")
    assert "## Mesh check" in (out / "diagnosis.md").read_text()
    # The free-wrench probe: the reference's problem with the pelvis residuals freed, started at
    # the reference (where the residuals are zero), can only end at or below its objective; its
    # tracking error is the floor of the gap closure.
    p = d["probe"]
    assert p["converged"] and p["objective"] <= d["reference"]["objective"] * (1 + 1e-6)
    assert {w["component"] for w in p["wrench"]} == {"pelvis_tilt", "pelvis_list", "pelvis_rotation", "pelvis_tx",
                                                     "pelvis_ty", "pelvis_tz"}
    assert all(abs(w["mean"]) <= w["rms"] * (1 + 1e-12) for w in p["wrench"])
    assert 0 <= p["floor_relative"] < p["reference_relative"]
    assert c["gap_closure"] == pytest.approx((c["reference_relative"] - c["relative"]) /
                                             (c["reference_relative"] - p["floor_relative"]))
    assert (out / "probe" / "sprint_actuators.sto").exists() and "## Free-wrench probe" in (out / "diagnosis.md").read_text()
    assert d["ablation"]["torques"]["skipped"].startswith("the study is torque-driven")  # nothing to ablate
    assert c["folder"] and (out / "probe_wrench.png").stat().st_size > 0 and (out / "before_after.png").stat().st_size > 0
    # Without the check the same run accepts it on the study's mesh alone.
    r = subprocess.run([str(TRACK_SPRINT), "diagnose", str(withheld_drag_trial / "study.toml"), "--output", str(out),
                        "--force", "--candidates", "grf_time_offset.seconds", "--confirm", "1", "--null-threshold", "0.01",
                        "--mesh-check", "1", "--probe-wrench", "0", "--no-ablation"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    d = json.loads((out / "diagnosis.json").read_text())
    assert "mesh_check" not in d and d["candidates"][0]["accepted"] and "mesh_check" not in d["candidates"][0]
    assert "probe" not in d and "ablation" not in d  # --probe-wrench 0: no probe, the gap closure's floor 0
    c = d["candidates"][0]
    assert c["gap_closure"] == pytest.approx((c["reference_relative"] - c["relative"]) / c["reference_relative"])
