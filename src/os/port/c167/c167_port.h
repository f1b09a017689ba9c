/*
 * c167_port.h - the real C167: registers at their addresses, interrupt
 * functions in the compiler's own syntax.
 *
 * Compiled for real by a C166 toolchain (make firmware) and, to keep the
 * portable code honest about 16-bit int, by avr-gcc in `make portcheck`.
 * avr-gcc knows no C166 interrupt keyword, so there C167_ISR makes an
 * ordinary function; the object code is only measured, never run.
 *
 * Any other compiler is refused.  The vectors are bound only by the
 * interrupt keyword (c167_vector_set does nothing on the chip), so a
 * compiler that fell through to plain functions would build an image in
 * which no interrupt ever runs: no kernel, no sensors, no radio.  A new
 * toolchain needs its own branch here, with its interrupt syntax or a
 * vector table that c167_vector_set fills.
 */
#ifndef C167_PORT_H
#define C167_PORT_H

#include <stdint.h>

#define SFR_AT(addr) (*(volatile uint16_t *)(uintptr_t)(addr))
#define SFR(name) SFR_AT(C167_ADDR_##name)

/* Interrupt syntax per compiler (predefined macros as recalled [R]):
 * Keil C166 defines __C166__ and writes `void f(void) interrupt 0x11`;
 * TASKING C166 defines _C166 and writes `interrupt (0x11) void f(void)`. */
#if defined(__C166__)
#define C167_ISR(fn, trap) void fn(void) interrupt trap
#elif defined(_C166)
#define C167_ISR(fn, trap) interrupt (trap) void fn(void)
#elif defined(NAVBOT_PORTCHECK)
#define C167_ISR(fn, trap) void fn(void); void fn(void)
#else
#error "c167_port.h: unknown C166 compiler (Keil __C166__ and TASKING _C166 are supported); add its interrupt syntax here"
#endif

/* Vectors are bound by the interrupt keyword at link time. */
#define c167_vector_set(trap, fn) ((void)(trap), (void)(fn))

#endif /* C167_PORT_H */
