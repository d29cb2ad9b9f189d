#!/bin/sh
# pipelines/sections.sh: the per-stage copies of a case file's sections that pipelines/rules.mk
# makes the stages depend on.
# Usage: sections.sh [-n] CASE DIR STAGE=REGEX...
# For each STAGE, the sections of CASE whose names match REGEX (an awk regexp of section names,
# "!" first to invert the match), without comments and blank lines, are compared with
# DIR/STAGE.ini. Prints the names of the stages whose copy is missing or differs and rewrites
# those copies (creating DIR); a copy whose content is unchanged is left alone, mtime included.
# With -n nothing is written, only the names are printed. Without a readable CASE it prints
# nothing and exits 0 (make then says the case file is missing).
dry=
[ "$1" = -n ] && { dry=1; shift; }
case_file=$1
dir=$2
shift 2
[ -r "$case_file" ] || exit 0
sections() { # sections REGEX: the matching sections of the case file on stdout
    awk -v want="$1" 'BEGIN { inv = sub(/^!/, "", want); want = "^(" want ")$" }
        /^[ \t]*([;#]|$)/ { next }
        /^[ \t]*\[/ { s = $0; gsub(/^[ \t]*\[|\][ \t]*(;.*)?$/, "", s); on = (s ~ want) != inv } on' \
        "$case_file"
}
for arg; do
    stage=${arg%%=*}
    want=${arg#*=}
    copy=$dir/$stage.ini
    [ -f "$copy" ] && sections "$want" | cmp -s - "$copy" && continue
    echo "$stage"
    [ -n "$dry" ] && continue
    mkdir -p "$dir" && sections "$want" >"$copy.tmp" && mv -f "$copy.tmp" "$copy" || exit 1
done
