#!/usr/bin/env python3
"""The robustness suite of issue 36: default studies on many stances, case by case.

Each case is a study that names only the model, the kinematics (or markers), the loads, the foot,
which of its stances and the mesh (20 intervals) -- every other key at its default -- tracked by
`track_sprint track`. Every case keeps its folder under OUT (study.toml, log.txt, run/, status.json),
so an interrupted suite resumes where it stopped: a case whose status.json exists is not run again
(delete the folder to redo it). The table of all finished cases is written to OUT/table.md.

    python3 bench/robustness.py OUT                 # every case, in order
    python3 bench/robustness.py OUT --cases 'dorn_*' --max-cases 2
    python3 bench/robustness.py OUT --list          # the cases, and which are done
    python3 bench/robustness.py OUT --table         # only the table of what is done

A case that takes longer than --timeout (default 1200 s) is stopped, its last iterate kept and
reported as stopped; "tracks the data" needs the verdict and exit 0.

Cases: the Dorn et al. 2012 sprint and jog (both feet, first two stances), the Hamner et al. 2013
run (both feet, first two stances; torque-driven, its model has no muscles), the four bundled synthetic trials, and freshly generated
synthetic trials of each phase (`track_sprint synth`, seeds 1..8; the truth solve runs first and
keeps its folder too). Data from SPRINTSIM_DATA (default ../shared/data beside the repository).
"""
import argparse
import fnmatch
import json
import os
import sys
import time

from bench_steps import wait_or_stop

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.environ.get("SPRINTSIM_DATA", os.path.join(os.path.dirname(ROOT), "shared", "data"))
PHASES = ("early-acceleration", "mid-acceleration", "max-velocity")


def toml_str(path):
    return json.dumps(os.path.abspath(path))  # a TOML basic string is a JSON string for paths


def lab_cases():
    """(name, model, kinematics key, its file, loads, foot, stance, extra [model] keys) of the recorded data.
    The Hamner et al. 2013 subject01 model of this folder has no muscles: its cases are torque-driven
    (model.muscles = false, the one key the model itself demands)."""
    d = os.path.join(DATA, "dorn2012_sprint")
    h = os.path.join(DATA, "hamner2013_run3")
    sets = [
        ("dorn_sprint", os.path.join(d, "model", "JA1_SCALED.osim"), "markers", os.path.join(d, "sprint", "sprint.trc"),
         os.path.join(d, "sprint", "sprint_grf.xml"), ""),
        ("dorn_jog", os.path.join(d, "model", "JA1_SCALED.osim"), "markers", os.path.join(d, "jog", "jog.trc"),
         os.path.join(d, "jog", "jog_grf.xml"), ""),
        ("hamner_run3", os.path.join(h, "subject01.osim"), "kinematics", os.path.join(h, "ikTrackingData.sto"),
         os.path.join(h, "Run_3_grf.xml"), "muscles = false\n"),
    ]
    out = []
    for name, model, key, kin, loads, extra in sets:
        for foot in ("r", "l"):
            for stance in (0, 1):
                out.append((f"{name}_{foot}{stance}", model, key, kin, loads, foot, stance, extra))
    return out


def bundled_cases():
    out = []
    for trial in ("early_acceleration", "mid_acceleration", "max_velocity_1", "max_velocity_2"):
        t = os.path.join(ROOT, "data", "trials", trial)
        out.append((f"bundled_{trial}", os.path.join(ROOT, "data", "models", "sprintsim_sprinter.osim"), "kinematics",
                    os.path.join(t, "sprint_kinematics.mot"), os.path.join(t, "sprint_grf.xml"), "r", 0, ""))
    return out


def synth_cases(seeds):
    return [(f"synth_{p.replace('-', '_')}_{s}", p, s) for p in PHASES for s in range(1, seeds + 1)]


def default_study(model, key, kin, loads, foot, stance, intervals, extra=""):
    return (f"# A default study of the robustness suite (bench/robustness.py): model, data, foot, mesh.\n"
            f"[model]\nfile = {toml_str(model)}\n{extra}\n"
            f"[[trial]]\nname = \"stance\"\n{key} = {toml_str(kin)}\nloads = {toml_str(loads)}\n"
            f"foot = \"{foot}\"\nstance = {stance}\nintervals = {intervals}\n")


def run(cmd, log_path, timeout=None):
    """Runs cmd with its output into log_path; after `timeout` seconds it gets SIGTERM (track
    then writes its run folder from the last iterate and exits 130) and 120 s more to do so."""
    t0 = time.time()
    with open(log_path, "a") as log:
        log.write("$ " + " ".join(cmd) + "\n")
        log.flush()
        code = wait_or_stop(cmd, log, timeout, grace=120)
    return code, time.time() - t0


def last_line(path):
    try:
        lines = [l.strip() for l in open(path, errors="replace") if l.strip()]
        return lines[-1][:200] if lines else ""
    except OSError:
        return ""


