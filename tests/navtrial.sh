#!/bin/sh
# navtrial.sh - navigation trials on a graph the robot made itself.
#
# Each trial loads the graph into a fresh robot (botsim --graph-in), puts
# the robot where it made the start node (the node's recorded true pose,
# on the axis heading it was made with), tells the AI so ("at NODE DIR"),
# and asks it to go to the goal node; the trial succeeds when the AI says
# it reached the goal with the robot truly within 50 cm of where the goal
# node was made.  Pairs are drawn at random (seeded) from the graph's
# decision nodes, or goals among its unknown nodes too (--unknown).  Trials
# are separate processes, run JOBS at a time.  POSIX sh and awk only.
#
#   tests/navtrial.sh [options] GRAPH
#     --map FILE      the world (default maps/vansco.map)
#     --pairs N       how many trials (default 20)
#     --seed N        draws the pairs; trial k runs with seed N*1000+k (default 1)
#     --unknown       every other goal is an unknown node (a cubicle)
#     --noise L       botsim --noise (default 1)
#     --jobs J        trials at once (default: the number of cores)
#     --out DIR       keep each trial's report and script here (default: a temp dir)
#     --botsim PATH   default build/bin/botsim
#     --emit          print one botsim command line per trial instead of running
#                     them (for GNU parallel or a job array; see docs/ai.md)
#     --after-map LOOPS REPORT -- BOTSIM MAP OPTIONS...
#                     one trial of a sweep (tests/sweep.sh): run the mapping
#                     command given after --, and if it closed LOOPS loops,
#                     the trials on the graph it made, with its fault options
#                     (--noise --ir-noise --dark --slip --sonar-loss --gaps
#                     --gap-width --robot-scale), its AI (--ai: the large-pool
#                     build of a big floor) and map; REPORT is the mapping run's report
#                     with navigations and navigations_ok set to the trials'
# Prints one line per trial (from, to, ok, error cm, collisions, seconds) and a
# summary "navigation: K of N reached within 50 cm (P%)".  Exit 0 when all trials
# ran (whatever their outcome), 2 on a usage or input error.
set -eu

map=maps/vansco.map pairs=20 seed=1 unknown=0 noise=1 jobs= out= botsim=build/bin/botsim emit=0 graph=
after=0 loops= report= faults=
die() { echo "navtrial: $*" >&2; exit 2; }
while [ $# -gt 0 ]; do
    case $1 in
    --map) map=${2:?}; shift ;;
    --pairs) pairs=${2:?}; shift ;;
    --seed) seed=${2:?}; shift ;;
    --unknown) unknown=1 ;;
    --noise) noise=${2:?}; shift ;;
    --jobs) jobs=${2:?}; shift ;;
    --out) out=${2:?}; shift ;;
    --botsim) botsim=${2:?}; shift ;;
    --faults) faults=${2?}; shift ;;
    --emit) emit=1 ;;
    --after-map) after=1; loops=${2:?}; report=${3:?}; shift 2 ;;
    --) shift; break ;;
    -*) die "unknown option '$1'" ;;
    *) [ -z "$graph" ] || die "one graph only"; graph=$1 ;;
    esac
    shift
done
if [ "$after" = 1 ]; then
    # the mapping run: botsim MAP options..., with a graph and a report of ours
    [ $# -ge 2 ] || die "--after-map needs the mapping command after --"
    botsim=$1 map=$2
    faults=$(echo "$@" | awk '{ for (i = 3; i < NF; i++) if ($i ~ /^--(ir-noise|dark|slip|sonar-loss|gaps|gap-width|robot-scale|ai)$/) printf " %s %s", $i, $(i + 1) }')
    case " $* " in *" --noise "*) noise=$(echo "$@" | awk '{ for (i = 1; i < NF; i++) if ($i == "--noise") print $(i + 1) }') ;; esac
    work=$(mktemp -d "${TMPDIR:-/tmp}/navtrial.XXXXXX")
    trap 'rm -rf "$work"' EXIT
    rc=0
    "$@" --graph "$work/map.graph" --report "$work/map.json" || rc=$?
    # exit 1: the mapping run failed while running (a command the AI
    # refused, its loop having gone wrong) with its outputs complete: scored
    # by its report, with no navigations; anything else is no trial
    if [ "$rc" -ne 0 ]; then
        [ "$rc" -eq 1 ] && [ -s "$work/map.json" ] && ! grep -q '"interrupted":' "$work/map.json" || exit 1
    fi
    closed=$(sed -n 's/.*"loops_closed": *\([0-9]*\).*/\1/p' "$work/map.json")
    ok=0 n=0
    if [ "${closed:-0}" -ge "$loops" ]; then
        set --
        [ "$unknown" = 1 ] && set -- --unknown
        sh "$0" --map "$map" --pairs "$pairs" --seed "$seed" --noise "$noise" --jobs "${jobs:-1}" \
            --botsim "$botsim" --faults "$faults" "$@" "$work/map.graph" >"$work/nav.txt" || exit 1
        n=$(sed -n 's/^navigation: [0-9]* of \([0-9]*\) .*/\1/p' "$work/nav.txt")
        ok=$(sed -n 's/^navigation: \([0-9]*\) of .*/\1/p' "$work/nav.txt")
    fi
    sed -e "s/\"navigations\": *[0-9]*/\"navigations\": ${n:-0}/" \
        -e "s/\"navigations_ok\": *[0-9]*/\"navigations_ok\": ${ok:-0}/" "$work/map.json" >"$report.tmp" &&
        mv "$report.tmp" "$report"
    exit 0
