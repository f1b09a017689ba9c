/*
 * c167_ssc.c - model of the SSC as a receive-only slave.
 *
 * The external master (the PS/2 mouse) drives the clock; the model is told
 * every clock edge with the data line's level.  Clock polarity and phase
 * follow the user's manual as recalled [R]: SSCPO = 1 makes the idle clock
 * high, so the leading edge is the falling one; SSCPH = 1 latches data on
 * the leading edge, SSCPH = 0 on the trailing edge.  Bits go in LSB first
 * unless SSCHB; after SSCBM + 1 bits the word lands in SSCRB and SSCRIR is
 * requested.  A word completed while the previous request is still
 * pending sets the receive error flag and requests SSCEIR.  Clearing
 * SSCEN (programming mode) drops a word in progress [R].
 */
#include "os/port/host/c167/c167_host.h"

#include "os/port/os_port.h"

static struct {
    bool clk;
    uint16_t word;
    uint8_t bits;
    uint32_t words;
} ssc;

void c167_ssc_reset(void)
{
    ssc.clk = true;
    ssc.word = 0;
    ssc.bits = 0;
    ssc.words = 0;
}

uint32_t c167_ssc_words(void) { return ssc.words; }

void c167_ssc_poll(void)
{
    if ((SFR(SSCCON) & C167_SSCCON_EN) == 0u) {
        ssc.bits = 0;
        ssc.word = 0;
    }
}

void c167_ssc_clock(bool clk, bool data)
{
    uint16_t con = SFR(SSCCON);
    bool was = ssc.clk;
    bool leading;
    bool latch_on_leading;
    uint8_t width;
    ssc.clk = clk;
    if (was == clk) return;
    if ((con & C167_SSCCON_EN) == 0u || (con & C167_SSCCON_MS) != 0u) {
        ssc.bits = 0;
        ssc.word = 0;
        return;
    }
    leading = (con & C167_SSCCON_PO) ? (was && !clk) : (!was && clk);
    latch_on_leading = (con & C167_SSCCON_PH) != 0u;
    if (leading != latch_on_leading) return;
    width = (uint8_t)((con & 0x0Fu) + 1u);
    if (con & C167_SSCCON_HB) {
        ssc.word = (uint16_t)((ssc.word << 1) | (data ? 1u : 0u));
    } else if (data) {
        ssc.word |= (uint16_t)(1u << ssc.bits);
    }
    if (++ssc.bits < width) return;
    if (SFR(SSCRIC) & C167_IC_IR) {
        SFR(SSCCON) |= C167_SSCCON_RE;
        SFR(SSCEIC) |= C167_IC_IR;
    }
    SFR(SSCRB) = ssc.word;
    SFR(SSCRIC) |= C167_IC_IR;
    ssc.words++;
    ssc.word = 0;
    ssc.bits = 0;
}
