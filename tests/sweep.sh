#!/bin/sh
# sweep.sh - many seeded botsim trials across fault conditions, and how
# often the robot maps its world (docs/faults.md).
#
#   sh tests/sweep.sh [--plan FILE | --types LIST --seeds N|A-B [--fault KNOB=L1:L2...]...]
#                     [--jobs N] [--out DIR] [--bin DIR] [--resume] [--quiet]
#   sh tests/sweep.sh ... --emit        print one botsim command line per trial, run nothing
#   sh tests/sweep.sh --summarize [--out DIR]   tables and plot from the reports in DIR
#
# Every trial is an independent botsim process with its own seed, writing
# its report to DIR/reports/TYPE+FAULT+LEVEL+SEED.json; locally they run
# side by side on the cores (xargs -P), elsewhere anything that can run a
# list of command lines can run them (--emit; GNU parallel, a Slurm job
# array), after which --summarize reads what came back.  A trial whose
# report is missing (botsim failed, or never ran) counts as a failure and
# is listed.
#
# Trial types (TYPE):
#   loop     maps/loop.map, the thesis's single loop: 1 loop expected
#   vansco   maps/vansco.map with maps/vansco.commands: 4 loops expected
#   loopnav, vansconav  the same mapping run, then, if it closed every
#            loop, NAV_PAIRS (default 10) navigations on the graph it made
#            (tests/navtrial.sh: a fresh robot put at a decision node with
#            the graph loaded, sent to another node; for vansconav every
#            other goal is a cubicle), under the same faults
#   floor-NAME     the floor maps/floors/NAME.map with its truth and its
#            operator script (docs/floors.md): its truth's loops expected,
#            and its worst decision node within its class's bound (30 cm
#            rectilinear, 50 angled); `floors` in a plan is every floor
#   floornav-NAME  the same, then NAV_PAIRS navigations between decision
#            nodes; floornavu-NAME every other goal an unknown node
#            (`floorsnav`, `floorsnavu`: every floor)
#   explore-NAME   the floor (or vansco) with `explore all` and no other
#            command (maps/floors/explore-all.commands); `explores`: every
#            floor of more than one loop, and vansco
#   A floor of more than LARGE_LOOPS (10) loops runs the AI built with a
#   larger graph pool (botsim --ai build/large/lib/navbot/ai/topo.so,
#   AI_POOL=LARGE_POOL: docs/ai.md, docs/floors.md), made (or brought up
#   to date) first.
# A mapping trial succeeds when the AI closed every expected loop
# (loops_closed >= expected), found every ground-truth junction
# (truth.junctions_found == truth.junctions) and never touched a wall
# (collisions == 0).  The nav column is the share of all navigations of a
# condition that reached the goal within 50 cm (navigations_ok over
# navigations, summed over its trials); for types that do not navigate it
# says n/a.
#
# Output in DIR: trials.tsv (the expanded plan), reports/, logs/ (stderr
# of failed runs), results.tsv (one line a trial), summary.tsv (one line a
# condition, also printed), fifty.tsv (where success falls under 50%),
# plot.tsv and sweep.png (success against fault level, by tools plotsweep).
# The last line gives the run's wall time and the CPU time (user and
# system) of all its trials, the figure to compare on a shared machine.
# Paths must not contain blanks.
set -u

ROOT=$(cd "$(dirname "$0")/.." && pwd)
PROG=$0
OUT=${SWEEP_OUT:-out/sweep}
BIN=${SWEEP_BIN:-$ROOT/build/bin}
JOBS=$(nproc 2>/dev/null || echo 2)
PLAN=""
TYPES=""
SEEDS=""
FAULTS=""
MODE=run
RESUME=0
QUIET=0

die() { echo "sweep: $*" >&2; exit 2; }

usage() {
    sed -n '2,8p' "$PROG" | sed 's/^# \{0,1\}//'
    exit "${1:-0}"
}

# ---- trial types ------------------------------------------------------------

