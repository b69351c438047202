"""report.html: the run report as one self-contained file (figures embedded as base64 PNG, inline CSS,
no external resource), beside report.md. Content as report.md: the run's status, per trial the
figures with their captions, the EMG correlations and the RMSD tables; the contact model."""
import base64
import html
import os

_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif; color: #222;
       max-width: 1180px; margin: 0 auto; padding: 1.2em 1.5em 3em; line-height: 1.45; background: #fff; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
h2 { font-size: 1.3em; border-bottom: 2px solid #ddd; padding-bottom: 0.2em; margin-top: 2em; }
h3 { font-size: 1.05em; margin: 1.4em 0 0.4em; }
.status { display: inline-block; padding: 0.2em 0.7em; border-radius: 4px; font-weight: bold; color: #fff; }
.ok { background: #2e7d32; } .bad { background: #c62828; }
table { border-collapse: collapse; margin: 0.4em 0 1em; font-size: 0.88em; }
th, td { border: 1px solid #d6d6d6; padding: 0.18em 0.6em; text-align: left; vertical-align: top; }
th { background: #f2f2f2; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
.tables { display: flex; flex-wrap: wrap; gap: 1.5em; align-items: flex-start; }
figure { margin: 1.4em 0; } figure img { max-width: 100%; height: auto; border: 1px solid #eee; }
figcaption { font-size: 0.9em; color: #444; max-width: 70em; }
figcaption b { color: #222; }
nav { font-size: 0.9em; background: #f7f7f7; padding: 0.5em 0.8em; border-radius: 4px; }
nav a { margin-right: 0.9em; color: #1565c0; text-decoration: none; }
.muted { color: #777; font-size: 0.85em; }
"""


def _e(x):
    return html.escape(str(x), quote=True)


def _num(v, fmt="{:.3g}"):
    return "–" if v is None or v != v else fmt.format(v)


def _table(header, rows, numeric=()):
    out = ["<table>" + ("<tr>" + "".join(f"<th>{_e(h)}</th>" for h in header) + "</tr>" if header else "")]
    for r in rows:
        cells = [f"<td class=\"num\">{_e(c)}</td>" if i in numeric else f"<td>{_e(c)}</td>" for i, c in enumerate(r)]
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def _figure(fig, anchor, number):
    with open(fig.path, "rb") as f:
        data = base64.b64encode(f.read()).decode("ascii")
    return (f"<figure id=\"{_e(anchor)}\"><img alt=\"{_e(fig.title)}\" src=\"data:image/png;base64,{data}\">"
            f"<figcaption><b>Figure {number}.</b> {_e(fig.caption)}</figcaption></figure>")


_RMSD_GROUPS = [("q", "coordinates"), ("grf", "ground reaction force"), ("moment", "joint moments")]
_UNITS = {"deg": "deg", "cm": "cm", "bw": "BW", "percent": "% of range", "nm": "N m"}


def _rmsd_tables(rmsd):
    """The per-variable RMSD as one table per group (coordinates, GRF, moments), side by side."""
    groups = {}
    for _, row in rmsd.iterrows():
        prefix, _, rest = str(row["variable"]).partition(".")
        name, _, unit = rest.rpartition("_")
        if unit not in _UNITS:
            name, unit = rest, ""
        groups.setdefault(prefix, []).append((name, _num(row["rmsd"]), _UNITS.get(unit, unit)))
    order = [g for g, _ in _RMSD_GROUPS if g in groups] + [g for g in groups if g not in dict(_RMSD_GROUPS)]
    parts = []
    for g in order:
        title = dict(_RMSD_GROUPS).get(g, g)
        parts.append(f"<div><h3>{_e(title)}</h3>{_table(['variable', 'RMSD', 'unit'], groups[g], numeric=(1,))}</div>")
    return "<div class=\"tables\">" + "\n".join(parts) + "</div>"


def write_html(path, run, sections, layout):
    """Writes report.html to `path`. `sections`: (trial, figures, emg DataFrame, rmsd DataFrame) per
    trial; `layout`: the contact layout Figure or None."""
    s = run.summary
    name = os.path.basename(os.path.abspath(run.folder))
    ok = bool(s.get("converged"))
    status = (f"<span class=\"status {'ok' if ok else 'bad'}\">{'converged' if ok else 'NOT CONVERGED'}</span> "
              f"{_e(s.get('status', ''))}")
    facts = [("mode", s.get("mode", "–")), ("iterations", s.get("iterations", "–")),
             ("wall time [s]", _num(s.get("wall_seconds"), "{:.1f}")), ("objective", _num(s.get("objective"), "{:.5g}")),
             ("largest pelvis residual [BW]", _num(s.get("max_pelvis_residual_bw"), "{:.2e}")),
             ("variables / constraints", f"{s.get('variables', '–')} / {s.get('constraints', '–')}"),
             ("body weight [N]", _num(s.get("body_weight_n"), "{:.1f}"))]
    body = [f"<h1>sprintsim run: {_e(name)}</h1>", f"<p>{status}</p>", _table(None, facts)]
    for trial, info in s.get("trials", {}).items():  # converged is not yet right: each trial's verdict
        v = info.get("verdict", {})
        if v:
            cls = "ok" if v.get("tracks_data") else "bad"
            body.append(f"<p><span class=\"status {cls}\">{_e(trial)}: {_e(v.get('text', ''))}</span></p>")
    nav = []
    for trial, figs, _, _ in sections:
        nav += [f"<a href=\"#{_e(trial)}-{i}\">{_e(trial)}: {_e(f.title)}</a>" for i, f in enumerate(figs)]
    if layout:
        nav.append("<a href=\"#contact\">contact layout</a>")
    body.append("<nav>" + " ".join(nav) + "</nav>")
    viol = s.get("constraint_violation", {})
    if viol:
        body.append("<h3>Largest scaled constraint violation per group</h3>")
        body.append(_table(["group", "scaled", "at"], [(k, _num(v.get("scaled"), "{:.2e}"), v.get("at", ""))
                                                      for k, v in viol.items()], numeric=(1,)))
    number = 0
    for trial, figs, emg, rmsd in sections:
        info = s["trials"][trial]
        w = info.get("window_s", [float("nan")] * 2)
        body.append(f"<h2 id=\"{_e(trial)}\">{_e(trial)}</h2>")
        body.append(f"<p>Window {_num(w[0], '{:.3f}')}–{_num(w[1], '{:.3f}')} s, stance "
                    f"{_num(info.get('touchdown_s'), '{:.3f}')}–{_num(info.get('takeoff_s'), '{:.3f}')} s "
                    "(grey in the figures).</p>")
        cats = info.get("categories", {})
        if cats:
            body.append("<h3>RMSD by category</h3>")
            body.append(_table(["category", "RMSD"], [(k, _num(v)) for k, v in cats.items()], numeric=(1,)))
        for i, f in enumerate(figs):
            number += 1
            body.append(_figure(f, f"{trial}-{i}", number))
        if not emg.empty:
            body.append("<h3>EMG channels against activations</h3>")
            body.append(_table(["EMG channel", "MTUs (mean activation)", "correlation r"],
                               [(r["channel"], ", ".join(r["muscles"]), _num(r["correlation"], "{:.2f}"))
                                for _, r in emg.iterrows()], numeric=(2,)))
        body.append("<h3>RMSD per variable</h3>")
        body.append(_rmsd_tables(rmsd))
    if layout:
        body.append("<h2 id=\"contact\">Contact model</h2>")
        body.append(_figure(layout, "contact-figure", number + 1))
        params = s.get("parameters", {})
        if params:
            body.append(_table(["parameter", "value"], [(k, _num(v, "{:.6g}")) for k, v in params.items()],
                               numeric=(1,)))
    from . import __version__

    body.append(f"<p class=\"muted\">Written by sprintsim {_e(__version__)} (python -m sprintsim.report) from "
                f"{_e(os.path.abspath(run.folder))}.</p>")
    doc = ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
           f"<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"><title>sprintsim run: {_e(name)}"
           f"</title><style>{_CSS}</style></head>\n<body>\n" + "\n".join(body) + "\n</body></html>\n")
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(doc)
    os.replace(tmp, path)
    return path
