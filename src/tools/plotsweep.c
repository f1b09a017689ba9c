/*
 * plotsweep - the picture of a fault sweep: mapping success against fault
 * level, one panel for each trial type and fault (tests/sweep.sh).
 *
 * plotsweep PLOT.tsv -o OUT.png [--title TEXT]
 *
 * The input is sweep.sh's plot.tsv: '#' comments, then one line a point,
 * tab-separated: TYPE FAULT LEVEL SUCCESS_PCT TRIALS.  Points of the same
 * TYPE and FAULT make one panel, in the order they come; the levels are
 * placed evenly along the x axis and labelled as written (a sweep's levels
 * are usually a geometric series), a level whose label says "(default)" is
 * drawn hollow.  Each point carries its 95% Wilson interval for TRIALS
 * trials; a dashed line marks 50%.  The table is read whole and bounded
 * (src/api/host/infile.h; lines of any length, a NUL refused), its numbers
 * by the one rule (num.h); the PNG goes through the one output writer
 * (outfile.h: refused if it is the table, replaced whole or not at all)
 * and must be named .png.  Any signal abandons.  Errors are one line on
 * stderr: exit 2 for usage, 1 for a table that does not plot.
 */
#include <cairo.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/host/infile.h"
#include "api/host/num.h"
#include "api/host/outfile.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define MAX_PANELS 64
#define MAX_POINTS 32
#define FIELD 64

typedef struct Point {
    char level[FIELD];
    double pct;
    int n;
    bool dflt;
} Point;

typedef struct Panel {
    char type[FIELD], fault[FIELD];
    Point pt[MAX_POINTS];
    int npt;
} Panel;

static const char usage[] = "usage: plotsweep PLOT.tsv -o OUT.png [--title TEXT]\n";

static int die(const char *what, const char *detail)
{
    fprintf(stderr, "plotsweep: %s%s%s\n", what, detail ? ": " : "", detail ? detail : "");
    return 1;
}

/* Split a line at tabs into at most n fields; returns the count. */
static int split_tabs(char *s, char **f, int n)
{
    int k = 0;
    s[strcspn(s, "\r")] = '\0';
    while (k < n) {
        f[k++] = s;
        char *t = strchr(s, '\t');
        if (t == NULL) break;
        *t = '\0';
        s = t + 1;
    }
    return k;
}

/* The panel of TYPE and FAULT, made if new; NULL when there are too many. */
static Panel *panel_for(Panel *p, int *np, const char *type, const char *fault)
{
    for (int k = 0; k < *np; k++) {
        if (strcmp(p[k].type, type) == 0 && strcmp(p[k].fault, fault) == 0) return &p[k];
    }
    if (*np == MAX_PANELS) return NULL;
    Panel *q = &p[(*np)++];
    memset(q, 0, sizeof *q);
    snprintf(q->type, FIELD, "%s", type);
    snprintf(q->fault, FIELD, "%s", fault);
    return q;
}

/* One data line into its panel: 0, or 1 with the message said (the
 * caller makes it an input error). */
static int add_point(char *line, const char *where, Panel *p, int *np)
{
    char *fl[6], msg[200];
    if (split_tabs(line, fl, 6) != 5) return die(where, "expected TYPE FAULT LEVEL SUCCESS_PCT TRIALS, tab-separated");
    double pct, n;
    if (num_parse(fl[3], (NumRange){ 0, 100, false, false }, &pct, msg, sizeof msg) != 0 ||
        num_parse(fl[4], (NumRange){ 0, 100000000, false, true }, &n, msg, sizeof msg) != 0)
        return die(where, msg);
    if (strlen(fl[0]) >= FIELD || strlen(fl[1]) >= FIELD || strlen(fl[2]) >= FIELD)
        return die(where, "a field longer than 63 bytes");
    Panel *k = panel_for(p, np, fl[0], fl[1]);
    if (k == NULL) return die(where, "too many panels (at most 64)");
    if (k->npt == MAX_POINTS) return die(where, "too many levels in one panel (at most 32)");
    Point *q = &k->pt[k->npt++];
    snprintf(q->level, FIELD, "%s", fl[2]);
    q->pct = pct;
    q->n = (int)n;
    char *d = strstr(q->level, " (default)");
    q->dflt = d != NULL;
    if (d) *d = '\0';
    return 0;
}