# type_info TYPE: sets MAP TRUTH CMDS UNTIL NAV BOUND TAI for a trial type
# (TAI: botsim's --ai option, empty for the built-in topo; a floor's LOOPS
# too, which its UNTIL needs); type_loops then LOOPS, the loops its truth
# has (a grep: only where it is wanted, not for every plain trial).
type_loops() { LOOPS=$(grep -c '^loop ' "$TRUTH"); }
LARGE_LOOPS=10
LARGE_POOL=1600
LARGE_AI=$ROOT/build/large/lib/navbot/ai/topo.so
type_info() {
    CMDS=""
    NAV=0
    BOUND=0
    TAI=
    case $1 in
    floor-*|floornav-*|floornavu-*|explore-*)
        name=${1#*-}
        MAP=$ROOT/maps/floors/$name.map
        [ "$name" = vansco ] && MAP=$ROOT/maps/vansco.map
        TRUTH=${MAP%.map}.truth
        [ -r "$MAP" ] && [ -r "$TRUTH" ] || die "no floor '$name' ($MAP and its .truth)"
        [ -r "${MAP%.map}.commands" ] && CMDS=${MAP%.map}.commands
        case $1 in
        floornav-*) NAV=1 ;;
        floornavu-*) NAV=2 ;;
        explore-*) CMDS=$ROOT/maps/floors/explore-all.commands ;;
        esac
        LOOPS=$(grep -c '^loop ' "$TRUTH")
        UNTIL=$((1500 * LOOPS + 1000))
        BOUND=30
        grep -q '^class angled' "$TRUTH" && BOUND=50
        [ "$LOOPS" -gt "$LARGE_LOOPS" ] && TAI="--ai $LARGE_AI"
        return ;;
    loop)    MAP=$ROOT/maps/loop.map TRUTH=$ROOT/maps/loop.truth UNTIL=1500 ;;
    vansco)  MAP=$ROOT/maps/vansco.map TRUTH=$ROOT/maps/vansco.truth CMDS=$ROOT/maps/vansco.commands UNTIL=4000 ;;
    loopnav) MAP=$ROOT/maps/loop.map TRUTH=$ROOT/maps/loop.truth UNTIL=1500 NAV=1 ;;
    vansconav) MAP=$ROOT/maps/vansco.map TRUTH=$ROOT/maps/vansco.truth CMDS=$ROOT/maps/vansco.commands UNTIL=4000 NAV=2 ;;
    *) die "unknown trial type '$1' (loop, vansco, loopnav, vansconav)" ;;
    esac
}