def run_case(exe, out, case, intervals, timeout):
    folder = os.path.join(out, case["name"])
    os.makedirs(folder, exist_ok=True)
    log = os.path.join(folder, "log.txt")
    status = {"case": case["name"]}
    if "phase" in case:  # a fresh synthetic trial first (its truth solve keeps its folder)
        trial = os.path.join(folder, "trial")
        if not os.path.exists(os.path.join(trial, "truth.toml")):
            code, wall = run([exe, "synth", "--phase", case["phase"], "--seed", str(case["seed"]), "--output", trial,
                              "--force"], log)
            status["synth_exit"], status["synth_seconds"] = code, round(wall, 1)
            if not os.path.exists(os.path.join(trial, "truth.toml")):
                status.update(exit=code, error="synth: " + last_line(log))
                return status
        model = os.path.join(ROOT, "data", "models", "sprintsim_sprinter.osim")
        case.update(model=model, key="kinematics", kin=os.path.join(trial, "sprint_kinematics.mot"),
                    loads=os.path.join(trial, "sprint_grf.xml"), foot="r", stance=0)
    study = os.path.join(folder, "study.toml")
    with open(study, "w") as f:
        f.write(default_study(case["model"], case["key"], case["kin"], case["loads"], case["foot"], case["stance"],
                              intervals, case.get("extra", "")))
    code, wall = run([exe, "track", study, "--output", os.path.join(folder, "run"), "--force"], log, timeout)
    status.update(exit=code, seconds=round(wall, 1))
    if not os.path.exists(os.path.join(folder, "run", "summary.json")):
        status["error"] = last_line(log)
    return status


def row(out, name):
    folder = os.path.join(out, name)
    st = json.load(open(os.path.join(folder, "status.json")))
    summary = os.path.join(folder, "run", "summary.json")
    if not os.path.exists(summary):
        return f"| {name} | — | — | — | — | — | — | — | {st.get('seconds', '—')} | {st['exit']}: {st.get('error', '')} |"
    s = json.load(open(summary))
    trial = next(iter(s["trials"].values()))
    checks = {c["name"]: c for c in trial["verdict"]["checks"]}

    def value(name, scale=1.0, fmt="{:.1f}"):
        c = checks.get(name)
        return "—" if c is None or c["value"] is None else fmt.format(c["value"] * scale)

    status = "stopped at the time limit" if st["exit"] == "timeout" else s["status"]
    return (f"| {name} | {'yes' if s['tracks_data'] and st['exit'] == 0 else 'no'} | {status} ({s['iterations']}) | "
            f"{value('vertical_grf')} | {value('touchdown', 1e3)} | {value('takeoff', 1e3)} | "
            f"{value('lower_limb_angles', fmt='{:.2f}')} | {value('contact_bounds', fmt='{:.0f}')} | "
            f"{s.get('wall_seconds', st.get('seconds', 0)):.0f} | {st['exit']} |")


def table(out, names):
    done = [n for n in names if os.path.exists(os.path.join(out, n, "status.json"))]
    lines = ["| case | tracks the data | Ipopt (iterations) | vertical GRF [%] | touchdown [ms] | take-off [ms] | "
             "lower-limb angles [deg] | contact parameters on a bound | wall [s] | exit |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    lines += [row(out, n) for n in done]
    ok = 0
    for n in done:
        summary = os.path.join(out, n, "run", "summary.json")
        ok += os.path.exists(summary) and json.load(open(summary))["tracks_data"] and \
            json.load(open(os.path.join(out, n, "status.json")))["exit"] == 0
    lines.append(f"\n{ok} of {len(done)} finished cases track the data ({len(names) - len(done)} not run yet).")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out", help="the suite's folder (created; cases resume inside it)")
    ap.add_argument("--cases", default="*", help="fnmatch pattern of case names (default: all)")
    ap.add_argument("--intervals", type=int, default=20)
    ap.add_argument("--seeds", type=int, default=8, help="synthetic seeds per phase (default 8)")
    ap.add_argument("--timeout", type=float, default=1200,
                    help="seconds a track may take before it is stopped (its last iterate kept; default 1200)")
    ap.add_argument("--max-cases", type=int, default=0, help="stop after running this many cases (0: no limit)")
    ap.add_argument("--list", action="store_true", help="list the cases and whether each is done")
    ap.add_argument("--table", action="store_true", help="only write and print the table of finished cases")
    ap.add_argument("--exe", default=os.path.join(ROOT, "build", "track_sprint"))
    a = ap.parse_args()
    cases = [dict(name=n, model=m, key=k, kin=f, loads=l, foot=ft, stance=s, extra=x)
             for n, m, k, f, l, ft, s, x in lab_cases() + bundled_cases()]
    cases += [dict(name=n, phase=p, seed=s) for n, p, s in synth_cases(a.seeds)]
    cases = [c for c in cases if fnmatch.fnmatch(c["name"], a.cases)]
    names = [c["name"] for c in cases]
    os.makedirs(a.out, exist_ok=True)
    if a.list:
        for n in names:
            print(("done   " if os.path.exists(os.path.join(a.out, n, "status.json")) else "to run ") + n)
        return 0
    ran = 0
    for c in cases if not a.table else []:
        if os.path.exists(os.path.join(a.out, c["name"], "status.json")):
            continue
        if a.max_cases and ran >= a.max_cases:
            break
        print(f"robustness: {c['name']} ...", flush=True)
        st = run_case(a.exe, a.out, c, a.intervals, a.timeout)
        with open(os.path.join(a.out, c["name"], "status.json"), "w") as f:
            json.dump(st, f, indent=1)
        print(f"robustness: {c['name']}: exit {st['exit']}, {st.get('seconds', 0):.0f} s", flush=True)
        ran += 1
    text = table(a.out, names)
    with open(os.path.join(a.out, "table.md"), "w") as f:
        f.write(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
