# Shared checks of the study report (tools/report/report.py), sourced by tests/stage/report_*.sh
# and tests/pipeline/report_*.sh after tests/lib.bash. Needs Debian's python3 with matplotlib
# (installed by tools/deps.sh when missing) and gdalinfo. Offers:
#   run_report ARGS...      runs the report in the current folder; output in $T/out, status in $rc
#   png_ok FILE             FILE is a PNG gdalinfo reads, 700 x 320 pixels, not one colour
#   curve_span FILE         the height, as a fraction of the image's, that the pixels of the
#                           plots' first-curve colour (#1f5fa8) cover right of the left axis
#                           label (x > 90 px): near 0 for a flat or missing curve
#   links_ok DIR            every relative link and image of DIR/index.md names a file
#   fmt4 VALUE              VALUE as the report's captions print it (4 digits, whole from 1000)
#   column_peak CSV COLUMN  "TIME VALUE" of the largest value of COLUMN in CSV (by header name,
#                           first column the time), in fmt4
#   expect_in FILE TEXT...  counts a check; fails for each TEXT that FILE does not contain
PY=/usr/bin/python3
REPORT=$ROOT/tools/report/report.py
"$ROOT/tools/deps.sh" python3 python3-matplotlib >/dev/null || exit 1
need_tools gdalinfo

run_report() {
    "$PY" "$REPORT" "$@" >"$T/out" 2>&1
    rc=$?
}

png_ok() {
    local info sd
    info=$(GDAL_PAM_ENABLED=NO gdalinfo -stats "$1" 2>&1) || { fail "$1: gdalinfo cannot read it"; return; }
    case $info in *"Driver: PNG/"*) ;; *) fail "$1: not a PNG" ;; esac
    case $info in *"Size is 700, 320"*) ;; *) fail "$1: not 700 x 320 pixels" ;; esac
    sd=$(sed -n 's/ *STATISTICS_STDDEV=//p' <<<"$info" | head -1)
    awk -v s="${sd:-0}" 'BEGIN { exit !(s > 5) }' || fail "$1: band 1 standard deviation ${sd:-none}: one colour"
}

curve_span() {
    "$PY" - "$1" <<'PYEOF'
import sys
import matplotlib.image as mpimg
import numpy as np
im = (mpimg.imread(sys.argv[1])[:, :, :3] * 255).astype(int)
near = (np.abs(im - np.array([0x1f, 0x5f, 0xa8])).sum(axis=2) < 30)
near[:, :90] = False
rows = np.nonzero(near.any(axis=1))[0]
print(f"{(rows.max() - rows.min()) / im.shape[0] if rows.size else 0:.3f}")
PYEOF
}

links_ok() {
    local target n=0
    while read -r target; do
        n=$((n + 1))
        [ -e "$1/$target" ] || fail "$1/index.md: link $target names no file"
    done < <(grep -o '](\([^)]*\))' "$1/index.md" | sed 's/^](//; s/)$//')
    [ $n -gt 0 ] || fail "$1/index.md: no link at all"
}

fmt4() {
    awk -v v="$1" 'BEGIN { if (v >= 1000 || v <= -1000) printf "%.0f", v; else printf "%.4g", v }'
}

column_peak() {
    awk -F, -v col="$2" '/^#/ { next }
        !h { for (i = 1; i <= NF; i++) if ($i == col) c = i; h = 1; next }
        c && $c != "" && (!n || $c + 0 > best) { best = $c + 0; t = $1; n = 1 }
        END { if (n) print t, best }' "$1" | { read -r t v && echo "$(fmt4 "$t") $(fmt4 "$v")"; }
}

expect_in() {
    local file=$1 text
    shift
    checks=$((checks + 1))
    for text; do
        grep -qF -- "$text" "$file" || fail "$file lacks: $text"
    done
}
