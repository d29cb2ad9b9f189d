#!/usr/bin/python3
"""spate-report: the one-page report of a study, REPORT/index.md (Markdown) with its figures
(PNG): the run's facts (summary.txt and the case), the flood maps (spate-maxfields' quicklooks),
a hydrograph per section (run/sections.csv), the monitor points' series (run/monitors.csv), the
gauge table (points.csv), included pages (gauges.md) and the damage tables (damage/). Run by
`make report` in a study folder (pipelines/rules.mk); see docs/file-formats.md, "report/".

The whole folder is written as REPORT.tmp and renamed into place at the end, so an error leaves
the previous report as it was. Exit status 0 done, 1 error (one line naming the file and the
cause), 2 bad usage."""
import argparse
import datetime
import math
import os
import re
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import page  # noqa: E402
import plots  # noqa: E402
import study  # noqa: E402
from study import ReportError  # noqa: E402

PROG = "spate-report"

# what each of spate-maxfields' quicklooks shows, in the order the report shows them
MAP_CAPTIONS = {
    "max_depth": "Maximum water depth over the run (m), over a hillshade of the terrain; "
                 "cells never wetter than the wet threshold are dry.",
    "max_speed": "Maximum flow speed over the run (m/s), over a hillshade of the terrain.",
    "arrival_time": "Arrival time of the flood: when the depth first reached the wet threshold "
                    "(`[outputs] threshold`), in the unit of the legend (s unless "
                    "spate-maxfields ran with --time-unit).",
    "hazard_class": "Flood hazard class for people from the hazard rating HR = |q| + 0.5 d + "
                    "DF(d) (q in m²/s, d in m): low (HR < 0.75), moderate (< 1.25), "
                    "significant (< 2.0), extreme (≥ 2.0).",
}
# the depth column of a damage CSV with one row per asset and time, by the names it has had
DAMAGE_DEPTH_COLUMNS = ("y_m", "Y_m", "depth_m", "Y")


class Report:
    """The report being made: OUTDIR (its final folder), WORK (the folder written now),
    the figure count and the input files read (for the list at the end)."""

    def __init__(self, outdir):
        self.outdir = outdir
        self.work = outdir + ".tmp"
        self.figures = 0
        self.inputs = []
        self.names = set()

    def rel(self, path):
        """PATH (as given, relative to the current folder or absolute) relative to OUTDIR."""
        return os.path.relpath(os.path.abspath(path), os.path.abspath(self.outdir))

    def read(self, path):
        """Notes PATH as an input of the report and returns it."""
        if path not in self.inputs:
            self.inputs.append(path)
        return path

    def figure(self, name, draw, caption):
        """Draws the next figure into WORK/NAME (NAME_2.png, ... when two names are made the
        same by file_name) with DRAW(path) and returns its Markdown with CAPTION. Raises
        ReportError naming the PNG when it cannot be written."""
        stem, k = name[:-4], 1
        while name in self.names:
            k += 1
            name = f"{stem}_{k}.png"
        self.names.add(name)
        path = os.path.join(self.work, name)
        try:
            draw(path)
        except (OSError, ValueError, RuntimeError) as e:
            raise ReportError(os.path.join(self.outdir, name), f"cannot draw: {e}") from None
        self.figures += 1
        return page.figure(self.figures, name, caption)


def file_name(text):
    """TEXT (a section or point name) as a safe part of a file name."""
    return re.sub(r"[^A-Za-z0-9_.-]", "_", text)


def peak(t, y):
    """(time, value) of the largest finite value of Y over times T; (NaN, NaN) when none."""
    finite = [(yi, -k, ti) for k, (ti, yi) in enumerate(zip(t, y)) if yi == yi]
    if not finite:
        return math.nan, math.nan
    yi, _, ti = max(finite)  # the first time the largest value is reached
    return ti, yi


def last_finite(t, y):
    """(time, value) of the last finite value of Y over times T; (NaN, NaN) when none."""
    for ti, yi in zip(reversed(t), reversed(y)):
        if yi == yi:
            return ti, yi
    return math.nan, math.nan


# ---- the parts of the page: each returns its Markdown lines ----------------------------------

