/*
 * c167_regs.h - the Infineon C167 special function registers the firmware
 * uses, named as in the C167 user's manual.
 *
 * Drivers never touch an address directly: they write SFR(ADCON), and the
 * port (os_port.h) decides what that means - a volatile word at the real
 * address on the chip, a word in the simulated register file on the host.
 * Only the registers, bits and trap numbers navbot needs are listed.
 *
 * Where each fact comes from (docs/firmware.md keeps the same table):
 *   [V] read in an emulator's register map or peripheral model (the rizin
 *       C166 register profile, a C16x SoC emulator's CAPCOM model);
 *   [R] recalled from the C167CR user's manual and not checked against a
 *       source here - check these against the manual or the compiler's
 *       reg167.h before trusting a board to them.
 */
#ifndef C167_REGS_H
#define C167_REGS_H

#include <stdint.h>

/* CPU clock of the evaluation board (thesis 3.1.2). */
#define C167_FCPU_HZ 20000000ul

/* ---- SFR / ESFR addresses -------------------------------------------- */

/* CPU [V] */
#define C167_ADDR_PSW     0xFF10u

/* CAPCOM1 unit: timers T0/T1, CC0..CC15, their mode and IC registers [V] */
#define C167_ADDR_T0      0xFE50u
#define C167_ADDR_T1      0xFE52u
#define C167_ADDR_T0REL   0xFE54u
#define C167_ADDR_T1REL   0xFE56u
#define C167_ADDR_CC0     0xFE80u /* CCn at 0xFE80 + 2n */
#define C167_ADDR_CC1     0xFE82u
#define C167_ADDR_CC2     0xFE84u
#define C167_ADDR_CC4     0xFE88u
#define C167_ADDR_CC12    0xFE98u
#define C167_ADDR_CC13    0xFE9Au
#define C167_ADDR_T01CON  0xFF50u
#define C167_ADDR_CCM0    0xFF52u /* CC0..CC3 */
#define C167_ADDR_CCM1    0xFF54u /* CC4..CC7 */
#define C167_ADDR_CCM2    0xFF56u /* CC8..CC11 */
#define C167_ADDR_CCM3    0xFF58u /* CC12..CC15 */
#define C167_ADDR_CC0IC   0xFF78u /* CCnIC at 0xFF78 + 2n */
#define C167_ADDR_CC1IC   0xFF7Au
#define C167_ADDR_CC2IC   0xFF7Cu
#define C167_ADDR_CC4IC   0xFF80u
#define C167_ADDR_CC12IC  0xFF90u
#define C167_ADDR_CC13IC  0xFF92u
#define C167_ADDR_T0IC    0xFF9Cu
#define C167_ADDR_T1IC    0xFF9Eu

/* GPT1 / GPT2 timers [V] */
#define C167_ADDR_T2      0xFE40u
#define C167_ADDR_T3      0xFE42u
#define C167_ADDR_T4      0xFE44u
#define C167_ADDR_T5      0xFE46u
#define C167_ADDR_T6      0xFE48u
#define C167_ADDR_T2CON   0xFF40u
#define C167_ADDR_T3CON   0xFF42u
#define C167_ADDR_T4CON   0xFF44u
#define C167_ADDR_T5CON   0xFF46u
#define C167_ADDR_T6CON   0xFF48u
#define C167_ADDR_T2IC    0xFF60u
#define C167_ADDR_T3IC    0xFF62u
#define C167_ADDR_T4IC    0xFF64u
#define C167_ADDR_T5IC    0xFF66u
#define C167_ADDR_T6IC    0xFF68u
#define C167_ADDR_CRIC    0xFF6Au

/* A/D converter: ADDAT, ADCON, ADCIC, ADEIC [V]; P5 (its input port) [V] */
#define C167_ADDR_ADDAT   0xFEA0u
#define C167_ADDR_ADCON   0xFFA0u
#define C167_ADDR_ADCIC   0xFF98u
#define C167_ADDR_ADEIC   0xFF9Au
#define C167_ADDR_P5      0xFFA2u

/* ASC0 [V] */
#define C167_ADDR_S0TBUF  0xFEB0u
#define C167_ADDR_S0RBUF  0xFEB2u
#define C167_ADDR_S0BG    0xFEB4u
#define C167_ADDR_S0CON   0xFFB0u
#define C167_ADDR_S0TIC   0xFF6Cu
#define C167_ADDR_S0RIC   0xFF6Eu
#define C167_ADDR_S0EIC   0xFF70u

/* SSC [V] (SSCTB/SSCRB/SSCBR are ESFRs) */
#define C167_ADDR_SSCTB   0xF0B0u
#define C167_ADDR_SSCRB   0xF0B2u
#define C167_ADDR_SSCBR   0xF0B4u
#define C167_ADDR_SSCCON  0xFFB2u
#define C167_ADDR_SSCTIC  0xFF72u
#define C167_ADDR_SSCRIC  0xFF74u
#define C167_ADDR_SSCEIC  0xFF76u

