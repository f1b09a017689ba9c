#!/bin/sh
# botsim_plugins.sh - botsim's heavy libraries are plugins (docs/build.md,
# "Plugins"; src/sim/run/plugin.h): botsim itself links neither cairo nor
# OSMesa nor FFmpeg's libraries nor libmicrohttpd; a run that draws and
# serves nothing loads no plugin,
# so it runs with the plugin folder empty; a run asked for a picture, a
# 3D frame or a video whose plugin cannot load is refused before it
# starts (exit 2, nothing written; --serve likewise) with one line naming the plugin and
# why: the file missing, a library it needs missing (by that library's
# name), or a plugin of another build.  NAVBOT_PLUGIN_DIR points the
# lookup at a folder made here.
set -u
T=${NAVBOT_TMP:-$(mktemp -d)}
fail() { echo "botsim_plugins: FAIL: $*"; exit 1; }
BOTSIM=$(command -v botsim) || fail "no botsim on PATH"
CC=${CC:-cc}

# 1. what botsim links
needed=$(readelf -d "$BOTSIM" | sed -n 's/.*Shared library: \[\(.*\)\]/\1/p' | tr '\n' ' ')
for lib in libcairo libOSMesa libavcodec libavformat libswscale libavutil libmicrohttpd; do
    case " $needed" in *" $lib"*) fail "botsim links $lib: $needed" ;; esac
done
echo "botsim_plugins: botsim needs only: $needed"

# 2. a run that draws nothing needs no plugin
mkdir -p $T/empty
NAVBOT_PLUGIN_DIR=$T/empty botsim maps/loop.map --until 5 --quiet --report $T/r.json --graph $T/g.txt ||
    fail "a run without pictures wants a plugin"
[ -s $T/r.json ] || fail "no report"

# refused DIR WHAT OPTIONS...: exit 2, one line naming WHAT, nothing written
refused() {
    dir=$1 what=$2
    shift 2
    rm -rf $T/out
    NAVBOT_PLUGIN_DIR=$dir botsim maps/loop.map --until 5 --quiet --report $T/out/r.json "$@" 2>$T/err.txt
    rc=$?
    [ $rc -eq 2 ] || fail "'$*' with plugins from $dir: exit $rc, not 2: $(cat $T/err.txt)"
    [ "$(wc -l <$T/err.txt)" -eq 1 ] || fail "'$*': not one line: $(cat $T/err.txt)"
    grep -q "$what" $T/err.txt || fail "'$*': the message does not say '$what': $(cat $T/err.txt)"
    [ ! -e $T/out/r.json ] && [ ! -e $T/out/p.png ] && [ ! -e $T/out/v.mp4 ] || fail "'$*': a refused run wrote: $(ls $T/out)"
    echo "botsim_plugins: refused: $(cat $T/err.txt)"
}
mkdir -p $T/out
refused $T/empty "draw.so (2D frames and pictures): cannot load: $T/empty/draw.so: cannot open" --graph-png $T/out/p.png
refused $T/empty "draw.so" --frames $T/out/f
refused $T/empty "video.so (--video): cannot load" --video $T/out/v.mp4
refused $T/empty "view.so (--serve): cannot load" --serve 0

# 3. a plugin whose library is missing: the message names the library
mkdir -p $T/gone $T/lib
echo 'int navbot_gone(void) { return 1; }' >$T/gone.c
echo 'int navbot_gone(void); int draw_plugin[2]; int call(void) { return navbot_gone(); }' >$T/p.c
$CC -shared -fPIC $T/gone.c -o $T/lib/libnavbot_gone.so || fail "cannot build the helper library"
for p in draw render3d video; do
    sed "s/draw_plugin/${p}_plugin/" $T/p.c >$T/$p.c
    $CC -shared -fPIC $T/$p.c -L$T/lib -lnavbot_gone -o $T/gone/$p.so || fail "cannot build a plugin that needs it"
done
rm $T/lib/libnavbot_gone.so
refused $T/gone "draw.so (2D frames and pictures): cannot load: libnavbot_gone.so: cannot open shared object file" --graph-png $T/out/p.png

# 4. 3D frames want render3d.so too: the real draw.so, no render3d.so
mkdir -p $T/no3d
cp "$(dirname "$BOTSIM")/../lib/navbot/draw.so" $T/no3d/ || fail "no draw.so beside botsim"
refused $T/no3d "render3d.so (3D frames): cannot load" --frames $T/out/f --3d
NAVBOT_PLUGIN_DIR=$T/no3d botsim maps/loop.map --until 2 --quiet --frames $T/fr ||
    fail "2D frames with draw.so alone"
[ -s $T/fr/frame00000.png ] || fail "no 2D frame"

# 5. a plugin of another build is refused, not called
mkdir -p $T/old
echo 'const unsigned draw_plugin[2] = { 999, 8 };' >$T/old.c
$CC -shared -fPIC $T/old.c -o $T/old/draw.so || fail "cannot build an old plugin"
refused $T/old "draw.so (2D frames and pictures): $T/old/draw.so: of another build (plugin ABI 999" --graph-png $T/out/p.png
echo "botsim_plugins: the plugins load only when asked for, and say why when they cannot"
