/*
 * ai_internal.h - the AI's modules and how they talk (private to src/ai).
 *
 * The levels of the thesis (chapter 4.3.1): sensor gathering (odometry,
 * IR logging; the sonar's classification lives in the API), movement
 * (follow wall, turns, seeking a wall, blind moves, rooms) and the decision
 * level (mapping, navigation), over a fixed pool of graph nodes.  Movement
 * modules are polled state machines: a start function, then one step call
 * per AI step until they report how they ended; none ever waits.
 *
 * Portable C99 for a 16-bit-int C167: fixed-width types everywhere, no
 * floating point, no allocation, all state in static structures.
 */
#ifndef AI_INTERNAL_H
#define AI_INTERNAL_H

#include <stdbool.h>
#include <stdint.h>

#include "ai.h"
#include "robot_api.h"

#ifndef AI_POOL
#define AI_POOL 400 /* graph nodes; a compile-time option */
#endif

#define AI_NONE ROBOT_NODE_NONE

/* Debug text to the monitor; compiled out unless AI_DEBUG is defined. */
#ifdef AI_DEBUG
#define AI_SAY(text) SendText(text)
void ai_say(const char *what, int32_t a, int32_t b, int32_t c); /* "what a b c" */
#define AI_SAY3(what, a, b, c) ai_say(what, a, b, c)
#else
#define AI_SAY(text) ((void)0)
#define AI_SAY3(what, a, b, c) ((void)0)
#endif

/* ---- tuning parameters (ai_params.c); ROBOT_CMD_SET changes them ---------- */

enum {
    P_SPEED,          /* speed factor while following */
    P_TARGET,         /* side IR distance to keep, cm */
    P_KRATE,          /* following: rotation per cm/s of drift, x100 */
    P_KYAW,           /* blind: turn back this many hundredths of the heading error a second */
    P_KDIST,          /* rotation per cm off target, x100 */
    P_LM_MIN,         /* smallest landmark step, cm */
    P_JUMP,           /* a change this fast (cm per step) starts a transition */
    P_LOSS_N,         /* readings without a wall before contact counts as lost */
    P_GAIN_N,         /* readings with a wall before contact counts as gained */
    P_FRONT_STOP,     /* front IR reading that stops the robot, cm */
    P_TICKS90,        /* encoder ticks of a 90 degree turn on the spot */
    P_APPROACH,       /* extra cm driven past a lost wall before the scan */
    P_CLOSE_DIST,     /* loop closing: the largest gap accepted, cm */
    P_PEEK,           /* how far the mapper looks into a room, cm */
    P_SEEK_MAX,       /* the farthest a wall is sought after a turn, cm */
    P_CONTACT_MAX,    /* the farthest side reading that counts as a wall, cm */
    P_SCALE,          /* odometry: mm travelled per 1000 mm the encoders count */
    P_MOUSE_UDEG,     /* micro-degrees of turn per mouse Y count (0: ignore the mouse) */
    P_MOUSE_CPCM,     /* mouse counts per cm of floor */
    P_COUNT
};

void ai_params_reset(void);
int16_t ai_param(uint8_t which);
bool ai_params_set(uint8_t which, int16_t value);

/* ---- integer trigonometry (ai_trig.c): mdeg, Q14 sines ----------------------- */

int32_t ai_norm(int32_t mdeg);          /* into (-180000, 180000] */
int16_t ai_sin(int32_t mdeg);           /* Q14 */
int16_t ai_cos(int32_t mdeg);
int32_t ai_atan2(int32_t y, int32_t x); /* mdeg, (-180000, 180000] */
int32_t ai_mul_sin(int32_t v, int32_t mdeg); /* v sin, rounded, |v| < 2^30 */
int32_t ai_mul_cos(int32_t v, int32_t mdeg);
/* The offset (dx, dy) along the direction mdeg, and across it (left +). */
int32_t ai_along(int32_t dx, int32_t dy, int32_t mdeg);
int32_t ai_across(int32_t dx, int32_t dy, int32_t mdeg);
uint32_t ai_isqrt32(uint32_t v);

/* ---- odometry (ai_odo.c) ------------------------------------------------------ */

/* Dead reckoning along the measured heading (the mouse, else the commanded
 * rotation; the mouse's count, else the encoders, for distance).  Position
 * in mm, heading in mdeg counter-clockwise from the frame's +x.  `ref` is
 * the heading the robot means to hold (a wall's direction, or the old one
 * plus a turn); the yaw is the measured heading less it, and `dir`, the
 * robot's direction in the graph, the axis direction nearest to it. */
