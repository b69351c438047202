"""The withheld-effect suite of the gap diagnosis (docs/diagnosis.md): synthetic trials that differ
from the study that tracks them by known effects (or none), each diagnosed blind, scored.

    python3 bench/withheld_effects.py OUT [--cases NAME,...] [--intervals N] [--tracking-intervals N]
                                          [--model MODEL.osim] [--timeout S] [--rediagnose]

Each case is its own folder OUT/CASE (effects.toml, trial/ from `track_sprint synth --effects`,
diagnosis/ from `track_sprint diagnose trial/study.toml`, status.json); a rerun skips what a case
already has, so the suite runs case by case across sittings. OUT/table.md is collected from the
folders every time: per case the truth, the top candidate, whether it is right, the estimate's
error, the gap closure; then top-1 accuracy, pairs with both effects in the top three, false
alarms on the null cases, and the null threshold's calibration: the largest objective decrease
(relative to the reference) that any candidate other than a true effect reached in its re-solves,
on the study's mesh and, where the mesh check ran, on the finer one. `--rediagnose` diagnoses again
(with the current build) cases that already have a diagnosis; status.json records the commit.
"""
import argparse
import json
import math
import pathlib
import random
import subprocess
import sys
import time

from bench_steps import wait_or_stop

ROOT = pathlib.Path(__file__).resolve().parents[1]
TRACK_SPRINT = ROOT / "build" / "track_sprint"


def draw(rng, lo, hi):
    return round(rng.uniform(lo, hi), 4)


def cases(seed=7):
    """Every case: phase, effects (as in truth.toml's tables), and the diagnosis's --set. Magnitudes
    are drawn from seeded ranges that stay off every default and bound."""
    r = random.Random(seed)
    contact_sets = ['contact.calibrate=["positions"]']  # stiffness and dissipation become candidates
    c = [
        ("null_max_velocity", "max-velocity", {}, []),
        ("null_early_acceleration", "early-acceleration", {}, []),
        ("drag_max_velocity", "max-velocity", {"drag": {"drag_coefficient": draw(r, 0.7, 1.1)}}, []),
        ("drag_early_acceleration", "early-acceleration", {"drag": {"drag_coefficient": draw(r, 0.7, 1.1)}}, []),
        ("grf_offset", "max-velocity", {"grf_time_offset": {"seconds": draw(r, 0.003, 0.012)}}, []),
        ("mtp_stiffness", "max-velocity", {"mtp_spring": {"stiffness": draw(r, 25, 45)}}, []),
        ("strength", "mid-acceleration", {"muscle_strength": {"strength_scale": draw(r, 2.3, 2.8)}}, []),
        ("torso_mass", "max-velocity", {"segment_mass": {"torso_mass_scale": draw(r, 1.05, 1.12)}}, []),
        ("contact_dissipation", "max-velocity", {"contact": {"dissipation": draw(r, 0.15, 0.3)}}, contact_sets),
        ("pair_drag_offset", "max-velocity", {"drag": {"drag_coefficient": draw(r, 0.7, 1.1)},
                                              "grf_time_offset": {"seconds": draw(r, 0.003, 0.012)}}, []),
        ("pair_mtp_strength", "mid-acceleration", {"mtp_spring": {"stiffness": draw(r, 25, 45)},
                                                   "muscle_strength": {"strength_scale": draw(r, 2.3, 2.8)}}, []),
    ]
    return [{"name": n, "phase": p, "effects": e, "sets": s} for n, p, e, s in c]


def effects_toml(effects):
    lines = []
    for table, keys in effects.items():
        lines.append(f"[effects.{table}]")
        lines += [f"{k} = {v}" for k, v in keys.items()]
        lines.append("")
    return "\n".join(lines) + "\n"


