/*
 * ai.c - the AI's entry points and its top level.
 *
 * ai_step() runs the sensor level (odometry, IR logging), sends a few
 * pending nodes, then the decision module in charge: the mapper or the
 * navigator, or nothing while the AI waits for a command.  A command
 * arriving between steps is kept and acted on at the start of the next, so
 * nothing the operator does ever runs inside another module's step.  Every
 * change of what the AI is doing goes out as a status (robot_api.h).
 */
#include "ai_internal.h"
#include "robot_ai.h"

#include <string.h>

#define SENDS_PER_STEP 4
#define CMD_QUEUE 4 /* commands that may arrive between two steps */

typedef enum { MODE_IDLE, MODE_MAP, MODE_NAV, MODE_EXPLORE, MODE_REJOIN } Mode;

typedef struct Ai {
    Mode mode;
    RobotCommand queue[CMD_QUEUE];
    uint8_t head, count;
    RobotCommand cmd;   /* the one being acted on */
    bool started;
} Ai;

static Ai ai;

void ai_status(uint8_t status, uint16_t arg) { SendStatus(status, arg); }

#ifdef AI_DEBUG
/* Debug text with three numbers, without stdio. */
static char *put_num(char *p, int32_t v)
{
    char tmp[12];
    uint8_t n = 0;
    uint32_t u = v < 0 ? (uint32_t)-v : (uint32_t)v;
    do {
        tmp[n++] = (char)('0' + u % 10);
        u /= 10;
    } while (u);
    *p++ = ' ';
    if (v < 0) *p++ = '-';
    while (n) *p++ = tmp[--n];
    return p;
}

void ai_say(const char *what, int32_t a, int32_t b, int32_t c)
{
    char buf[80];
    char *p = buf;
    while (*what && p < buf + 40) *p++ = *what++;
    p = put_num(p, a);
    p = put_num(p, b);
    p = put_num(p, c);
    *p = '\0';
    SendText(buf);
}
#endif

void ai_init(void)
{
    memset(&ai, 0, sizeof ai);
    ai_params_reset();
    ai_odo_init();
    ai_ir_init();
    ai_near_init();
    ai_motion_init();
    ai_wall_init();
    ai_room_init();
    ai_graph_init();
    ai_map_init();
    ai_nav_init();
    ai_explore_init();
    SNRReset();
    SNRSetFowardScan();
}

/* Commands are queued, one acted on per step, so that two sent back to
 * back ("at 3 east" then "goto 9") both count; a full queue drops the
 * newest and says so. */
void ai_command(const RobotCommand *cmd)
{
    if (ai.count == CMD_QUEUE) {
        ai_status(ROBOT_STATUS_BAD_COMMAND, cmd->op);
        return;
    }
    ai.queue[(ai.head + ai.count) % CMD_QUEUE] = *cmd;
    ai.count++;
}

bool ai_load(const RobotNode *nodes, uint16_t count)
{
    ai_nav_init();
    return ai_graph_load(nodes, count);
}

static void go_idle(void)
{
    ai_motion_motor_stop();
    ai.mode = MODE_IDLE;
    ai_status(ROBOT_STATUS_IDLE, ai_nav_current()); /* ROBOT_NODE_NONE: off the graph */
}

static void refuse(void) { ai_status(ROBOT_STATUS_BAD_COMMAND, ai.cmd.op); }

/* Off the graph, a goto or an explore first goes back onto it at the
 * junction nearest where odometry puts it (ai_nav_rejoin), then is acted
 * on from there; with none near, refused. */
static void rejoin_or_refuse(void)
{
    if (!ai_nav_rejoin()) {
        refuse();
        go_idle();
        return;
    }
    ai_status(ROBOT_STATUS_NAVIGATING, ai_nav_goal());
    ai.mode = MODE_REJOIN;
}

