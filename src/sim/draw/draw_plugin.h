/*
 * draw_plugin.h - draw.h's functions as one table: what the draw plugin
 * (draw.so) exports, so that a program can load cairo only when it draws.
 *
 * botsim links no drawing code: a run asked for a frame, a picture or a
 * video loads draw.so (src/sim/run/plugin.h) and calls through the table
 * below, whose entries are exactly draw.h's functions.  mapedit and botmon,
 * which always draw, link libdraw and call draw.h directly.  The table's
 * first two fields let the loader refuse a plugin of another build (a
 * different ABI number or table size) instead of calling into it.
 */
#ifndef DRAW_PLUGIN_H
#define DRAW_PLUGIN_H

#include "sim/draw/draw.h"

#define DRAW_PLUGIN_ABI 2u

typedef struct DrawPlugin {
    uint32_t abi;  /* DRAW_PLUGIN_ABI */
    uint32_t size; /* sizeof (DrawPlugin) */
    DrawView (*view_fit)(const MapWorld *w, double scale, double margin_cm);
    Draw *(*begin)(const char *path, DrawView view, char *err, size_t errlen);
    int (*check)(const char *path, DrawView view, char *err, size_t errlen);
    Draw *(*begin_into)(OutFile *out, const char *name, DrawView view, char *err, size_t errlen);
    Draw *(*begin_image)(DrawView view, char *err, size_t errlen);
    const uint8_t *(*pixels)(Draw *d, int *stride);
    int (*end)(Draw *d, char *err, size_t errlen);
    void (*abort)(Draw *d);
    void (*grid)(Draw *d, double step_cm);
    void (*world)(Draw *d, const MapWorld *w);
    void (*robot)(Draw *d, const MapWorld *model, double x, double y, double heading, uint32_t color);
    void (*segment)(Draw *d, double x1, double y1, double x2, double y2, uint32_t color, double width_px);
    void (*dot)(Draw *d, double x, double y, double radius_px, uint32_t color);
    void (*polygon)(Draw *d, const double *xy, size_t npts, uint32_t color, double alpha);
    void (*polyline)(Draw *d, const double *xy, size_t npts, uint32_t color, double width_px);
    void (*graph)(Draw *d, const RobotNode *nodes, size_t n, DrawFrame frame, bool labels);
    void (*text)(Draw *d, double px, double py, double size, const char *text);
    void (*size_of)(const Draw *d, int *w, int *h);
    void (*lcd)(Draw *d, const uint8_t *fb, int px, int py, int scale);
    int (*lcd_png)(const char *path, const uint8_t *fb, int scale, char *err, size_t errlen);
    int (*lcd_png_into)(OutFile *out, const uint8_t *fb, int scale, char *err, size_t errlen);
    DrawLayer *(*layer_save)(Draw *d);
    int (*layer_restore)(Draw *d, const DrawLayer *l);
    void (*layer_free)(DrawLayer *l);
    DrawPngCache *(*png_cache_new)(void);
    void (*png_cache_free)(DrawPngCache *c);
    void (*png_bands)(Draw *d, DrawPngCache *c);
} DrawPlugin;

/* The table, in draw.so (and in libdraw, for programs that link it). */
extern const DrawPlugin draw_plugin;

#endif
