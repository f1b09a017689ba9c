/*
 * map_write.c - write a world back as plain statements (mapedit flatten).
 *
 * The thesis's "save to all lines format": every group, copy, arc, rect
 * and depth is already resolved in a MapWorld, so this is one `line` per
 * segment, one `tri` per roof triangle, the surfaces, the placement and the
 * robot model.  Numbers are printed in the shortest form that reads back as
 * the same double, so building the output gives exactly the same segments.
 */
#include "sim/world/map.h"

#include <stdlib.h>
#include <string.h>

const char *map_format_num(char *buf, size_t n, double v)
{
    for (int prec = 6; prec <= 17; prec++) {
        snprintf(buf, n, "%.*g", prec, v);
        if (strtod(buf, NULL) == v) break;
    }
    if (strcmp(buf, "-0") == 0) snprintf(buf, n, "0");
    return buf;
}

#define num map_format_num

static void write_robot_model(FILE *f, const MapRobotModel *m)
{
    static const char *irk[MAP_IR_KINDS] = { "front", "rfront", "lfront", "left", "right" };
    static const char *bumps[8] = { "rightfront", "rightback", "rearright", "rearleft",
                                    "leftfront",  "leftback",  "frontright", "frontleft" };
    char a[40], b[40], c[40], d[40], e[40], g[40], h[40], i[40], j[40];
    const MapDrive *dr = &m->drive;
    fprintf(f, "drive track=%s tick=%s speed=%s rate=%s accel=%s turn=%s slip=%s turnslip=%s timeout=%s\n",
            num(a, 40, dr->track), num(b, 40, dr->tick), num(c, 40, dr->speed_step), num(d, 40, dr->rate_step),
            num(e, 40, dr->accel), num(g, 40, dr->turn_speed), num(h, 40, dr->slip), num(i, 40, dr->turn_slip),
            num(j, 40, dr->timeout));
    for (int k = 0; k < m->nir; k++) {
        const MapIr *r = &m->ir[k];
        fprintf(f, "ir %s %s %s %s min=%s max=%s period=%s width=%s noise=%s\n", irk[r->kind], num(a, 40, r->x),
                num(b, 40, r->y), num(c, 40, r->angle), num(d, 40, r->min), num(e, 40, r->max),
                num(g, 40, r->period), num(h, 40, r->width), num(i, 40, r->noise));
    }
    if (m->sonar.present) {
        const MapSonar *s = &m->sonar;
        fprintf(f, "sonar %s %s %s min=%s max=%s rate=%s step=%s noise=%s critical=%s", num(a, 40, s->x),
                num(b, 40, s->y), num(c, 40, s->angle), num(d, 40, s->min), num(e, 40, s->max),
                num(g, 40, s->rate), num(h, 40, s->step), num(i, 40, s->noise), num(j, 40, s->critical));
        fprintf(f, " threshold=%s", num(a, 40, s->threshold));
        if (s->beam[0]) fprintf(f, " beam=%s", s->beam);
        fputc('\n', f);
    }
    for (int k = 0; k < m->nbump; k++) {
        const MapBump *bp = &m->bump[k];
        int bit = 0;
        while (bit < 8 && (1u << bit) != bp->bit) bit++;
        fprintf(f, "bump %s %s %s %s %s\n", bumps[bit & 7], num(a, 40, bp->x1), num(b, 40, bp->y1),
                num(c, 40, bp->x2), num(d, 40, bp->y2));
    }
    if (m->mouse.present) {
        fprintf(f, "mouse %s %s maxspeed=%s cpcm=%s\n", num(a, 40, m->mouse.x), num(b, 40, m->mouse.y),
                num(c, 40, m->mouse.max_speed), num(d, 40, m->mouse.counts_per_cm));
    }
}

int map_write_flat(FILE *f, const MapWorld *w)
{
    char a[40], b[40], c[40], d[40], e[40], g[40], h[40];
    fprintf(f, "# %s, flattened: %zu segments, %zu roof triangles\n", w->source[0] ? w->source : "map",
            w->nseg, w->ntri);
    for (size_t i = 0; i < w->nsurf; i++) {
        const MapSurface *s = &w->surfaces[i];
        fprintf(f, "surface %s ir=%s sonar=%s color=#%06X height=%s\n", s->name, num(a, 40, s->ir),
                num(b, 40, s->sonar), (unsigned)s->color, num(c, 40, s->height));
    }
    for (size_t i = 0; i < w->nseg; i++) {
        const MapSeg *s = &w->segs[i];
        fprintf(f, "line %s %s %s %s surface=%s height=%s\n", num(a, 40, s->x1), num(b, 40, s->y1),
                num(c, 40, s->x2), num(d, 40, s->y2), w->surfaces[s->surface].name, num(e, 40, s->height));
    }
    for (size_t i = 0; i < w->ntri; i++) {
        const MapTri *t = &w->tris[i];
        fprintf(f, "tri %s %s %s %s %s %s surface=%s height=%s\n", num(a, 40, t->x[0]), num(b, 40, t->y[0]),
                num(c, 40, t->x[1]), num(d, 40, t->y[1]), num(e, 40, t->x[2]), num(g, 40, t->y[2]),
                w->surfaces[t->surface].name, num(h, 40, t->height));
    }
    if (w->has_robot) {
        fprintf(f, "robot %s %s %s\n", num(a, 40, w->robot_x), num(b, 40, w->robot_y), num(c, 40, w->robot_heading));
    }
    if (w->model.present) write_robot_model(f, &w->model);
    return ferror(f) ? -1 : 0;
}
