/*
 * map_gaps.c - the gaps fault: small openings cut into a world's walls.
 *
 * Real partitions are panels with joints between them, and the thesis's
 * robot suffered from them: its 1 cm IR beam went through a 2-3 cm gap and
 * read the wall behind, or nothing (chapter 5.3.2).  map_cut_gaps() makes
 * such joints at random in a flat world, as geometry, so every sensor and
 * the collision test see them without knowing about faults.
 *
 * Every segment at least GAP_MIN_LEN long is considered metre by metre:
 * each whole metre of its length gets a gap with probability per_m, and the
 * remaining fraction f of a metre with probability per_m * f, at a place
 * drawn uniformly along the segment but at least GAP_MARGIN from either
 * end (so corners and the ends of short pieces stay closed).  A gap that
 * would overlap one already cut is dropped.  A cut segment becomes its pieces, in order, in its place;
 * they keep its surface, height, group and source line.  The random
 * numbers come from splitmix64 over the seed, never rand(), so a seed
 * always gives the same gaps.
 */
#include "sim/world/map.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define GAP_MIN_LEN 40.0 /* cm: shorter segments are never cut */
#define GAP_MARGIN 10.0  /* cm kept closed at each end of a segment */
#define GAP_MAX_PER_SEG 1000 /* metres considered along one segment */

static uint64_t next(uint64_t *x)
{
    uint64_t z = (*x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static double uniform(uint64_t *x) { return (double)(next(x) >> 11) * (1.0 / 9007199254740992.0); }

typedef struct Gap {
    size_t seg;
    double at; /* centre, cm along the segment from its first end */
} Gap;

long map_cut_gaps(MapWorld *w, double per_m, double gap_cm, uint64_t seed)
{
    if (!(per_m > 0) || !(gap_cm > 0) || w->nseg == 0) return 0;
    if (per_m > 1) per_m = 1;
    uint64_t rng = seed ^ 0x6761707321ull; /* "gaps!": a stream of its own */
    Gap *g = NULL;
    size_t n = 0, cap = 0;
    /* first pass: where the gaps go, segment by segment, sorted along each */
    for (size_t i = 0; i < w->nseg; i++) {
        const MapSeg *s = &w->segs[i];
        double len = hypot(s->x2 - s->x1, s->y2 - s->y1);
        if (!(len >= GAP_MIN_LEN) || len - 2 * GAP_MARGIN <= gap_cm) continue;
        double metres = len / 100.0, whole = floor(metres);
        int trials = (int)(whole < GAP_MAX_PER_SEG ? whole : GAP_MAX_PER_SEG);
        size_t first = n;
        for (int k = 0; k <= trials; k++) {
            double p = k < trials ? per_m : per_m * (metres - whole);
            if (uniform(&rng) >= p) continue;
            double lo = GAP_MARGIN + gap_cm / 2, hi = len - GAP_MARGIN - gap_cm / 2;
            if (n == cap) {
                size_t ncap = cap ? 2 * cap : 256;
                Gap *ng = realloc(g, ncap * sizeof *ng);
                if (ng == NULL) {
                    free(g);
                    return -1;
                }
                g = ng;
                cap = ncap;
            }
            g[n++] = (Gap){ i, lo + (hi - lo) * uniform(&rng) };
        }
        /* sort this segment's gaps along it; one overlapping the gap
         * before it is dropped, so gaps stay gap_cm wide and disjoint */
        for (size_t a = first + 1; a < n; a++) {
            Gap v = g[a];
            size_t b = a;
            while (b > first && g[b - 1].at > v.at) {
                g[b] = g[b - 1];
                b--;
            }
            g[b] = v;
        }
        size_t m = first;
        for (size_t a = first; a < n; a++) {
            if (m > first && g[a].at - g[m - 1].at < gap_cm) continue;
            g[m++] = g[a];
        }
        n = m;
    }
    if (n == 0) {
        free(g);
        return 0;
    }
    /* second pass: a cut segment becomes its pieces, in its place */
    MapSeg *segs = malloc((w->nseg + n) * sizeof *segs);
    if (segs == NULL) {
        free(g);
        return -1;
    }
    size_t o = 0, k = 0;
    for (size_t i = 0; i < w->nseg; i++) {
        const MapSeg *s = &w->segs[i];
        if (k == n || g[k].seg != i) {
            segs[o++] = *s;
            continue;
        }
        double len = hypot(s->x2 - s->x1, s->y2 - s->y1);
        double ux = (s->x2 - s->x1) / len, uy = (s->y2 - s->y1) / len;
        MapSeg piece = *s;
        for (; k < n && g[k].seg == i; k++) {
            double to = g[k].at - gap_cm / 2, from = g[k].at + gap_cm / 2;
            piece.x2 = s->x1 + ux * to;
            piece.y2 = s->y1 + uy * to;
            segs[o++] = piece;
            piece.x1 = s->x1 + ux * from;
            piece.y1 = s->y1 + uy * from;
        }
        piece.x2 = s->x2; /* the last piece ends exactly where the segment did */
        piece.y2 = s->y2;
        segs[o++] = piece;
    }
    free(g);
    free(w->segs);
    w->segs = segs;
    w->nseg = o;
    return (long)n;
}
