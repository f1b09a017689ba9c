/*
 * map_json.c - a world as JSON, for the live view's /world (docs/live-view.md).
 *
 * The members of one object, which the caller opens and closes so that it
 * can add its own (the robot's model, the sonar beam, the graph's frame):
 *
 *   "source":    the file it came from
 *   "bounds":    [x0, y0, x1, y1] of the segments and the placement, cm
 *   "surfaces":  [{"name", "color": "#rrggbb"}], indexed by the segments
 *   "groups":    the group names, [0] "" (the top level)
 *   "segments":  [[x1, y1, x2, y2, surface, group, line]]
 *   "tris":      [[x1, y1, x2, y2, x3, y3, surface]], the roofs
 *   "placement": [x, y, heading] of the `robot` statement, or null
 *
 * Numbers are printed with 10 significant digits: exact to far below a
 * pixel on any zoom the page allows.  Arrays rather than objects per
 * segment keep a floor of thousands of walls to a few hundred kilobytes.
 */
#include "sim/world/map.h"

static void json_text(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p == '"' || *p == '\\') fprintf(f, "\\%c", *p);
        else if (*p < 0x20 || *p == 0x7f || *p >= 0x80) fprintf(f, "\\u%04x", *p); /* names are ASCII words */
        else fputc(*p, f);
    }
    fputc('"', f);
}

static void bounds(FILE *f, const MapWorld *w)
{
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    bool any = map_bounds(w, &x0, &y0, &x1, &y1);
    if (w->has_robot) {
        if (!any) x0 = x1 = w->robot_x, y0 = y1 = w->robot_y;
        x0 = w->robot_x < x0 ? w->robot_x : x0;
        y0 = w->robot_y < y0 ? w->robot_y : y0;
        x1 = w->robot_x > x1 ? w->robot_x : x1;
        y1 = w->robot_y > y1 ? w->robot_y : y1;
        any = true;
    }
    if (any) fprintf(f, "\"bounds\":[%.10g,%.10g,%.10g,%.10g]", x0, y0, x1, y1);
    else fputs("\"bounds\":null", f);
}

int map_json_world(FILE *f, const MapWorld *w)
{
    fputs("\"source\":", f);
    json_text(f, w->source);
    fputc(',', f);
    bounds(f, w);
    fputs(",\"surfaces\":[", f);
    for (size_t i = 0; i < w->nsurf; i++) {
        fputs(i ? ",{\"name\":" : "{\"name\":", f);
        json_text(f, w->surfaces[i].name);
        fprintf(f, ",\"color\":\"#%06x\"}", (unsigned)(w->surfaces[i].color & 0xffffffu));
    }
    fputs("],\"groups\":[", f);
    for (size_t i = 0; i < w->ngroup; i++) {
        if (i) fputc(',', f);
        json_text(f, w->groups[i]);
    }
    fputs("],\"segments\":[", f);
    for (size_t i = 0; i < w->nseg; i++) {
        const MapSeg *s = &w->segs[i];
        fprintf(f, "%s[%.10g,%.10g,%.10g,%.10g,%u,%u,%u]", i ? "," : "", s->x1, s->y1, s->x2, s->y2, s->surface, s->group,
                s->line);
    }
    fputs("],\"tris\":[", f);
    for (size_t i = 0; i < w->ntri; i++) {
        const MapTri *t = &w->tris[i];
        fprintf(f, "%s[%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%u]", i ? "," : "", t->x[0], t->y[0], t->x[1], t->y[1], t->x[2],
                t->y[2], t->surface);
    }
    fputc(']', f);
    if (w->has_robot) fprintf(f, ",\"placement\":[%.10g,%.10g,%.10g]", w->robot_x, w->robot_y, w->robot_heading);
    else fputs(",\"placement\":null", f);
    return ferror(f) ? -1 : 0;
}

int map_json_model(FILE *f, const MapWorld *model)
{
    fputc('[', f);
    for (size_t i = 0; model && i < model->nseg; i++) {
        const MapSeg *s = &model->segs[i];
        fprintf(f, "%s[%.10g,%.10g,%.10g,%.10g]", i ? "," : "", s->x1, s->y1, s->x2, s->y2);
    }
    fputc(']', f);
    return ferror(f) ? -1 : 0;
}