# The floors a plan's `floors`, `floorsnav`, `floorsnavu` and `explores` stand for.
floor_names() {
    for m in "$ROOT"/maps/floors/*.map; do
        [ -r "${m%.map}.truth" ] || continue
        n=$(basename "${m%.map}")
        if [ "$1" = explores ]; then
            [ "$(grep -c '^loop ' "${m%.map}.truth")" -gt 1 ] && echo "$n"
        else
            echo "$n"
        fi
    done
    [ "$1" = explores ] && echo vansco
}

# fault_args FAULT LEVEL: botsim's options for a condition.
fault_args() {
    case $1 in
    default) echo "" ;;
    ir-noise|dark|slip|sonar-loss|gaps|start-jitter|noise|robot-scale) echo "--$1 $2" ;;
    gap-width) echo "--gaps 1 --gap-width $2" ;;
    *) die "unknown fault '$1' (ir-noise dark slip sonar-loss gaps gap-width start-jitter noise robot-scale)" ;;
    esac
}

# The command line of one trial: botsim, or for a navigation type
# tests/navtrial.sh running botsim's mapping and then its navigations.
trial_cmd() {
    type_info "$1"
    c="$BIN/botsim $MAP --truth $TRUTH"
    [ -n "$TAI" ] && c="$c $TAI"
    [ -n "$CMDS" ] && c="$c --commands $CMDS"
    c="$c --seed $4 --until $UNTIL --quiet"
    f=$(fault_args "$2" "$3")
    [ -n "$f" ] && c="$c $f"
    r=$OUT/reports/$1+$2+$3+$4.json
    if [ "$NAV" -gt 0 ]; then
        type_loops
        u=""
        [ "$NAV" -eq 2 ] && u="--unknown"
        echo "sh $ROOT/tests/navtrial.sh --after-map $LOOPS $r --pairs ${NAV_PAIRS:-10} --seed $4 --jobs 1 $u -- $c"
    else
        echo "$c --report $r"
    fi
}

# ---- one trial (what xargs runs) ---------------------------------------------

if [ "${1:-}" = "--one" ]; then
    shift
    id="$1+$2+$3+$4"
    t0=$(date +%s)
    cmd=$(trial_cmd "$@")
    # the trial's stderr is kept in memory and written out only if it
    # fails: no file to make and remove for each of the thousands that
    # pass (processes are a good share of a short trial's cost)
    exec 3>&1
    if err=$($cmd 2>&1 >&3); then
        rc=0
        [ ! -e "$OUT/logs/$id.err" ] || rm -f "$OUT/logs/$id.err" # an earlier failure's, with --resume
    else
        rc=$?
        # exit 1 is a failure while running with the outputs complete (a
        # command the AI refused, its loop having gone wrong; the AI's fault):
        # a trial that ran, scored by its report as --summarize scores an
        # --emit run's; any other status, or a run cut short by a signal,
        # leaves no report (docs/files.md)
        if [ "$rc" -ne 1 ] || grep -q '"interrupted":' "$OUT/reports/$id.json" 2>/dev/null; then
            rm -f "$OUT/reports/$id.json"
        fi
        { [ -z "$err" ] || printf '%s\n' "$err"; echo "exit status $rc: $cmd"; } >"$OUT/logs/$id.err"
    fi
    echo "$id $rc $(( $(date +%s) - t0 ))" >>"$OUT/done.log"
    exit 0
fi

# ---- options -------------------------------------------------------------------

while [ $# -gt 0 ]; do
    case $1 in
    --plan) PLAN=${2:?}; shift ;;
    --types) TYPES=$(echo "${2:?}" | tr ',' ' '); shift ;;
    --seeds) SEEDS=${2:?}; shift ;;
    --fault) FAULTS="$FAULTS ${2:?}"; shift ;;
    --jobs) JOBS=${2:?}; shift ;;
    --out) OUT=${2:?}; shift ;;
    --bin) BIN=${2:?}; shift ;;
    --emit) MODE=emit ;;
    --summarize) MODE=summarize ;;
    --resume) RESUME=1 ;;
    --quiet) QUIET=1 ;;
    -h|--help) usage 0 ;;
    *) echo "sweep: unknown option '$1'" >&2; usage 2 ;;
    esac
    shift
done
case $JOBS in ''|*[!0-9]*|0) die "--jobs needs a positive number" ;; esac
case "$OUT$BIN$ROOT" in *[[:space:]]*) die "paths with blanks are not supported" ;; esac
case $OUT in /*) ;; *) OUT=$(pwd)/$OUT ;; esac
case $BIN in /*) ;; *) BIN=$(pwd)/$BIN ;; esac
export SWEEP_OUT="$OUT" SWEEP_BIN="$BIN"

# ---- the plan: blocks "TYPE SEEDS FAULT LEVELS", expanded into trials ------------

plan_lines() {
    if [ -n "$TYPES$SEEDS$FAULTS" ]; then
        [ -z "$PLAN" ] || die "--plan or --types/--seeds/--fault, not both"
        [ -n "$TYPES" ] || TYPES=loop
        [ -n "$SEEDS" ] || SEEDS=10
        [ -n "$FAULTS" ] || FAULTS="default=-"
        for t in $TYPES; do
            for f in $FAULTS; do
                case $f in *=*) ;; *) die "--fault needs KNOB=LEVEL[:LEVEL...], not '$f'" ;; esac
                echo "$t $SEEDS ${f%%=*} ${f#*=}"
            done
        done
    else
        [ -n "$PLAN" ] || PLAN=$ROOT/tests/sweep.plan
        [ -r "$PLAN" ] || die "cannot read the plan '$PLAN'"
        sed -e 's/#.*//' "$PLAN" | awk 'NF'
    fi
}