def part_title(opts, description):
    """The title (the study folder's name), the case's description and how the page was made."""
    name = opts.study_name or os.path.basename(os.path.abspath("."))
    lines = [f"# spate study report: {name}", ""]
    if description:
        lines += [description, ""]
    when = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    lines += [f"Made by {PROG} (`make report`) on {when} from the files listed at the end.", ""]
    return lines


def part_run(rep, opts, facts, cp):
    """The run's facts: particles, dx, t_end, steps, wall time, outflow, the volume balance and
    the particles found below the terrain, from summary.txt and the case file."""
    dim, dx = study.case_value(cp, "domain", "dim"), study.case_value(cp, "domain", "dx")
    t_end = study.case_value(cp, "run", "t_end")
    g = facts.get

    def num(key):
        """The summary's KEY as a number (NaN when absent)."""
        return study.summary_number(facts, key, opts.summary)

    rows = [["particles (at the end)", g("particles", "–")],
            ["dimensions", dim or "–"],
            ["particle spacing dx", f"{dx} m" if dx else "–"],
            ["t_end (case file)", f"{t_end} s" if t_end else "–"],
            ["simulated time t", f"{g('t')} s" if g("t") else "–"],
            ["steps", g("steps", "–")],
            ["wall time", wall_time(num("wall_s"), g("threads"))]]
    if g("outflow_particles") is not None:
        rows.append(["left through the study area's edge (outflow)",
                     f"{g('outflow_particles')} particles, "
                     f"{page.fmt(num('outflow_volume_m3'), 'm³')}"])
    rows += volume_rows(facts, num)
    if g("below_terrain_max") is not None:
        rows.append(["most fluid particles below the terrain in one snapshot",
                     f"{g('below_terrain_max')} (in {g('below_terrain_snapshots', '0')} "
                     f"snapshots)"])
    lines = ["## Run", ""] + page.table(["quantity", "value"], rows) + [""]
    lines += [f"From {page.link(opts.summary, rep.rel(opts.summary))} and "
              f"{page.link(opts.case, rep.rel(opts.case))}.", ""]
    return lines


def wall_time(s, threads):
    """The wall time text for S seconds (NaN: unknown): seconds (and minutes or hours when
    long) and the THREADS (None: not said)."""
    if s != s:
        return "–"
    text = page.fmt(s, "s")
    if s >= 3600:
        text += f" ({s / 3600:.2f} h)"
    elif s >= 120:
        text += f" ({s / 60:.1f} min)"
    return text + (f" on {threads} threads" if threads else "")


def volume_rows(facts, num):
    """The volume balance rows of a run with inlets or outlets (the summary FACTS, NUM(key) a
    value as a number), else one row saying there is none (summary.txt holds it only for such
    runs)."""
    keys = [("volume_initial_m3", "initial volume"), ("volume_entered_m3", "volume entered"),
            ("volume_left_m3", "volume left"),
            ("volume_domain_m3", "volume in the domain at the end"),
            ("volume_balance_m3", "volume balance (initial + entered - left - domain)")]
    if "volume_balance_m3" not in facts:
        return [["volume balance", "not computed: the case has no inlet or outlet"]]
    return [[label, page.fmt(num(k), "m³")] for k, label in keys if k in facts]


def part_maps(rep, opts):
    """The quicklooks of MAPS (spate-maxfields' PNGs), each with its caption and its GeoTIFF,
    in MAP_CAPTIONS' order and then by name; a line saying why when there are none."""
    lines = ["## Flood maps", ""]
    if opts.maps is None:
        return lines + ["No flood maps: the study has no terrain (a lab case).", ""]
    pngs = sorted(f[:-4] for f in os.listdir(opts.maps) if f.endswith(".png")) \
        if os.path.isdir(opts.maps) else []
    if not pngs:
        return lines + [f"No flood maps: {opts.maps}/ holds no PNG quicklook (spate-maxfields "
                        "not run, or run with --no-png).", ""]
    order = [n for n in MAP_CAPTIONS if n in pngs] + [n for n in pngs if n not in MAP_CAPTIONS]
    for name in order:
        png = rep.read(os.path.join(opts.maps, name + ".png"))
        tif = os.path.join(opts.maps, name + ".tif")
        caption = MAP_CAPTIONS.get(name, f"The quicklook {name}.png of spate-maxfields.")
        if os.path.isfile(tif):
            caption += f" GeoTIFF for a GIS: {page.link(name + '.tif', rep.rel(tif))}."
        rep.figures += 1
        lines += page.figure(rep.figures, rep.rel(png), caption)
    return lines