void ai_odo_init(void);
void ai_odo_update(void);
int32_t ai_odo_x(void);
int32_t ai_odo_y(void);
uint8_t ai_odo_dir(void);                  /* the axis direction nearest the reference heading */
uint8_t ai_odo_dir_of(int32_t mdeg);       /* the axis direction nearest a heading */
void ai_odo_set_dir(uint8_t dir);          /* heading and reference both that axis direction */
void ai_odo_set_pos(int32_t x_mm, int32_t y_mm);
int32_t ai_odo_meter(void); /* mm travelled forward (or back) in total */
int32_t ai_odo_along(uint8_t dir);            /* position along an axis direction, mm */
void ai_odo_set_along(uint8_t dir, int32_t v);
void ai_odo_command(int8_t angle);  /* the rotation factor now commanded */
int32_t ai_odo_heading(void);       /* measured heading, mdeg */
void ai_odo_set_heading(int32_t mdeg); /* ... corrected (the yaw kept) */
int32_t ai_odo_ref(void);           /* reference heading, mdeg */
void ai_odo_set_ref(int32_t mdeg);
int32_t ai_odo_yaw(void);           /* measured heading less the reference, mdeg ccw */
void ai_odo_yaw_set(int32_t mdeg);  /* moves the reference so that the yaw is mdeg */
void ai_odo_yaw_add(int32_t mdeg);
int32_t ai_odo_rot(void);           /* signed rotation measured since the mark, mdeg */
/* A straight wall followed, running `wall` mdeg, for `mm` more: sets the
 * building's grid, or corrects the heading towards it and says which of
 * the grid's directions it runs along (ai_odo.c). */
bool ai_odo_grid_wall(int32_t wall, int32_t mm, int32_t *axis); /* true: it runs along the grid, `axis` */
bool ai_odo_grid(int32_t *grid);    /* the grid's direction, mdeg 0..90000, once set */
void ai_odo_grid_reset(void);       /* learn it again (the heading has just been corrected) */
void ai_odo_rot_mark(void);
/* A rotation on the spot of `ticks` (MVTurn's argument) begins, and the
 * reference heading moves `axis` mdeg with it.  Odometry measures the
 * real turn (the mouse, else the encoders) once it has ended. */
void ai_odo_turn_begin(int16_t ticks, int32_t axis);
int16_t ai_odo_ticks_for(int32_t mdeg); /* MVTurn ticks for a turn, by the learnt ticks a quarter */
bool ai_odo_mouse_ok(void);          /* the mouse has been tracking the floor */
int16_t ai_odo_enc_scale(void);      /* learnt encoder scale, per mille */
int32_t ai_odo_t90(void);            /* learnt ticks of a quarter turn, x100 */
int32_t ai_odo_udeg(void);           /* the mouse's udeg a Y count in use */
void ai_odo_udeg_scale(int32_t num, int32_t den); /* correct it by num/den (a loop's heading error) */

uint8_t ai_odo_dir_add(uint8_t dir, int8_t quarters);
uint8_t ai_odo_dir_side(uint8_t heading, uint8_t side); /* the direction of that side */

/* ---- IR logging (ai_ir.c) -------------------------------------------------------- */

#define IR_SIDES 2 /* indexed by ROBOT_SIDE_* */
#define IR_LOG_N 16 /* change log entries kept per side */

/* One entry of a side's change log: the filtered distance became d (cm,
 * IR_NONE for contact lost) at time t (KRNLGetTicksL, ms). */
typedef struct IrChange {
    uint32_t t;
    int16_t d;
} IrChange;

void ai_ir_init(void);
void ai_ir_update(void);      /* sample all five sensors; once a step */
bool ai_ir_wall(uint8_t side); /* contact after the gap filter */
int16_t ai_ir_dist(uint8_t side); /* filtered distance, cm (meaningful with contact) */
int16_t ai_ir_raw(uint8_t side);  /* last reading, cm, 255 = none */
enum { AI_IR_FRONT, AI_IR_LFRONT, AI_IR_RFRONT, AI_IR_LEFT, AI_IR_RIGHT, AI_IR_N };
uint8_t ai_ir_reading(uint8_t which); /* this step's reading of sensor AI_IR_*, cm, IR_NONE = none */
/* Something beside the robot out to the sensor's reach, by the same gap
 * filter as contact: the median of the last readings that saw it, cm,
 * IR_NONE without.
 * Beyond P_CONTACT_MAX a wall is too far to follow, not to measure a
 * hallway's width by. */
