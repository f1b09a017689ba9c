/*
 * draw.c - the cairo renderer behind every picture navbot makes.
 *
 * The canvas keeps cairo's default pixel space (origin top left, y down)
 * and maps world centimetres into it by hand (px = (x - x0) * s, py =
 * (y1 - y) * s), so line widths and symbol sizes stay in pixels whatever
 * the zoom.  Every picture goes to its file through the one output writer
 * (src/api/host/outfile.h): SVG and PDF by cairo into the output's stream
 * as they go, PNG at the end by draw_png.c (cairo's own PNG writer was
 * four fifths of a frame's time: the same pixels, made five times
 * faster; a run's frames also hand it the cache of the frame before, so
 * that only the bands of rows that changed are compressed again), so a
 * temporary is renamed into place only when the picture is whole, and a
 * FIFO or "-" is written straight through like any other output.
 */
#include "sim/draw/draw.h"

#include "api/host/outfile.h"
#include "sim/draw/draw_png.h"

#include <cairo.h>
#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/stat.h>

#define MAX_PIXELS 20000

typedef enum { FMT_PNG, FMT_SVG, FMT_PDF } Format;

struct Draw {
    cairo_surface_t *surface;
    cairo_t *cr;
    Format fmt;
    DrawView view;
    double s; /* pixels per cm */
    int w, h;
    OutFile *out;
    bool own;           /* draw_begin opened out: draw_end commits it */
    DrawPngCache *bands; /* the PNG's bands of the picture before, or NULL */
    uint8_t *pixels;     /* an image's own memory (see image_surface) */
    bool blank;          /* not yet painted white (see cr_of) */
};

static void px(const Draw *d, double x, double y, double *ox, double *oy)
{
    *ox = (x - d->view.x0) * d->s;
    *oy = (d->view.y1 - y) * d->s;
}

static void set_color(cairo_t *cr, uint32_t c, double alpha)
{
    cairo_set_source_rgba(cr, ((c >> 16) & 0xFF) / 255.0, ((c >> 8) & 0xFF) / 255.0, (c & 0xFF) / 255.0, alpha);
}

DrawView draw_view_fit(const MapWorld *w, double scale, double margin_cm)
{
    DrawView v = { .x0 = 0, .y0 = 0, .x1 = 1000, .y1 = 1000, .scale = scale };
    double x0, y0, x1, y1;
    if (map_bounds(w, &x0, &y0, &x1, &y1)) {
        v = (DrawView){ x0 - margin_cm, y0 - margin_cm, x1 + margin_cm, y1 + margin_cm, scale };
    }
    if (w->has_robot) {
        double rx = w->robot_x, ry = w->robot_y;
        if (rx - margin_cm < v.x0) v.x0 = rx - margin_cm;
        if (ry - margin_cm < v.y0) v.y0 = ry - margin_cm;
        if (rx + margin_cm > v.x1) v.x1 = rx + margin_cm;
        if (ry + margin_cm > v.y1) v.y1 = ry + margin_cm;
    }
    return v;
}

static bool ends_with(const char *s, const char *suffix)
{
    size_t a = strlen(s), b = strlen(suffix);
    return a >= b && strcmp(s + a - b, suffix) == 0;
}

static cairo_status_t to_stream(void *closure, const unsigned char *data, unsigned int length)
{
    return fwrite(data, 1, length, closure) == length ? CAIRO_STATUS_SUCCESS : CAIRO_STATUS_WRITE_ERROR;
}

/* The format by the name's extension, and the picture's size in pixels. */
static int check(const char *path, DrawView view, Format *fmt, int *w, int *h, char *err, size_t errlen)
{
    if (ends_with(path, ".png")) {
        *fmt = FMT_PNG;
    } else if (ends_with(path, ".svg")) {
        *fmt = FMT_SVG;
    } else if (ends_with(path, ".pdf")) {
        *fmt = FMT_PDF;
    } else {
        snprintf(err, errlen, "%s: unknown picture type (use .png, .svg or .pdf)", path);
        return -1;
    }
    if (!(view.scale > 0) || !(view.x1 > view.x0) || !(view.y1 > view.y0)) {
        snprintf(err, errlen, "%s: empty view", path);
        return -1;
    }
    double s = view.scale / 100.0;
    double wf = ceil((view.x1 - view.x0) * s), hf = ceil((view.y1 - view.y0) * s);
    if (!(wf <= MAX_PIXELS && hf <= MAX_PIXELS && wf >= 1 && hf >= 1)) {
        snprintf(err, errlen, "%s: picture of %.0f x %.0f pixels is too large (at most %d a side): lower --scale",
                 path, wf, hf, MAX_PIXELS);
        return -1;
    }
    *w = (int)wf;
    *h = (int)hf;
    return 0;
}

