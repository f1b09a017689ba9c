/*
 * os_bump.h - the eight bump switches (thesis 3.4.4.1).
 *
 * The switches are buffered by Schmitt triggers on the interface board and
 * read directly when the AI polls: a port read is as cheap as a queue
 * read.  A pressed switch reads high.  P7.4-P7.7 carry the right side and
 * rear switches, P2.0-P2.3 the left side and front (see os_pins.h for why
 * not P8.0-P8.3 as the thesis lists).
 */
#ifndef OS_BUMP_H
#define OS_BUMP_H

#include <stdint.h>

void os_bump_init(void);

/* The Table 2-2 byte: BMP_* bits of the switches pressed now. */
uint8_t os_bump_byte(void);

#endif /* OS_BUMP_H */