int16_t ai_ir_seen(uint8_t side);
/* Drift towards (-) or away from (+) the wall, cm/s x 10, over the last
 * second of contact (by the samples' time stamps), and how far the
 * readings scatter about that trend (cm x 10); false until there is
 * enough history. */
bool ai_ir_slope(uint8_t side, int16_t *cm_s_x10, int16_t *scatter_x10);
uint8_t ai_ir_slope_n(void);      /* how many samples the last slope was fitted to */
void ai_ir_forget(uint8_t side);  /* drop the history (after a step change) */
uint8_t ai_ir_changes(uint8_t side); /* change log entries held, up to IR_LOG_N */
/* Change log entry `back` (0 = the newest); false past the oldest held. */
bool ai_ir_change(uint8_t side, uint8_t back, IrChange *out);
uint8_t ai_ir_front(void);        /* nearest of the three front IRs, cm */
bool ai_ir_front_blocked(void);   /* something in the path, close, two readings in a row */
int16_t ai_ir_stop_cm(void);      /* cm beyond the nose nearer than which a thing in the path blocks it */
/* Which front sensors saw the blockage: bit 0 front, 1 left front, 2 right front. */
uint8_t ai_ir_blocked_who(void);
/* The diagonal sensor on that side sees something in the path within
 * 45 cm of the bumper, two readings in a row: something standing out of
 * the wall ahead, seen while its edge is still in the beam. */
bool ai_ir_diag_blocked(uint8_t side);
#define AI_WHO_FRONT 1u
#define AI_WHO_LFRONT 2u
#define AI_WHO_RFRONT 4u
/* cm ahead of the bumper of the nearest reading in the path (1000: none),
 * and which sensors see something in the path, this step */
int16_t ai_ir_ahead(uint8_t *who);

/* The body and its front sensors (maps/robot.map), cm: the path kept
 * clear is the body's half-width and a margin either side. */
#define AI_HALF_W 13
#define AI_NOSE 18
/* A turn on the spot swings the body's corners out to 22 cm from the
 * centre (36 x 26 cm, the centre of rotation in its middle): the front
 * corner on the side turned towards and the rear corner on the other side
 * each end 9 cm past that side, once the turn passes 54 degrees; one
 * 15-degree step takes the rear corner 4 cm past.  The side sensors stand
 * 10 cm inside the sides, so a turn of 45 degrees or more wants
 * AI_ROOM_TURN cm on both sensors, and a step the side turned away from
 * AI_ROOM_STEP. */
#define AI_ROOM_TURN 21
#define AI_ROOM_STEP 16
#define AI_CORRIDOR 17
#define IR_FRONT_X 8 /* the front sensors stand 8 cm ahead of the centre ... */
#define IR_DIAG_Y 3  /* ... the diagonal ones 3 cm to either side */
void ai_ir_front_clear(void);     /* forget readings taken before a turn */

/* ---- points seen near (ai_near.c) ------------------------------------------------------- */

void ai_near_init(void);
void ai_near_update(void);       /* the readings within reach as points; once a step, after ai_ir_update */
int32_t ai_near_turn_room(void); /* mm to move straight (+ on) before a turn on the spot, 0: none */
uint8_t ai_near_n(void);          /* points kept, recent or not */
bool ai_near_front(uint8_t i, int32_t *x, int32_t *y); /* kept point i (odometry's frame, mm) if recent and seen by a front sensor facing within 30 degrees of now */
int32_t ai_near_path(uint8_t *side); /* mm beyond the nose to the nearest kept point in the path (INT32_MAX: none), its side */

/* ---- movement ------------------------------------------------------------------------ */

typedef enum {
    MOVE_RUNNING,
    MOVE_DONE,
    MOVE_FRONT,   /* stopped: something ahead */
    MOVE_BUMP,    /* stopped: a bump switch */
    MOVE_LOST,    /* follow wall: contact lost */
    MOVE_STEP,    /* follow wall: a landmark step */
    MOVE_LIMIT,   /* seek: no wall within reach */
    MOVE_BEND,    /* follow wall: the wall has bent by a corner's worth (ai_wall_bends) */
} MoveResult;

