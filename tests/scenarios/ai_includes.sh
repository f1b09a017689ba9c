#!/bin/sh
# The AI learns the world only through robot_api.h: every #include in
# every file under src/ai/ (subdirectories too) must be robot_api.h, one
# of the AI's own headers (NAME.h, a file beside it in src/ai; no path at
# all, so no ".." either), or one of the freestanding C headers below.
# Anything else - and any file that is not C source or header - fails
# `make test`.  Then src/ai is compiled as a copy of src/ai alone, with only include/ and the system's headers on
# the include path (not src/), so that no include can reach the simulator
# or the firmware however it is written.
set -eu
# the headers a freestanding embedded build can count on and the AI uses
std=' assert.h limits.h stdbool.h stddef.h stdint.h string.h '
bad() { echo "$*"; echo bad >>"$NAVBOT_TMP/bad"; }
rm -f "$NAVBOT_TMP/bad"
find src/ai -type f | sort > "$NAVBOT_TMP/files"
while IFS= read -r f; do
    case $f in
    src/ai/*/*) bad "$f: src/ai has no subdirectories (the checks and portcheck see src/ai/*.c only)" ;;
    *.c|*.h) ;;
    *) bad "$f: not a C source or header" ;;
    esac
done < "$NAVBOT_TMP/files"
while IFS= read -r f; do
    case $f in *.c|*.h) ;; *) continue ;; esac
    # every include line, also ones odd spacing might hide
    grep -n '^[[:space:]]*#[[:space:]]*include' "$f" | while IFS= read -r line; do
        h=$(echo "$line" | sed -n 's/.*include[[:space:]]*[<"]\([^>"]*\)[>"].*/\1/p')
        case $h in
        robot_api.h|robot_ai.h) continue ;;
        */*) ;;
        *.h) case "$std" in *" $h "*) continue ;; esac
             [ -f "src/ai/$h" ] && continue ;;
        esac
        bad "$f:${line%%:*}: src/ai may not include '${h:-?}' (only robot_api.h, the AI's own NAME.h, freestanding C headers)"
    done
done < "$NAVBOT_TMP/files"
[ ! -e "$NAVBOT_TMP/bad" ] || exit 1
# the same, by the compiler: the AI's headers alone beside include/
mkdir -p "$NAVBOT_TMP/ai"
cp src/ai/*.c src/ai/*.h "$NAVBOT_TMP/ai/"
for f in src/ai/*.c; do
    ${CC:-cc} -std=c99 -fsyntax-only -Iinclude "$NAVBOT_TMP/ai/${f##*/}" 2> "$NAVBOT_TMP/cc.err" ||
        { cat "$NAVBOT_TMP/cc.err"; bad "$f: does not compile with only robot_api.h and the AI's headers"; }
done
[ ! -e "$NAVBOT_TMP/bad" ] || exit 1
echo "src/ai includes only robot_api.h, its own headers and freestanding C headers"
