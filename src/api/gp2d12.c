/*
 * gp2d12.c - the GP2D12 curve as an array, and integer interpolation on it
 * (gp2d12.h).  Kept apart from both bodies so that the simulator's sensor
 * model and the firmware's lookup table read one set of points.
 */
#include "api/gp2d12.h"

#define GP2D12_PT(cm, mv) { (cm), (mv) },
#define GP2D12_ONE(cm, mv) +1

const Gp2d12Point gp2d12_curve[] = { GP2D12_NEAR(GP2D12_PT) GP2D12_RANGE(GP2D12_PT) GP2D12_FAR(GP2D12_PT) };
const uint8_t gp2d12_curve_len = (uint8_t)(sizeof gp2d12_curve / sizeof gp2d12_curve[0]);
const uint8_t gp2d12_range_first = (uint8_t)(0 GP2D12_NEAR(GP2D12_ONE));
const uint8_t gp2d12_range_last = (uint8_t)(0 GP2D12_NEAR(GP2D12_ONE) GP2D12_RANGE(GP2D12_ONE) - 1);

uint16_t gp2d12_mv(uint16_t mm)
{
    uint8_t i;
    for (i = 1; i < gp2d12_curve_len; i++) {
        uint16_t a = (uint16_t)(gp2d12_curve[i - 1u].cm * 10u);
        uint16_t b = (uint16_t)(gp2d12_curve[i].cm * 10u);
        if (mm <= b) {
            int32_t va = gp2d12_curve[i - 1u].mv;
            int32_t vb = gp2d12_curve[i].mv;
            int32_t num = (vb - va) * (int32_t)(mm - a);
            int32_t den = (int32_t)(b - a);
            /* rounded to the nearest mV either way */
            return (uint16_t)(va + (num >= 0 ? num + den / 2 : num - den / 2) / den);
        }
    }
    return gp2d12_curve[gp2d12_curve_len - 1u].mv;
}

uint16_t gp2d12_mm(uint16_t mv)
{
    uint8_t i;
    if (mv >= gp2d12_curve[gp2d12_range_first].mv) return (uint16_t)(gp2d12_curve[gp2d12_range_first].cm * 10u);
    if (mv < gp2d12_curve[gp2d12_range_last].mv) return GP2D12_NONE;
    for (i = (uint8_t)(gp2d12_range_first + 1u); i <= gp2d12_range_last; i++) {
        if (mv >= gp2d12_curve[i].mv) {
            uint32_t span = (uint32_t)(gp2d12_curve[i - 1u].mv - gp2d12_curve[i].mv);
            uint32_t into = (uint32_t)(gp2d12_curve[i - 1u].mv - mv);
            uint32_t dmm = (uint32_t)(gp2d12_curve[i].cm - gp2d12_curve[i - 1u].cm) * 10u;
            return (uint16_t)(gp2d12_curve[i - 1u].cm * 10u + (dmm * into + span / 2u) / span);
        }
    }
    return (uint16_t)(gp2d12_curve[gp2d12_range_last].cm * 10u);
}
