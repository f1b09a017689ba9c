/*
 * bench_qt_box2d.h - bench_qt's Box2D peer (bench_qt_box2d.cc, C++),
 * behind a C interface: build a Box2D world of segments, cast rays, free.
 */
#ifndef BENCH_QT_BOX2D_H
#define BENCH_QT_BOX2D_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct BenchQtBox2d BenchQtBox2d;

/* A world of nseg segments, xy[4 i .. 4 i + 3] = x1 y1 x2 y2 in cm; NULL
 * out of memory. */
BenchQtBox2d *bench_qt_box2d_build(const double *xy, size_t nseg);

/* The nearest segment the ray from (x, y) along the unit (dx, dy) meets
 * within len cm: its distance in *t and index in *seg.  False: none. */
bool bench_qt_box2d_ray(BenchQtBox2d *p, double x, double y, double dx, double dy, double len, double *t,
                        uint32_t *seg);

void bench_qt_box2d_free(BenchQtBox2d *p);

#ifdef __cplusplus
}
#endif

#endif
