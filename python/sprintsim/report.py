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


def _one_line(text):
    """An error message as one readable line (control characters as '?', long words cut), as
    track_sprint prints its own (core/text.hpp error_line)."""
    words = []
    for w in "".join(c if c.isprintable() else "?" for c in str(text)).split(" "):
        words.append(w if len(w) <= 100 else w[:30] + "..." + w[-60:])
    line = " ".join(words)
    return line if len(line) <= 560 else line[:560] + "..."


def _check_run_folder(run, out):
    """Bad input before any file is read: a summary.json of the right shape with finite numbers,
    trial names that stay inside the folder, only regular files (a FIFO would block), and a
    writable report folder (its permission bits, also for root). Raises ReportInputError."""
    summary_path = os.path.join(run, "summary.json")
    for name in sorted(os.listdir(run)):
        path = os.path.join(run, name)
        if not os.path.isdir(path) and not os.path.isfile(path):
            raise ReportInputError(f"{path}: is not a regular file (a FIFO, socket or device); expected a run folder's file")

    def no_constant(c):
        raise ReportInputError(f"{summary_path}: the number {c}; expected finite numbers")

    with open(summary_path, encoding="utf-8") as f:
        summary = json.load(f, parse_constant=no_constant)
    if not isinstance(summary, dict) or not isinstance(summary.get("trials"), dict) or not summary["trials"]:
        raise ReportInputError(f"{summary_path}: expected an object whose 'trials' maps each trial name to its results")
    for name, info in summary["trials"].items():
        if (not name or "/" in name or "\\" in name or ".." in name or name == "."
                or any(not c.isprintable() for c in name)):
            raise ReportInputError(f"{summary_path}: trial name '{_one_line(name)[:40]}' would leave the run folder; "
                                   "expected a plain file name")
        if not isinstance(info, dict):
            raise ReportInputError(f"{summary_path}: trial '{name}': expected an object of its results")
    at = out
    while not os.path.exists(at):
        at = os.path.dirname(os.path.abspath(at))
    mode = os.stat(at).st_mode
    if not os.access(at, os.W_OK) or not (mode & 0o222):
        raise ReportInputError(f"{out}: the report folder {'is' if at == out else 'would be made in ' + at + ', which is'} "
                               "read-only; expected a folder you can write to (--output)")


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m sprintsim.report", description=__doc__.split("\n\n")[0])
    p.add_argument("run", help="run folder written by track_sprint track/calibrate/validate")
    p.add_argument("--output", help="report folder (default RUN/report)")
    a = p.parse_args(argv)

    def fail(message):
        print(f"sprintsim.report: error: {_one_line(message)}", file=sys.stderr)
        return 2

    if not os.path.isfile(os.path.join(a.run, "summary.json")):
        return fail(f"{a.run} is not a run folder (no summary.json)")
    out = a.output or os.path.join(a.run, "report")
    if os.path.isdir(out) and os.path.samefile(out, a.run):
        return fail(f"--output {out} is the run folder itself, expected a folder of the report's own (default "
                    "RUN/report), so the run's files stay as the run wrote them")
    if os.path.exists(out) and not os.path.isdir(out):
        return fail(f"--output {out} is a file, expected a folder")
    try:
        _check_run_folder(a.run, out)
        md = make_report(a.run, a.output)
    except ReportInputError as e:
        return fail(str(e))
    except json.JSONDecodeError as e:  # a damaged summary.json: one line, its place
        return fail(f"{os.path.join(a.run, 'summary.json')}:{e.lineno}:{e.colno}: {e.msg}")
    except (OSError, ValueError) as e:  # the bound readers' InputError is a ValueError
        message = str(e).splitlines()[0] if str(e) else type(e).__name__
        return fail(message if a.run in message else f"{a.run}: {message}")
    except (KeyError, TypeError, IndexError, AttributeError, RecursionError, SyntaxError) as e:
        # A run folder whose files have the wrong shape (hand-edited, truncated, another tool's).
        return fail(f"{a.run}: a damaged run folder ({type(e).__name__}: {e}); expected one written by "
                    "track_sprint track, calibrate or validate")
    print(md)
    print(os.path.join(os.path.dirname(md), "report.html"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
