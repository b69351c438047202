"""The report of a run folder: report.md with PNG figures and report.html (the same, self-contained:
figures embedded), in the style of the seed paper's figures (Haralabidis et al. 2021, Figs. 3–6):
the processed data at their own rate against the simulation at every collocation point — pelvis,
lower-limb, trunk and arm coordinates, GRF and centre of pressure, lower-limb joint moments,
reserves, activations and EMG envelopes — with the stance shaded, the contact sphere layout, and
the RMSD tables.

    python -m sprintsim.report RUN_FOLDER [--output RUN_FOLDER/report]

Exit status 0, or 2 with one line on stderr when RUN_FOLDER is not a run folder.
"""
import argparse
import json
import os
import sys

from . import read_run
from . import report_figures as rf
from .report_data import ReportInputError, TrialSeries, read_solution
from .report_html import write_html

LEG = ["hip_flexion", "hip_adduction", "hip_rotation", "knee_angle", "ankle_angle", "subtalar_angle", "mtp_angle"]
ARM = ["arm_flex", "arm_add", "arm_rot", "elbow_flex", "pro_sup", "wrist_flex", "wrist_dev"]
PELVIS = [["pelvis_tilt", "pelvis_list", "pelvis_rotation"], ["pelvis_tx", "pelvis_ty", "pelvis_tz"]]
TRUNK = [["lumbar_extension", "lumbar_bending", "lumbar_rotation"]]


def _arm_groups(t):
    """The arm coordinates per side, and any coordinate no other figure draws, so none is left out."""
    source = t.q_sim if t.q_sim is not None else t.q_data
    names = list(source.columns) if source is not None else []
    known = {c for g in PELVIS + TRUNK for c in g} | {f"{j}_{s}" for j in LEG for s in "rl"}
    arms = [[f"{j}_{s}" for j in ARM] for s in "rl"]
    rest = [c for c in names if c not in known and c not in arms[0] + arms[1]]
    return arms + ([rest] if rest else [])


def trial_figures(t):
    """Every figure of one trial (report_data.TrialSeries), written to t.output; the Figures."""
    figs = [rf.coordinates(t, "pelvis", "pelvis coordinates", PELVIS, ncols=3),
            rf.coordinates(t, "right_leg", "right leg joint angles", [[f"{j}_r" for j in LEG]]),
            rf.coordinates(t, "left_leg", "left leg joint angles", [[f"{j}_l" for j in LEG]]),
            rf.coordinates(t, "trunk", "trunk coordinates", TRUNK, ncols=3),
            rf.coordinates(t, "arms", "arm joint angles", _arm_groups(t)),
            rf.grf(t), rf.moments(t), rf.reserves(t), rf.emg(t), rf.activations(t)]
    return [f for f in figs if f]


def _markdown(run, sections, layout):
    s = run.summary
    lines = [f"# sprintsim run: {os.path.basename(os.path.abspath(run.folder))}", "",
             f"- {'converged' if s.get('converged') else '**NOT CONVERGED**'} ({s.get('status', '?')}), "
             f"{s.get('iterations', '?')} iterations, {s.get('wall_seconds', float('nan')):.1f} s; "
             f"objective {s.get('objective', float('nan')):.4g}",
             f"- largest pelvis residual {s.get('max_pelvis_residual_bw', float('nan')):.2e} BW",
             "- the same report with the figures embedded: report.html", ""]
    number = 0
    for trial, figs, emg, rmsd in sections:
        info = s["trials"][trial]
        w = info.get("window_s", [float("nan")] * 2)
        lines += [f"## {trial}", "",
                  f"Window {w[0]:.3f}–{w[1]:.3f} s, stance {info.get('touchdown_s', float('nan')):.3f}–"
                  f"{info.get('takeoff_s', float('nan')):.3f} s (grey in the figures).", "",
                  f"**Verdict: {info.get('verdict', {}).get('text', 'not judged')}.**", "",
                  "| category | RMSD |", "|---|---|"]
        lines += [f"| {k} | {_num(v)} |" for k, v in info.get("categories", {}).items()]
        lines.append("")
        for f in figs:
            number += 1
            lines += [f"![{f.title}]({os.path.basename(f.path)})", "", f"*Figure {number}.* {f.caption}", ""]
        if not emg.empty:
            lines += ["| EMG channel | MTUs (mean activation) | correlation r |", "|---|---|---|"]
            lines += [f"| {r['channel']} | {', '.join(r['muscles'])} | {_num(r['correlation'], '{:.2f}')} |"
                      for _, r in emg.iterrows()]
            lines.append("")
        lines += ["| variable | RMSD |", "|---|---|"]
        lines += [f"| {row['variable']} | {_num(row['rmsd'])} |" for _, row in rmsd.iterrows()]
        lines.append("")
    if layout:
        lines += ["## Contact model", "", f"![contact layout]({os.path.basename(layout.path)})", "",
                  f"*Figure {number + 1}.* {layout.caption}", ""]
        lines += [f"- {k} = {v:.6g}" for k, v in s.get("parameters", {}).items()]
    return "\n".join(lines) + "\n"


def _num(v, fmt="{:.3g}"):
    return "–" if v is None or v != v else fmt.format(v)


def make_report(folder, output=None):
    """Writes report.md, report.html and the PNG figures into `output` (default FOLDER/report);
    returns the path of report.md."""
    run = read_run(folder)
    out = output or os.path.join(run.folder, "report")
    os.makedirs(out, exist_ok=True)
    solution = read_solution(run.folder)
    sections = []
    for trial in run.trials:
        t = TrialSeries(run.folder, run.summary, solution, trial, out)
        sections.append((trial, trial_figures(t), run.emg(trial), run.rmsd(trial)))
    layout = rf.contact_layout(run.folder, out)
    write_html(os.path.join(out, "report.html"), run, sections, layout)
    md = os.path.join(out, "report.md")
    tmp = md + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(_markdown(run, sections, layout))
    os.replace(tmp, md)
    return md


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m sprintsim.report", description=__doc__.split("\n\n")[0])
    p.add_argument("run", help="run folder written by track_sprint track/calibrate/validate")
    p.add_argument("--output", help="report folder (default RUN/report)")
    a = p.parse_args(argv)
    if not os.path.exists(os.path.join(a.run, "summary.json")):
        print(f"sprintsim.report: error: {a.run} is not a run folder (no summary.json)", file=sys.stderr)
        return 2
    out = a.output or os.path.join(a.run, "report")
    if os.path.isdir(out) and os.path.samefile(out, a.run):
        print(f"sprintsim.report: error: --output {out} is the run folder itself, expected a folder of the report's "
              f"own (default RUN/report), so the run's files stay as the run wrote them", file=sys.stderr)
        return 2
    if os.path.exists(out) and not os.path.isdir(out):
        print(f"sprintsim.report: error: --output {out} is a file, expected a folder", file=sys.stderr)
        return 2
    try:
        md = make_report(a.run, a.output)
    except ReportInputError as e:
        print(f"sprintsim.report: error: {e}", file=sys.stderr)
        return 2
    except json.JSONDecodeError as e:  # a damaged summary.json: one line, its place
        print(f"sprintsim.report: error: {os.path.join(a.run, 'summary.json')}:{e.lineno}:{e.colno}: {e.msg}",
              file=sys.stderr)
        return 2
    except (OSError, ValueError) as e:  # the bound readers' InputError is a ValueError
        print(f"sprintsim.report: error: {str(e).splitlines()[0] if str(e) else type(e).__name__}", file=sys.stderr)
        return 2
    print(md)
    print(os.path.join(os.path.dirname(md), "report.html"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