fi
[ -n "$graph" ] || die "usage: tests/navtrial.sh [options] GRAPH (see the top of the script)"
[ -r "$graph" ] || die "$graph: cannot read"
[ -r "$map" ] || die "$map: cannot read"
case $pairs$seed in *[!0-9]*) die "--pairs and --seed take whole numbers" ;; esac
[ -x "$botsim" ] || die "$botsim: not built (make)"
[ -n "$jobs" ] || jobs=$(getconf _NPROCESSORS_ONLN 2>/dev/null || echo 2)
if [ -z "$out" ]; then
    out=$(mktemp -d "${TMPDIR:-/tmp}/navtrial.XXXXXX")
    [ "$emit" = 1 ] || trap 'rm -rf "$out"' EXIT
fi
mkdir -p "$out"

# The trials: "k from to x y heading dir" per line, drawn by awk.
awk -v pairs="$pairs" -v seed="$seed" -v unknown="$unknown" '
function field(line, key,    i, n, w, kv) {
    n = split(line, w, " ")
    for (i = 1; i <= n; i++) if (index(w[i], key "=") == 1) return substr(w[i], length(key) + 2)
    return ""
}
$1 == "node" {
    id = field($0, "id"); type = field($0, "type"); truth = field($0, "truth")
    if (truth == "") next
    split(truth, t, ",")
    tx[id] = t[1]; ty[id] = t[2]; hd[id] = field($0, "heading")
    if (type == "decision") dec[nd++] = id
    if (type == "unknown") unk[nu++] = id
}
END {
    if (nd < 2) { print "navtrial: the graph has fewer than two decision nodes with truth" > "/dev/stderr"; exit 1 }
    srand(seed)
    deg["east"] = 0; deg["north"] = 90; deg["west"] = 180; deg["south"] = 270
    for (k = 0; k < pairs; ) {
        a = dec[int(rand() * nd)]
        if (unknown && nu > 0 && k % 2 == 1) b = unk[int(rand() * nu)]
        else b = dec[int(rand() * nd)]
        if (a == b) continue
        print k, a, b, tx[a], ty[a], deg[hd[a]], hd[a]
        k++
    }
}' "$graph" >"$out/trials" || die "$graph: no trials could be drawn"

while read -r k a b x y h d; do
    printf 'at %s %s\ngoto %s\n' "$a" "$d" "$b" >"$out/c$k"
    echo "$botsim $map --seed $((seed * 1000 + k)) --noise $noise$faults --graph-in $graph --start $x,$y,$h" \
        "--commands $out/c$k --until 1500 --report $out/r$k.json --quiet"
done <"$out/trials" >"$out/commands"

if [ "$emit" = 1 ]; then
    cat "$out/commands"
    exit 0
fi

# Run them; a trial's failure to run shows as a missing report.
tr '\n' '\0' <"$out/commands" | xargs -0 -P "$jobs" -I{} sh -c '{} 2>/dev/null || true'

num() { sed -n "s/.*\"$2\": *\([-0-9.a-z]*\).*/\1/p" "$1" | head -n 1; }
total=0 good=0
while read -r k a b x y h d; do
    total=$((total + 1))
    r=$out/r$k.json
    if [ ! -s "$r" ]; then
        echo "trial $k: $a -> $b  no report"
        continue
    fi
    ok=$(num "$r" navigations_ok) err=$(num "$r" goal_error_cm) col=$(num "$r" collisions) t=$(num "$r" sim_seconds)
    [ "$ok" = 1 ] && good=$((good + 1))
    echo "trial $k: $a -> $b  ok=$ok error=${err}cm collisions=$col ${t}s"
done <"$out/trials"
awk -v g="$good" -v n="$total" 'BEGIN { printf "navigation: %d of %d reached within 50 cm (%.1f%%)\n", g, n, n ? 100 * g / n : 0 }'
