"""study: reads a spate study's products for the report (run/summary.txt, the case file, the
stages' CSV files). Every reader names the file in the ReportError it raises; none writes."""
import configparser
import csv
import math
import os


class ReportError(Exception):
    """An input the report cannot use: PATH (a file or folder) and the cause, for the message
    'spate-report: PATH: CAUSE'."""

    def __init__(self, path, cause):
        super().__init__(f"{path}: {cause}")
        self.path = path
        self.cause = cause


def read_text(path):
    """The text of the file PATH; raises ReportError naming it when it cannot be read."""
    try:
        with open(path, encoding="utf-8") as f:
            return f.read()
    except (OSError, UnicodeDecodeError) as e:
        raise ReportError(path, f"cannot read ({getattr(e, 'strerror', None) or e})") from None


def summary_number(facts, key, path):
    """The value of KEY in the summary FACTS (read_summary of PATH) as a float, NaN when the key
    is absent; raises ReportError naming PATH and KEY when it is not a number."""
    text = facts.get(key)
    if text is None:
        return math.nan
    try:
        return float(text)
    except ValueError:
        raise ReportError(path, f"{key} = '{text}' is not a number") from None


def read_summary(path):
    """The 'key = value' lines of a solver's run/summary.txt as a dict of strings, in file order.
    Raises ReportError when PATH cannot be read (the run has not ended) or holds no such line."""
    try:
        with open(path, encoding="utf-8") as f:
            lines = f.read().splitlines()
    except (OSError, UnicodeDecodeError) as e:
        raise ReportError(path, f"cannot read ({getattr(e, 'strerror', None) or e}): run the "
                                "solver first") from None
    facts = {}
    for line in lines:
        key, sep, value = line.partition("=")
        if sep and key.strip():
            facts[key.strip()] = value.strip()
    if not facts:
        raise ReportError(path, "no 'key = value' line: not a solver summary")
    return facts


def read_case(path):
    """The case file PATH as a configparser (sections and keys as spate reads them: ';' and '#'
    comment lines, ';' after a blank ends a value) and its description: the comment lines before
    its first section or key, without their ';' or '#', joined into one paragraph ('' when it
    starts with none). Raises ReportError when the file cannot be read or parsed."""
    text = read_text(path)
    cp = configparser.ConfigParser(comment_prefixes=(";", "#"), inline_comment_prefixes=(";",),
                                   interpolation=None, strict=False, delimiters=("=", ":"))
    try:
        cp.read_string(text, source=path)
    except configparser.Error as e:
        raise ReportError(path, f"not a case file: {e.message.splitlines()[0]}") from None
    return cp, case_description(text)


def case_description(text):
    """The leading comment block of a case file's TEXT as one line of prose ('' when none)."""
    words = []
    for line in text.splitlines():
        s = line.strip()
        if not s:
            if words:
                break
            continue
        if s[0] not in ";#":
            break
        words.append(s.lstrip(";#").strip())
    return " ".join(w for w in words if w)


def case_value(cp, section, key):
    """The value of [SECTION] KEY of the parsed case CP, or None when it is not given."""
    if cp.has_section(section) and cp.has_option(section, key):
        return cp.get(section, key)
    return None


class Table:
    """A CSV file read by its header: path, comments (the leading '#' lines, without '#'),
    columns (the header's names) and rows (one dict per line, column name -> text)."""

    def __init__(self, path, comments, columns, rows):
        self.path = path
        self.comments = comments
        self.columns = columns
        self.rows = rows

    def has(self, name):
        """Whether the header names the column NAME."""
        return name in self.columns

    def need(self, *names):
        """Raises ReportError naming the file and the first of NAMES the header lacks."""
        for name in names:
            if name not in self.columns:
                raise ReportError(self.path, f"no column '{name}' in the header "
                                             f"({','.join(self.columns)})")

    def numbers(self, name, rows=None):
        """The column NAME of ROWS (default: every row) as floats; an empty field is NaN.
        Raises ReportError naming the file, line and column of a field that is not a number."""
        self.need(name)
        out = []
        for row in self.rows if rows is None else rows:
            text = row[name].strip()
            try:
                out.append(float(text) if text else math.nan)
            except ValueError:
                raise ReportError(self.path, f"line {row['_line']}: column '{name}': "
                                             f"'{text}' is not a number") from None
        return out


def read_csv(path):
    """The CSV file PATH as a Table: the leading lines that start with '#' are comments (spate's
    stages may write one), the next line is the header, the rest are rows (RFC 4180 quoting).
    Each row also holds '_line', its line number. Raises ReportError naming the file when it
    cannot be read, has no header, or a row's field count differs from the header's."""
    lines = read_text(path).splitlines()
    first = 0
    while first < len(lines) and lines[first].startswith("#"):
        first += 1
    comments = [line.lstrip("#").strip() for line in lines[:first]]
    records = list(csv.reader(lines[first:]))
    if not records or not any(records[0]):
        raise ReportError(path, "no header line")
    columns = [c.strip() for c in records[0]]
    rows = []
    for k, rec in enumerate(records[1:], start=first + 2):
        if not rec:
            continue
        if len(rec) != len(columns):
            raise ReportError(path, f"line {k}: {len(rec)} fields, the header has {len(columns)}")
        row = dict(zip(columns, rec))
        row["_line"] = k
        rows.append(row)
    return Table(path, comments, columns, rows)


def section_series(table):
    """The hydrographs of run/sections.csv (TABLE): a list of (name, t, Q, volume) per section,
    in the header's order, from the columns time_s, NAME_Q_m3s and NAME_volume_m3 (volume None
    when that column is absent). Raises ReportError when time_s is missing."""
    t = table.numbers("time_s")
    out = []
    for col in table.columns:
        if col.endswith("_Q_m3s"):
            name = col[: -len("_Q_m3s")]
            vol = f"{name}_volume_m3"
            out.append((name, t, table.numbers(col),
                        table.numbers(vol) if table.has(vol) else None))
    return out


def monitor_series(table):
    """The monitor points of run/monitors.csv (TABLE, one row per point and time) as a list of
    dicts in first-seen order: id, x, y (map, NaN when absent), t, depth (m), speed (m/s, NaN
    where the column is dry or the file has no vx, vy, vz). Raises ReportError when time_s, id
    or depth_m is missing."""
    table.need("time_s", "id", "depth_m")
    by_id = {}
    for row in table.rows:
        by_id.setdefault(row["id"], []).append(row)
    points = []
    for pid, rows in by_id.items():
        p = {"id": pid, "t": table.numbers("time_s", rows), "depth": table.numbers("depth_m", rows)}
        for axis in ("x", "y"):
            p[axis] = table.numbers(axis, rows[:1])[0] if table.has(axis) else math.nan
        if all(table.has(c) for c in ("vx", "vy", "vz")):
            comps = zip(*(table.numbers(c, rows) for c in ("vx", "vy", "vz")))
            p["speed"] = [math.sqrt(a * a + b * b + c * c) for a, b, c in comps]
        else:
            p["speed"] = [math.nan] * len(rows)
        points.append(p)
    return points


def find_column(table, candidates):
    """The first of CANDIDATES (column names) that TABLE's header has, or None."""
    return next((c for c in candidates if table.has(c)), None)


def exists(path):
    """Whether PATH is given (not None) and is a file."""
    return path is not None and os.path.isfile(path)