static int read_plot(const char *path, Panel *p, int *np)
{
    char *text, err[600];
    size_t len;
    *np = 0;
    if (infile_read(path, "PLOT.tsv", INFILE_TABLE, 0, &text, &len, err, sizeof err) != 0) {
        die(err, NULL);
        return 2; /* an input error */
    }
    int no = 0, rc = 0;
    for (char *line = text, *next; rc == 0 && line != NULL && *line; line = next) {
        char *nl = strchr(line, '\n');
        next = nl ? nl + 1 : NULL;
        if (nl) *nl = '\0';
        no++;
        if (line[0] == '#' || line[strspn(line, " \t\r")] == '\0') continue; /* a comment, however long */
        char where[600];
        snprintf(where, sizeof where, "%s:%d", path, no);
        rc = add_point(line, where, p, np);
    }
    free(text);
    if (rc == 0 && *np == 0) rc = die(path, "no points to plot");
    return rc ? 2 : 0; /* a table that does not parse: an input error */
}

/* The 95% Wilson score interval of k successes in n, in percent. */
static void wilson(double pct, int n, double *lo, double *hi)
{
    if (n <= 0) {
        *lo = *hi = pct;
        return;
    }
    const double z = 1.96;
    double p = pct / 100, d = 1 + z * z / n;
    double c = (p + z * z / (2.0 * n)) / d, h = z * sqrt(p * (1 - p) / n + z * z / (4.0 * n * n)) / d;
    *lo = 100 * fmax(0, c - h);
    *hi = 100 * fmin(1, c + h);
}

static void text_at(cairo_t *cr, double x, double y, const char *s, double align_x, double align_y)
{
    cairo_text_extents_t e;
    cairo_text_extents(cr, s, &e);
    cairo_move_to(cr, x - e.x_bearing - align_x * e.width, y - e.y_bearing - align_y * e.height);
    cairo_show_text(cr, s);
}

enum { PW = 380, PH = 270, ML = 52, MR = 16, MT = 34, MB = 46, TITLE_H = 40 };

static void draw_panel(cairo_t *cr, const Panel *p, double ox, double oy)
{
    double x0 = ox + ML, x1 = ox + PW - MR, y0 = oy + MT, y1 = oy + PH - MB;
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_rectangle(cr, ox + 4, oy + 4, PW - 8, PH - 8);
    cairo_fill(cr);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
    cairo_set_font_size(cr, 13);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    char title[2 * FIELD + 4];
    snprintf(title, sizeof title, "%s: %s", p->type, p->fault);
    text_at(cr, (x0 + x1) / 2, oy + 12, title, 0.5, 0);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 10);
    /* y grid and labels: success in percent */
    for (int v = 0; v <= 100; v += 25) {
        double y = y1 - (y1 - y0) * v / 100.0;
        cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
        cairo_set_line_width(cr, 1);
        cairo_move_to(cr, x0, y);
        cairo_line_to(cr, x1, y);
        cairo_stroke(cr);
        char lab[16];
        snprintf(lab, sizeof lab, "%d%%", v);
        cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
        text_at(cr, x0 - 6, y, lab, 1, 0.5);
    }
    /* 50% */
    double y50 = y1 - (y1 - y0) * 0.5;
    const double dash[] = { 5, 4 };
    cairo_set_dash(cr, dash, 2, 0);
    cairo_set_source_rgb(cr, 0.8, 0.2, 0.2);
    cairo_move_to(cr, x0, y50);
    cairo_line_to(cr, x1, y50);
    cairo_stroke(cr);
    cairo_set_dash(cr, NULL, 0, 0);
    /* axes */
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    cairo_rectangle(cr, x0, y0, x1 - x0, y1 - y0);
    cairo_stroke(cr);
    cairo_save(cr);
    text_at(cr, (x0 + x1) / 2, y1 + 28, "level", 0.5, 0);
    cairo_translate(cr, ox + 12, (y0 + y1) / 2);
    cairo_rotate(cr, -M_PI / 2);
    text_at(cr, 0, 0, "mapping success", 0.5, 0.5);
    cairo_restore(cr);
    /* points: evenly spaced, labelled */
    int n = p->npt;
    double px[MAX_POINTS], py[MAX_POINTS];
    for (int i = 0; i < n; i++) {
        px[i] = x0 + (x1 - x0) * (i + 0.5) / n;
        py[i] = y1 - (y1 - y0) * p->pt[i].pct / 100;
        cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
        text_at(cr, px[i], y1 + 6, p->pt[i].level, 0.5, 0);
        if (p->pt[i].dflt) text_at(cr, px[i], y1 + 17, "default", 0.5, 0);
    }
    cairo_set_source_rgb(cr, 0.15, 0.35, 0.7);
    cairo_set_line_width(cr, 2);
    for (int i = 0; i < n; i++) {
        if (i == 0) cairo_move_to(cr, px[i], py[i]);
        else cairo_line_to(cr, px[i], py[i]);
    }
    cairo_stroke(cr);
    cairo_set_line_width(cr, 1.2);
    for (int i = 0; i < n; i++) {
        double lo, hi;
        wilson(p->pt[i].pct, p->pt[i].n, &lo, &hi);
        double ylo = y1 - (y1 - y0) * lo / 100, yhi = y1 - (y1 - y0) * hi / 100;
        cairo_move_to(cr, px[i], ylo);
        cairo_line_to(cr, px[i], yhi);
        cairo_move_to(cr, px[i] - 4, ylo);
        cairo_line_to(cr, px[i] + 4, ylo);
        cairo_move_to(cr, px[i] - 4, yhi);
        cairo_line_to(cr, px[i] + 4, yhi);
        cairo_stroke(cr);
        cairo_arc(cr, px[i], py[i], 4, 0, 2 * M_PI);
        if (p->pt[i].dflt) {
            cairo_set_source_rgb(cr, 1, 1, 1);
            cairo_fill_preserve(cr);
            cairo_set_source_rgb(cr, 0.15, 0.35, 0.7);
            cairo_stroke(cr);
        } else {
            cairo_fill(cr);
        }
    }
}

