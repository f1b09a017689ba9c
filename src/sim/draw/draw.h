/*
 * draw.h - 2D pictures of worlds, robots and graphs (cairo).
 *
 * One renderer for every program that draws: mapedit render (the map and
 * the robot's placement), botsim's frames (plus rays, beam, trail and the
 * AI's graph) and the graph figures of botsim and botmon.  A Draw is a
 * canvas with a world-to-pixel view (y up, like the maps); PNG, SVG and PDF
 * are chosen by the output file's extension and written through the one
 * output writer (src/api/host/outfile.h): atomically for a file, straight
 * through for "-", a FIFO or a device.
 */
#ifndef DRAW_H
#define DRAW_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "api/host/outfile.h"
#include "sim/draw/draw_png.h"
#include "robot_api.h"
#include "sim/world/map.h"

typedef struct Draw Draw;

typedef struct DrawView {
    double x0, y0, x1, y1; /* world rectangle shown, cm */
    double scale;          /* pixels per metre */
} DrawView;

/* Where the robot's own frame (graph positions) sits in the world. */
typedef struct DrawFrame {
    double x, y, heading; /* cm, degrees */
} DrawFrame;

/* A view of the world's bounds with a margin (all of it if empty). */
DrawView draw_view_fit(const MapWorld *w, double scale, double margin_cm);

/* Start a picture to be saved at `path` (.png, .svg or .pdf).  Returns NULL
 * with a message if the extension is unknown or the image too large. */
Draw *draw_begin(const char *path, DrawView view, char *err, size_t errlen);

/* The checks of draw_begin alone (type and size), nothing created: an
 * output can be refused before a run, and drawn after it. */
int draw_check(const char *path, DrawView view, char *err, size_t errlen);

/* Draw into an output the caller opened and commits (with others, in one
 * outfile_commit); `name` gives the type.  draw_end then writes the
 * picture into it but does not commit it; on a failure the caller
 * discards it. */
Draw *draw_begin_into(OutFile *out, const char *name, DrawView view, char *err, size_t errlen);

/* A picture in memory only (the frames of a video): draw into it, read
 * its pixels with draw_pixels, free it with draw_abort. */
Draw *draw_begin_image(DrawView view, char *err, size_t errlen);
/* The pixels of a picture from draw_begin_image: 32-bit words in cairo's
 * native ARGB order (B, G, R, A bytes on a little-endian machine), `stride`
 * bytes a row, draw_size's width and height. */
const uint8_t *draw_pixels(Draw *d, int *stride);

/* Finish: write the picture (and, after draw_begin, commit the file) and
 * free the canvas.  Returns 0, or -1 with a message; after draw_begin
 * nothing is left behind on failure. */
int draw_end(Draw *d, char *err, size_t errlen);

/* Free without writing. */
void draw_abort(Draw *d);

/* A picture's pixels kept to start others of the same size with: a run's
 * frames all begin with the same world, which is drawn once, kept, and
 * copied into each frame (the same pixels as drawing it again).  save:
 * NULL if the picture is not an image (SVG, PDF) or there is no memory
 * (the caller then draws as before); restore: -1 if the sizes differ. */
typedef struct DrawLayer DrawLayer;
DrawLayer *draw_layer_save(Draw *d);
int draw_layer_restore(Draw *d, const DrawLayer *l);
void draw_layer_free(DrawLayer *l);

/* A run's frames, written one after another at one size, differ in a few
 * rows: with a cache (draw_png.h: draw_png_cache_new, one for the run),
 * draw_end compresses only the bands of rows that changed since the
 * picture written before through it (the same file either way).  For a
 * PNG only; c may be NULL (the default: everything compressed). */
void draw_png_bands(Draw *d, DrawPngCache *c);

void draw_grid(Draw *d, double step_cm);
void draw_world(Draw *d, const MapWorld *w);

/* The robot model's geometry (its map's segments) at a pose. */
void draw_robot(Draw *d, const MapWorld *model, double x, double y, double heading, uint32_t color);
/* A placement marker (circle and heading arrow) for when there is no model. */
void draw_pose(Draw *d, double x, double y, double heading, uint32_t color);

void draw_segment(Draw *d, double x1, double y1, double x2, double y2, uint32_t color, double width_px);
void draw_dot(Draw *d, double x, double y, double radius_px, uint32_t color);
void draw_polygon(Draw *d, const double *xy, size_t npts, uint32_t color, double alpha);
void draw_polyline(Draw *d, const double *xy, size_t npts, uint32_t color, double width_px);

/* The AI's graph in the thesis's symbols: decision node a square,
 * landmark a circle with its arrow, unknown node a triangle, an unexplored
 * hallway a long arrow; links as lines.  `frame` puts the robot frame into
 * the world; labels the node ids when `labels`. */
void draw_graph(Draw *d, const RobotNode *nodes, size_t n, DrawFrame frame, bool labels);

/* Text at a pixel position from the top left. */
void draw_text(Draw *d, double px, double py, double size, const char *text);

/* Size in pixels (for frame layout). */
void draw_size(const Draw *d, int *w, int *h);

/* The robot's 128x64 LCD (os_lcd.h's layout: 8 pages of 128 bytes, bit 0
 * of fb[page * 128 + x] is pixel (x, 8 * page)), drawn pixel-exact: each
 * LCD pixel a `scale` x `scale` square, dark pixels on the green-grey
 * panel.  draw_lcd puts it into a picture with its top left at pixel
 * (px, py), framed; draw_lcd_png writes it alone as a PNG of exactly
 * 128*scale x 64*scale pixels (atomically, like draw_end). */
#define DRAW_LCD_W 128
#define DRAW_LCD_H 64
#define DRAW_LCD_PANEL 0x9aa58cu /* unlit pixels */
#define DRAW_LCD_DARK 0x1c241cu  /* lit pixels */
void draw_lcd(Draw *d, const uint8_t *fb, int px, int py, int scale);
int draw_lcd_png(const char *path, const uint8_t *fb, int scale, char *err, size_t errlen);
/* The same into an output the caller commits (as draw_begin_into). */
int draw_lcd_png_into(OutFile *out, const uint8_t *fb, int scale, char *err, size_t errlen);

#endif
