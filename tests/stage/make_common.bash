# Shared set-up of the make tests (sourced by tests/stage/make_*.sh): a scratch copy of the
# spate build tree, so a test can touch sources and rebuild without racing the checkout's build,
# and a small lab study that points at it. Offers:
#   $T                   the scratch folder (removed on exit unless KEEP=1)
#   $S                   the copy of the spate tree: Makefile, common/, stages/, tools/,
#                        pipelines/rules.mk and sections.sh, build/ objects and archive, bin/,
#                        mtimes kept (so the copy is as up to date as the checkout)
#   $STUDY               a lab study (a 2D tank, 100 particles, t_end 0.05 s) with SPATE := $S
#   $T/log               every cc and ar run under the study's and the copy's make, one line
#                        each at its start and end: "start TOOL OUTPUT RUNNING" (RUNNING: how
#                        many cc/ar were running then, itself included), "end TOOL OUTPUT",
#                        and "OVERLAP OUTPUT" when another process was writing OUTPUT already
#   fail MSG             count a failure (the script exits with the count)
#   snapshot             path, mtime, size and md5 of every file of $STUDY, $S/bin and $S/build
set -u
source "$(dirname "${BASH_SOURCE[0]}")/../lib.bash"
# the suite may run under a make of its own: these tests drive make themselves
unset MAKEFLAGS MFLAGS MAKELEVEL MAKEOVERRIDES
export OMP_WAIT_POLICY=passive
for b in particles solve; do
    need_bin STAGE_BIN "$ROOT/bin/spate-$b"
done
[ -f "$ROOT/build/libspate.a" ] || { echo "$(basename "$0" .sh): build/libspate.a not found; run make first" >&2; exit 1; }

S=$T/spate
mkdir -p "$S/pipelines" "$S/build"
cp -a "$ROOT"/Makefile "$ROOT"/common "$ROOT"/stages "$ROOT"/tools "$ROOT"/bin "$S"/
cp -a "$ROOT"/pipelines/rules.mk "$ROOT"/pipelines/sections.sh "$S"/pipelines/
cp -a "$ROOT"/build/.deps "$ROOT"/build/libspate.a "$ROOT"/build/common "$ROOT"/build/stages "$S"/build/

# cc and ar wrappers first in PATH (the Makefile runs $(CC), by default cc, and ar)
mkdir -p "$T/wrap" "$T/locks" "$T/running"
: > "$T/log"
for tool in cc ar; do
    real=$(command -v $tool) || { echo "no $tool in PATH" >&2; exit 1; }
    cat > "$T/wrap/$tool" <<EOF
#!/bin/bash
tool=$tool
real=$real
T=$T
EOF
    cat >> "$T/wrap/$tool" <<'EOF'
out=
if [ "$tool" = ar ]; then out=$2; else
    prev=
    for a; do [ "$prev" = -o ] && out=$a; prev=$a; done
fi
[ -n "$out" ] || exec "$real" "$@"
case $out in /*) ;; *) out=$PWD/$out ;; esac
key=$(printf '%s' "$out" | tr / _)
mkdir "$T/locks/$key" 2>/dev/null || { echo "OVERLAP $out" >> "$T/log"; key=; }
: > "$T/running/$$"
echo "start $tool $out $(ls "$T/running" | wc -l)" >> "$T/log"
"$real" "$@"
rc=$?
echo "end $tool $out" >> "$T/log"
rm -f "$T/running/$$"
[ -n "$key" ] && rmdir "$T/locks/$key"
exit $rc
EOF
    chmod +x "$T/wrap/$tool"
done
export PATH=$T/wrap:$PATH
export CC=cc

STUDY=$T/study
mkdir -p "$STUDY"
printf 'SPATE := %s\ninclude $(SPATE)/pipelines/rules.mk\n' "$S" > "$STUDY/Makefile"
small_tank_case "$STUDY/case.ini"

snapshot() {
    (cd "$T" && find study spate/bin spate/build -type f -printf '%p %T@ %s ' -exec md5sum {} \; | sort)
}
