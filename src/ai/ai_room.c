/*
 * ai_room.c - the unknown-area modules (thesis 4.3.6).
 *
 * Rooms do not fit a topological graph, so an unknown node is a place the
 * robot goes into a little way and comes out of the same way.  Entering:
 * slowly straight on, up to a limit, stopping short of anything ahead and
 * edging away from anything close at either side.  Leaving: straight back
 * out by the distance entered, so the robot ends where it started.
 */
#include "ai_internal.h"

#include <stddef.h>

#define ROOM_SPEED 2   /* 10 cm/s */
#define ROOM_AHEAD 35  /* cm: stop when the front IRs see this close */
#define ROOM_SIDE 18   /* cm: edge away from a side this close */

typedef struct Room {
    int32_t start;
    int32_t limit;
    int16_t entered;
} Room;

static Room r;

void ai_room_init(void) { r.start = r.limit = 0, r.entered = 0; }

void ai_room_enter_start(int16_t max_cm)
{
    r.start = ai_odo_meter();
    r.limit = (int32_t)max_cm * 10;
    r.entered = 0;
    ai_motion_motor_go(ROOM_SPEED, ai_motion_heading_hold(2));
}

int16_t ai_room_entered(void) { return r.entered; }

MoveResult ai_room_enter_step(void)
{
    r.entered = (int16_t)((ai_odo_meter() - r.start) / 10);
    if (ai_motion_bumped()) return MOVE_BUMP;
    uint8_t front = ai_ir_front();
    /* a corner kept from a diagonal sensor stops it too (ai_near_path) */
    bool kept = ai_near_path(NULL) <= (int32_t)(ROOM_AHEAD + IR_FRONT_X - AI_NOSE) * 10;
    if ((front != IR_NONE && front <= ROOM_AHEAD) || kept || ai_odo_meter() - r.start >= r.limit) {
        ai_motion_motor_stop();
        return MOVE_DONE;
    }
    int16_t l = ai_ir_raw(ROBOT_SIDE_LEFT), rt = ai_ir_raw(ROBOT_SIDE_RIGHT);
    int8_t angle = ai_motion_heading_hold(2);
    if (l != IR_NONE && l < ROOM_SIDE) angle = -3;
    if (rt != IR_NONE && rt < ROOM_SIDE) angle = (int8_t)(angle + 3);
    ai_motion_motor_go(ROOM_SPEED, angle);
    return MOVE_RUNNING;
}

void ai_room_leave_start(int16_t cm) { ai_motion_move_start((int16_t)-cm); }

MoveResult ai_room_leave_step(void) { return ai_motion_move_step(); }
