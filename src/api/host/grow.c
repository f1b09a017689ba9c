/*
 * grow.c - the growable-array helper (grow.h).  The size is checked
 * against SIZE_MAX before it is multiplied, so a huge `need` fails
 * cleanly instead of wrapping into a small allocation.
 */
#include "api/host/grow.h"

#include <stdint.h>
#include <stdlib.h>

int grow_to(void **buf, size_t *cap, size_t need, size_t elem)
{
    if (need <= *cap) return 0;
    if (elem == 0 || need > SIZE_MAX / elem) return -1;
    size_t ncap = *cap ? *cap : 16;
    while (ncap < need) ncap = ncap > SIZE_MAX / 2 ? need : ncap * 2;
    if (ncap > SIZE_MAX / elem) ncap = need;
    void *nb = realloc(*buf, ncap * elem);
    if (nb == NULL) return -1;
    *buf = nb;
    *cap = ncap;
    return 0;
}
