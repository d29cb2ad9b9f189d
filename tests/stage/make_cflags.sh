#!/bin/bash
# Black-box test of the top-level Makefile with the user's own flags: `make CFLAGS=...` and
# `make LDFLAGS=...` on the command line replace those variables, and the build must still get
# the flags it needs (C11, the warnings, OpenMP, the pkg-config include paths and libraries);
# before, CFLAGS='-O3 -march=native' dropped them and the build failed. Checked on the commands
# `make -n -B` prints for one object and one stage: nothing is built.
# Run from the repository root: tests/stage/make_cflags.sh
set -u
. "$(dirname "$0")/../lib.bash"
need_tools make pkg-config
unset MAKEFLAGS MFLAGS MAKELEVEL
inc=$(pkg-config --cflags hdf5-serial)
libs=$(pkg-config --libs hdf5-serial)

# has WHAT TEXT WANT...: TEXT holds every WANT
has() {
    local what=$1 text=$2 want
    shift 2
    checks=$((checks + 1))
    for want in "$@"; do
        case $text in *"$want"*) ;; *) fail "$what: lacks '$want': $text" ;; esac
    done
}

cc_line=$(cd "$ROOT" && make -s -n -B CFLAGS='-O3 -march=native' build/common/h5f.o 2>&1 | grep -- '-c common/h5f.c')
has "CFLAGS=-O3 -march=native, compile" "$cc_line" "-O3 -march=native" "-std=c11" "-Wall" "-fopenmp" "$inc"
pair_line=$(cd "$ROOT" && make -s -n -B CFLAGS=-O1 build/stages/solve/interact.o 2>&1 | grep -- '-c stages/solve/interact.c')
has "CFLAGS=-O1, the pair loop" "$pair_line" "-O1" "-std=c11" "-ffp-contract=fast"
ld_line=$(cd "$ROOT" && make -s -n -B LDFLAGS=-Wl,-O1 bin/spate-dem 2>&1 | grep -- '-o bin/spate-dem')
has "LDFLAGS=-Wl,-O1, link" "$ld_line" "-Wl,-O1" "-fopenmp" "$libs" "-lm"
def_line=$(cd "$ROOT" && make -s -n -B build/common/h5f.o 2>&1 | grep -- '-c common/h5f.c')
has "default flags" "$def_line" "-O2 -g" "-std=c11" "$inc"
finish make_cflags
