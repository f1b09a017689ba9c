/*
 * grow.h - the one growable-array helper: make room for `need` elements,
 * doubling, so that appending n elements costs O(n) copies in all.
 */
#ifndef GROW_H
#define GROW_H

#include <stddef.h>

/* Grow *buf (of *cap elements of `elem` bytes) to hold at least `need`.
 * Returns 0, or -1 when memory or size_t runs out (then *buf and *cap are
 * unchanged, the old block still valid). */
int grow_to(void **buf, size_t *cap, size_t need, size_t elem);

#endif