/* Follow wall (ai_wall.c). */
void ai_wall_init(void);
void ai_wall_start(uint8_t side);   /* a new wall: its lane is set from here */
void ai_wall_resume(uint8_t side);  /* the same wall after a step: keep the lane */
void ai_wall_regain(uint8_t side);  /* the same wall after a gap: keep the lane, re-place */
void ai_wall_pass(uint8_t side);    /* ... past something standing out of it, in the way now */
MoveResult ai_wall_step(void);
void ai_wall_last_step(bool *closer, int16_t *size); /* the step it stopped for */
/* How far the line of the wall's near face (the one the lane was set
 * from) is from the robot, cm: not thrown by a shelf set back. */
int16_t ai_wall_lane_distance(void);
void ai_wall_bends(bool on);  /* report bends: MOVE_BEND at 35 degrees, then every 90 */
int32_t ai_wall_bend(void);   /* mdeg the wall has bent since it began, towards the followed side + */
void ai_wall_bend_done(void); /* the bend reported is dealt with: the next at 90 degrees more */
int16_t ai_wall_bend_offset(void); /* cm the robot stands left (+) of its line before the bend began */
int32_t ai_wall_bend_line(void);   /* the direction the bend is measured from (the straight's, then a quarter on each time), mdeg */

/* Motor commands, turns, seeking a wall, blind moves (ai_motion.c). */
void ai_motion_motor_go(int8_t speed, int8_t angle);
void ai_motion_motor_stop(void);
int8_t ai_motion_heading_hold(int8_t limit); /* steering that turns the yaw back to 0 */
int32_t ai_motion_heading_hold_x1000(void);  /* ... before rounding, thousandths of a step */
int8_t ai_motion_steer_fine(int32_t u_x1000, int8_t limit); /* a fine command, dithered to steps */
void ai_motion_turn_start(int8_t quarters); /* + counter-clockwise */
void ai_motion_turn_mdeg(int32_t mdeg);     /* the reference turned by any angle, + counter-clockwise, and the robot to face it */
void ai_motion_turn_to(int32_t th);         /* turn to face heading th, mdeg: the reference from then on */
MoveResult ai_motion_turn_step(void);
void ai_motion_seek_start(uint8_t side, int16_t max_cm); /* straight on until a wall on `side` */
MoveResult ai_motion_seek_step(void);
void ai_motion_move_start(int16_t cm);      /* straight on (back if negative) by cm */
void ai_motion_nudge_start(int8_t away_side); /* a small turn away from a side (after a bump) */
void ai_motion_nudge_rot(int8_t rot);          /* ... counter-clockwise for rot > 0 */
void ai_motion_escape(uint8_t bumps, int16_t back_cm, int16_t *move_cm, int8_t *rot); /* after a bump: move, then nudge */
MoveResult ai_motion_move_step(void);
void ai_motion_init(void);
void ai_motion_stop(void);
bool ai_motion_bumped(void);

/* Rooms (ai_room.c): in up to max_cm avoiding objects, and out again. */
void ai_room_init(void);
void ai_room_enter_start(int16_t max_cm);
MoveResult ai_room_enter_step(void);
int16_t ai_room_entered(void);       /* cm actually entered */
void ai_room_leave_start(int16_t cm);
MoveResult ai_room_leave_step(void);

/* ---- the graph (ai_graph.c) ------------------------------------------------------------ */

typedef struct AiNode {
    uint8_t type;       /* ROBOT_NODE_*; 0 = free */
    uint8_t heading;    /* axis heading when made */
    uint8_t side;       /* wall side followed */
    uint8_t event;      /* landmark event */
    int16_t x, y;       /* cm, robot frame */
    int16_t size;       /* landmark size, cm */
    uint16_t link[ROBOT_DIRS];
    uint16_t loop;
    uint8_t path[ROBOT_DIRS];
    uint16_t parent;
    uint16_t next;      /* free list */
    int32_t meter;      /* odometer when made (loop closing; the order made) */
    int16_t th;         /* the measured heading when made, cdeg (the axis `heading` is its nearest) */
    bool dirty;         /* to be sent */
    uint8_t clone;      /* bit d: link[d] is a clone link (a guess, revisable) */
    uint8_t lane;       /* cm to the followed wall beside the robot when made; 0: none seen */
} AiNode;