/* PWM module [R]; PP0/PP1 match an emulator's name table [V] */
#define C167_ADDR_PW0     0xFE30u /* PWn at 0xFE30 + 2n */
#define C167_ADDR_PT0     0xF030u /* PTn at 0xF030 + 2n (ESFR) */
#define C167_ADDR_PP0     0xF038u /* PPn at 0xF038 + 2n (ESFR) */
#define C167_ADDR_PWMCON0 0xFF30u
#define C167_ADDR_PWMCON1 0xFF32u

/* Ports: P2, P3, P7 and their direction registers [V]; P8/DP8 [R] */
#define C167_ADDR_P2      0xFFC0u
#define C167_ADDR_DP2     0xFFC2u
#define C167_ADDR_P3      0xFFC4u
#define C167_ADDR_DP3     0xFFC6u
#define C167_ADDR_P7      0xFFD0u
#define C167_ADDR_DP7     0xFFD2u
#define C167_ADDR_P8      0xFFD4u
#define C167_ADDR_DP8     0xFFD6u

/* Word address of CCn, CCnIC, PWn, PPn for channel n. */
#define C167_ADDR_CCN(n)   ((uint16_t)(C167_ADDR_CC0 + 2u * (n)))
#define C167_ADDR_CCNIC(n) ((uint16_t)(C167_ADDR_CC0IC + 2u * (n)))
#define C167_ADDR_PWN(n)   ((uint16_t)(C167_ADDR_PW0 + 2u * (n)))
#define C167_ADDR_PPN(n)   ((uint16_t)(C167_ADDR_PP0 + 2u * (n)))

/* ---- Bits ---------------------------------------------------------- */

/* xxIC interrupt control registers [V] */
#define C167_IC_GLVL_MASK 0x0003u
#define C167_IC_ILVL_SHIFT 2
#define C167_IC_ILVL_MASK 0x003Cu
#define C167_IC_IE        0x0040u
#define C167_IC_IR        0x0080u
/* An enabled source at interrupt level `ilvl` (1..15), group level `glvl`
 * (0..3).  Each enabled source needs its own (ilvl, glvl) pair. */
#define C167_IC(ilvl, glvl) \
    ((uint16_t)(C167_IC_IE | ((uint16_t)(ilvl) << C167_IC_ILVL_SHIFT) | (uint16_t)(glvl)))

/* PSW [V] */
#define C167_PSW_IEN        0x0800u
#define C167_PSW_ILVL_SHIFT 12
#define C167_PSW_ILVL_MASK  0xF000u

/* T01CON [V]: T0 in the low byte, T1 in the high byte. */
#define C167_T01CON_T0I(p)  ((uint16_t)((p) & 7u))        /* fCPU / 2^(3+p) */
#define C167_T01CON_T0M     0x0008u                       /* counter mode */
#define C167_T01CON_T0R     0x0040u                       /* run */
#define C167_T01CON_T1I(p)  ((uint16_t)(((p) & 7u) << 8))
#define C167_T01CON_T1M     0x0800u
#define C167_T01CON_T1R     0x4000u

/* CCMx [V]: four bits per channel, channel n at bits 4*(n%4). */
#define C167_CCMOD_OFF       0u /* disabled */
#define C167_CCMOD_CAP_RISE  1u /* capture on a rising edge of CCnIO */
#define C167_CCMOD_CAP_FALL  2u
#define C167_CCMOD_CAP_BOTH  3u
#define C167_CCMOD_CMP0      4u /* compare mode 0: interrupt only */
#define C167_CCMOD_CMP1      5u /* compare mode 1: toggle the pin */
#define C167_CCMOD_CMP2      6u /* compare mode 2: once per period */
#define C167_CCMOD_CMP3      7u /* compare mode 3: set pin, clear on overflow */
#define C167_CCM_ACC         8u /* allocate the channel to T1 (else T0) */
#define C167_CCM_SHIFT(n)    (4u * ((n) & 3u))
#define C167_CCM_FIELD(n, v) ((uint16_t)((uint16_t)(v) << C167_CCM_SHIFT(n)))

/* GPT TxCON [R]: input select, mode, run. */
#define C167_TCON_TI(i)     ((uint16_t)((i) & 7u))
#define C167_TCON_TM(m)     ((uint16_t)(((m) & 7u) << 3))
#define C167_TCON_TR        0x0040u
#define C167_TCON_TUD       0x0080u
#define C167_TM_TIMER       0u
#define C167_TM_COUNTER     1u
#define C167_TI_EDGE_RISE   1u /* counter mode: count rising edges on TxIN */
#define C167_TI_EDGE_FALL   2u
#define C167_TI_EDGE_BOTH   3u

