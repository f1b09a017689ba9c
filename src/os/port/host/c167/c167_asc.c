/*
 * c167_asc.c - model of ASC0 in 8-bit asynchronous mode.
 *
 * A byte takes 10 bit times (start, 8 data, stop) at the rate set by
 * S0BG: fCPU / (32 * (S0BG + 1)) with S0BRS = 0, or / 48 with S0BRS = 1.
 * Transmit: a byte written to S0TBUF moves to the shift register when it
 * is free, which requests S0TIR; the shifted byte reaches the radio side
 * one byte time later.  Receive: bytes from the radio side arrive one byte
 * time apart while the receiver is enabled; each lands in S0RBUF and
 * requests S0RIR, and one that arrives while the previous request is still
 * pending sets S0OE and requests S0EIR (an overrun).
 */
#include "os/port/host/c167/c167_host.h"

#include "os/port/os_port.h"

#define ASC_RING 2048u /* power of two */

static struct {
    uint8_t rx[ASC_RING];
    uint16_t rx_head, rx_tail;
    uint8_t tx[ASC_RING];
    uint16_t tx_head, tx_tail;
    bool shifting;
    uint8_t shift;
    uint32_t tx_left;
    uint32_t rx_left;
} asc;

void c167_asc_reset(void)
{
    asc.rx_head = asc.rx_tail = 0;
    asc.tx_head = asc.tx_tail = 0;
    asc.shifting = false;
    asc.shift = 0;
    asc.tx_left = 0;
    asc.rx_left = 0;
}

uint32_t c167_asc_byte_clocks(void)
{
    uint32_t per_bit = (SFR(S0CON) & C167_S0CON_S0BRS) ? 48u : 32u;
    return 10u * per_bit * ((uint32_t)SFR(S0BG) + 1u);
}

uint16_t c167_asc_rx_push(const uint8_t *src, uint16_t n)
{
    uint16_t i;
    for (i = 0; i < n; i++) {
        uint16_t next = (uint16_t)((asc.rx_head + 1u) & (ASC_RING - 1u));
        if (next == asc.rx_tail) break;
        asc.rx[asc.rx_head] = src[i];
        asc.rx_head = next;
    }
    return i;
}

uint16_t c167_asc_tx_pop(uint8_t *dst, uint16_t max)
{
    uint16_t i = 0;
    while (i < max && asc.tx_tail != asc.tx_head) {
        dst[i++] = asc.tx[asc.tx_tail];
        asc.tx_tail = (uint16_t)((asc.tx_tail + 1u) & (ASC_RING - 1u));
    }
    return i;
}

static void asc_load(void)
{
    uint16_t tbuf = SFR(S0TBUF);
    if (asc.shifting || tbuf == C167_HOST_TBUF_EMPTY) return;
    asc.shift = (uint8_t)(tbuf & 0xFFu);
    asc.shifting = true;
    asc.tx_left = c167_asc_byte_clocks();
    SFR(S0TBUF) = C167_HOST_TBUF_EMPTY;
    SFR(S0TIC) |= C167_IC_IR;
}

static void asc_tx(uint32_t clocks)
{
    asc_load();
    if (!asc.shifting) return;
    if (asc.tx_left > clocks) {
        asc.tx_left -= clocks;
        return;
    }
    asc.shifting = false;
    {
        uint16_t next = (uint16_t)((asc.tx_head + 1u) & (ASC_RING - 1u));
        if (next != asc.tx_tail) {
            asc.tx[asc.tx_head] = asc.shift;
            asc.tx_head = next;
        }
    }
    asc_load(); /* back to back when the ISR has refilled S0TBUF */
}

static void asc_rx(uint32_t clocks)
{
    if ((SFR(S0CON) & C167_S0CON_S0REN) == 0u || asc.rx_tail == asc.rx_head) {
        asc.rx_left = 0;
        return;
    }
    if (asc.rx_left == 0u) asc.rx_left = c167_asc_byte_clocks();
    if (asc.rx_left > clocks) {
        asc.rx_left -= clocks;
        return;
    }
    asc.rx_left = 0;
    if (SFR(S0RIC) & C167_IC_IR) {
        SFR(S0CON) |= C167_S0CON_S0OE;
        SFR(S0EIC) |= C167_IC_IR;
    }
    SFR(S0RBUF) = asc.rx[asc.rx_tail];
    asc.rx_tail = (uint16_t)((asc.rx_tail + 1u) & (ASC_RING - 1u));
    SFR(S0RIC) |= C167_IC_IR;
}

void c167_asc_step(uint32_t clocks)
{
    if ((SFR(S0CON) & C167_S0CON_S0R) == 0u) return;
    asc_tx(clocks);
    asc_rx(clocks);
}
