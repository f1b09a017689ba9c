/*
 * os_bump.c - two port nibbles into the Table 2-2 byte.
 */
#include "os/os_bump.h"

#include "os/os_pins.h"
#include "os/port/os_port.h"

void os_bump_init(void)
{
    SFR(DP7) &= (uint16_t)~OS_P7_BUMP_MASK;
    SFR(DP2) &= (uint16_t)~OS_P2_BUMP_MASK;
}

uint8_t os_bump_byte(void)
{
    uint16_t lo = (uint16_t)((SFR(P7) & OS_P7_BUMP_MASK) >> OS_P7_BUMP_SHIFT);
    uint16_t hi = (uint16_t)((SFR(P2) & OS_P2_BUMP_MASK) >> OS_P2_BUMP_LO_SHIFT);
    return (uint8_t)(lo | (uint16_t)(hi << 4));
}
