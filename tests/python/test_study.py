"""The study surface: run a study from TOML, read the run folder into DataFrames, errors."""
import json
import pathlib
import tomllib
import subprocess

import pytest

import sprintsim

ROOT = pathlib.Path(__file__).resolve().parents[2]
MODEL = ROOT / "data" / "models" / "sprintsim_demo.osim"
TRACK_SPRINT = ROOT / "build" / "track_sprint"


def _bundled_study_text(study):
    """The bundled study's text with its relative paths made absolute, so that a copy written
    elsewhere (a deliberately bad variant) reads the same model and trial files."""
    text = study.read_text().replace('polynomials = "polynomials.txt"', f'polynomials = "{study.parent / "polynomials.txt"}"')
    text = text.replace('file = "../../models/', f'file = "{ROOT / "data" / "models"}/')
    text = text.replace('kinematics = "sprint_kinematics.mot"', f'kinematics = "{study.parent / "sprint_kinematics.mot"}"')
    text = text.replace('loads = "sprint_grf.xml"', f'loads = "{study.parent / "sprint_grf.xml"}"')
    return text.replace('emg = ["sprint_emg.csv"]', f'emg = ["{study.parent / "sprint_emg.csv"}"]')


@pytest.fixture(scope="module")
def demo_study(tmp_path_factory):
    d = tmp_path_factory.mktemp("study")
    if not TRACK_SPRINT.exists():
        pytest.skip("build/track_sprint not built")
    subprocess.run([str(TRACK_SPRINT), "demo", "--output", str(d / "demo")], check=True, capture_output=True)
    study = d / "study.toml"
    study.write_text(
        f'[model]\nfile = "{MODEL}"\nmuscles = false\n\n[contact]\ncalibrate = []\n\n'
        '[[trial]]\nname = "demo"\nkinematics = "demo/demo_truth.mot"\nloads = "demo/demo_grf.xml"\nintervals = 4\n\n'
        "[solver]\nmax_iterations = 10\n"
    )
    return study


def test_run_study_and_read_the_run_folder(demo_study):
    out = demo_study.parent / "run"
    r = sprintsim.run_study(demo_study, "track", output=out)
    assert r["output"] == str(out)
    assert r["iterations"] <= 10 and isinstance(r["converged"], bool)
    run = sprintsim.read_run(out)
    assert run.trials == ["demo"]
    assert run.summary["converged"] == r["converged"]
    kin = run.table("demo", "kinematics")
    exp = run.table("demo", "kinematics_experimental")
    assert list(kin.columns) == list(exp.columns) and "knee_angle_r" in kin.columns
    assert kin.index.name == "time" and len(kin) == 5  # the mesh points of 4 intervals
    grf = run.table("demo", "grf")
    assert "ground_force_r_vy" in grf.columns
    table = run.rmsd("demo")
    assert list(table.columns) == ["variable", "rmsd"]
    assert "q.knee_angle_r_deg" in set(table["variable"])
    with pytest.raises(KeyError, match="unknown table"):
        run.table("demo", "kinematic")
    # The solver log names where the result is infeasible and which variables sit on a bound.
    log = (out / "solver_log.txt").read_text()
    assert "largest scaled constraint violation per group:" in log
    assert "variables on a bound (within 1e-4 of the half-range), by series:" in log


def test_stop_at_infeasibility_ends_the_solve_early_and_says_so(demo_study, tmp_path):
    # A threshold every iterate meets: the solve stops after its first iteration, not converged,
    # and the status names the rule; the run folder is still written.
    out = tmp_path / "run_stop"
    r = sprintsim.run_study(demo_study, "track", output=out, report=False,
                            overrides=["solver.stop_at_infeasibility=1e9"])
    assert r["iterations"] == 1 and r["converged"] is False
    assert "solver.stop_at_infeasibility" in r["status"]
    assert sprintsim.read_run(out).summary["status"] == r["status"]
    free = sprintsim.run_study(demo_study, "track", output=tmp_path / "run_free", report=False)
    assert free["iterations"] > 1  # without the rule the same solve goes on