static cairo_status_t to_stream(void *closure, const unsigned char *data, unsigned int length)
{
    return fwrite(data, 1, length, closure) == length ? CAIRO_STATUS_SUCCESS : CAIRO_STATUS_WRITE_ERROR;
}

int main(int argc, char **argv)
{
    outfile_signals("plotsweep", OUTFILE_SIGINT_ABANDONS);
    const char *in = NULL, *out = NULL, *title = "mapping success against fault level (95% intervals)";
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "-o") == 0 && i + 1 < argc) {
            out = argv[++i];
        } else if (strcmp(argv[i], "--title") == 0 && i + 1 < argc) {
            title = argv[++i];
        } else if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            fputs(usage, stdout);
            return 0;
        } else if (argv[i][0] == '-' || in != NULL) {
            fprintf(stderr, "plotsweep: unexpected argument '%s'\n%s", argv[i], usage);
            return 2;
        } else {
            in = argv[i];
        }
    }
    if (in == NULL || out == NULL) {
        fputs(usage, stderr);
        return 2;
    }
    size_t ol = strlen(out);
    if (ol < 4 || strcmp(out + ol - 4, ".png") != 0) {
        fprintf(stderr, "plotsweep: %s: the picture is a PNG: name it .png\n", out);
        return 2;
    }
    static Panel panels[MAX_PANELS];
    int np, rc = read_plot(in, panels, &np);
    if (rc != 0) return rc;
    char err[600];
    OutFile *of = outfile_open(out, err, sizeof err);
    if (of == NULL) {
        fprintf(stderr, "plotsweep: %s\n", err);
        return outfile_refused() ? 2 : 1;
    }
    int cols = np < 3 ? np : 3, rows = (np + cols - 1) / cols;
    cairo_surface_t *sf = cairo_image_surface_create(CAIRO_FORMAT_RGB24, cols * PW, rows * PH + TITLE_H);
    cairo_t *cr = cairo_create(sf);
    cairo_set_source_rgb(cr, 0.95, 0.95, 0.95);
    cairo_paint(cr);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
    cairo_set_font_size(cr, 15);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    text_at(cr, cols * PW / 2.0, 12, title, 0.5, 0);
    for (int k = 0; k < np; k++) draw_panel(cr, &panels[k], (k % cols) * PW, TITLE_H + (k / cols) * PH);
    cairo_destroy(cr);
    cairo_status_t st = cairo_surface_write_to_png_stream(sf, to_stream, outfile_stream(of));
    cairo_surface_destroy(sf);
    if (st != CAIRO_STATUS_SUCCESS) {
        outfile_discard(of);
        return die(out, cairo_status_to_string(st));
    }
    if (outfile_close(of, err, sizeof err) != 0) return die(err, NULL);
    return 0;
}
