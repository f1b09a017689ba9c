#!/bin/sh
# floors.sh - the AI on the floor suite (maps/floors, docs/floors.md):
# every floor (or those named) mapped by botsim with its truth and
# operator script at each seed, one line per floor and a summary.
#
#   sh tests/floors.sh [--seeds LIST] [--until S] [--jobs J] [--out DIR]
#                      [--bin DIR] [--large AI.so] [--trials] [--check] [FLOOR...]
#     FLOOR      a floor's name (lring) or its .map; default every
#                maps/floors/*.map that has a .truth beside it
#     --seeds    seeds as 1,2,3 or 1-5 (default 1-5)
#     --until    botsim --until (default 1500 s a loop, plus 1000)
#     --jobs     trials at once (default 1: each trial is a whole core)
#     --out      reports/ and logs/ go here (default out/floors)
#     --bin      where botsim and mapedit are (default build/bin)
#     --large    the large-pool AI for floors of more than ten loops
#                (default: built from this tree into build/large); give
#                the one built from the same sources as --bin's to compare
#                two builds on gen-large too
#     --trials   print every trial's line too, not only each floor's
#     --check    run nothing; check the truth instead: every junction and
#                the start at least 30 cm from any wall, every opening
#                within 80 cm of one (a doorway's jambs)
#
# A trial passes when the AI closed every loop the truth lists
# (loops_closed >= its "loop" records), found every junction (a decision
# node within 100 cm), never touched anything (collisions 0), and its worst
# decision node is within the class's bound of where it was made (report
# decision_error_cm.max: 30 cm on a "class rectilinear" floor, 50 cm on
# "class angled").  Columns: trials passed; loops closed / expected and
# junctions found / total, summed over the seeds; collisions, summed;
# the worst decision-node error over the seeds against the bound; nodes
# and simulated seconds, the mean of the seeds.  Exit 0 when every trial
# ran (whatever its outcome), 1 when botsim failed, 2 on a usage error.
# POSIX sh and awk only.  Paths must not contain blanks.
set -u

ROOT=$(cd "$(dirname "$0")/.." && pwd)
PROG=$0
LARGE_LOOPS=10   # floors of more loops than this: the large-pool build
LARGE_POOL=1600
BIN=$ROOT/build/bin
OUT=out/floors
SEEDS=1-5
UNTIL=
JOBS=1
LARGE_AI=
TRIALS=0
CHECK=0

die() { echo "floors: $*" >&2; exit 2; }
usage() { sed -n '2,22p' "$PROG" | sed 's/^# \{0,1\}//'; exit "${1:-0}"; }

# ---- one trial (what xargs runs): NAME MAP SEED --------------------------------

if [ "${1:-}" = "--one" ]; then
    name=$2 map=$3 seed=$4
    base=${map%.map}
    loops=$(grep -c '^loop ' "$base.truth")
    until=${FLOORS_UNTIL:-$((1500 * loops + 1000))}
    set -- "$FLOORS_BIN/botsim" "$map" --truth "$base.truth"
    [ "$loops" -gt "$LARGE_LOOPS" ] && set -- "$@" --ai "$FLOORS_LARGE"
    [ -r "$base.commands" ] && set -- "$@" --commands "$base.commands"
    set -- "$@" --seed "$seed" --until "$until" --quiet --report "$FLOORS_OUT/reports/$name+$seed.json"
    if "$@" 2>"$FLOORS_OUT/logs/$name+$seed.err"; then
        rm -f "$FLOORS_OUT/logs/$name+$seed.err"
    else
        echo "exit status $?: $*" >>"$FLOORS_OUT/logs/$name+$seed.err"
    fi
    exit 0
fi

# ---- options ------------------------------------------------------------------------

FLOORS=""
while [ $# -gt 0 ]; do
    case $1 in
    --seeds) SEEDS=${2:?}; shift ;;
    --until) UNTIL=${2:?}; shift ;;
    --jobs) JOBS=${2:?}; shift ;;
    --out) OUT=${2:?}; shift ;;
    --bin) BIN=${2:?}; shift ;;
    --large) LARGE_AI=${2:?}; shift ;;
    --trials) TRIALS=1 ;;
    --check) CHECK=1 ;;
    -h|--help) usage 0 ;;
    -*) echo "floors: unknown option '$1'" >&2; usage 2 ;;
    *) FLOORS="$FLOORS $1" ;;
    esac
    shift