def test_an_explicit_window_is_used_and_bad_windows_are_refused(demo_study, tmp_path):
    base = demo_study.read_text()
    study = demo_study.parent / "window.toml"
    study.write_text(base.replace("intervals = 4\n", "intervals = 4\nstart = 0.06\nend = 0.32\n"))
    r = sprintsim.run_study(study, "track", output=tmp_path / "run_window", report=False,
                            overrides=["solver.max_iterations=1"])
    kin = sprintsim.read_run(r["output"]).table("demo", "kinematics")
    assert abs(kin.index[0] - 0.06) < 1e-9 and abs(kin.index[-1] - 0.32) < 1e-9
    half = demo_study.parent / "half.toml"
    half.write_text(base.replace("intervals = 4\n", "intervals = 4\nstart = 0.06\n"))
    with pytest.raises(sprintsim.InputError, match="go together"):
        sprintsim.run_study(half, "track", output=tmp_path / "run_half")
    backwards = demo_study.parent / "backwards.toml"
    backwards.write_text(base.replace("intervals = 4\n", "intervals = 4\nstart = 0.3\nend = 0.1\n"))
    with pytest.raises(sprintsim.InputError, match="must be after"):
        sprintsim.run_study(backwards, "track", output=tmp_path / "run_backwards")


def test_ctrl_c_during_a_solve_writes_the_last_iterate_marked_interrupted(demo_study, tmp_path):
    import json
    import signal

    study = demo_study.parent / "long.toml"
    study.write_text(demo_study.read_text().replace("max_iterations = 10", "max_iterations = 3000")
                     .replace("intervals = 4", "intervals = 12"))
    out = tmp_path / "run_int"
    p = subprocess.Popen([str(TRACK_SPRINT), "track", str(study), "--output", str(out), "--no-report"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for line in p.stderr:  # the first iterations are printed as they happen
        if line.split()[:1] == ["1"]:
            p.send_signal(signal.SIGINT)
            break
    _, err = p.communicate(timeout=300)
    assert p.returncode == 130, err
    assert "interrupted" in err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["converged"] is False and summary["status"].startswith("interrupted")
    assert 1 <= summary["iterations"] < 3000
    assert (out / "solution.csv").exists() and (out / "demo_kinematics.mot").exists()


def test_bad_study_key_raises_input_error(demo_study):
    bad = demo_study.parent / "bad.toml"
    bad.write_text(demo_study.read_text().replace("max_iterations", "max_iteration"))
    with pytest.raises(sprintsim.InputError, match="did you mean 'solver.max_iterations'"):
        sprintsim.run_study(bad, "track", output=demo_study.parent / "bad_run")
    with pytest.raises(sprintsim.InputError, match="mode 'trak'"):
        sprintsim.run_study(demo_study, "trak", output=demo_study.parent / "bad_run2")


def test_report_writes_markdown_and_figures(demo_study, tmp_path):
    out = demo_study.parent / "run_for_report"
    sprintsim.run_study(demo_study, "track", output=out)
    from sprintsim import report

    md = report.make_report(out, tmp_path / "rep")
    text = pathlib.Path(md).read_text()
    assert "## demo" in text and "| q.knee_angle_r_deg |" in text
    for png in ("demo_pelvis.png", "demo_right_leg.png", "demo_grf.png", "demo_moments.png", "contact_layout.png"):
        assert (tmp_path / "rep" / png).stat().st_size > 1000, png
        assert f"]({png})" in text
    assert report.main([str(tmp_path)]) == 2  # not a run folder


def test_emg_envelopes_are_written_and_read_back(demo_study, tmp_path):
    # 0–0.4 s at 1 kHz: a burst in "VL" during the demo stance, noise-free "TA".
    import numpy as np

    t = np.arange(0, 0.4, 0.001)
    vl = np.sin(2 * np.pi * 80 * t) * np.exp(-(((t - 0.2) / 0.05) ** 2))
    ta = 0.1 * np.sin(2 * np.pi * 60 * t)
    csv = demo_study.parent / "demo_emg.csv"
    csv.write_text("time,VL,TA\n" + "".join(f"{a:.4f},{b:.6f},{c:.6f}\n" for a, b, c in zip(t, vl, ta)))
    study = demo_study.parent / "study_emg.toml"
    study.write_text(demo_study.read_text().replace("intervals = 4\n", 'intervals = 4\nemg = ["demo_emg.csv"]\n'))
    out = tmp_path / "run_emg"
    r = sprintsim.run_study(study, "track", output=out, report=False)
    assert "report" not in r
    run = sprintsim.read_run(out)
    env = run.table("demo", "emg")
    assert list(env.columns) == ["VL", "TA"] and len(env) == 5
    assert env.max().max() <= 1.0 + 1e-9 and env["VL"].max() > env["VL"].min()
    cmp = run.emg("demo")
    assert list(cmp.columns) == ["channel", "muscles", "correlation"]
    assert cmp.empty  # a torque-driven study has no activations to compare with
    bad = demo_study.parent / "study_emg_bad.toml"
    bad.write_text(study.read_text().replace('emg = ["demo_emg.csv"]\n', 'emg = ["demo_emg.csv"]\nemg_muscles = { VL = "vas_lat_r" }\n'))
    with pytest.raises(sprintsim.InputError, match="a study without muscles cannot use"):
        sprintsim.run_study(bad, "track", output=tmp_path / "run_bad")


def test_a_coordinate_locked_in_the_data_is_untracked_and_has_no_rmsd(demo_study, tmp_path):
    # The demo motion with lumbar_bending held at 0 (as IK locks do): free in the problem, no RMSD.
    src = (demo_study.parent / "demo" / "demo_truth.mot").read_text().split("\n")
    end = next(i for i, l in enumerate(src) if l.strip() == "endheader")
    labels = src[end + 1].split("\t")
    col = labels.index("lumbar_bending")
    rows = []
    for line in src[end + 2:]:
        if line.strip():
            f = line.split("\t")
            f[col] = "0"
            line = "\t".join(f)
        rows.append(line)
    (demo_study.parent / "demo" / "locked.mot").write_text("\n".join(src[: end + 2] + rows))
    study = demo_study.parent / "study_locked.toml"
    study.write_text(demo_study.read_text().replace("demo/demo_truth.mot", "demo/locked.mot"))
    out = tmp_path / "run_locked"
    sprintsim.run_study(study, "track", output=out, report=False)
    run = sprintsim.read_run(out)
    assert run.summary["trials"]["demo"]["rmsd"]["q.lumbar_bending_deg"] is None  # null in summary.json
    rmsd = dict(run.rmsd("demo").values)
    assert rmsd["q.lumbar_bending_deg"] != rmsd["q.lumbar_bending_deg"]  # NaN in the DataFrame
    assert rmsd["q.knee_angle_r_deg"] >= 0 and rmsd["q.lumbar_extension_deg"] >= 0
    # trial.track_constant: the user says the coordinate really was held there; it is tracked.
    kept = demo_study.parent / "study_kept.toml"
    kept.write_text(study.read_text().replace("intervals = 4\n", 'intervals = 4\ntrack_constant = ["lumbar_bending"]\n'))
    sprintsim.run_study(kept, "track", output=tmp_path / "run_kept", report=False)
    kept_rmsd = sprintsim.read_run(tmp_path / "run_kept").summary["trials"]["demo"]["rmsd"]
    assert kept_rmsd["q.lumbar_bending_deg"] is not None and kept_rmsd["q.lumbar_bending_deg"] >= 0
    bad = demo_study.parent / "study_kept_bad.toml"
    bad.write_text(study.read_text().replace("intervals = 4\n", 'intervals = 4\ntrack_constant = ["lumbar_bend"]\n'))
    with pytest.raises(sprintsim.InputError, match="track_constant names coordinate 'lumbar_bend'.*did you mean 'lumbar_bending'"):
        sprintsim.run_study(bad, "track", output=tmp_path / "run_kept_bad", report=False)


def test_synth_writes_a_lab_trial_and_its_truth(tmp_path):
    # 300 iterations of each truth stage: enough for this small truth to stand on the floor. With
    # 60 it did on one machine and, on another (2026-12-21; the previous release's build too),
    # stage 2 solved to a truth whose foot never loads a sphere to 20 N (about 28 s here).
    r = sprintsim.synth("max-velocity", tmp_path / "syn", seed=3, model=MODEL, intervals=6, tracking_intervals=2,
                        overrides=["solver.max_iterations=300", "solver.print_level=0"])
    folder = pathlib.Path(r["folder"])
    for f in ("sprint_kinematics.mot", "sprint_grf.mot", "sprint_grf.xml", "truth.toml", "study_truth.toml"):
        assert (folder / f).exists(), f
    assert r["contact_time"] > 0 and r["speed"] > 5
    truth = tomllib.loads((folder / "truth.toml").read_text())
    assert r["contacts"] == truth["metrics"]["contacts"] >= 1
    kin = sprintsim.read_storage(folder / "sprint_kinematics.mot", as_dataframe=True)
    assert "pelvis_tx" in kin.columns
    with pytest.raises(sprintsim.InputError, match="unknown sprint phase 'fast'"):
        sprintsim.synth("fast", tmp_path / "bad", model=MODEL)


def test_weights_per_coordinate_on_the_grf_and_the_com_are_checked(demo_study, tmp_path):
    study = demo_study.read_text()
    typo = demo_study.parent / "study_weights_typo.toml"
    typo.write_text(study + "\n[weights]\ngrf = 10.0\ncoordinates = { knee_angle = 0.5 }\n")
    with pytest.raises(sprintsim.InputError, match="weights.coordinates names coordinate 'knee_angle'.*did you mean 'knee_angle_"):
        sprintsim.run_study(typo, "track", output=tmp_path / "run_typo", report=False)
    negative = demo_study.parent / "study_weights_negative.toml"
    negative.write_text(study + "\n[weights]\ncoordinates = { knee_angle_r = -1.0 }\n")
    with pytest.raises(sprintsim.InputError, match=r"study_weights_negative.toml:\d+:\d+: 'weights.coordinates.knee_angle_r' must be >= 0"):
        sprintsim.run_study(negative, "track", output=tmp_path / "run_negative", report=False)
    grf = demo_study.parent / "study_weights_grf.toml"
    grf.write_text(study + "\n[weights]\ngrf = -2.0\n")
    with pytest.raises(sprintsim.InputError, match=r"study_weights_grf.toml:\d+:\d+: 'weights.grf' must be >= 0"):
        sprintsim.run_study(grf, "track", output=tmp_path / "run_grf", report=False)
    com = demo_study.parent / "study_weights_com.toml"
    com.write_text(study + "\n[weights]\ncom = -0.5\n")
    with pytest.raises(sprintsim.InputError, match=r"study_weights_com.toml:\d+:\d+: 'weights.com' must be >= 0"):
        sprintsim.run_study(com, "track", output=tmp_path / "run_com", report=False)
    floor = demo_study.parent / "study_weights_floor.toml"
    floor.write_text(study + "\n[weights]\ngrf_floor = 10.0\ngrf_floor_fraction = 1.5\n")
    with pytest.raises(sprintsim.InputError,
                       match=r"study_weights_floor.toml:\d+:\d+: 'weights.grf_floor_fraction' must be in \[0, 1\], found 1.5"):
        sprintsim.run_study(floor, "track", output=tmp_path / "run_floor", report=False)
    step = demo_study.parent / "study_weights_step.toml"
    step.write_text(study + "\n[weights]\ngrf_step = -1.0\n")
    with pytest.raises(sprintsim.InputError,
                       match=r"study_weights_step.toml:\d+:\d+: 'weights.grf_step' must be >= 0, found -1"):
        sprintsim.run_study(step, "track", output=tmp_path / "run_step", report=False)
    assert not (tmp_path / "run_typo" / "summary.json").exists()  # stopped before any solve


def test_activation_bound_fiber_damping_and_passive_zero_length_reach_the_muscle_problem(tmp_path):
    """bounds.activation is every activation's lower bound; model.fiber_damping is the β of the
    Hill equilibrium (eq. 69), model.passive_zero_length the l0 of its passive curve (eq. 61a):
    on the bundled 92-MTU sprinter, at the start (no iteration)."""
    study = ROOT / "data" / "trials" / "max_velocity_1" / "study.toml"
    base = ["trial.0.intervals=2", "solver.max_iterations=0", "contact.calibrate=[]"]

    def start(name, *extra):
        r = sprintsim.run_study(study, "track", output=tmp_path / name, overrides=base + list(extra), report=False)
        sol = (tmp_path / name / "solution.csv").read_text().splitlines()[1:]
        act = [float(line.rsplit(",", 1)[1]) for line in sol if line.startswith("activation[")]
        return r, act

    r, act = start("a20", "bounds.activation=0.2")
    assert act and min(act) >= 0.2 - 1e-9  # the default start (0.1) lies below: pushed onto the bound
    _, act = start("a05")
    assert min(act) < 0.2
    eq = {}
    for beta in ("0.0", "0.5"):
        r, _ = start("b" + beta, "model.fiber_damping=" + beta)
        summary = json.loads((tmp_path / ("b" + beta) / "summary.json").read_text())
        eq[beta] = summary["constraint_violation"]["equilibrium"]["scaled"]
    assert eq["0.5"] != pytest.approx(eq["0.0"], rel=1e-6)  # β ṽ enters every equilibrium row
    viol = {}
    for zero in ("1.0", "0.2"):
        start("p" + zero, "model.passive_zero_length=" + zero)
        summary = json.loads((tmp_path / ("p" + zero) / "summary.json").read_text())
        viol[zero] = summary["constraint_violation"]["equilibrium"]["scaled"]
    assert viol["0.2"] != pytest.approx(viol["1.0"], rel=1e-9)  # f_p shifted up below l̃ = 1
    bad = tmp_path / "bad.toml"
    text = _bundled_study_text(study)
    bad.write_text(text.replace("height = 1.79", "height = 1.79\nfiber_damping = -0.1"))
    with pytest.raises(sprintsim.InputError, match=r"bad.toml:\d+:\d+: 'model.fiber_damping' must be >= 0, found -0.1"):
        sprintsim.run_study(bad, "track", output=tmp_path / "bad", report=False)
    bad.write_text(text.replace("height = 1.79", "height = 1.79\npassive_zero_length = 1.2"))
    with pytest.raises(sprintsim.InputError, match=r"bad.toml:\d+:\d+: 'model.passive_zero_length' must be in \[0, 1\], found 1.2"):
        sprintsim.run_study(bad, "track", output=tmp_path / "bad", report=False)
    bad.write_text(text + "\n[bounds]\nactivation = 1.0\n")
    with pytest.raises(sprintsim.InputError, match=r"bad.toml:\d+:\d+: 'bounds.activation' must be in \(0, 1\), found 1"):
        sprintsim.run_study(bad, "track", output=tmp_path / "bad", report=False)


def test_contact_stiffness_and_dissipation_keys_set_the_start_and_bounds(tmp_path):
    """contact.stiffness / contact.dissipation replace the layout's initial value and bounds:
    the run's contact_layout.xml and the start of its solution hold them; bad values are errors
    with file:line:column, the merged value outside its bounds an error naming the key."""
    study = ROOT / "data" / "trials" / "max_velocity_1" / "study.toml"
    # Without the contact pre-fit, which would start from its fit to the plate instead.
    base = ["trial.0.intervals=2", "solver.max_iterations=0", "contact.prefit=false"]
    sprintsim.run_study(study, "track", output=tmp_path / "a", report=False,
                        overrides=base + ["contact.dissipation={value = 0.1, upper = 0.5}", "contact.stiffness.lower=2e5"])
    layout = (tmp_path / "a" / "contact_layout.xml").read_text()
    assert "<dissipation><value>0.1</value><lower>0.01</lower><upper>0.5</upper></dissipation>" in layout
    assert "<stiffness><value>1000000</value><lower>200000</lower><upper>10000000</upper></stiffness>" in layout
    sol = (tmp_path / "a" / "solution.csv").read_text().splitlines()
    assert any(line.startswith("parameters[foot_contact.dissipation],") and float(line.split(",")[-1]) == pytest.approx(0.1) for line in sol)
    # With the pre-fit (the default) the start moves, inside the bounds the keys set.
    sprintsim.run_study(study, "track", output=tmp_path / "p", report=False,
                        overrides=base[:2] + ["contact.dissipation={value = 0.1, upper = 0.5}", "contact.stiffness.lower=2e5"])
    start = {line.split(",")[0]: float(line.split(",")[-1]) for line in (tmp_path / "p" / "solution.csv").read_text().splitlines()
             if line.startswith("parameters[foot_contact.")}
    assert 0.01 <= start["parameters[foot_contact.dissipation]"] <= 0.5
    assert 2e5 <= start["parameters[foot_contact.stiffness]"] <= 1e7
    assert start["parameters[foot_contact.dissipation]"] != pytest.approx(0.1)
    text = _bundled_study_text(study)
    bad = tmp_path / "bad.toml"
    for entry, message in [
        ("dissipation = { value = 0.1, uper = 0.5 }", r"bad.toml:10:30: unknown key 'contact.dissipation.uper' \(did you mean 'contact.dissipation.upper'\?\)"),
        ("dissipation = { value = 3.0, upper = 0.5 }", r"bad.toml:10:25: 'contact.dissipation.value' \(3.0+\) is outside \[-inf, 0.50+\]"),
        ("stiffness = { lower = -1 }", r"bad.toml:10:23: 'contact.stiffness.lower' must be >= 0, found -1"),
        ("stiffness = 1e6", r"bad.toml:10:13: 'contact.stiffness' must be a table, found a number"),
    ]:
        bad.write_text(text.replace("[contact]\n", "[contact]\n" + entry + "\n"))
        with pytest.raises(sprintsim.InputError, match=message):
            sprintsim.run_study(bad, "track", output=tmp_path / "bad", report=False)
    # Merged with the layout's bounds: a lower bound above the layout's value.
    bad.write_text(text.replace("[contact]\n", "[contact]\ndissipation = { lower = 1.0 }\n"))
    with pytest.raises(sprintsim.InputError, match=r"bad.toml: 'contact.dissipation': the value 0.50+ is outside \[1.0+, 2.0+\]"):
        sprintsim.run_study(bad, "track", output=tmp_path / "bad", report=False)


def test_solver_stages_run_in_order_from_each_others_result(tmp_path):
    """[[solver.stage]]: a continuation inside the study; each stage is logged, has its own Ipopt
    log and starts from the previous stage's result; a bad stage key names its place."""
    study = ROOT / "data" / "trials" / "max_velocity_1" / "study.toml"
    text = _bundled_study_text(study)
    staged = tmp_path / "staged.toml"
    staged.write_text(text.replace("intervals = 5", "intervals = 2") +
                      '\n[[solver.stage]]\nhessian = "gauss-newton"\nmax_iterations = 2\n'
                      '\n[[solver.stage]]\nhessian = "differenced"\nmax_iterations = 1\nipopt = { bound_push = 1e-10, bound_frac = 1e-10 }\n')
    r = sprintsim.run_study(staged, "track", output=tmp_path / "run", report=False)
    log = (tmp_path / "run" / "solver_log.txt").read_text()
    assert "stage 1 of 2 (hessian gauss-newton)" in log and "stage 2 of 2 (hessian differenced)" in log
    assert log.index("stage 1 of 2") < log.index("stage 2 of 2")
    assert (tmp_path / "run" / "ipopt_log_stage1.txt").exists() and (tmp_path / "run" / "ipopt_log_stage2.txt").exists()
    # Stage 2 starts where stage 1 ended (bounds pushed by 1e-10 only): its first objective is stage 1's last.
    rows = {1: [], 2: []}
    stage = 0
    for line in log.splitlines():
        if line.startswith("stage ") and "(hessian" in line:
            stage = int(line.split()[1])
        parts = line.split()
        if stage and len(parts) >= 6 and parts[0].isdigit():
            rows[stage].append(float(parts[1]))
    assert len(rows[1]) == 3 and len(rows[2]) == 2
    assert rows[2][0] == pytest.approx(rows[1][-1], rel=1e-3)
    assert not r["converged"]  # one iteration of the last stage cannot converge: marked so
    # solver.max_iterations caps each stage's own limit.
    sprintsim.run_study(staged, "track", output=tmp_path / "capped", report=False, overrides=["solver.max_iterations=1"])
    capped = (tmp_path / "capped" / "solver_log.txt").read_text()
    assert "stage 1 of 2: maximum iterations exceeded in 1 iterations" in capped, capped
    bad = tmp_path / "bad.toml"
    bad.write_text(text + '\n[[solver.stage]]\nhesian = "gauss-newton"\n')
    with pytest.raises(sprintsim.InputError, match=r"unknown key 'solver.stage\[0\].hesian' \(did you mean 'solver.stage\[0\].hessian'\?\)"):
        sprintsim.run_study(bad, "track", output=tmp_path / "bad", report=False)