def part_hydrographs(rep, opts):
    """A hydrograph per section of run/sections.csv, with its peak and total volume in the
    caption; a line saying why when the run has no sections."""
    lines = ["## Hydrographs", ""]
    path = os.path.join(opts.run, "sections.csv")
    if not os.path.isfile(path):
        return lines + [f"No hydrographs: no {path} (the case has no `[section:NAME]`).", ""]
    series = study.section_series(study.read_csv(rep.read(path)))
    if not series:
        return lines + [f"No hydrographs: {path} has no `NAME_Q_m3s` column.", ""]
    for name, t, q, vol in series:
        tp, qp = peak(t, q)
        caption = (f"Hydrograph of section {name}: discharge Q through it (m³/s, solid, left "
                   f"axis; the mean over each monitor interval, positive downstream) and the "
                   f"cumulative volume (m³, dashed, right axis) against time (s). "
                   f"Peak {page.fmt(qp, 'm³/s')} at t = {page.fmt(tp, 's')}")
        if vol is not None:
            tv, v = last_finite(t, vol)
            caption += f"; {page.fmt(v, 'm³')} through it by t = {page.fmt(tv, 's')}"
        lines += rep.figure(f"hydrograph_{file_name(name)}.png",
                            lambda p: plots.plot_hydrograph(p, name, t, q, vol), caption + ".")
    lines += [f"Data: {page.link(path, rep.rel(path))}.", ""]
    return lines


def read_points(rep, opts):
    """points.csv (spate-points) as a Table, or None when the study names none or it is
    missing."""
    if not study.exists(opts.points):
        return None
    table = study.read_csv(rep.read(opts.points))
    table.need("id")
    return table


def part_gauges(rep, opts, points):
    """The gauge table (every column of points.csv, its comment as a note) and the included
    pages (gauges.md: measured against computed); a line saying why when there is no table."""
    lines = ["## Gauges", ""]
    if points is None:
        why = ("the study names no POINTS" if opts.points is None
               else f"{opts.points} not found (spate-points not run)")
        lines += [f"No gauge table: {why}.", ""]
    else:
        lines += ["Arrival time, maximum water level and depth at the study's points "
                  f"({page.link(opts.points, rep.rel(opts.points))}; times in s, levels "
                  "and depths in m; – = never reached).", ""]
        lines += page.table(points.columns, [[r[c] for c in points.columns] for r in points.rows])
        lines += [""] + [f"> {c}" for c in points.comments] + ([""] if points.comments else [])
    for path in opts.include:
        lines += included_page(rep, path)
    return lines


def included_page(rep, path):
    """The Markdown page PATH (gauges.md) under a heading naming it, its own headings nested;
    a line saying so when it is missing."""
    lines = [f"### {os.path.basename(path)}", ""]
    if not os.path.isfile(path):
        return lines + [f"{path} not found: left out.", ""]
    return lines + page.demoted(study.read_text(rep.read(path)), 3) + [""]


def part_monitors(rep, opts, points):
    """The monitor points of run/monitors.csv: the depths of all the wet ones in one figure
    (when there are several), then a figure per wet point (depth, speed, and the arrival time of
    points.csv when the point is there) and a line naming the dry ones; a line saying why when
    the run has none."""
    lines = ["## Monitor points", ""]
    path = os.path.join(opts.run, "monitors.csv")
    if not os.path.isfile(path):
        return lines + [f"No monitor series: no {path} (the case has no `[outputs] points`).", ""]
    arrivals = {}
    if points is not None and points.has("arrival_s"):
        arrivals = dict(zip((r["id"] for r in points.rows), points.numbers("arrival_s")))
    series = study.monitor_series(study.read_csv(rep.read(path)))
    wet = [p for p in series if peak(p["t"], p["depth"])[1] > 0]
    if len(wet) > 1:
        lines += rep.figure("monitors_depth.png", lambda f: plots.plot_lines(
            f, "Water depth at the monitor points", "time (s)", "depth (m)",
            [(p["id"], p["t"], p["depth"]) for p in wet]),
            f"Water depth (m) at the {len(wet)} monitor points the flood reached, against "
            "time (s).")
    for p in wet:
        lines += monitor_figure(rep, p, arrivals.get(p["id"]))
    dry = [p["id"] for p in series if not any(p is w for w in wet)]
    if dry:
        lines += [f"Dry at every sample (depth 0, not plotted): {', '.join(dry)}.", ""]
    lines += [f"Data: {page.link(path, rep.rel(path))} (one row per point and time).", ""]
    return lines


