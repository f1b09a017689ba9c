#!/bin/sh
# portcheck.sh OBJ... - inspect the avr-gcc objects of the portable code.
# Fails when an object calls a floating-point helper, the allocator or
# stdio; prints code and static data sizes per directory.
fail=0
for o in "$@"; do
    bad=$(avr-nm -u "$o" | awk '{print $2}' |
          grep -E '^(__(add|sub|mul|div|neg|cmp|un|eq|ne|lt|le|gt|ge)sf[0-9]|__fix|__float|malloc$|calloc$|realloc$|free$|printf$|fprintf$|sprintf$|snprintf$|puts$|fopen$|fwrite$)' )
    if [ -n "$bad" ]; then
        echo "portcheck: $o uses:" $bad >&2
        fail=1
    fi
done
for dir in src/ai src/api src/os; do
    objs=$(printf '%s\n' "$@" | grep "/$dir/")
    [ -n "$objs" ] || continue
    avr-size -t $objs | awk -v d="$dir" 'END { printf "portcheck: %-8s text %6d B  data %5d B  bss %6d B\n", d, $1, $2, $3 }'
done
[ "$fail" -eq 0 ] && echo "portcheck: passed (avr-gcc, 16-bit int, no float, no malloc, no stdio)"
exit $fail
