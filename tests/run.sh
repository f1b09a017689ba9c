#!/bin/sh
# run.sh - the test runner behind `make test`.
#
# Arguments are cmocka suite binaries and scenario scripts (*.sh).  Each
# suite's cases are counted from cmocka's own summary; each scenario script
# is one test that passes when it exits 0.  Scenario scripts run with
# NAVBOT_BIN on PATH, in a fresh scratch directory ($NAVBOT_TMP), from the
# repository root.  The last line is always "N passed, N failed", and the
# exit status is non-zero when anything failed.  Cases a suite skips (a
# known bug waiting for its fix) count as neither; a line before the last
# says how many there were.
passed=0
failed=0
skipped=0
failures=""
root=$(pwd)
scratch=$(mktemp -d "${TMPDIR:-/tmp}/navbot-test.XXXXXX")
trap 'rm -rf "$scratch"' EXIT INT TERM
PATH="$NAVBOT_BIN:$PATH"
export PATH NAVBOT_BIN

for t in "$@"; do
    name=$(basename "$t")
    case "$t" in
    *.sh)
        dir="$scratch/$name"
        mkdir -p "$dir"
        start=$(date +%s)
        if NAVBOT_TMP="$dir" NAVBOT_ROOT="$root" timeout 900 sh "$t" >"$dir.log" 2>&1; then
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
        ran=$(sed -n 's/.*\[==========\] .*\b\([0-9][0-9]*\) test(s) run\..*/\1/p' "$out" | tail -1)
        [ -n "$ran" ] || ran=$(sed -n 's/.*\[==========\] Running \([0-9][0-9]*\) test(s)\..*/\1/p' "$out" | tail -1)
        [ -n "$ran" ] || ran=1
        skip=$(sed -n 's/^ *\([0-9][0-9]*\) SKIPPED TEST(S).*/\1/p' "$out" | tail -1)
        [ -n "$skip" ] || skip=0
        skipped=$((skipped + skip))
        ran=$((ran - skip))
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

[ -z "$failures" ] || echo "failing:$failures"
[ "$skipped" -eq 0 ] || echo "$skipped skipped (known bugs: see the skipped cases' comments)"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