done
case $JOBS in ''|*[!0-9]*|0) die "--jobs needs a positive number, not '$JOBS'" ;; esac
case $UNTIL in *[!0-9.]*) die "--until needs seconds, not '$UNTIL'" ;; esac
case $SEEDS in
*-*) a=${SEEDS%-*} b=${SEEDS#*-}
     case "$a$b" in ''|*[!0-9]*) die "bad --seeds '$SEEDS' (1,2,3 or 1-5)" ;; esac
     SEEDS=$(awk -v a="$a" -v b="$b" 'BEGIN { for (s = a; s <= b; s++) printf "%d ", s }') ;;
*) SEEDS=$(echo "$SEEDS" | tr ',' ' ')
   case "$(echo "$SEEDS" | tr -d ' ')" in ''|*[!0-9]*) die "bad --seeds (1,2,3 or 1-5)" ;; esac ;;
esac
case $OUT in /*) ;; *) OUT=$(pwd)/$OUT ;; esac
case $BIN in /*) ;; *) BIN=$(pwd)/$BIN ;; esac
case "$OUT$BIN$ROOT" in *[[:space:]]*) die "paths with blanks are not supported" ;; esac

# the floors: NAME MAP, one a line
list_floors() {
    if [ -z "$FLOORS" ]; then
        for m in "$ROOT"/maps/floors/*.map; do
            [ -r "${m%.map}.truth" ] && echo "$(basename "${m%.map}") $m"
        done
    else
        for f in $FLOORS; do
            case $f in
            *.map) m=$f ;;
            *) m=$ROOT/maps/floors/$f.map ;;
            esac
            [ -r "$m" ] || die "no floor '$f' ($m)"
            [ -r "${m%.map}.truth" ] || die "$m has no ${m%.map}.truth"
            echo "$(basename "${m%.map}") $m"
        done
    fi
}
floors=$(list_floors) || exit 2
[ -n "$floors" ] || die "no floors found"

# ---- --check: the truth's points against the map ------------------------------------

# check_floor NAME MAP: every junction and the start have 30 cm clear all
# round (16 rays), every opening has a wall within 80 cm (its jambs).
check_floor() {
    qt=$OUT/check/$1.qt
    "$BIN/mapedit" build "$2" -o "$qt" || { echo "$1: does not build"; return 1; }
    pts=$(awk '$1 == "junction" { print "junction", $2, $3, $4 } $1 == "start" { print "start", "-", $2, $3 }' "${2%.map}.truth")
    echo "$pts" | while read -r kind nm x y; do
        [ -n "$kind" ] || continue
        min=1000
        for d in 0 22.5 45 67.5 90 112.5 135 157.5 180 202.5 225 247.5 270 292.5 315 337.5; do
            r=$("$BIN/mapedit" ray "$qt" "$x" "$y" "$d" 100 | awk '{ print ($1 == "none") ? 1000 : $1 }')
            min=$(awk -v a="$min" -v b="$r" 'BEGIN { print (b < a) ? b : a }')
        done
        awk -v m="$min" 'BEGIN { exit !(m < 30) }' && echo "$1: $kind $nm ($x, $y) is $min cm from a wall"
    done
    awk '$1 == "opening" { print $2 "." $3, $4, $5 }' "${2%.map}.truth" | while read -r nm x y; do
        near=$("$BIN/mapedit" query "$qt" "$(awk -v v="$x" 'BEGIN { print v - 80 }')" "$(awk -v v="$y" 'BEGIN { print v - 80 }')" \
            "$(awk -v v="$x" 'BEGIN { print v + 80 }')" "$(awk -v v="$y" 'BEGIN { print v + 80 }')" | wc -l)
        [ "$near" -gt 0 ] || echo "$1: opening $nm ($x, $y) is not on a wall"
    done
}

if [ "$CHECK" -eq 1 ]; then
    mkdir -p "$OUT/check" || die "cannot create $OUT/check"
    echo "$floors" | while read -r name map; do
        problems=$(check_floor "$name" "$map")
        if [ -n "$problems" ]; then echo "$problems"; else echo "$name: truth ok"; fi
    done
    exit 0
fi

# ---- run -------------------------------------------------------------------------------------

[ -x "$BIN/botsim" ] || die "no $BIN/botsim (build first: make -s build, or give --bin)"
mkdir -p "$OUT/reports" "$OUT/logs" || die "cannot create $OUT"
# A floor of more than LARGE_LOOPS loops runs the AI built with a graph
# pool of LARGE_POOL nodes (the default 400 fits the firmware's RAM, not a
# 20-loop floor: docs/ai.md), a shared object botsim loads by its path
# (--ai), made in build/large (or brought up to date) first.
LARGE=$ROOT/build/large/lib/navbot/ai/topo.so
if [ -n "$LARGE_AI" ]; then
    case $LARGE_AI in /*) LARGE=$LARGE_AI ;; *) LARGE=$(pwd)/$LARGE_AI ;; esac
    [ -r "$LARGE" ] || die "no large-pool AI '$LARGE_AI'"
elif echo "$floors" | while read -r name map; do [ "$(grep -c '^loop ' "${map%.map}.truth")" -gt "$LARGE_LOOPS" ] && echo x; done | grep -q x; then
    make -s -C "$ROOT" BUILD=build/large OPT="-O2 -g -DAI_POOL=$LARGE_POOL" "${LARGE#"$ROOT"/}" >&2 ||
        die "cannot build the large-pool AI ($LARGE)"
fi
export FLOORS_OUT="$OUT" FLOORS_BIN="$BIN" FLOORS_LARGE="$LARGE"
[ -n "$UNTIL" ] && export FLOORS_UNTIL="$UNTIL"
rm -f "$OUT"/reports/*.json "$OUT"/logs/*.err
echo "$floors" | while read -r name map; do
    for s in $SEEDS; do echo "$name $map $s"; done
done | xargs -P "$JOBS" -n 3 sh "$PROG" --one

# ---- the table -------------------------------------------------------------------------------

echo "$floors" | while read -r name map; do
    t=${map%.map}.truth
    class=$(awk '$1 == "class" { print $2 }' "$t")
    echo "$name ${class:-rectilinear} $(grep -c '^loop ' "$t") $SEEDS"
done | awk -v out="$OUT" -v trials="$TRIALS" '
# The number after "KEY": on a report line (see src/sim/session.c).
function val(line, key,    i, s) {
    i = index(line, "\"" key "\": ")
    if (i == 0) return ""
    s = substr(line, i + length(key) + 4)
    sub(/[],}].*/, "", s)
    return s
}
function report(path,    line, have) {
    have = 0; lc = col = jf = jn = dmax = nodes = sim = -1
    while ((getline line < path) > 0) {
        have = 1
        if ((v = val(line, "loops_closed")) != "") lc = v + 0
        if ((v = val(line, "collisions")) != "") col = v + 0
        if ((v = val(line, "sim_seconds")) != "") sim = v + 0
        if (line ~ /"nodes":/) nodes = val(line, "total") + 0
        if (line ~ /"decision_error_cm":/) dmax = val(line, "max") + 0
        if (line ~ /"truth":/) { jn = val(line, "junctions") + 0; jf = val(line, "junctions_found") + 0 }
    }
    close(path)
    return have && lc >= 0 && col >= 0
}
BEGIN {
    printf "%-12s %-6s %5s %9s %11s %5s %14s %6s %7s\n", "floor", "class", "pass", "loops", "junctions", "coll", "dec.err max", "nodes", "sim s"
}
{
    name = $1; class = $2; loops = $3; bound = class == "angled" ? 50 : 30
    n = pass = slc = sjf = sjn = scol = worst = snodes = ssim = errs = 0
    for (i = 4; i <= NF; i++) {
        n++
        if (!report(out "/reports/" name "+" $i ".json")) { errs++; continue }
        ok = lc >= loops && jf == jn && col == 0 && dmax <= bound
        pass += ok; slc += lc; sjf += jf; sjn += jn; scol += col; snodes += nodes; ssim += sim
        if (dmax > worst) worst = dmax
        if (trials)
            printf "  %-10s seed %-4s %-4s loops %d/%d, junctions %d/%d, %d collisions, worst decision node %.1f cm, %d nodes, %.0f s\n",
                name, $i, ok ? "ok" : "FAIL", lc, loops, jf, jn, col, dmax, nodes, sim
    }
    ran = n - errs
    printf "%-12s %-6s %5s %9s %11s %5d %14s %6.0f %7.0f%s\n", name, class == "angled" ? "angled" : "rect",
        pass "/" n, slc "/" loops * ran, sjf "/" sjn, scol, sprintf("%.1f/%d", worst, bound),
        ran ? snodes / ran : 0, ran ? ssim / ran : 0, errs ? sprintf("  (%d did not run: see logs/)", errs) : ""
    floors++; tpass += pass; tn += n; terr += errs
    if (pass == n) fpass++
    else failing = failing " " name
}
END {
    printf "\nfloors: %d of %d floors pass every trial, %d of %d trials pass", fpass, floors, tpass, tn
    if (terr) printf ", %d trials did not run", terr
    printf "\n"
    if (failing != "") printf "floors: failing:%s\n", failing
    exit terr > 0
}'