def monitor_figure(rep, p, arrival):
    """The figure of monitor point P (study.monitor_series) with ARRIVAL (s, None: unknown)."""
    tm, dm = peak(p["t"], p["depth"])
    where = f" at x = {p['x']:.1f}, y = {p['y']:.1f}" if p["x"] == p["x"] else ""
    caption = (f"Monitor point {p['id']}{where}: water depth (m, solid, left axis) and flow "
               f"speed (m/s, dashed, right axis) against time (s). Maximum depth "
               f"{page.fmt(dm, 'm')} at t = {page.fmt(tm, 's')}")
    if arrival is not None and arrival == arrival:
        caption += f"; arrival (dotted line) at {page.fmt(arrival, 's')}"
    caption += "."
    return rep.figure(f"monitor_{file_name(p['id'])}.png",
                      lambda f: plots.plot_monitor(f, p["id"], p["t"], p["depth"], p["speed"],
                                                   arrival), caption)


def part_damage(rep, opts):
    """The damage assessment: damage/summary.md (nested), then each CSV of the folder: a table
    when it has a row per asset, a plot of the depth when it has a row per asset and time; a
    line saying why when there is no assessment."""
    lines = ["## Damage", ""]
    summary = None if opts.damage is None else os.path.join(opts.damage, "summary.md")
    if summary is None or not os.path.isfile(summary):
        why = ("the study names no ASSETS" if opts.damage is None
               else f"{summary} not found (spate-damage not run)")
        return lines + [f"No damage assessment: {why}.", ""]
    lines += page.demoted(study.read_text(rep.read(summary)), 2) + [""]
    for name in sorted(os.listdir(opts.damage)):
        if name.endswith(".csv"):
            lines += damage_csv(rep, os.path.join(opts.damage, name))
    gpkg = os.path.join(opts.damage, "assets.gpkg")
    if os.path.isfile(gpkg):
        lines += [f"The assets with their damage attributes, for a GIS: "
                  f"{page.link('assets.gpkg', rep.rel(gpkg))}.", ""]
    return lines


def damage_csv(rep, path):
    """A damage CSV: a table of every column (its header's names carry the units) for one row
    per asset, or the plot of its depth column per asset for one row per asset and time (its
    first column a time)."""
    table = study.read_csv(rep.read(path))
    name = os.path.basename(path)
    lines = [f"### {name}", ""]
    if table.columns[0].startswith("time") and table.has("id"):
        return lines + damage_series(rep, table, name)
    lines += page.table(table.columns, [[r[c] for c in table.columns] for r in table.rows],
                        lambda n: f"{n} more rows in {page.link(name, rep.rel(path))}.")
    lines += [""] + [f"> {c}" for c in table.comments] + ([""] if table.comments else [])
    return lines + [f"Data: {page.link(name, rep.rel(path))}.", ""]


def damage_series(rep, table, name):
    """The plot of a per-time damage CSV's depth (the first of DAMAGE_DEPTH_COLUMNS it has)
    per asset against its first column; a line saying so when it has no depth column."""
    link = page.link(name, rep.rel(table.path))
    col = study.find_column(table, DAMAGE_DEPTH_COLUMNS)
    if col is None:
        return [f"{link}: one row per asset and time, no depth column "
                f"({', '.join(DAMAGE_DEPTH_COLUMNS)}) to plot.", ""]
    tcol = table.columns[0]
    series = []
    for aid in dict.fromkeys(r["id"] for r in table.rows):
        rows = [r for r in table.rows if r["id"] == aid]
        series.append((aid, table.numbers(tcol, rows), table.numbers(col, rows)))
    caption = (f"Water depth over each asset of {name} ({col}: the area-weighted mean depth over "
               f"its grid cells, m) against time ({tcol}). Data: {link}.")
    return rep.figure(f"damage_{file_name(name[:-4])}.png",
                      lambda f: plots.plot_lines(f, f"Depth at the assets of {name}",
                                                 "time (s)", f"{col} (m)", series), caption)