expand() {
    while read -r t seeds f levels extra; do
        [ -n "$levels" ] && [ -z "${extra:-}" ] || die "bad plan line: $t $seeds $f $levels ${extra:-}"
        case $t in
        floors|floorsnav|floorsnavu|explores)
            p=floor
            [ "$t" = floorsnav ] && p=floornav
            [ "$t" = floorsnavu ] && p=floornavu
            [ "$t" = explores ] && p=explore
            for n in $(floor_names "$t"); do echo "$p-$n $seeds $f $levels"; done | expand
            continue ;;
        esac
        type_info "$t"
        fault_args "$f" x >/dev/null
        case $seeds in
        *-*) a=${seeds%-*} b=${seeds#*-} ;;
        *) a=1 b=$seeds ;;
        esac
        case "$a$b" in ''|*[!0-9]*) die "bad seeds '$seeds' (N or A-B)" ;; esac
        [ "$f" = default ] && levels=-
        for l in $(echo "$levels" | tr ':' ' '); do
            case $l in *[!0-9.,]*) [ "$l" = - ] || die "bad level '$l' for $f" ;; esac
            s=$a
            while [ "$s" -le "$b" ]; do
                printf '%s\t%s\t%s\t%s\n' "$t" "$f" "$l" "$s"
                s=$((s + 1))
            done
        done
    done
}

# ---- summary: reports -> results.tsv, summary.tsv, fifty.tsv, plot.tsv, png -------