int draw_check(const char *path, DrawView view, char *err, size_t errlen)
{
    Format fmt;
    int w, h;
    return check(path, view, &fmt, &w, &h, err, errlen);
}

/* An image surface over memory of the Draw's own, from malloc: cairo's
 * own image surface is calloc'ed, its zeroing (or, fresh from the
 * system, its pages' faults) a tenth of a frame's time, and every pixel
 * is painted white at once anyway (ready). */
static cairo_surface_t *image_surface(Draw *d)
{
    int stride = cairo_format_stride_for_width(CAIRO_FORMAT_ARGB32, d->w);
    if (stride > 0) d->pixels = malloc((size_t)stride * (size_t)d->h);
    if (d->pixels == NULL) return cairo_image_surface_create(CAIRO_FORMAT_ARGB32, d->w, d->h); /* its own error */
    return cairo_image_surface_create_for_data(d->pixels, CAIRO_FORMAT_ARGB32, d->w, d->h, stride);
}

/* The white ground (painted as the source, so the memory under it is
 * never read). */
static void ground(Draw *d)
{
    cairo_set_source_rgb(d->cr, 1, 1, 1);
    cairo_set_operator(d->cr, CAIRO_OPERATOR_SOURCE);
    cairo_paint(d->cr);
    cairo_set_operator(d->cr, CAIRO_OPERATOR_OVER);
    d->blank = false;
}

/* The context to draw with: every use goes through here, so an image
 * gets its white ground before anything is drawn on it or read from it,
 * and not at all if a layer (draw_layer_restore) covers it first: a run's
 * frames all start from one, and painting white under it was a twentieth
 * of a frame's time. */
static cairo_t *cr_of(Draw *d)
{
    if (d->blank) ground(d);
    return d->cr;
}

/* A new surface made ready to draw on: round caps and joins, and white
 * (an image's at its first use). */
static Draw *ready(Draw *d)
{
    d->cr = cairo_create(d->surface);
    cairo_set_line_cap(d->cr, CAIRO_LINE_CAP_ROUND);
    cairo_set_line_join(d->cr, CAIRO_LINE_JOIN_ROUND);
    d->blank = true;
    if (d->fmt != FMT_PNG) ground(d); /* a vector picture's first thing, as it always was */
    return d;
}

Draw *draw_begin_into(OutFile *out, const char *name, DrawView view, char *err, size_t errlen)
{
    Format fmt;
    int w, h;
    if (check(name, view, &fmt, &w, &h, err, errlen) != 0) return NULL;
    Draw *d = calloc(1, sizeof *d);
    if (d == NULL) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    d->fmt = fmt;
    d->view = view;
    d->s = view.scale / 100.0;
    d->w = w;
    d->h = h;
    d->out = out;
    FILE *f = outfile_stream(out);
    if (fmt == FMT_PNG) d->surface = image_surface(d);
    else if (fmt == FMT_SVG) d->surface = cairo_svg_surface_create_for_stream(to_stream, f, d->w, d->h);
    else d->surface = cairo_pdf_surface_create_for_stream(to_stream, f, d->w, d->h);
    if (cairo_surface_status(d->surface) != CAIRO_STATUS_SUCCESS) {
        snprintf(err, errlen, "%s: %s", name, cairo_status_to_string(cairo_surface_status(d->surface)));
        draw_abort(d);
        return NULL;
    }
    return ready(d);
}

