/*
 * render3d_plugin.h - render3d.h's two functions as the table the 3D
 * plugin (render3d.so) exports, so that OSMesa (and LLVM behind its
 * llvmpipe) is loaded only by a run that asks for a 3D frame.  As
 * draw_plugin.h: the loader checks the ABI number and the table's size.
 */
#ifndef RENDER3D_PLUGIN_H
#define RENDER3D_PLUGIN_H

#include "sim/draw/render3d.h"

#define RENDER3D_PLUGIN_ABI 1u

typedef struct Render3dPlugin {
    uint32_t abi;  /* RENDER3D_PLUGIN_ABI */
    uint32_t size; /* sizeof (Render3dPlugin) */
    int (*png)(const Render3dScene *sc, int width, int height, const char *path, char *err, size_t errlen);
    int (*rgba)(const Render3dScene *sc, int width, int height, uint8_t *rgba, char *err, size_t errlen);
} Render3dPlugin;

extern const Render3dPlugin render3d_plugin;

#endif