def truths(case, truth_toml):
    """The candidates the case's effects should be found as, with their true values."""
    t = {}
    e = case["effects"]
    if "drag" in e:
        t["drag.drag_area"] = e["drag"]["drag_coefficient"] * truth_toml["effects"]["drag"]["frontal_area_m2"]
    if "grf_time_offset" in e:
        t["grf_time_offset.seconds"] = e["grf_time_offset"]["seconds"]
    if "mtp_spring" in e:
        t["mtp_spring.stiffness"] = e["mtp_spring"]["stiffness"]
    if "muscle_strength" in e:
        t["muscle_strength.scale"] = e["muscle_strength"]["strength_scale"] / 2.0
    if "segment_mass" in e:  # the truth scales the torso alone; the candidate the trunk group
        t["segment_mass.trunk_scale"] = None
    if "contact" in e:
        t["contact.dissipation"] = e["contact"]["dissipation"]
    return t


def commit():
    p = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    return p.stdout.strip() or "unknown"


def spurious(diag, true_names):
    """The largest relative objective decrease of a candidate that is not a true effect, on the
    study's mesh and on the mesh check's (None where none was re-solved)."""
    ref = (diag.get("reference") or {}).get("objective") or math.nan
    fine_ref = ((diag.get("mesh_check") or {}).get("reference") or {}).get("objective") or math.nan
    coarse, fine = None, None
    for c in diag.get("candidates", []):
        if c["effect"] + "." + c["parameter"] in true_names or not c.get("resolved"):
            continue
        if c.get("objective_decrease") is not None:
            coarse = max(coarse or 0.0, c["objective_decrease"] / ref)
        m = c.get("mesh_check") or {}
        if m.get("objective_decrease") is not None:
            fine = max(fine or 0.0, m["objective_decrease"] / fine_ref)
    return coarse, fine


def run(args, log, timeout):
    """Runs one step; past its timeout it is asked to stop (SIGTERM: diagnose then writes what it
    has, verdict "interrupted"), and killed a minute later."""
    with open(log, "w") as f:
        return wait_or_stop(args, f, timeout, grace=60)


def run_case(out, case, a):
    d = out / case["name"]
    d.mkdir(parents=True, exist_ok=True)
    status_file = d / "status.json"
    status = json.loads(status_file.read_text()) if status_file.exists() else {}
    (d / "effects.toml").write_text(effects_toml(case["effects"]))
    if "synth" not in status:
        t0 = time.time()
        args = [str(TRACK_SPRINT), "synth", "--phase", case["phase"], "--output", str(d / "trial"), "--force",
                "--effects", str(d / "effects.toml"), "--intervals", str(a.intervals),
                "--tracking-intervals", str(a.tracking_intervals)]
        if a.model:
            args += ["--model", a.model]
        status["synth"] = {"exit": run(args, d / "synth.log", a.timeout), "seconds": round(time.time() - t0, 1)}
        status_file.write_text(json.dumps(status, indent=2))
    if a.rediagnose:
        status.pop("diagnose", None)
    if "diagnose" not in status and status["synth"]["exit"] in (0, 1):
        t0, build = time.time(), commit()
        args = [str(TRACK_SPRINT), "diagnose", str(d / "trial" / "study.toml"), "--output", str(d / "diagnosis"),
                "--force", "--set", f"trial.0.intervals={a.tracking_intervals}"]
        for s in case["sets"]:
            args += ["--set", s]
        status["diagnose"] = {"exit": run(args, d / "diagnose.log", a.timeout), "seconds": round(time.time() - t0, 1),
                              "commit": build}
        status_file.write_text(json.dumps(status, indent=2))
    return status