summarize() {
    [ -r "$OUT/trials.tsv" ] || die "no $OUT/trials.tsv: nothing was planned there"
    for t in $(cut -f1 "$OUT/trials.tsv" | sort -u); do
        type_info "$t"
        type_loops
        echo "$t $LOOPS $NAV $BOUND"
    done >"$OUT/types.txt"
    awk -v out="$OUT" -f - "$OUT/types.txt" "$OUT/trials.tsv" <<'AWK'
# The value after "KEY": on a report line (the keys are fixed, see
# src/sim/run/session.c), or "" when the line has no such key.
function val(line, key,    i, s) {
    i = index(line, "\"" key "\": ")
    if (i == 0) return ""
    s = substr(line, i + length(key) + 4)
    sub(/[],}].*/, "", s)
    return s
}
function dflt(f) { return f == "ir-noise" || f == "slip" || f == "noise" || f == "robot-scale" ? 1 : f == "start-jitter" ? "0,0" : 0 }
# Where the line from level a (rate ra) to level b (rate rb) crosses 50%,
# component by component for levels like "CM,DEG".
function cross(a, b, ra, rb,    na, nb, pa, pb, i, r) {
    na = split(a, pa, ","); nb = split(b, pb, ",")
    r = ""
    for (i = 1; i <= na; i++) {
        if (i > nb) pb[i] = pb[nb]
        r = r (i > 1 ? "," : "") sprintf("%.3g", pa[i] + (50 - ra) * (pb[i] - pa[i]) / (rb - ra))
    }
    return r
}
function pct(a, b) { return b > 0 ? sprintf("%.0f%%", 100 * a / b) : "-" }
BEGIN { resf = out "/results.tsv"; sumf = out "/summary.tsv"; plotf = out "/plot.tsv"; fiftyf = out "/fifty.tsv" }
FNR == NR { loops[$1] = $2; navtype[$1] = $3; bound[$1] = $4; next }
{
    t = $1; f = $2; l = $3; s = $4
    key = t SUBSEP f SUBSEP l
    if (!(key in n)) { order[++nkeys] = key; kt[key] = t; kf[key] = f; kl[key] = l }
    n[key]++
    path = out "/reports/" t "+" f "+" l "+" s ".json"
    have = 0; lc = jf = jn = col = navs = navok = -1; gap = err = ""; dmax = -1; sim = -1
    while ((getline line < path) > 0) {
        have = 1
        if ((v = val(line, "collisions")) != "") col = v + 0
        if ((v = val(line, "loops_closed")) != "") lc = v + 0
        if ((v = val(line, "loop_gap_cm")) != "") gap = v + 0
        if (line ~ /"node_error_cm":/) err = val(line, "mean") + 0
        if (line ~ /"decision_error_cm":/) dmax = val(line, "max") + 0
        if ((v = val(line, "sim_seconds")) != "") sim = v + 0
        if (line ~ /"truth":/) { jn = val(line, "junctions") + 0; jf = val(line, "junctions_found") + 0 }
        if ((v = val(line, "navigations")) != "") navs = v + 0
        if ((v = val(line, "navigations_ok")) != "") navok = v + 0
    }
    close(path)
    if (!have || lc < 0 || col < 0) {
        status = "error"; nerr[key]++
    } else {
        okl = lc >= loops[t]; okj = jn >= 0 && jf == jn; okc = col == 0
        okd = bound[t] == 0 || (dmax >= 0 && dmax <= bound[t])
        nl[key] += okl; nj[key] += okj; nc[key] += okc; nd[key] += okd
        if (dmax > dworst[key]) dworst[key] = dmax
        if (okl) { simsum[key] += sim; simn[key]++ }
        if (navtype[t] && navs > 0) { nnav[key] += navok; navn[key] += navs }
        status = okl && okj && okc && okd ? "ok" : "fail"
        if (status == "ok") nok[key]++
        if (lc > 0) { gsum[key] += gap; gn[key]++ }
        esum[key] += err; en[key]++
    }
    printf "%s\t%s\t%s\t%s\t%s\t%d\t%d\t%d\t%d\t%d\t%s\t%s\t%d\t%d\t%s\t%s\n", t, f, l, s, status, lc, loops[t], jf, jn, col,
        gap == "" ? "-" : gap, err == "" ? "-" : err, navs, navok, dmax < 0 ? "-" : dmax, sim < 0 ? "-" : sim > resf
}
END {
    hdr = "type\tfault\tlevel\ttrials\tsuccess\tloop_closed\tall_junctions\tno_collision\tmean_loop_gap_cm\tmean_node_error_cm\tnav\terrors\tdecision_in_bound\tworst_decision_cm\tmean_sim_s"
    print hdr > sumf
    printf "%-18s %-12s %-6s %6s %8s %7s %9s %8s %8s %9s %6s %6s %7s %8s %7s\n", "type", "fault", "level", "trials", "success",
        "loops", "junctions", "no-coll", "gap cm", "node cm", "nav", "errors", "dec-ok", "dec max", "sim s"
    for (i = 1; i <= nkeys; i++) {
        k = order[i]
        sr = pct(nok[k], n[k])
        gm = gn[k] ? sprintf("%.1f", gsum[k] / gn[k]) : "-"
        em = en[k] ? sprintf("%.1f", esum[k] / en[k]) : "-"
        nv = navtype[kt[k]] ? pct(nnav[k], navn[k]) : "n/a"
        dw = k in dworst ? sprintf("%.1f", dworst[k]) : "-"
        sm = simn[k] ? sprintf("%.0f", simsum[k] / simn[k]) : "-"
        printf "%s\t%s\t%s\t%d\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%d\t%s\t%s\t%s\n", kt[k], kf[k], kl[k], n[k], sr, pct(nl[k], n[k]),
            pct(nj[k], n[k]), pct(nc[k], n[k]), gm, em, nv, nerr[k] + 0, pct(nd[k], n[k]), dw, sm > sumf
        printf "%-18s %-12s %-6s %6d %8s %7s %9s %8s %8s %9s %6s %6d %7s %8s %7s\n", kt[k], kf[k], kl[k], n[k], sr, pct(nl[k], n[k]),
            pct(nj[k], n[k]), pct(nc[k], n[k]), gm, em, nv, nerr[k] + 0, pct(nd[k], n[k]), dw, sm
        rate[k] = 100 * nok[k] / n[k]
        if (kf[k] == "default") base[kt[k]] = k
    }
    # plot.tsv: for each (type, fault) its levels, after the default level
    # (the type's default block, if it ran); fifty.tsv: where the success
    # rate first falls under 50%, interpolated on the level's first number
    print "# type\tfault\tlevel\tsuccess_pct\ttrials" > plotf
    print "type\tfault\tunder_50_at\tbetween" > fiftyf
    for (i = 1; i <= nkeys; i++) {
        k = order[i]; t = kt[k]; f = kf[k]
        if (f == "default" || ((t, f) in seen)) continue
        seen[t, f] = 1
        m = 0
        if (t in base) { m++; px[m] = dflt(f); pl[m] = dflt(f) " (default)"; py[m] = rate[base[t]]; pn[m] = n[base[t]] }
        for (j = i; j <= nkeys; j++) {
            q = order[j]
            if (kt[q] != t || kf[q] != f) continue
            m++; px[m] = kl[q]; pl[m] = kl[q]; py[m] = rate[q]; pn[m] = n[q]
        }
        for (a = 1; a <= m; a++) printf "%s\t%s\t%s\t%.1f\t%d\n", t, f, pl[a], py[a], pn[a] > plotf
        # under_50_at: a level, "<LEVEL" (already below at the first
        # level), or ">LEVEL" (not below within the levels)
        at = ">" px[m]; btw = "-"
        for (a = 1; a <= m; a++) {
            if (py[a] >= 50) continue
            if (a == 1) { at = "<" px[a]; break }
            at = cross(px[a - 1], px[a], py[a - 1], py[a]); btw = pl[a - 1] " .. " pl[a]
            break
        }
        printf "%s\t%s\t%s\t%s\n", t, f, at, btw > fiftyf
    }
}
AWK
    if [ "$(wc -l <"$OUT/fifty.tsv")" -gt 1 ]; then
        echo
        echo "success falls under 50%:"
        tail -n +2 "$OUT/fifty.tsv" | awk -F'\t' '{
            w = $3 ~ /^</ ? "already at " substr($3, 2) : $3 ~ /^>/ ? "not up to " substr($3, 2) : "at about " $3 "  (between " $4 ")"
            printf "  %-8s %-13s %s\n", $1, $2, w }'
        if [ -x "$BIN/plotsweep" ]; then
            "$BIN/plotsweep" "$OUT/plot.tsv" -o "$OUT/sweep.png" && echo "sweep: plot in $OUT/sweep.png"
        else
            echo "sweep: no $BIN/plotsweep, no plot" >&2
        fi
    fi
    bad=$(awk -F'\t' '$5 == "error" { n++ } END { print n + 0 }' "$OUT/results.tsv")
    [ "$bad" -eq 0 ] || echo "sweep: $bad trial(s) without a report (botsim failed or never ran): see $OUT/logs/ and results.tsv"
    echo "sweep: tables in $OUT/summary.tsv (per condition) and $OUT/results.tsv (per trial)"
}

