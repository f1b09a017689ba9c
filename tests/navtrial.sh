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
# Prints one line per trial (from, to, ok, error cm, collisions, seconds) and a
# summary "navigation: K of N reached within 50 cm (P%)".  Exit 0 when all trials
# ran (whatever their outcome), 2 on a usage or input error.
set -eu

map=maps/vansco.map pairs=20 seed=1 unknown=0 noise=1 jobs= out= botsim=build/bin/botsim emit=0 graph=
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
    --emit) emit=1 ;;
    -*) die "unknown option '$1'" ;;
    *) [ -z "$graph" ] || die "one graph only"; graph=$1 ;;
    esac
    shift
done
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
    echo "$botsim $map --seed $((seed * 1000 + k)) --noise $noise --graph-in $graph --start $x,$y,$h" \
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
