/*
 * render3d_plugin.c - the table of render3d.so (render3d_plugin.h), its
 * one exported name.
 */
#include "sim/draw/render3d_plugin.h"

const Render3dPlugin render3d_plugin = {
    .abi = RENDER3D_PLUGIN_ABI,
    .size = sizeof(Render3dPlugin),
    .png = render3d_png,
    .rgba = render3d_rgba,
};