Draw *draw_begin_image(DrawView view, char *err, size_t errlen)
{
    Format fmt;
    int w, h;
    if (check("(memory).png", view, &fmt, &w, &h, err, errlen) != 0) return NULL;
    Draw *d = calloc(1, sizeof *d);
    if (d == NULL) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    *d = (Draw){ .fmt = FMT_PNG, .view = view, .s = view.scale / 100.0, .w = w, .h = h };
    d->surface = image_surface(d);
    if (cairo_surface_status(d->surface) != CAIRO_STATUS_SUCCESS) {
        snprintf(err, errlen, "a picture of %d x %d: %s", w, h, cairo_status_to_string(cairo_surface_status(d->surface)));
        draw_abort(d);
        return NULL;
    }
    return ready(d);
}

const uint8_t *draw_pixels(Draw *d, int *stride)
{
    (void)cr_of(d); /* the ground, if nothing was drawn */
    cairo_surface_flush(d->surface);
    *stride = cairo_image_surface_get_stride(d->surface);
    return cairo_image_surface_get_data(d->surface);
}

Draw *draw_begin(const char *path, DrawView view, char *err, size_t errlen)
{
    if (draw_check(path, view, err, errlen) != 0) return NULL;
    OutFile *out = outfile_open(path, err, errlen);
    if (out == NULL) return NULL;
    Draw *d = draw_begin_into(out, path, view, err, errlen);
    if (d == NULL) {
        outfile_discard(out);
        return NULL;
    }
    d->own = true;
    return d;
}

static void release(Draw *d)
{
    if (d->cr) cairo_destroy(d->cr);
    if (d->surface) cairo_surface_destroy(d->surface);
    free(d->pixels); /* after the surface over it */
    free(d);
}

void draw_abort(Draw *d)
{
    if (d == NULL) return;
    OutFile *out = d->own ? d->out : NULL;
    release(d);
    outfile_discard(out); /* after cairo, which may still write into it */
}

/* The picture into its output: PNG by draw_png.c, SVG and PDF by cairo
 * (which has written most of it already). */
static int finish(Draw *d, const char *name, char *err, size_t errlen)
{
    if (d->fmt == FMT_PNG) {
        int stride;
        const uint8_t *px = draw_pixels(d, &stride);
        return draw_png_write(outfile_stream(d->out), name, px, d->w, d->h, stride, DRAW_PNG_CAIRO, d->bands, err,
                              errlen);
    }
    cairo_surface_finish(d->surface);
    cairo_status_t st = cairo_surface_status(d->surface);
    if (st == CAIRO_STATUS_SUCCESS) return 0;
    snprintf(err, errlen, "%s: %s", name, cairo_status_to_string(st));
    return -1;
}

int draw_end(Draw *d, char *err, size_t errlen)
{
    if (finish(d, outfile_name(d->out), err, errlen) != 0) {
        draw_abort(d);
        return -1;
    }
    OutFile *out = d->own ? d->out : NULL;
    release(d);
    return out ? outfile_close(out, err, errlen) : 0;
}

void draw_png_bands(Draw *d, DrawPngCache *c)
{
    d->bands = c;
}

struct DrawLayer {
    int w, h, stride;
    uint8_t *px;
};

DrawLayer *draw_layer_save(Draw *d)
{
    if (d->fmt != FMT_PNG) return NULL;
    int stride;
    const uint8_t *px = draw_pixels(d, &stride);
    DrawLayer *l = malloc(sizeof *l);
    size_t n = (size_t)stride * (size_t)d->h;
    uint8_t *copy = l ? malloc(n) : NULL;
    if (copy == NULL) {
        free(l);
        return NULL;
    }
    memcpy(copy, px, n);
    *l = (DrawLayer){ d->w, d->h, stride, copy };
    return l;
}

int draw_layer_restore(Draw *d, const DrawLayer *l)
{
    if (d->fmt != FMT_PNG || l == NULL || l->w != d->w || l->h != d->h) return -1;
    cairo_surface_flush(d->surface);
    if (cairo_image_surface_get_stride(d->surface) != l->stride) return -1;
    memcpy(cairo_image_surface_get_data(d->surface), l->px, (size_t)l->stride * (size_t)l->h);
    cairo_surface_mark_dirty(d->surface);
    d->blank = false; /* every pixel is the layer's */
    return 0;
}

void draw_layer_free(DrawLayer *l)
{
    if (l) free(l->px);
    free(l);
}