void ai_graph_init(void);
uint16_t ai_graph_new(uint8_t type); /* AI_NONE when the pool is full */
AiNode *ai_graph_node(uint16_t id);  /* NULL for free or bad ids */
AiNode *ai_graph_pool(void);          /* the pool itself, AI_POOL nodes, type 0 free: for whole-pool scans */
uint16_t ai_graph_used(void);
void ai_graph_link(uint16_t a, uint8_t dir, uint16_t b);
void ai_graph_unlink(uint16_t a, uint8_t dir); /* both ends */
void ai_graph_touch(uint16_t id);    /* mark for sending */
void ai_graph_send_some(uint8_t max); /* SendNode up to max dirty nodes */
void ai_graph_to_robot(uint16_t id, RobotNode *out);
bool ai_graph_load(const RobotNode *nodes, uint16_t count);
bool ai_graph_dirty(void);
uint16_t ai_graph_max_loop(void);    /* the highest loop id in the graph (0: none) */

/* ---- shortest paths (ai_path.c): a search spread over steps --------------------------- */

void ai_path_start(uint16_t from, uint16_t to); /* to AI_NONE: every node's distance (ai_path_dist) */
/* Expand some nodes; true when finished (found or not). */
bool ai_path_step(void);
bool ai_path_found(void);
/* The route, from the first hop to the goal: route[0] is the node after
 * `from`.  Returns its length. */
uint16_t ai_path_route(uint16_t *route, uint16_t cap);
uint32_t ai_path_cost(void);
uint32_t ai_path_dist(uint16_t id); /* a settled node's distance from `from`; 0xFFFFFFFF: none */

/* ---- loop closing (ai_loop.c) ------------------------------------------------------------ */

/* The robot stands at decision node `at` (already in the graph), which is
 * where loop `loop` began; `now_x, now_y` (cm) is where odometry says it
 * is.  Spread the difference back over the loop's nodes in proportion to
 * the distance travelled to each, and mark them for sending.  Returns the
 * largest correction in cm. */
int16_t ai_loop_close(uint16_t loop, uint16_t at, int16_t now_x, int16_t now_y, int16_t fix_x, int16_t fix_y,
                      int32_t start_meter, int32_t end_meter);
/* Where the robot stands level with node `a` when it is `lane_now` cm
 * from the wall `a` was made beside (mm, robot frame): the node's place
 * moved away from that wall by the difference of the lanes.  False, and
 * the node's own place, when either lane is unknown (0) or they differ by
 * less than AI_LANE_SAME: a lane is measured to within a few centimetres
 * (the median of readings at the moment of an event, a face seen past a
 * cubicle's opening), and a difference of that size is no other lane but
 * the robot's own scatter about the mapper's, which the node's place
 * says better. */
#define AI_LANE_SAME 20
bool ai_loop_place(const AiNode *a, uint8_t lane_now, int32_t *x_mm, int32_t *y_mm);

/* ---- the decision level ------------------------------------------------------------------ */

void ai_map_init(void);
void ai_map_start(uint8_t side);                                 /* a first loop, here */
void ai_map_explore(uint16_t node, uint8_t dir, uint8_t side);   /* a new loop from a node */
void ai_map_blocks_only(bool on); /* explore all: give up a loop that goes round the outside */
bool ai_map_step(void);                                          /* false when mapping is over */
uint16_t ai_map_last_node(void);                                 /* the node mapping left the robot at, or AI_NONE: off the graph */

void ai_nav_init(void);
void ai_nav_goto(uint16_t goal);
bool ai_nav_rejoin(void);                                        /* off the graph: back onto it at the junction nearest; false if none */
void ai_nav_framed(void);                                        /* odometry now runs in the graph's frame (a map begun) */
void ai_nav_at(uint16_t node, uint8_t dir);
void ai_nav_set_current(uint16_t node);                          /* the robot is at node (mapping says); AI_NONE: off the graph */
bool ai_nav_step(void);                                          /* false when navigation is over */
bool ai_nav_succeeded(void);
uint16_t ai_nav_current(void);
uint16_t ai_nav_goal(void);

/* explore all (ai_explore.c): frontier exploration over the graph */
void ai_explore_init(void);
void ai_explore_start(void);
bool ai_explore_step(void); /* false when it is over */
bool ai_explore_succeeded(void);

/* Report a status once (the AI's status path). */
void ai_status(uint8_t status, uint16_t arg);

#endif
