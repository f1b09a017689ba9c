/*
 * plugin.h - the heavy libraries a run loads only when it is asked for
 * what they make (docs/build.md, "Plugins").
 *
 *   draw.so      2D frames, the graph picture, the LCD picture   cairo
 *   render3d.so  3D frames                                       OSMesa (LLVM), cairo
 *   video.so     --video                                         FFmpeg's libraries
 *   view.so      --serve (the live view)                         libmicrohttpd, GnuTLS
 *
 * botsim links none of them: loading and relocating them cost some 70 ms
 * of CPU at every start, far more than a short run (a sweep's trial, a
 * test) spends simulating.  A plugin is found as NAME.so in the folder
 * $NAVBOT_PLUGIN_DIR names, else in lib/navbot beside the program's bin/
 * (build/bin/botsim: build/lib/navbot/; PREFIX/bin/botsim:
 * PREFIX/lib/navbot/, beside the built-in AIs' ai/), loaded once with
 * dlopen and kept until the process ends.  Its table (draw_plugin.h,
 * render3d_plugin.h, video_plugin.h) is its one exported name; what it
 * calls back into the program (the output writer, the map's bounds) the
 * program exports (the Makefile's plugin_host.dynlist).
 *
 * A plugin that does not load is one line in err naming the plugin, what
 * it is for and dlopen's reason, which names the missing library when it
 * is a library the plugin needs that is missing:
 *   draw.so (2D frames and pictures): /usr/lib/navbot/draw.so: cannot
 *   load: libcairo.so.2: cannot open shared object file: ...
 * Callers ask before the run starts (session_create), so a run that
 * cannot draw what it was asked for never begins.
 */
#ifndef PLUGIN_H
#define PLUGIN_H

#include <stddef.h>

#include "sim/draw/draw_plugin.h"
#include "sim/draw/render3d_plugin.h"
#include "sim/video/video_plugin.h"
#include "tools/view/view_plugin.h"

#define PLUGIN_ENV "NAVBOT_PLUGIN_DIR"

/* Each: the table, loaded on the first call; NULL with one line in err. */
const DrawPlugin *plugin_draw(char *err, size_t errlen);
const Render3dPlugin *plugin_render3d(char *err, size_t errlen);
const VideoPlugin *plugin_video(char *err, size_t errlen);
const ViewPlugin *plugin_view(char *err, size_t errlen);

/* The folder plugins are looked for in.  0, or -1 if it cannot be told. */
int plugin_dir(char *out, size_t n);

#endif