/* ADCON [R] */
#define C167_ADCON_ADCH_MASK 0x000Fu
#define C167_ADCON_ADM_SINGLE 0x0000u /* fixed channel, single conversion */
#define C167_ADCON_ADST     0x0080u
#define C167_ADCON_ADBSY    0x0100u
#define C167_ADCON_ADSTC(x) ((uint16_t)(((x) & 3u) << 12)) /* sample time */
#define C167_ADCON_ADCTC(x) ((uint16_t)(((x) & 3u) << 14)) /* conversion time */
/* ADDAT [R]: result in bits 0..9, channel in bits 12..15. */
#define C167_ADDAT_RESULT_MASK 0x03FFu
#define C167_ADDAT_CHNR_SHIFT 12

/* The converter's transfer function with VAREF = 5 V (10 bits).  The IR
 * tables and the host model both use it, so they agree by construction. */
#define C167_ADC_VAREF_MV 5000u
#define C167_ADC_COUNTS(mv) \
    ((uint16_t)(((uint32_t)(mv) * 1024u / C167_ADC_VAREF_MV) > 1023u ? 1023u \
                : ((uint32_t)(mv) * 1024u / C167_ADC_VAREF_MV)))

/* S0CON [R]; the layout agrees with a published init value 0xA011 (8-bit
 * asynchronous, receiver on, baud rate generator running). */
#define C167_S0CON_S0M_8N1  0x0001u
#define C167_S0CON_S0STP    0x0008u
#define C167_S0CON_S0REN    0x0010u
#define C167_S0CON_S0OE     0x0400u /* overrun error flag */
#define C167_S0CON_S0BRS    0x2000u
#define C167_S0CON_S0R      0x8000u
/* Baud rate with S0BRS = 0: fCPU / (32 * (S0BG + 1)). */
#define C167_S0BG_FOR(baud) ((uint16_t)(C167_FCPU_HZ / (32ul * (baud)) - 1u))

/* SSCCON [R] (programming-mode meaning of the bits). */
#define C167_SSCCON_BM(bits) ((uint16_t)(((bits) - 1u) & 0x0Fu)) /* data width */
#define C167_SSCCON_HB      0x0010u /* MSB first (else LSB first) */
#define C167_SSCCON_PH      0x0020u /* clock phase */
#define C167_SSCCON_PO      0x0040u /* clock idles high */
#define C167_SSCCON_REN     0x0200u /* receive error detection */
#define C167_SSCCON_MS      0x4000u /* master (else slave) */
#define C167_SSCCON_EN      0x8000u
#define C167_SSCCON_RE      0x0200u /* operating mode: receive error flag */

/* PWMCON0 / PWMCON1 [R] */
#define C167_PWMCON0_PTR(n) ((uint16_t)(1u << (n)))        /* timer n runs */
#define C167_PWMCON0_PTI(n) ((uint16_t)(1u << (4u + (n)))) /* fCPU/64 clock */
#define C167_PWMCON1_PEN(n) ((uint16_t)(1u << (n)))        /* output enable */
#define C167_PWMCON1_PM(n)  ((uint16_t)(1u << (4u + (n)))) /* centre aligned */

/* ---- Trap numbers (vector address = 4 * trap) ------------------------- */
/* Bare literals: the C166 compilers' interrupt keywords take a constant. */
/* CC0..CC15, T0, T1, T4, T5, T6, ADEIC, ASC0 and SSC [V]; T2, T3, CRIC and
 * ADCIC follow the same sequence [R]. */
#define C167_TRAP_CCN(n) (0x10 + (n))
#define C167_TRAP_CC1    0x11
#define C167_TRAP_CC2    0x12
#define C167_TRAP_CC4    0x14
#define C167_TRAP_CC12   0x1C
#define C167_TRAP_CC13   0x1D
#define C167_TRAP_T0     0x20
#define C167_TRAP_T1     0x21
#define C167_TRAP_T2     0x22
#define C167_TRAP_T3     0x23
#define C167_TRAP_T4     0x24
#define C167_TRAP_T5     0x25
#define C167_TRAP_T6     0x26
#define C167_TRAP_CR     0x27
#define C167_TRAP_ADC    0x28
#define C167_TRAP_ADE    0x29
#define C167_TRAP_S0T    0x2A
#define C167_TRAP_S0R    0x2B
#define C167_TRAP_S0E    0x2C
#define C167_TRAP_SSCT   0x2D
#define C167_TRAP_SSCR   0x2E
#define C167_TRAP_SSCE   0x2F
#define C167_TRAPS       0x80

#endif /* C167_REGS_H */