def collect(out, all_cases):
    import tomllib

    rows, top1, singles, pairs, pairs_ok, nulls, false_alarms = [], 0, 0, 0, 0, 0, 0
    spur = []
    for case in all_cases:
        d = out / case["name"]
        dj = d / "diagnosis" / "diagnosis.json"
        if not dj.exists():
            rows.append(f"| {case['name']} | {case['phase']} | – | not run | | | | |")
            continue
        diag = json.loads(dj.read_text())
        truth = tomllib.loads((d / "trial" / "truth.toml").read_text())
        t = truths(case, truth)
        cands = diag.get("candidates", [])
        name = lambda c: c["effect"] + "." + c["parameter"]  # noqa: E731
        accepted = [name(c) for c in cands if c.get("accepted")]
        top = name(cands[0]) if cands else "–"
        truth_text = ", ".join(f"{k} = {v:.4g}" if v is not None else k for k, v in t.items()) or "none"
        if not t:
            nulls += 1
            false_alarms += bool(accepted)
            right = "yes" if not accepted else "no (false alarm)"
        elif len(t) == 1:
            singles += 1
            ok = top in t
            top1 += ok
            right = "yes" if ok else "no"
        else:
            pairs += 1
            top3 = [name(c) for c in cands[:3]]
            ok = all(k in top3 for k in t)
            pairs_ok += ok
            right = "both in the top 3" if ok else "no"
        sc, sf = spurious(diag, t)
        spur.append((case["name"], sc, sf))
        err, closure = "", ""
        for c in cands:
            if name(c) in t and t[name(c)] is not None and c.get("resolved"):
                tv = t[name(c)]
                err = f"{c['estimate'] - tv:+.3g} ({100 * (c['estimate'] - tv) / tv:+.0f} %)" if tv else f"{c['estimate']:+.3g}"
                closure = f"{c.get('gap_closure', math.nan):.2f}"
        rows.append(f"| {case['name']} | {case['phase']} | {truth_text} | {top} | {', '.join(accepted) or '–'} | "
                    f"{right} | {err} | {closure} |")
    lines = ["# Withheld-effect suite", "",
             "| case | phase | withheld (truth) | ranked first | accepted | right | estimate error | gap closure |",
             "|---|---|---|---|---|---|---|---|", *rows, "",
             f"top-1 on single-effect cases: {top1} of {singles}; pairs with both in the top three: {pairs_ok} of "
             f"{pairs}; false alarms on null cases: {false_alarms} of {nulls}.", "",
             "The null threshold's calibration: the largest objective decrease (fraction of the reference) that a "
             "candidate other than a true effect reached, per case (on the study's mesh; on the mesh check's):", "",
             "| case | study's mesh | finer mesh |", "|---|---|---|",
             *[f"| {n} | {'–' if c is None else f'{c:.4f}'} | {'–' if f is None else f'{f:.4f}'} |" for n, c, f in spur], ""]
    (out / "table.md").write_text("\n".join(lines))
    return "\n".join(lines)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("out")
    p.add_argument("--cases", default="")
    p.add_argument("--intervals", type=int, default=30, help="truth mesh intervals")
    p.add_argument("--tracking-intervals", type=int, default=10, help="the diagnosis's mesh")
    p.add_argument("--model", default="")
    p.add_argument("--timeout", type=float, default=14400,
                   help="seconds per synth or diagnose (a full-model diagnosis with its mesh check can take over an hour)")
    p.add_argument("--rediagnose", action="store_true", help="diagnose again cases that already have a diagnosis")
    a = p.parse_args()
    out = pathlib.Path(a.out)
    all_cases = cases()
    chosen = [c for c in all_cases if not a.cases or c["name"] in a.cases.split(",")]
    if a.cases and len(chosen) != len(a.cases.split(",")):
        known = ", ".join(c["name"] for c in all_cases)
        print(f"withheld_effects: error: --cases names an unknown case (known: {known})", file=sys.stderr)
        return 2
    for case in chosen:
        print(f"withheld_effects: {case['name']} ...", flush=True)
        s = run_case(out, case, a)
        print(f"withheld_effects: {case['name']}: {json.dumps(s)}", flush=True)
    print(collect(out, all_cases))
    return 0


if __name__ == "__main__":
    sys.exit(main())
