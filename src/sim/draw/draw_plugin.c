/*
 * draw_plugin.c - the table of draw.so (draw_plugin.h): draw.h's
 * functions, entry for entry.  It is the one name the plugin exports
 * (the Makefile's version script), so nothing else of cairo's or of the
 * drawing code can clash with the program that loads it.
 */
#include "sim/draw/draw_plugin.h"

const DrawPlugin draw_plugin = {
    .abi = DRAW_PLUGIN_ABI,
    .size = sizeof(DrawPlugin),
    .view_fit = draw_view_fit,
    .begin = draw_begin,
    .check = draw_check,
    .begin_into = draw_begin_into,
    .begin_image = draw_begin_image,
    .pixels = draw_pixels,
    .end = draw_end,
    .abort = draw_abort,
    .grid = draw_grid,
    .world = draw_world,
    .robot = draw_robot,
    .segment = draw_segment,
    .dot = draw_dot,
    .polygon = draw_polygon,
    .polyline = draw_polyline,
    .graph = draw_graph,
    .text = draw_text,
    .size_of = draw_size,
    .lcd = draw_lcd,
    .lcd_png = draw_lcd_png,
    .lcd_png_into = draw_lcd_png_into,
    .layer_save = draw_layer_save,
    .layer_restore = draw_layer_restore,
    .layer_free = draw_layer_free,
    .png_cache_new = draw_png_cache_new,
    .png_cache_free = draw_png_cache_free,
    .png_bands = draw_png_bands,
};