void draw_size(const Draw *d, int *w, int *h)
{
    *w = d->w;
    *h = d->h;
}

void draw_grid(Draw *d, double step)
{
    cairo_t *cr = cr_of(d);
    if (!(step > 0) || (d->view.x1 - d->view.x0) / step > 2000) return;
    cairo_save(cr);
    cairo_set_font_size(cr, 10);
    for (int axis = 0; axis < 2; axis++) {
        double lo = axis ? d->view.y0 : d->view.x0, hi = axis ? d->view.y1 : d->view.x1;
        for (double v = ceil(lo / step) * step; v <= hi; v += step) {
            bool major = fmod(fabs(v), step * 5) < 1e-6;
            cairo_set_source_rgb(cr, major ? 0.75 : 0.9, major ? 0.75 : 0.9, major ? 0.8 : 0.92);
            cairo_set_line_width(cr, major ? 1.0 : 0.5);
            double ax, ay, bx, by;
            if (axis == 0) {
                px(d, v, d->view.y0, &ax, &ay);
                px(d, v, d->view.y1, &bx, &by);
            } else {
                px(d, d->view.x0, v, &ax, &ay);
                px(d, d->view.x1, v, &bx, &by);
            }
            cairo_move_to(cr, ax, ay);
            cairo_line_to(cr, bx, by);
            cairo_stroke(cr);
            if (major) {
                char label[32];
                snprintf(label, sizeof label, "%g m", v / 100.0);
                cairo_set_source_rgb(cr, 0.45, 0.45, 0.5);
                cairo_move_to(cr, axis == 0 ? ax + 2 : 2, axis == 0 ? d->h - 3 : ay - 2);
                cairo_show_text(cr, label);
            }
        }
    }
    cairo_restore(cr);
}

static uint32_t lighten(uint32_t c, double f)
{
    uint32_t r = (c >> 16) & 0xFF, g = (c >> 8) & 0xFF, b = c & 0xFF;
    r = (uint32_t)(r + (255 - r) * f);
    g = (uint32_t)(g + (255 - g) * f);
    b = (uint32_t)(b + (255 - b) * f);
    return r << 16 | g << 8 | b;
}

void draw_world(Draw *d, const MapWorld *w)
{
    cairo_t *cr = cr_of(d);
    for (size_t i = 0; i < w->ntri; i++) {
        const MapTri *t = &w->tris[i];
        double x, y;
        for (int k = 0; k < 3; k++) {
            px(d, t->x[k], t->y[k], &x, &y);
            if (k == 0) cairo_move_to(cr, x, y);
            else cairo_line_to(cr, x, y);
        }
        cairo_close_path(cr);
        set_color(cr, lighten(w->surfaces[t->surface].color, 0.55), 1);
        cairo_fill(cr);
    }
    double lw = d->s * 2.0 < 1.0 ? 1.0 : d->s * 2.0 > 3.0 ? 3.0 : d->s * 2.0;
    for (size_t i = 0; i < w->nseg; i++) {
        const MapSeg *s = &w->segs[i];
        double ax, ay, bx, by;
        px(d, s->x1, s->y1, &ax, &ay);
        px(d, s->x2, s->y2, &bx, &by);
        cairo_move_to(cr, ax, ay);
        cairo_line_to(cr, bx, by);
        set_color(cr, w->surfaces[s->surface].color, 1);
        cairo_set_line_width(cr, lw);
        cairo_stroke(cr);
    }
}

void draw_segment(Draw *d, double x1, double y1, double x2, double y2, uint32_t color, double width_px)
{
    double ax, ay, bx, by;
    px(d, x1, y1, &ax, &ay);
    px(d, x2, y2, &bx, &by);
    cairo_move_to(cr_of(d), ax, ay);
    cairo_line_to(cr_of(d), bx, by);
    set_color(cr_of(d), color, 1);
    cairo_set_line_width(cr_of(d), width_px);
    cairo_stroke(cr_of(d));
}

void draw_dot(Draw *d, double x, double y, double radius_px, uint32_t color)
{
    double cx, cy;
    px(d, x, y, &cx, &cy);
    cairo_arc(cr_of(d), cx, cy, radius_px, 0, 2 * M_PI);
    set_color(cr_of(d), color, 1);
    cairo_fill(cr_of(d));
}