static void act(const RobotCommand *c)
{
    switch (c->op) {
    case ROBOT_CMD_MAP:
        if (c->side > 1) {
            refuse();
            return;
        }
        ai_odo_set_pos(0, 0);
        ai_odo_set_dir(ROBOT_DIR_E);
        ai_nav_framed();
        ai_map_start(c->side);
        ai.mode = MODE_MAP;
        return;
    case ROBOT_CMD_EXPLORE:
        if (c->node == AI_NONE) {
            /* explore all: from where the robot stands, on a graph or not */
            ai_explore_start();
            ai.mode = MODE_EXPLORE;
            return;
        }
        if (c->side > 1 || c->dir > 3 || ai_graph_node(c->node) == 0 || ai_graph_node(c->node)->type != ROBOT_NODE_DECISION) {
            refuse();
            go_idle();
            return;
        }
        if (ai_nav_current() == AI_NONE) {
            rejoin_or_refuse();
            return;
        }
        ai_map_explore(c->node, c->dir, c->side);
        ai.mode = MODE_MAP;
        return;
    case ROBOT_CMD_GOTO:
        if (ai_graph_node(c->node) == 0) {
            refuse();
            go_idle();
            return;
        }
        if (ai_nav_current() == AI_NONE) {
            rejoin_or_refuse();
            return;
        }
        ai_status(ROBOT_STATUS_NAVIGATING, c->node);
        ai_nav_goto(c->node);
        ai.mode = MODE_NAV;
        return;
    case ROBOT_CMD_AT:
        if (ai_graph_node(c->node) == 0 || c->dir > 3) {
            refuse();
            return;
        }
        ai_nav_at(c->node, c->dir);
        go_idle();
        return;
    case ROBOT_CMD_STOP:
        SNRReset();
        SNRSetFowardScan();
        /* stopped between nodes: the robot is off the graph until "at"
         * says where it is (a goto from here would start from a node it
         * left) */
        if (ai.mode != MODE_IDLE) ai_nav_set_current(AI_NONE);
        go_idle();
        return;
    case ROBOT_CMD_SET:
        if (!ai_params_set(c->param, c->value)) refuse();
        return;
    default:
        refuse();
        return;
    }
}

static void do_command(void)
{
    ai.cmd = ai.queue[ai.head];
    ai.head = (uint8_t)((ai.head + 1) % CMD_QUEUE);
    ai.count--;
    act(&ai.cmd);
}

void ai_step(void)
{
    if (!ai.started) {
        ai.started = true;
        ai_status(ROBOT_STATUS_IDLE, AI_NONE); /* nowhere on a graph yet */
    }
    ai_odo_update();
    ai_ir_update();
    ai_near_update();
#ifdef AI_DEBUG
    static uint16_t dbg_n;
    if (++dbg_n % 20 == 0) {
        int32_t grid;
        bool gs = ai_odo_grid(&grid);
        AI_SAY3("yaw", ai_odo_yaw(), ai_odo_heading(), gs ? grid : -1);
        AI_SAY3("pos", ai_odo_x() / 10, ai_odo_y() / 10, ai_odo_meter() / 10);
    }
#endif
    ai_graph_send_some(SENDS_PER_STEP);
    if (ai.count) do_command();
    switch (ai.mode) {
    case MODE_MAP:
        if (!ai_map_step()) {
            ai_nav_set_current(ai_map_last_node());
            go_idle();
        }
        break;
    case MODE_EXPLORE:
        if (!ai_explore_step()) {
            if (ai_explore_succeeded()) ai_status(ROBOT_STATUS_GOAL_REACHED, ai_nav_current());
            go_idle();
        }
        break;
    case MODE_REJOIN:
        if (ai_nav_step()) break;
        if (ai_nav_succeeded()) {
            act(&ai.cmd); /* on the graph again: the command from here */
        } else {
            ai_status(ROBOT_STATUS_LOST, 0);
            ai_nav_set_current(AI_NONE);
            go_idle();
        }
        break;
    case MODE_NAV:
        if (!ai_nav_step()) {
            if (ai_nav_succeeded()) {
                ai_status(ROBOT_STATUS_GOAL_REACHED, ai_nav_current());
            } else {
                /* lost says the last node passed; the robot is past it,
                 * off the graph */
                ai_status(ROBOT_STATUS_LOST, ai_nav_current() == AI_NONE ? 0 : ai_nav_current());
                ai_nav_set_current(AI_NONE);
            }
            go_idle();
        }
        break;
    default:
        break;
    }
}

/* The AI's table, as every body finds an AI (robot_ai.h). */
ROBOT_AI("topo", ai_init, ai_step, ai_command, ai_load);
