#!/bin/sh
# An AI learns the world only through robot_api.h: every #include in
# every file under src/ai/ (subdirectories too) must be robot_api.h or
# robot_ai.h, one of the AI's own headers (NAME.h, a file beside it in its
# folder; no path at all, so no ".." either), or one of the freestanding
# C headers below.  The AIs are src/ai itself and each example in
# src/ai/examples/NAME/ (a folder of its own, no deeper).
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
    src/ai/examples/*/*/*) bad "$f: an example AI is one folder, src/ai/examples/NAME/, with no subfolders" ;;
    src/ai/examples/*/*) ;;
    src/ai/*/*) bad "$f: src/ai has no subdirectories but examples/NAME/ (the checks and portcheck see src/ai/*.c only)" ;;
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
             [ -f "$(dirname "$f")/$h" ] && continue ;;
        esac
        bad "$f:${line%%:*}: an AI may not include '${h:-?}' (only robot_api.h, robot_ai.h, the AI's own NAME.h, freestanding C headers)"
    done
done < "$NAVBOT_TMP/files"
[ ! -e "$NAVBOT_TMP/bad" ] || exit 1
# the same, by the compiler: each AI's files alone beside include/
for dir in src/ai src/ai/examples/*; do
    [ -d "$dir" ] || continue
    copy="$NAVBOT_TMP/ai/$(echo "$dir" | tr / _)"
    mkdir -p "$copy"
    cp "$dir"/*.c "$copy/"
    for h in "$dir"/*.h; do [ -f "$h" ] && cp "$h" "$copy/"; done
    for f in "$dir"/*.c; do
        ${CC:-cc} -std=c99 -fsyntax-only -Iinclude "$copy/${f##*/}" 2> "$NAVBOT_TMP/cc.err" ||
            { cat "$NAVBOT_TMP/cc.err"; bad "$f: does not compile with only navbot's headers and the AI's own"; }
    done
done
[ ! -e "$NAVBOT_TMP/bad" ] || exit 1
echo "src/ai and its examples include only robot_api.h, robot_ai.h, their own headers and freestanding C headers"