static void path_points(Draw *d, const double *xy, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        double x, y;
        px(d, xy[2 * i], xy[2 * i + 1], &x, &y);
        if (i == 0) cairo_move_to(cr_of(d), x, y);
        else cairo_line_to(cr_of(d), x, y);
    }
}

void draw_polygon(Draw *d, const double *xy, size_t n, uint32_t color, double alpha)
{
    if (n < 3) return;
    path_points(d, xy, n);
    cairo_close_path(cr_of(d));
    set_color(cr_of(d), color, alpha);
    cairo_fill(cr_of(d));
}

void draw_polyline(Draw *d, const double *xy, size_t n, uint32_t color, double width_px)
{
    if (n < 2) return;
    path_points(d, xy, n);
    set_color(cr_of(d), color, 1);
    cairo_set_line_width(cr_of(d), width_px);
    cairo_stroke(cr_of(d));
}

void draw_robot(Draw *d, const MapWorld *model, double x, double y, double heading, uint32_t color)
{
    double c = cos(heading * M_PI / 180), s = sin(heading * M_PI / 180);
    for (size_t i = 0; i < model->nseg; i++) {
        const MapSeg *g = &model->segs[i];
        draw_segment(d, x + c * g->x1 - s * g->y1, y + s * g->x1 + c * g->y1, x + c * g->x2 - s * g->y2,
                     y + s * g->x2 + c * g->y2, color, 1.5);
    }
    draw_dot(d, x, y, 2, color);
}

void draw_pose(Draw *d, double x, double y, double heading, uint32_t color)
{
    double cx, cy;
    px(d, x, y, &cx, &cy);
    double r = 15 * d->s < 5 ? 5 : 15 * d->s;
    cairo_arc(cr_of(d), cx, cy, r, 0, 2 * M_PI);
    set_color(cr_of(d), color, 1);
    cairo_set_line_width(cr_of(d), 1.5);
    cairo_stroke(cr_of(d));
    double a = heading * M_PI / 180;
    cairo_move_to(cr_of(d), cx, cy);
    cairo_line_to(cr_of(d), cx + 2 * r * cos(a), cy - 2 * r * sin(a));
    cairo_stroke(cr_of(d));
}

void draw_text(Draw *d, double x, double y, double size, const char *text)
{
    cairo_save(cr_of(d));
    cairo_set_font_size(cr_of(d), size);
    cairo_set_source_rgb(cr_of(d), 0.1, 0.1, 0.1);
    cairo_move_to(cr_of(d), x, y);
    cairo_show_text(cr_of(d), text);
    cairo_new_path(cr_of(d)); /* show_text leaves a current point behind */
    cairo_restore(cr_of(d));
}

/* ---- the graph ----------------------------------------------------------------- */

static void graph_point(DrawFrame f, const RobotNode *n, double *x, double *y)
{
    double c = cos(f.heading * M_PI / 180), s = sin(f.heading * M_PI / 180);
    *x = f.x + c * n->x - s * n->y;
    *y = f.y + s * n->x + c * n->y;
}

/* Direction (in pixel space, unit) of robot-frame direction `dir`. */
static void dir_vec(DrawFrame f, unsigned dir, double *ux, double *uy)
{
    double a = (f.heading + 90.0 * dir) * M_PI / 180;
    *ux = cos(a);
    *uy = -sin(a);
}

static const RobotNode *find_node(const RobotNode *nodes, size_t n, uint16_t id)
{
    for (size_t i = 0; i < n; i++) {
        if (nodes[i].id == id) return &nodes[i];
    }
    return NULL;
}

static void arrow(cairo_t *cr, double x, double y, double ux, double uy, double len, bool bar)
{
    double ex = x + ux * len, ey = y + uy * len;
    cairo_move_to(cr, x, y);
    cairo_line_to(cr, ex, ey);
    cairo_move_to(cr, ex, ey);
    cairo_line_to(cr, ex - ux * 4 - uy * 3, ey - uy * 4 + ux * 3);
    cairo_move_to(cr, ex, ey);
    cairo_line_to(cr, ex - ux * 4 + uy * 3, ey - uy * 4 - ux * 3);
    if (bar) {
        double mx = x + ux * len * 0.5, my = y + uy * len * 0.5;
        cairo_move_to(cr, mx - uy * 4, my + ux * 4);
        cairo_line_to(cr, mx + uy * 4, my - ux * 4);
    }
    cairo_stroke(cr);
}

