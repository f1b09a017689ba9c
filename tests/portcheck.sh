#!/bin/sh
# portcheck.sh --ai DIR OBJ... --body OBJ... - inspect the avr-gcc objects
# of what goes on the robot: an AI (from DIR) and the body under it (the
# shared portable code and the firmware).
#
# Fails when an object calls a floating-point helper, the allocator or
# stdio, or when the AI's objects do not define the robot_ai table
# (robot_ai.h); prints code and static data sizes: the AI's, then the
# body's per directory.  avr-gcc has 16-bit int like the C167, so what
# compiled without a warning here makes no int-size assumption.
fail=0
ai_dir=""
ai_objs=""
body_objs=""
group=""
while [ $# -gt 0 ]; do
    case $1 in
    --ai) group=ai; ai_dir=$2; shift ;;
    --body) group=body ;;
    *) if [ "$group" = ai ]; then ai_objs="$ai_objs $1"; else body_objs="$body_objs $1"; fi ;;
    esac
    shift
done
for o in $ai_objs $body_objs; do
    bad=$(avr-nm -u "$o" | awk '{print $2}' |
          grep -E '^(__(add|sub|mul|div|neg|cmp|un|eq|ne|lt|le|gt|ge)sf[0-9]|__fix|__float|malloc$|calloc$|realloc$|free$|printf$|fprintf$|sprintf$|snprintf$|puts$|fopen$|fwrite$)' )
    if [ -n "$bad" ]; then
        echo "portcheck: $o uses:" $bad >&2
        fail=1
    fi
done
size() { # LABEL OBJ...
    label=$1
    shift
    [ $# -gt 0 ] || return 0
    avr-size -t "$@" | awk -v d="$label" 'END { printf "portcheck: %-10s text %6d B  data %5d B  bss %6d B\n", d, $1, $2, $3 }'
}
if [ -z "$ai_objs" ]; then
    echo "portcheck: $ai_dir: no C sources for the AI" >&2
    fail=1
elif ! avr-nm -g --defined-only $ai_objs | awk '$3 == "robot_ai" { f = 1 } END { exit !f }'; then
    echo "portcheck: $ai_dir: no robot_ai table (define it with ROBOT_AI(...), robot_ai.h)" >&2
    fail=1
fi
size "AI $ai_dir" $ai_objs
for dir in src/api src/os; do
    size "$dir" $(printf '%s\n' $body_objs | grep "/$dir/")
done
[ "$fail" -eq 0 ] && echo "portcheck: passed (avr-gcc, 16-bit int, no float, no malloc, no stdio)"
exit $fail
