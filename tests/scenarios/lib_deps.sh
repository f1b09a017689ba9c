#!/bin/sh
# lib_deps.sh - the libraries use each other one way only, as the Makefile's
# table says (LIB_USES; docs/build.md, "Libraries").
#
# Three checks, each a list of every breach:
#   1. the rule itself: every folder of src/ that holds C sources is a
#      library of the table (or one of the program and firmware-image
#      folders below), and the uses form no cycle;
#   2. includes: every #include "..." of a library's own files names a
#      header of the same folder, of a library it uses, or of a header-only
#      interface folder (include/, the firmware's port boundary);
#   3. symbols: every name a library's objects leave undefined that some
#      other library defines is defined by one it uses (nm on build/lib),
#      unless an interface header declares it: robot_api.h's calls, which
#      every body implements, robot_ai.h's table, which every AI defines,
#      and the port boundary's calls, which every port implements;
#   4. names: every name a library's object FILE.o exports begins with
#      FILE's first word and an underscore (qt_file.o: qt_..., sim_drive.o:
#      sim_...; the module prefix of its file), unless an interface header
#      declares it.
# Then it checks itself: the same checks against a rule with one real use
# taken away, and with a cycle added, must fail and name the breach.
#
#   sh tests/scenarios/lib_deps.sh [--rule FILE] [--libs DIR]
# --rule reads the table from FILE (the format of `make print-libs`).
set -u
ROOT=${NAVBOT_ROOT:-$(pwd)}
cd "$ROOT" || exit 2
TMP=${NAVBOT_TMP:-$(mktemp -d)}
LIBDIR=${NAVBOT_BIN:+$NAVBOT_BIN/../lib}
LIBDIR=${LIBDIR:-build/lib}
RULE=""
while [ $# -gt 0 ]; do
    case $1 in
    --rule) RULE=$2; shift ;;
    --libs) LIBDIR=$2; shift ;;
    *) echo "lib_deps: unknown option $1" >&2; exit 2 ;;
    esac
    shift
done
# folders with C sources that are not libraries: the programs, the C167
# image's own port (built only by `make firmware` and portcheck), and the
# example AIs (each built alone into a shared object)
NOT_LIBS="src/tools src/os/port/c167 $(ls -d src/ai/examples/*/ 2>/dev/null | sed 's#/$##' | tr '\n' ' ')"

if [ -z "$RULE" ]; then
    RULE=$TMP/rule
    MAKEFLAGS= MAKELEVEL= make -s --no-print-directory print-libs >"$RULE" || { echo "lib_deps: make print-libs failed"; exit 1; }
fi

# off_prefix LIB: from nm's listing of LIB's archive on stdin, every
# exported name not of its object file's prefix nor an interface's.
# (Names the compiler makes, __odr_asan.* and such, are not the code's.)
off_prefix() {
    awk -v l="$1" '/:$/ { f = $0; sub(/:$/, "", f); sub(/\.o$/, "", f); p = f; sub(/_.*/, "", p); next }
         NF == 3 && index($3, p "_") != 1 && $3 !~ /^__/ { print $3, l, f ".o", p "_" }' |
    awk 'NR == FNR { i[$1] = 1; next } !($1 in i) { print "lib" $2 ".a: " $3 " exports " $1 ", not of its prefix " $4 }' "$TMP/iface" -
}

