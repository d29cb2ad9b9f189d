"""page: Markdown pieces of the report. Every function returns a list of lines (no trailing
newlines) that report.py joins into report/index.md."""
import re

TABLE_MAX_ROWS = 50  # a longer table shows its first rows and says how many more the file has


def cell(text):
    """TEXT as a Markdown table cell: '|' escaped, line breaks as blanks, '–' when empty."""
    text = str(text).replace("\n", " ").replace("|", "\\|").strip()
    return text if text else "–"


def table(columns, rows, more_note=None):
    """A Markdown table of COLUMNS (header names) and ROWS (lists of cells, as many as COLUMNS).
    Beyond TABLE_MAX_ROWS rows it shows the first ones and then MORE_NOTE(n), a line saying
    where the n others are (default: 'n more rows')."""
    lines = ["| " + " | ".join(cell(c) for c in columns) + " |",
             "|" + "---|" * len(columns)]
    for row in rows[:TABLE_MAX_ROWS]:
        lines.append("| " + " | ".join(cell(c) for c in row) + " |")
    extra = len(rows) - TABLE_MAX_ROWS
    if extra > 0:
        lines += ["", more_note(extra) if more_note else f"{extra} more rows."]
    return lines


def figure(number, src, caption):
    """Figure NUMBER: the image SRC (a path relative to the report) and its CAPTION below it."""
    return [f"![Figure {number}]({src})", "", f"*Figure {number}. {caption}*", ""]


def link(text, target):
    """A Markdown link to TARGET (relative path) showing TEXT as code."""
    return f"[`{text}`]({target})"


def demoted(markdown, levels):
    """The lines of the Markdown text MARKDOWN with every ATX heading LEVELS deeper ('# A' ->
    '### A' for 2), so that an included page nests under the report's own headings; headings
    inside fenced code blocks are left alone."""
    out, fenced = [], False
    for line in markdown.splitlines():
        if line.lstrip().startswith("```"):
            fenced = not fenced
        if not fenced and re.match(r"#{1,6} ", line):
            line = "#" * levels + line
        out.append(line)
    return out


def fmt(value, unit=""):
    """VALUE (a float) for the text: whole numbers from 1000 on, else 4 significant digits (%g:
    an exponent below 1e-4, as for a volume balance of 1.5e-09); 'NaN' for NaN; UNIT appended
    after a blank when given."""
    if value != value:
        text = "NaN"
    elif abs(value) >= 1000:
        text = f"{value:.0f}"
    else:
        text = f"{value:.4g}"
    return f"{text} {unit}" if unit else text
