#!/bin/sh
# run.sh - the test runner behind `make test`.
#
# Arguments are cmocka suite binaries and scenario scripts (*.sh).  Each
# suite's cases are counted from cmocka's own summary; each scenario script
# is one test that passes when it exits 0.  Scenario scripts run with
# NAVBOT_BIN on PATH, in a fresh scratch directory ($NAVBOT_TMP), from the
# repository root.  Two options may come between tests: `--tag T` starts a
# new pass whose tests' names are prefixed with T (the sanitizer pass of
# `make test` is tagged "san:"), `--bin DIR` makes DIR the NAVBOT_BIN of
# the scenarios after it.  The passes run side by side (the first one's
# output appears as it goes, the others' after it); the last line is
# always "N passed, N failed" over all of them, and the exit status is
# non-zero when anything failed.
#
# Sanitizer reports: the runtimes write them to files in a scratch
# directory of the pass (log_path), not to the test's output, so that a
# report from a program a scenario runs quietly is still seen.  A test
# after which any report file exists fails, whatever its exit status, and
# the reports are shown.
root=$(pwd)
scratch=$(mktemp -d "${TMPDIR:-/tmp}/navbot-test.XXXXXX")
trap 'rm -rf "$scratch"' EXIT INT TERM
base_path=$PATH
bin0=$NAVBOT_BIN

# Fail the test just run if a sanitizer wrote a report; print and clear them.
san_reports() {
    set -- "$sanlog"/report*
    [ -e "$1" ] || return 1
    echo "[ FAIL ] $name: sanitizer report(s):"
    for f in "$@"; do sed -e '/^Shadow bytes around/,/ABORTING/d' -e 's/^/    /' "$f" | head -60; rm -f "$f"; done
    return 0
}

# run_pass P ARGS...: run the tests of pass P (1 = before the first --tag)
# and write "passed failed failures..." to $scratch/count.P.
run_pass() {
    pass=$1
    shift
    passed=0
    failed=0
    failures=""
    tag=""
    p=1
    NAVBOT_BIN=$bin0
    PATH="$NAVBOT_BIN:$base_path"
    export PATH NAVBOT_BIN
    sanlog="$scratch/sanitizer.$pass"
    mkdir -p "$sanlog"
    ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}log_path=$sanlog/report"
    UBSAN_OPTIONS="${UBSAN_OPTIONS:+$UBSAN_OPTIONS:}halt_on_error=1:print_stacktrace=1:log_path=$sanlog/report"
    LSAN_OPTIONS="${LSAN_OPTIONS:+$LSAN_OPTIONS:}print_suppressions=0"
    export ASAN_OPTIONS UBSAN_OPTIONS LSAN_OPTIONS
    while [ $# -gt 0 ]; do
        t=$1
        shift
        case "$t" in
        --tag) tag=$1; p=$((p + 1)); shift; continue ;;
        --bin) NAVBOT_BIN=$1; PATH="$NAVBOT_BIN:$base_path"; shift; continue ;;
        esac
        [ "$p" -eq "$pass" ] || continue
        name=$tag$(basename "$t")
        case "$t" in
        *.sh)
            dir="$scratch/$name"
            mkdir -p "$dir"
            start=$(date +%s)
            NAVBOT_TMP="$dir" NAVBOT_ROOT="$root" timeout 900 sh "$t" >"$dir.log" 2>&1
            rc=$?
            san_reports && rc=1
            if [ "$rc" -eq 0 ]; then
                passed=$((passed + 1))
                echo "[ PASS ] scenario $name ($(( $(date +%s) - start ))s)"
            else
                failed=$((failed + 1))
                failures="$failures $name"
                echo "[ FAIL ] scenario $name ($(( $(date +%s) - start ))s); its output:"
                sed 's/^/    /' "$dir.log" | tail -40
            fi
            ;;
        *)
            out="$scratch/$name.out"
            timeout 900 "$t" >"$out" 2>&1
            rc=$?
            cat "$out"
            san_reports && [ "$rc" -eq 0 ] && rc=1
            ran=$(sed -n 's/.*\[==========\] .*\b\([0-9][0-9]*\) test(s) run\..*/\1/p' "$out" | tail -1)
            [ -n "$ran" ] || ran=$(sed -n 's/.*\[==========\] Running \([0-9][0-9]*\) test(s)\..*/\1/p' "$out" | tail -1)
            [ -n "$ran" ] || ran=1
            if [ "$rc" -eq 0 ]; then
                passed=$((passed + ran))
            else
                bad=$(sed -n 's/^ *\([0-9][0-9]*\) FAILED TEST(S).*/\1/p' "$out" | tail -1)
                [ -n "$bad" ] || bad=$ran
                failed=$((failed + bad))
                passed=$((passed + ran - bad))
                failures="$failures $name"
                [ "$rc" -gt 128 ] && echo "[ FAIL ] $name died with signal $((rc - 128))"
            fi
            ;;
        esac
    done
    echo "$passed $failed$failures" >"$scratch/count.$pass"
}

passes=1
for a in "$@"; do [ "$a" = --tag ] && passes=$((passes + 1)); done
p=2
while [ "$p" -le "$passes" ]; do
    (run_pass "$p" "$@") >"$scratch/out.$p" 2>&1 &
    p=$((p + 1))
done
(run_pass 1 "$@")
wait
p=2
while [ "$p" -le "$passes" ]; do
    cat "$scratch/out.$p"
    p=$((p + 1))
done

passed=0
failed=0
failures=""
p=1
while [ "$p" -le "$passes" ]; do
    if read -r np nf rest <"$scratch/count.$p"; then
        passed=$((passed + np))
        failed=$((failed + nf))
        failures="$failures${rest:+ $rest}"
    else
        failed=$((failed + 1))
        failures="$failures pass$p(runner)"
    fi
    p=$((p + 1))
done
[ -z "$failures" ] || echo "failing:$failures"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
