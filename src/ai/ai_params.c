/*
 * ai_params.c - the AI's tuning parameters.
 *
 * Every constant an operator might want to tune on the real robot (the
 * thesis tuned its follow-wall damping and landmark threshold by trial)
 * lives here, with its default and allowed range, and can be changed at
 * run time with the "set PARAM VALUE" command.  docs/ai.md lists them.
 */
#include "ai_internal.h"

typedef struct Param {
    int16_t def, lo, hi;
} Param;

static const Param table[P_COUNT] = {
    [P_SPEED] = { 4, 1, 9 },        [P_TARGET] = { 35, 20, 70 },     [P_KRATE] = { 155, 0, 1000 }, [P_KYAW] = { 60, 0, 500 },
    [P_KDIST] = { 23, 0, 500 },     [P_LM_MIN] = { 9, 3, 60 },       [P_JUMP] = { 6, 2, 40 },
    [P_LOSS_N] = { 6, 1, 40 },      [P_GAIN_N] = { 4, 1, 40 },       [P_FRONT_STOP] = { 30, 12, 100 },
    [P_TICKS90] = { 19, 1, 200 },   [P_APPROACH] = { 3, -50, 100 },  [P_CLOSE_DIST] = { 120, 20, 2000 },
    [P_PEEK] = { 90, 0, 200 },      [P_SEEK_MAX] = { 200, 20, 1000 }, [P_CONTACT_MAX] = { 80, 20, 120 },
    [P_SCALE] = { 990, 800, 1200 },  [P_MOUSE_UDEG] = { 26068, 0, 32767 }, [P_MOUSE_CPCM] = { 157, 1, 2000 },
};

static int16_t values[P_COUNT];

void ai_params_reset(void)
{
    for (uint8_t i = 0; i < P_COUNT; i++) values[i] = table[i].def;
}

int16_t ai_param(uint8_t which) { return which < P_COUNT ? values[which] : 0; }

bool ai_params_set(uint8_t which, int16_t value)
{
    if (which >= P_COUNT || value < table[which].lo || value > table[which].hi) return false;
    values[which] = value;
    return true;
}
