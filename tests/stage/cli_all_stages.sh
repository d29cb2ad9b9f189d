#!/bin/bash
# Black-box test of the command line that every stage shares (common/cli.c). Run from the
# repository root:
#   tests/stage/cli_all_stages.sh
# For each bin/spate-*: --help exits 0 with "usage: spate-NAME" on stdout and nothing on stderr,
# and every long option of its options list is also in the short usage of a bad command line;
# an unknown option, a missing required argument (the case file or a required option, as the
# usage line says), an option without its value and --threads with a non-number (where the
# stage has --threads) exit 2, with a message naming the culprit on stderr and nothing on
# stdout. Runs in an empty folder, so a stage that ran by mistake would find no input.
# Exits 0 only if every check passes; prints each failed check.
set -u

source "$(dirname "$0")/../lib.bash"
STAGES="dem extrude perimeter particles solve points maxfields damage qgis"
for s in $STAGES; do
    need_bin STAGE_BIN "$ROOT/bin/spate-$s"
done
cd "$T" || exit 1

# run BIN ARGS...: runs the stage with stdout in $T/out, stderr in $T/err; rc = its status
run() {
    local bin=$1
    shift
    "$bin" "$@" >"$T/out" 2>"$T/err"
    rc=$?
}

# bad_usage NAME WANT ARGS...: the stage must exit 2, print nothing on stdout and a message
# containing WANT plus the short usage on stderr
bad_usage() {
    local name=$1 want=$2
    shift 2
    checks=$((checks + 1))
    run "$ROOT/bin/spate-$name" "$@"
    [ $rc -eq 2 ] || fail "spate-$name $*: exit $rc, expected 2"
    [ -s "$T/out" ] && fail "spate-$name $*: printed on stdout: $(head -3 "$T/out")"
    grep -q "^spate-$name: error: .*$want" "$T/err" ||
        fail "spate-$name $*: no error naming '$want' on stderr: $(head -3 "$T/err")"
    grep -q "^usage: spate-$name " "$T/err" || fail "spate-$name $*: no short usage on stderr"
}

# the long options of a help text's options list, one per line ("output", "quiet", ...)
listed_options() {
    sed -n '/^options:$/,/^$/p' "$1" | sed -n 's/^ *\(-[a-zA-Z], \)\{0,1\}--\([a-z-]*\).*/\2/p'
}

# the options of a help text's list that take a value
valued_options() {
    sed -n '/^options:$/,/^$/p' "$1" | sed -n 's/^ *\(-[a-zA-Z], \)\{0,1\}--\([a-z-]*\) [^ ].*/\2/p'
}

check_help() {
    local name=$1
    checks=$((checks + 1))
    run "$ROOT/bin/spate-$name" --help
    [ $rc -eq 0 ] || fail "spate-$name --help: exit $rc"
    [ -s "$T/err" ] && fail "spate-$name --help: printed on stderr: $(head -3 "$T/err")"
    head -1 "$T/out" | grep -q "^usage: spate-$name " ||
        fail "spate-$name --help: first line is not 'usage: spate-$name ...': $(head -1 "$T/out")"
    cp "$T/out" "$T/help"
    [ -n "$(listed_options "$T/help")" ] || fail "spate-$name --help: no options list"
}

# every option of the help's list is in the short usage (the usage lines of stderr)
check_short_usage() {
    local name=$1 opt
    checks=$((checks + 1))
    run "$ROOT/bin/spate-$name" --no-such-option
    sed -n '/^usage: /,/^try /p' "$T/err" >"$T/usage"
    for opt in $(listed_options "$T/help"); do
        grep -q -- "--$opt\b" "$T/usage" || fail "spate-$name: --$opt is in --help, not in the short usage"
    done
}

# the usage line says what is required: CASE.ini and the options outside brackets; leaving one
# out is bad usage
check_required() {
    local name=$1 usage opt
    usage=$(sed -n '/^usage: /,/^$/p' "$T/help" | tr '\n' ' ' | sed 's/\[[^]]*\]//g')
    case $usage in *" CASE.ini "*) bad_usage "$name" "no case file given" ;; esac
    for opt in $(echo "$usage" | grep -o -- ' --[a-z-]*' | sed 's/ --//'); do
        bad_usage "$name" "--$opt" x.ini
    done
}

for s in $STAGES; do
    check_help "$s"
    check_short_usage "$s"
    bad_usage "$s" "no-such-option" --no-such-option x.ini
    bad_usage "$s" "'-Z'" -Z x.ini
    check_required "$s"
    for opt in $(valued_options "$T/help"); do
        bad_usage "$s" "--$opt" "--$opt"
    done
    bad_usage "$s" "'--quiet' takes no value" --quiet=yes x.ini
    if listed_options "$T/help" | grep -qx threads; then
        bad_usage "$s" "--threads: expected a positive integer, got 'abc'" --threads abc x.ini
        bad_usage "$s" "--threads" --threads 0 x.ini
    fi
done

# every stage's short usage has the same layout: the usage lines, then the hint
checks=$((checks + 1))
for s in $STAGES; do
    run "$ROOT/bin/spate-$s" --no-such-option
    [ "$(tail -1 "$T/err")" = "try 'spate-$s --help'" ] ||
        fail "spate-$s: short usage does not end with \"try 'spate-$s --help'\""
done

finish cli_all_stages
