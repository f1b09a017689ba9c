/*
 * bench_stat.h - the order statistics every benchmark reports: its
 * figures are medians (and bests) of repeated runs, since one run on a
 * shared machine scatters by several per cent.  Header-only: each bench
 * is one program of one file.
 */
#ifndef BENCH_STAT_H
#define BENCH_STAT_H

#include <stdlib.h>

/* qsort's comparison for doubles, ascending. */
static inline int bench_cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* The median of v[0..n) (n > 0); v is left sorted. */
static inline double bench_median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, bench_cmp_double);
    return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

#endif
