/*
 * ai_loop.c - closing a loop (thesis 4.3.9).
 *
 * Back where a loop began, odometry disagrees with where the robot truly
 * is by the error gathered on the way round.  Where it truly is, is the
 * node it came back to, moved across the way by the difference of the
 * lanes when they differ by a lane's width (ai_loop_place: a wall met
 * again after another turn is followed further out or nearer in than it
 * was the first time).  That error is random, so it is
 * shared out: each node of the loop moves by the fraction of the loop's
 * length travelled when it was made, the first not at all, the last by
 * nearly the whole gap.  The nodes moved are marked for sending, so the
 * monitor's copy of the graph is corrected too.
 */
#include "ai_internal.h"

int16_t ai_loop_close(uint16_t loop, uint16_t at, int16_t now_x, int16_t now_y, int16_t fix_x, int16_t fix_y,
                      int32_t start_meter, int32_t end_meter)
{
    if (ai_graph_node(at) == 0) return 0;
    int32_t ex = (int32_t)fix_x - now_x, ey = (int32_t)fix_y - now_y;
    int32_t span = end_meter - start_meter;
    if (span <= 0) return 0;
    int16_t largest = 0;
    for (uint16_t i = 0; i < AI_POOL; i++) {
        AiNode *n = ai_graph_node(i);
        if (n == 0 || n->loop != loop || i == at) continue;
        int32_t f = n->meter - start_meter; /* how far round, in mm */
        if (f <= 0) continue;
        if (f > span) f = span;
        /* scale down to keep the products inside 32 bits */
        int32_t fs = f / 16, ss = span / 16;
        if (ss == 0) ss = 1;
        int32_t dx = ex * fs / ss, dy = ey * fs / ss;
        n->x = (int16_t)(n->x + dx);
        n->y = (int16_t)(n->y + dy);
        ai_graph_touch(i);
        int32_t mag = (dx < 0 ? -dx : dx) + (dy < 0 ? -dy : dy);
        if (mag > largest) largest = (int16_t)mag;
    }
    return largest;
}

bool ai_loop_place(const AiNode *a, uint8_t lane_now, int32_t *x_mm, int32_t *y_mm)
{
    *x_mm = (int32_t)a->x * 10;
    *y_mm = (int32_t)a->y * 10;
    if (a->lane == 0 || lane_now == 0) return false;
    int32_t off = ((int32_t)lane_now - a->lane) * 10;
    if (off < AI_LANE_SAME * 10 && off > -AI_LANE_SAME * 10) return false; /* the same lane, give or take */
    int32_t away = (int32_t)a->th * 10 + (a->side == ROBOT_SIDE_RIGHT ? 90000 : -90000);
    *x_mm += ai_mul_cos(off, away);
    *y_mm += ai_mul_sin(off, away);
    return true;
}