# ---- run ---------------------------------------------------------------------------

# Seconds now (to the ms where date knows %N), and the CPU seconds, user
# plus system, of every process this shell has waited for: the second line
# of the shell's own `times` (its children's, which hold theirs), so it is
# run here and not in a command substitution's subshell.
now_s() { date +%s.%N 2>/dev/null | awk '{ printf "%.3f", ($0 ~ /N/ ? int($0) : $0) }'; }
children_cpu() {
    times >"$OUT/times.txt"
    awk 'NR == 2 { n = 0; for (i = 1; i <= 2; i++) { split($i, p, "m"); sub(/s$/, "", p[2]); n += p[1] * 60 + p[2] } printf "%.3f", n }' "$OUT/times.txt"
    rm -f "$OUT/times.txt"
}

if [ "$MODE" = summarize ]; then
    summarize
    exit 0
fi

[ -x "$BIN/botsim" ] || die "no $BIN/botsim (build first: make, or give --bin)"
plan=$(plan_lines) || exit 2
for t in $(echo "$plan" | awk '{ print $1 }' | sort -u); do
    case $t in floors|floorsnav|floorsnavu|explores) continue ;; esac
    type_info "$t"
    [ -z "$CMDS" ] || [ -r "$CMDS" ] || die "trial type '$t' needs $CMDS, which does not exist yet"
