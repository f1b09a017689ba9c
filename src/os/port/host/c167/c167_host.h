/*
 * c167_host.h - the simulated C167's peripheral models, for the board
 * (board.c) and for tests.  Not part of the firmware.
 *
 * Time advances in steps of CPU clocks (20 MHz).  c167_host_step() moves
 * every timer and peripheral on by one step, then lets the interrupt
 * controller call the ISRs whose requests are pending, highest priority
 * first.  Inputs from outside the chip (pin edges, analog levels, bytes on
 * RXD0) are given to the models before the step they happen in; an edge
 * may carry an offset into the step so that captures are exact.
 *
 * Each model reads and writes only the register file, as the hardware
 * does.  One convention replaces write detection: S0TBUF holds
 * C167_HOST_TBUF_EMPTY while the transmit buffer is empty, a value no
 * 8-bit write produces.
 */
#ifndef C167_HOST_H
#define C167_HOST_H

#include <stdbool.h>
#include <stdint.h>

#include "os/port/c167_regs.h"

#define C167_HOST_STEP_CLOCKS 200u /* 10 us: the board's quantum */
#define C167_HOST_TBUF_EMPTY 0xFFFFu

/* Error bits, sticky until reset: things real silicon would not survive
 * or the firmware should never do. */
#define C167_HOST_E_BAD_ADDR   0x01u /* access outside 0xF000..0xFFFF */
#define C167_HOST_E_NO_VECTOR  0x02u /* interrupt taken with no ISR bound */
#define C167_HOST_E_SAME_LEVEL 0x04u /* two enabled sources share ILVL/GLVL */
#define C167_HOST_E_STORM      0x08u /* an ISR kept re-requesting itself */

/* Whole chip */
void c167_host_reset(void);
void c167_host_step(uint32_t clocks);
uint64_t c167_host_clocks(void);
uint16_t c167_host_errors(void);
uint32_t c167_host_isr_count(int trap);
/* Service pending interrupts now (c167_host_step does this itself). */
void c167_host_dispatch(void);

/* CAPCOM1: T0/T1 and CC0..CC15 */
void c167_capcom_reset(void);
void c167_capcom_step(uint32_t clocks);
/* An edge on CCnIO `offset` clocks into the coming step. */
void c167_capcom_edge(uint8_t ch, bool rising, uint32_t offset);

/* GPT1/GPT2: `edges` edges on TxIN of timer 2..6 (counter mode) */
void c167_gpt_edges(uint8_t timer, uint16_t edges);

/* A/D converter */
void c167_adc_reset(void);
void c167_adc_step(uint32_t clocks);
void c167_adc_set_mv(uint8_t channel, uint16_t mv);
uint32_t c167_adc_conversions(uint8_t channel);

/* ASC0 */
void c167_asc_reset(void);
void c167_asc_step(uint32_t clocks);
uint16_t c167_asc_rx_push(const uint8_t *src, uint16_t n); /* bytes accepted */
uint16_t c167_asc_tx_pop(uint8_t *dst, uint16_t max);     /* bytes sent */
uint32_t c167_asc_byte_clocks(void);

/* SSC: the level of the clock line and the data line after an edge */
void c167_ssc_reset(void);
void c167_ssc_clock(bool clk, bool data);
uint32_t c167_ssc_words(void);
/* Called every chip step: an SSC out of operation (SSCEN clear) loses the
 * bits of a word in progress, as the real one does when it is disabled. */
void c167_ssc_poll(void);

/* PWM: the duty (permille) seen on POUTn at its pin */
uint16_t c167_pwm_permille(uint8_t ch);

#endif /* C167_HOST_H */
