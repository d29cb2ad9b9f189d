"""plots: the report's PNG figures, drawn by matplotlib (Agg, no display). Each function writes
one PNG of FIG_SIZE at DPI to PATH and returns nothing; an error of matplotlib or of the file
system propagates (report.py names the file). matplotlib is imported with the first figure
(about 1 s), so --help and a bad input answer without it."""
import math

FIG_SIZE = (7.0, 3.2)  # inches: 700 x 320 pixels at DPI
DPI = 100
C_MAIN, C_SECOND, C_MARK = "#1f5fa8", "#c0392b", "#555555"


def _pyplot():
    """matplotlib.pyplot on the Agg backend (imported once, at the first call)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot
    return matplotlib.pyplot


def _save(fig, path):
    """Lays out FIG, writes it to PATH as PNG and frees it."""
    fig.tight_layout()
    fig.savefig(path, format="png", dpi=DPI)
    _pyplot().close(fig)


def _twin_axes(xlabel, left_label, right_label):
    """A figure with a left and a right y axis over one time axis, labelled."""
    fig, ax = _pyplot().subplots(figsize=FIG_SIZE)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(left_label, color=C_MAIN)
    ax.grid(True, alpha=0.3)
    ax2 = ax.twinx()
    ax2.set_ylabel(right_label, color=C_SECOND)
    return fig, ax, ax2


def plot_hydrograph(path, name, t, q, volume):
    """The hydrograph of section NAME: discharge Q (m3/s) against time T (s) on the left axis,
    the cumulative VOLUME (m3; None: left out) dashed on the right axis."""
    fig, ax, ax2 = _twin_axes("time (s)", "discharge Q (m³/s)", "cumulative volume (m³)")
    ax.plot(t, q, color=C_MAIN, label="Q")
    ax.axhline(0.0, color=C_MARK, linewidth=0.6)
    if volume is not None:
        ax2.plot(t, volume, color=C_SECOND, linestyle="--", label="volume")
    else:
        ax2.set_yticks([])
    ax.set_title(f"Section {name}")
    _save(fig, path)


def plot_monitor(path, pid, t, depth, speed, arrival):
    """The series of monitor point PID: water depth (m) against time T (s) on the left axis,
    the flow speed (m/s; all NaN: left out) dashed on the right axis, and the ARRIVAL time (s;
    NaN or None: left out) as a dotted vertical line."""
    fig, ax, ax2 = _twin_axes("time (s)", "depth (m)", "speed (m/s)")
    ax.plot(t, depth, color=C_MAIN)
    ax.set_ylim(bottom=0.0)
    if any(s == s for s in speed):
        ax2.plot(t, speed, color=C_SECOND, linestyle="--")
        ax2.set_ylim(bottom=0.0)
    else:
        ax2.set_yticks([])
    if arrival is not None and not math.isnan(arrival):
        ax.axvline(arrival, color=C_MARK, linestyle=":", label=f"arrival {arrival:.4g} s")
        ax.legend(loc="upper left", fontsize="small")
    ax.set_title(f"Monitor point {pid}")
    _save(fig, path)


def plot_lines(path, title, xlabel, ylabel, series):
    """One axis with a line per (label, x, y) of SERIES against X, a legend when there are
    several (outside the axes, right, when there are more than 4); TITLE and the axis labels as
    given."""
    fig, ax = _pyplot().subplots(figsize=FIG_SIZE)
    for label, x, y in series:
        ax.plot(x, y, label=label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    if len(series) > 4:
        ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0))
    elif len(series) > 1:
        ax.legend(fontsize="small")
    _save(fig, path)