done
mkdir -p "$OUT/reports" "$OUT/logs" || die "cannot create $OUT"
echo "$plan" | expand >"$OUT/trials.tsv.new" || exit 2
# floors too large for the default graph pool run the AI built with a larger one
if cut -f1 "$OUT/trials.tsv.new" | sort -u | while read -r t; do type_info "$t"; [ -n "$TAI" ] && echo x; done | grep -q x; then
    make -s -C "$ROOT" BUILD=build/large OPT="-O2 -g -DAI_POOL=$LARGE_POOL" "${LARGE_AI#"$ROOT"/}" >&2 ||
        die "cannot build the large-pool AI ($LARGE_AI)"
fi
mv "$OUT/trials.tsv.new" "$OUT/trials.tsv"
total=$(wc -l <"$OUT/trials.tsv")

if [ "$MODE" = emit ]; then
    while IFS="$(printf '\t')" read -r t f l s; do trial_cmd "$t" "$f" "$l" "$s"; done <"$OUT/trials.tsv"
    echo "sweep: $total trial command lines; afterwards: sh $PROG --summarize --out $OUT" >&2
    exit 0
fi

[ "$RESUME" -eq 1 ] || rm -f "$OUT"/reports/*.json "$OUT"/logs/*.err
rm -f "$OUT/done.log"
: >"$OUT/done.log"
todo="$OUT/todo.tsv"
while IFS="$(printf '\t')" read -r t f l s; do
    [ -s "$OUT/reports/$t+$f+$l+$s.json" ] || printf '%s %s %s %s\n' "$t" "$f" "$l" "$s"
done <"$OUT/trials.tsv" >"$todo"
ntodo=$(wc -l <"$todo")
[ "$QUIET" -eq 1 ] || echo "sweep: $ntodo of $total trials to run, $JOBS at a time, into $OUT"
start=$(date +%s)
start_wall=$(now_s)
children_cpu >"$OUT/cpu0.txt"
# progress on a terminal, from the trials' lines in done.log
progress() {
    while :; do
        d=$(wc -l <"$OUT/done.log")
        e=$(( $(date +%s) - start ))
        eta=$([ "$d" -gt 0 ] && echo "$(( e * (ntodo - d) / d )) s" || echo "?")
        printf '\rsweep: %d/%d trials done, %d failed to run, %d s, about %s to go   ' "$d" "$ntodo" \
            "$(awk '$2 != 0' "$OUT/done.log" | wc -l)" "$e" "$eta" >&2
        sleep 1
    done
}
ppid_=""
if [ "$QUIET" -eq 0 ] && [ -t 2 ]; then
    progress &
    ppid_=$!
fi
trap '[ -z "$ppid_" ] || kill "$ppid_" 2>/dev/null; exit 130' INT TERM
xargs -P "$JOBS" -n 4 sh "$PROG" --one <"$todo"
trap - INT TERM
if [ -n "$ppid_" ]; then
    kill "$ppid_" 2>/dev/null
    wait "$ppid_" 2>/dev/null
    printf '\rsweep: %d/%d trials done%40s\n' "$(wc -l <"$OUT/done.log")" "$ntodo" "" >&2
fi
rm -f "$todo"
wall=$(awk -v a="$start_wall" -v b="$(now_s)" 'BEGIN { printf "%.1f", b - a }')
children_cpu >"$OUT/cpu1.txt"
cpu=$(awk 'NR == FNR { a = $1; next } { printf "%.1f", $1 - a }' "$OUT/cpu0.txt" "$OUT/cpu1.txt")
rm -f "$OUT/cpu0.txt" "$OUT/cpu1.txt"
summarize
echo "sweep: $ntodo trials in $wall s wall, $cpu s CPU ($JOBS at a time)"