def part_inputs(rep):
    """The list of the files the report was made from, as links."""
    return ["## Inputs", ""] + [f"- {page.link(p, rep.rel(p))}" for p in rep.inputs] + [""]


# ---- making the folder -----------------------------------------------------------------------

def make_report(opts):
    """Writes OPTS.outdir: index.md and its figures, made in OPTS.outdir.tmp and renamed into
    place (the old folder removed) only when all are written. Raises ReportError on any input
    the report cannot use; the tmp folder is removed then."""
    rep = Report(opts.outdir)
    shutil.rmtree(rep.work, ignore_errors=True)
    os.makedirs(rep.work)
    try:
        facts = study.read_summary(rep.read(opts.summary))
        cp, description = study.read_case(rep.read(opts.case))
        points = read_points(rep, opts)
        lines = part_title(opts, description)
        lines += part_run(rep, opts, facts, cp)
        lines += part_maps(rep, opts)
        lines += part_hydrographs(rep, opts)
        lines += part_gauges(rep, opts, points)
        lines += part_monitors(rep, opts, points)
        lines += part_damage(rep, opts)
        lines += part_inputs(rep)
        write_text(os.path.join(rep.work, "index.md"), "\n".join(lines))
    except BaseException:
        shutil.rmtree(rep.work, ignore_errors=True)
        raise
    replace_folder(rep.work, rep.outdir)
    return rep


def write_text(path, text):
    """Writes TEXT (plus a final newline) to PATH; raises ReportError naming it on failure."""
    try:
        with open(path, "w", encoding="utf-8") as f:
            f.write(text.rstrip("\n") + "\n")
    except OSError as e:
        raise ReportError(path, f"cannot write ({e.strerror})") from None


def replace_folder(work, final):
    """Puts the finished folder WORK in FINAL's place: FINAL (if any) is first renamed aside
    (FINAL.old.tmp) and removed after the rename of WORK, so FINAL is never half-written."""
    old = final + ".old.tmp"
    shutil.rmtree(old, ignore_errors=True)
    try:
        if os.path.exists(final):
            os.rename(final, old)
        os.rename(work, final)
    except OSError as e:
        raise ReportError(final, f"cannot rename {work} into place ({e.strerror})") from None
    shutil.rmtree(old, ignore_errors=True)


def parse_args(argv):
    """The command line: the study's files (paths as seen from the current folder, the study
    folder under make) and the report's folder. Exits 2 with a usage line when it is bad."""
    ap = argparse.ArgumentParser(
        prog=PROG, description="Writes the one-page report of a spate study: OUTDIR/index.md "
        "(Markdown) with its PNG plots. Only --case and --run are required inputs; a part whose "
        "option is not given, or whose file is missing, is left out with a line saying so.")
    ap.add_argument("--case", default="case.ini", help="the study's case file (default case.ini)")
    ap.add_argument("--run", default="run",
                    help="the solver's run folder: summary.txt, sections.csv, monitors.csv "
                         "(default run)")
    ap.add_argument("--maps", metavar="DIR", help="spate-maxfields' folder (PNG quicklooks)")
    ap.add_argument("--points", metavar="CSV", help="spate-points' points.csv (the gauge table)")
    ap.add_argument("--damage", metavar="DIR", help="spate-damage's folder (summary.md, CSVs)")
    ap.add_argument("--include", metavar="MD", action="append", default=[],
                    help="a Markdown page to show under Gauges, e.g. gauges.md (repeatable)")
    ap.add_argument("--outdir", default="report", help="the report's folder (default report)")
    ap.add_argument("--name", dest="study_name", metavar="NAME",
                    help="the study's name in the title (default: the current folder's name)")
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress line")
    opts = ap.parse_args(argv)
    opts.summary = os.path.join(opts.run, "summary.txt")
    return opts


def main(argv):
    """Makes the report; prints one line when done (unless --quiet) or one error line."""
    opts = parse_args(argv)
    try:
        rep = make_report(opts)
    except ReportError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 1
    except OSError as e:
        print(f"{PROG}: error: {e.filename or opts.outdir}: {e.strerror}", file=sys.stderr)
        return 1
    if not opts.quiet:
        print(f"{PROG}: {rep.figures} figures, {len(rep.inputs)} input files -> "
              f"{os.path.join(opts.outdir, 'index.md')}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