# check RULEFILE: print every breach, one a line; status 1 if any.
check() {
    rule=$1
    out=$TMP/breaches
    : >"$out"
    # 1. folders and cycles
    find src -name '*.c' | sed 's#/[^/]*$##' | sort -u | while read -r d; do
        case " $NOT_LIBS " in *" $d "*) continue ;; esac
        awk -v d="$d" '$2 == d { f = 1 } END { exit !f }' "$rule" ||
            echo "$d: a folder of C sources that is no library of the table" >>"$out"
    done
    awk '$1 != "headers" { n[$1] = 1; for (i = 4; i <= NF; i++) e[$1, i - 3] = $i; m[$1] = NF - 3 }
         function visit(l, path,   i) {
             if (state[l] == 2) return
             if (state[l] == 1) { print "cycle in the table: " path; bad = 1; return }
             state[l] = 1
             for (i = 1; i <= m[l]; i++) visit(e[l, i], path " -> " e[l, i])
             state[l] = 2
         }
         END { for (l in n) visit(l, l) }' "$rule" >>"$out"
    # 2. includes
    awk '$1 != "headers" { printf "%s %s", $1, $2; for (i = 4; i <= NF; i++) printf " %s", $i; print "" }' "$rule" |
    while read -r lib dir uses; do
        for f in "$dir"/*.c "$dir"/*.h; do
            [ -f "$f" ] || continue
            grep -n '^[[:space:]]*#[[:space:]]*include[[:space:]]*"' "$f" |
            sed 's/^\([0-9]*\):.*include[[:space:]]*"\([^"]*\)".*/\1 \2/' |
            while read -r line h; do
                hd=$(dirname "$h")
                [ "$hd" = . ] && continue # beside the file
                ok=0
                for hdr in $(awk '$1 == "headers" { for (i = 2; i <= NF; i++) print $i }' "$rule"); do
                    [ "src/$hd" = "$hdr" ] || [ "$hd" = "${hdr#include/}" ] && ok=1
                done
                [ -f "include/$h" ] && ok=1
                [ "src/$hd" = "$dir" ] && ok=1
                owner=$(awk -v d="src/$hd" '$1 != "headers" && $2 == d { print $1 }' "$rule")
                for u in $uses; do [ "$u" = "$owner" ] && ok=1; done
                [ $ok = 1 ] || echo "$f:$line: $lib may not include $h (${owner:-no library}); $lib uses: ${uses:-nothing}" >>"$out"
            done
        done
    done
    # 3. symbols
    awk '$1 != "headers" { print $1 }' "$rule" | while read -r lib; do
        [ -f "$LIBDIR/lib$lib.a" ] || { echo "lib$lib.a: not built in $LIBDIR" >>"$out"; continue; }
        nm -g --defined-only "$LIBDIR/lib$lib.a" 2>/dev/null | awk -v l="$lib" 'NF == 3 { print $3, l }'
    done | sort -u >"$TMP/defs.all"
    # the interfaces' own calls may come from any body or port
    for hdr in $(awk '$1 == "headers" { for (i = 2; i <= NF; i++) print $i }' "$rule"); do
        cat "$hdr"/*.h
    done >"$TMP/iface.h"
    { grep -oE '[A-Za-z_][A-Za-z0-9_]*[[:space:]]*\(' "$TMP/iface.h" | tr -d '( \t'
      sed -n 's/^extern [^;(]*[^A-Za-z0-9_]\([A-Za-z_][A-Za-z0-9_]*\);.*/\1/p' "$TMP/iface.h"; } | sort -u >"$TMP/iface"
    awk 'NR == FNR { i[$1] = 1; next } !($1 in i)' "$TMP/iface" "$TMP/defs.all" >"$TMP/defs"
    awk '$1 != "headers" { printf "%s", $1; for (i = 4; i <= NF; i++) printf " %s", $i; print "" }' "$rule" |
    while read -r lib uses; do
        [ -f "$LIBDIR/lib$lib.a" ] || continue
        nm -u "$LIBDIR/lib$lib.a" 2>/dev/null | awk '$1 == "U" { print $2 }' | sort -u |
        join - "$TMP/defs" | while read -r sym owner; do
            [ "$owner" = "$lib" ] && continue
            ok=0
            for u in $uses; do [ "$u" = "$owner" ] && ok=1; done
            [ $ok = 1 ] || echo "lib$lib.a calls $sym of lib$owner.a; $lib uses: ${uses:-nothing}" >>"$out"
        done
    done
    # 4. names
    awk '$1 != "headers" { print $1 }' "$rule" | while read -r lib; do
        [ -f "$LIBDIR/lib$lib.a" ] || continue
        nm -g --defined-only "$LIBDIR/lib$lib.a" 2>/dev/null | off_prefix "$lib"
    done >>"$out"
    sort -u "$out"
    [ ! -s "$out" ]
}

if ! check "$RULE"; then
    echo "lib_deps: the libraries break the table above (Makefile, LIB_USES)"
    exit 1
fi
echo "lib_deps: $(grep -vc '^headers' "$RULE") libraries, every include and symbol within the table"

# The check must be able to fail: take away a use the code really makes
# (the simulator reads its robot model through the map language), then
# add a cycle.
sed 's#^\(sim [^ ]* uses:.*\) world\( \|$\)#\1\2#' "$RULE" >"$TMP/rule.less"
if check "$TMP/rule.less" >"$TMP/less.out"; then
    echo "lib_deps: a table without 'sim uses world' passed the check"; exit 1
fi
grep -q 'sim may not include sim/world/' "$TMP/less.out" || { echo "lib_deps: the missing include breach was not named:"; cat "$TMP/less.out"; exit 1; }
grep -q 'libsim.a calls .* of libworld.a' "$TMP/less.out" || { echo "lib_deps: the missing symbol breach was not named:"; cat "$TMP/less.out"; exit 1; }
sed 's#^\(api [^ ]* uses:.*\)$#\1 run#' "$RULE" >"$TMP/rule.cycle"
if check "$TMP/rule.cycle" >"$TMP/cycle.out"; then
    echo "lib_deps: a table with a cycle passed the check"; exit 1
fi
grep -q '^cycle in the table' "$TMP/cycle.out" || { echo "lib_deps: the cycle was not named:"; cat "$TMP/cycle.out"; exit 1; }
echo "lib_deps: a table missing a use, and one with a cycle, both fail as they should"
printf 'qt_file.o:\n0000 T qt_file_save\n0000 T rlog_open\n0000 T MVTurn\n' | off_prefix world >"$TMP/names.out"
[ "$(cat "$TMP/names.out")" = "libworld.a: qt_file.o exports rlog_open, not of its prefix qt_" ] ||
    { echo "lib_deps: a name off its file's prefix was not caught as it should:"; cat "$TMP/names.out"; exit 1; }
echo "lib_deps: a name off its file's prefix is caught; interface names pass"
