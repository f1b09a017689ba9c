/*
 * host_port.h - the simulated C167 that the firmware runs on in tests and
 * under botsim.
 *
 * SFR() reaches a word of the simulated register file (0xF000..0xFFFF,
 * covering the ESFR and SFR areas) through c167_host_sfr(), so every
 * driver compiles unchanged.  Interrupt routines are plain functions that
 * the drivers bind with c167_vector_set(); the simulated interrupt
 * controller (c167_host.c) calls them by trap number, highest ILVL/GLVL
 * first.
 */
#ifndef HOST_PORT_H
#define HOST_PORT_H

#include <stdint.h>

volatile uint16_t *c167_host_sfr(uint16_t addr);

#define SFR_AT(addr) (*c167_host_sfr((uint16_t)(addr)))
#define SFR(name) SFR_AT(C167_ADDR_##name)

typedef void (*c167_isr_fn)(void);
void c167_vector_set(int trap, c167_isr_fn fn);

/* A prototype first keeps -Wmissing-prototypes quiet for ISRs, which are
 * deliberately not declared in any header. */
#define C167_ISR(fn, trap) void fn(void); void fn(void)

#endif /* HOST_PORT_H */
