#!/bin/sh
# install.sh - navbot installed, and an AI of one's own built against the
# installation from a folder outside the source tree, as docs/your-ai.md
# tells a newcomer: `make install` into a temporary prefix; an example AI
# copied out, built with `pkg-config --cflags navbot`, run by the installed
# botsim (which finds its robot model and built-in AIs by itself) on an
# installed map, directly and on the simulated C167 (--firmware): no
# collision, and the two bodies travel alike (within 10%) over the same
# two simulated minutes; the same source run as --ai FILE.c too; the
# installed botsim draws a frame and a 3D frame through its installed
# plugins (PREFIX/lib/navbot/*.so); then `make uninstall` leaves nothing
# of navbot behind.
#
# It installs the plain build, so it runs in the plain pass of make test
# only (the sanitizer pass says so and passes).
set -eu
T=$NAVBOT_TMP
fail() { echo "FAIL: $*" >&2; exit 1; }
case $NAVBOT_BIN in */san/*) echo "install: the plain pass installs and checks the plain build"; exit 0 ;; esac
P=$T/prefix
mk() { MAKEFLAGS= MAKELEVEL= make -s --no-print-directory "$@"; }
mk install PREFIX=$P > $T/install.out 2>&1 || { cat $T/install.out; fail "make install"; }
for f in bin/botsim bin/botmon bin/mapedit include/navbot/robot_api.h include/navbot/robot_ai.h \
         lib/navbot/ai/topo.so lib/navbot/ai/wallfollow.so lib/pkgconfig/navbot.pc \
         lib/navbot/draw.so lib/navbot/render3d.so lib/navbot/video.so lib/navbot/view.so \
         share/navbot/maps/robot.map share/navbot/maps/beam.map share/navbot/maps/vansco.map \
         share/navbot/examples/wallfollow/wallfollow.c; do
    [ -f $P/$f ] || fail "make install did not install $f"
done

# a newcomer's folder, nowhere near the source tree, and a PATH without it
W=$T/work
mkdir -p $W
cp $P/share/navbot/examples/wallfollow/wallfollow.c $W/myai.c
cd $W
export PKG_CONFIG_PATH=$P/lib/pkgconfig NAVBOT_CACHE=$W/cache
PATH=$P/bin:/usr/bin:/bin
cflags=$(pkg-config --cflags navbot) || fail "pkg-config does not know navbot"
${CC:-cc} -std=c99 -Wall -Wextra -Werror -shared -fPIC $cflags myai.c -o myai.so || fail "the example did not build"
MAP=$P/share/navbot/maps/floors/lring.map
botsim $MAP --ai ./myai.so --until 120 --quiet --report direct.json || fail "installed botsim, --ai ./myai.so"
botsim $MAP --ai ./myai.so --firmware --until 120 --quiet --report fw.json || fail "... --firmware"
botsim $MAP --ai ./myai.c --until 120 --quiet --report src.json || fail "... --ai ./myai.c"
botsim $P/share/navbot/maps/loop.map --until 60 --quiet --report topo.json || fail "the built-in topo AI, installed"
botsim $P/share/navbot/maps/loop.map --until 2 --quiet --frames fr --3d || fail "the installed botsim's frames (its plugins)"
[ -s fr/frame00000.png ] && [ -s fr/frame00000-3d.png ] || fail "no frames from the installed plugins: $(ls fr)"
field() { sed -n "s/.*\"$2\": \\([-0-9.]*\\).*/\\1/p" "$1" | head -1; }
for r in direct fw src; do
    [ "$(field $r.json collisions)" = 0 ] || fail "$r: the AI collided"
done
d1=$(field direct.json distance_cm)
d2=$(field fw.json distance_cm)
awk -v a="$d1" -v b="$d2" 'BEGIN { exit !(a > 1000 && b > 0.9 * a && b < 1.1 * a) }' ||
    fail "$d1 cm direct against $d2 cm on the firmware"
grep -q '"kind": "object"' direct.json || fail "the report does not name the object"
grep -q "\"path\": \"$W/myai.so\"" direct.json || fail "the report does not give the object's path"
grep -q '"kind": "source"' src.json || fail "the report does not name the source"
grep -q '"ai": "topo"' topo.json || fail "the installed topo AI did not run"
echo "install: an AI built outside the tree ran $d1 cm direct and $d2 cm on the firmware, no collision"

cd "$NAVBOT_ROOT"
mk uninstall PREFIX=$P > $T/uninstall.out 2>&1 || { cat $T/uninstall.out; fail "make uninstall"; }
left=$(find $P -type f | head -5)
[ -z "$left" ] || fail "make uninstall left: $left"
[ ! -e $P/share/navbot ] && [ ! -e $P/include/navbot ] && [ ! -e $P/lib/navbot ] || fail "navbot's folders are left"
echo "install: make uninstall removed everything"