static void draw_node(Draw *d, const RobotNode *n, DrawFrame f, bool label)
{
    cairo_t *cr = cr_of(d);
    double wx, wy, x, y;
    cairo_new_path(cr);
    graph_point(f, n, &wx, &wy);
    px(d, wx, wy, &x, &y);
    cairo_set_line_width(cr, 1.2);
    if (n->type == ROBOT_NODE_DECISION) {
        set_color(cr, 0x1f4fbf, 1);
        cairo_rectangle(cr, x - 5, y - 5, 10, 10);
        cairo_stroke(cr);
        for (unsigned dir = 0; dir < ROBOT_DIRS; dir++) {
            if (n->path[dir] != ROBOT_PATH_HALLWAY || n->link[dir] != ROBOT_NODE_NONE) continue;
            double ux, uy;
            dir_vec(f, dir, &ux, &uy);
            arrow(cr, x + ux * 6, y + uy * 6, ux, uy, 40, false); /* unexplored hallway */
        }
    } else if (n->type == ROBOT_NODE_LANDMARK) {
        set_color(cr, 0x2a8f3a, 1);
        cairo_arc(cr, x, y, 4, 0, 2 * M_PI);
        cairo_stroke(cr);
        unsigned wall_dir = (n->heading + (n->side == ROBOT_SIDE_LEFT ? 1u : 3u)) % 4u;
        double ux, uy;
        dir_vec(f, wall_dir, &ux, &uy);
        bool towards = n->event == ROBOT_LM_CLOSER || n->event == ROBOT_LM_GAIN;
        bool bar = n->event == ROBOT_LM_GAIN || n->event == ROBOT_LM_LOSS;
        double len = bar ? 12 : 6 + fabs((double)n->size) * d->s * 0.8;
        if (len > 40) len = 40;
        if (towards) arrow(cr, x - ux * (len + 4), y - uy * (len + 4), ux, uy, len, bar);
        else arrow(cr, x + ux * 4, y + uy * 4, ux, uy, len, bar);
    } else {
        set_color(cr, 0xb5651d, 1);
        cairo_move_to(cr, x, y - 6);
        cairo_line_to(cr, x + 5.5, y + 4);
        cairo_line_to(cr, x - 5.5, y + 4);
        cairo_close_path(cr);
        cairo_stroke(cr);
    }
    if (label) {
        char id[16];
        snprintf(id, sizeof id, "%u", n->id);
        draw_text(d, x + 6, y - 6, 9, id);
    }
}

void draw_graph(Draw *d, const RobotNode *nodes, size_t n, DrawFrame f, bool labels)
{
    cairo_t *cr = cr_of(d);
    cairo_set_line_width(cr, 1.0);
    set_color(cr, 0x7a7a7a, 1);
    for (size_t i = 0; i < n; i++) {
        for (unsigned dir = 0; dir < ROBOT_DIRS; dir++) {
            const RobotNode *m = n ? find_node(nodes, n, nodes[i].link[dir]) : NULL;
            if (m == NULL || m->id < nodes[i].id) continue; /* each link once */
            double ax, ay, bx, by, pax, pay, pbx, pby;
            graph_point(f, &nodes[i], &ax, &ay);
            graph_point(f, m, &bx, &by);
            px(d, ax, ay, &pax, &pay);
            px(d, bx, by, &pbx, &pby);
            cairo_move_to(cr, pax, pay);
            cairo_line_to(cr, pbx, pby);
        }
    }
    cairo_stroke(cr);
    for (size_t i = 0; i < n; i++) draw_node(d, &nodes[i], f, labels);
}

/* ---- the robot's LCD ---------------------------------------------------------------- */

/* The framebuffer as a cairo image at one pixel per LCD pixel, written
 * sample by sample, so nothing is smoothed; scaling is done by the caller
 * with the nearest-pixel filter. */
