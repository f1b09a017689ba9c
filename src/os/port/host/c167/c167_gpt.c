/*
 * c167_gpt.c - model of the GPT1/GPT2 timers T2..T6 as edge counters.
 *
 * Only counter mode is modelled, which is all the firmware uses (T5 and
 * T6 count shaft-encoder edges).  TxI selects rising, falling or both
 * edges; the model is told how many edges arrived and assumes they
 * alternate, so "rising only" counts every other one.  Counting is up
 * unless TxUD is set; passing 0xFFFF (or 0 downwards) requests TxIR.
 */
#include "os/port/host/c167/c167_host.h"

#include "os/port/os_port.h"

static struct {
    bool level[7]; /* TxIN level, for rising/falling-only counting */
} gpt;

static uint16_t gpt_addr(uint8_t t) { return (uint16_t)(C167_ADDR_T2 + 2u * (t - 2u)); }
static uint16_t gpt_con(uint8_t t) { return (uint16_t)(C167_ADDR_T2CON + 2u * (t - 2u)); }
static uint16_t gpt_ic(uint8_t t) { return (uint16_t)(C167_ADDR_T2IC + 2u * (t - 2u)); }

void c167_gpt_edges(uint8_t t, uint16_t edges)
{
    uint16_t con;
    uint16_t sel;
    uint32_t n = 0;
    uint16_t i;
    if (t < 2u || t > 6u || edges == 0u) return;
    con = SFR_AT(gpt_con(t));
    sel = (uint16_t)(con & 7u);
    for (i = 0; i < edges; i++) {
        gpt.level[t] = !gpt.level[t];
        if (sel == C167_TI_EDGE_BOTH || (sel == C167_TI_EDGE_RISE && gpt.level[t]) ||
            (sel == C167_TI_EDGE_FALL && !gpt.level[t])) {
            n++;
        }
    }
    if ((con & C167_TCON_TR) == 0u || ((con >> 3) & 7u) != C167_TM_COUNTER || n == 0u) return;
    {
        uint16_t v = SFR_AT(gpt_addr(t));
        uint32_t nv = (con & C167_TCON_TUD) ? (uint32_t)v - n : (uint32_t)v + n;
        if ((nv >> 16) != 0u) SFR_AT(gpt_ic(t)) |= C167_IC_IR;
        SFR_AT(gpt_addr(t)) = (uint16_t)nv;
    }
}
