#!/bin/sh
# The AI learns the world only through robot_api.h: every #include under
# src/ai/ must be robot_api.h, one of the AI's own headers, or a C
# standard header.  Anything else fails `make test`.
set -eu
std=' assert.h complex.h ctype.h errno.h fenv.h float.h inttypes.h iso646.h limits.h locale.h math.h
      setjmp.h signal.h stdalign.h stdarg.h stdatomic.h stdbool.h stddef.h stdint.h stdio.h stdlib.h
      stdnoreturn.h string.h tgmath.h threads.h time.h uchar.h wchar.h wctype.h '
bad=0
for f in src/ai/*.c src/ai/*.h; do
    # every include line, also ones a macro or odd spacing might hide
    grep -n '^[[:space:]]*#[[:space:]]*include' "$f" | while IFS= read -r line; do
        h=$(echo "$line" | sed -n 's/.*include[[:space:]]*[<"]\([^>"]*\)[>"].*/\1/p')
        case $h in
        robot_api.h) continue ;;
        ai/*.h) [ -f "src/$h" ] && continue ;;
        *) case "$std" in *" $h "*) continue ;; esac ;;
        esac
        echo "$f:${line%%:*}: src/ai may not include '${h:-?}' (only robot_api.h, ai/*.h, C standard headers)"
        echo bad >>"$NAVBOT_TMP/bad"
    done
done
[ ! -e "$NAVBOT_TMP/bad" ] || exit 1
echo "src/ai includes only robot_api.h, its own headers and the C standard headers"
