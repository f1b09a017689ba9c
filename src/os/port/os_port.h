/*
 * os_port.h - what the portable firmware may assume about the machine.
 *
 * The kernel and drivers in src/os/ are written against this header and
 * c167_regs.h only.  A port below provides:
 *
 *   SFR(NAME)          the register NAME as an lvalue of type volatile
 *                      uint16_t (NAME as in c167_regs.h: SFR(ADCON))
 *   SFR_AT(addr)       the same for a computed address (CCn, PWn)
 *   C167_ISR(fn, trap) the head of an interrupt service routine
 *   c167_vector_set(trap, fn)
 *                      bind an ISR to its trap where the binding is made at
 *                      run time (the host); the chip binds at link time
 *   c167_lcd_flush(fb) copy the 1024-byte framebuffer to the display
 *
 * Two ports exist, as FreeRTOS keeps a portable core above thin ports:
 *   port/c167  the real part (real addresses, compiler interrupt syntax);
 *              chosen by OS_PORT_C167 (make firmware) or by
 *              NAVBOT_PORTCHECK (avr-gcc compiling it for `make portcheck`)
 *   port/host  a simulated C167 that tests and botsim step tick by tick
 */
#ifndef OS_PORT_H
#define OS_PORT_H

#include <stdint.h>

#include "os/port/c167_regs.h"

#if defined(OS_PORT_C167) || defined(NAVBOT_PORTCHECK)
#include "os/port/c167/c167_port.h"
#else
#include "os/port/host/c167/host_port.h"
#endif

/* Critical sections for main-loop code that shares data with an ISR.
 * Clearing PSW.IEN masks every interrupt; the state saved is only the old
 * IEN bit, so sections nest.  The host port reads the same PSW bit. */
#define OS_IRQ_SAVE(state) \
    do { \
        (state) = (uint16_t)(SFR(PSW) & C167_PSW_IEN); \
        SFR(PSW) &= (uint16_t)~C167_PSW_IEN; \
    } while (0)
#define OS_IRQ_RESTORE(state) \
    do { \
        if ((state) != 0u) SFR(PSW) |= C167_PSW_IEN; \
    } while (0)

void c167_lcd_flush(const uint8_t *fb);

#endif /* OS_PORT_H */