static cairo_surface_t *lcd_surface(const uint8_t *fb)
{
    cairo_surface_t *img = cairo_image_surface_create(CAIRO_FORMAT_RGB24, DRAW_LCD_W, DRAW_LCD_H);
    if (cairo_surface_status(img) != CAIRO_STATUS_SUCCESS) return img;
    cairo_surface_flush(img);
    unsigned char *data = cairo_image_surface_get_data(img);
    int stride = cairo_image_surface_get_stride(img);
    for (int y = 0; y < DRAW_LCD_H; y++) {
        uint32_t *row = (uint32_t *)(void *)(data + (size_t)y * (size_t)stride);
        for (int x = 0; x < DRAW_LCD_W; x++) {
            bool on = (fb[(y / 8) * DRAW_LCD_W + x] >> (y % 8)) & 1u;
            row[x] = on ? DRAW_LCD_DARK : DRAW_LCD_PANEL;
        }
    }
    cairo_surface_mark_dirty(img);
    return img;
}

static void lcd_paint(cairo_t *cr, cairo_surface_t *img, int px, int py, int scale)
{
    cairo_save(cr);
    cairo_translate(cr, px, py);
    cairo_scale(cr, scale, scale);
    cairo_set_source_surface(cr, img, 0, 0);
    cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_NEAREST);
    cairo_rectangle(cr, 0, 0, DRAW_LCD_W, DRAW_LCD_H);
    cairo_fill(cr);
    cairo_restore(cr);
}

void draw_lcd(Draw *d, const uint8_t *fb, int px, int py, int scale)
{
    cairo_surface_t *img = lcd_surface(fb);
    if (cairo_surface_status(img) == CAIRO_STATUS_SUCCESS) {
        /* a dark bezel, so the panel reads as a display and not as map */
        set_color(cr_of(d), 0x303830, 1);
        cairo_rectangle(cr_of(d), px - 4, py - 4, DRAW_LCD_W * scale + 8, DRAW_LCD_H * scale + 8);
        cairo_fill(cr_of(d));
        lcd_paint(cr_of(d), img, px, py, scale);
    }
    cairo_surface_destroy(img);
}

static int lcd_into(Draw *d, const char *name, const uint8_t *fb, int scale, char *err, size_t errlen)
{
    cairo_surface_t *img = lcd_surface(fb);
    if (cairo_surface_status(img) != CAIRO_STATUS_SUCCESS) {
        snprintf(err, errlen, "%s: %s", name, cairo_status_to_string(cairo_surface_status(img)));
        cairo_surface_destroy(img);
        draw_abort(d);
        return -1;
    }
    lcd_paint(cr_of(d), img, 0, 0, scale);
    cairo_surface_destroy(img);
    return draw_end(d, err, errlen);
}

/* A view that is exactly the LCD's size in pixels (1 px = 1 cm at 100 px/m). */
static int lcd_view(const char *name, int scale, DrawView *v, char *err, size_t errlen)
{
    if (scale < 1 || scale > 16) {
        snprintf(err, errlen, "%s: LCD scale %d out of range (1-16)", name, scale);
        return -1;
    }
    if (!ends_with(name, ".png")) {
        snprintf(err, errlen, "%s: the LCD picture must be a .png", name);
        return -1;
    }
    *v = (DrawView){ .x0 = 0, .y0 = 0, .x1 = DRAW_LCD_W * scale, .y1 = DRAW_LCD_H * scale, .scale = 100 };
    return 0;
}

int draw_lcd_png(const char *path, const uint8_t *fb, int scale, char *err, size_t errlen)
{
    DrawView v;
    if (lcd_view(path, scale, &v, err, errlen) != 0) return -1;
    Draw *d = draw_begin(path, v, err, errlen);
    return d ? lcd_into(d, path, fb, scale, err, errlen) : -1;
}

int draw_lcd_png_into(OutFile *out, const uint8_t *fb, int scale, char *err, size_t errlen)
{
    DrawView v;
    const char *name = outfile_name(out);
    if (lcd_view(name, scale, &v, err, errlen) != 0) return -1;
    Draw *d = draw_begin_into(out, name, v, err, errlen);
    return d ? lcd_into(d, name, fb, scale, err, errlen) : -1;
}
