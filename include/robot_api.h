/*
 * robot_api.h - the one interface between the robot's AI and its body.
 *
 * This is the API of Kraut's thesis (chapter 2.4), with the function names
 * exactly as written there (including the thesis's spelling "Foward").  Two
 * bodies implement it: the simulator (src/sim, through the host dispatch in
 * src/api/host/robot_platform.c) and the C167 firmware (src/os).  The AI (src/ai)
 * includes this header, its own headers and the freestanding C headers, and
 * nothing else, so whatever runs on the simulator runs unchanged on the robot.
 *
 * Conventions
 *   - Fixed-width types throughout; the header is C99 and compiles on a
 *     compiler whose int is 16 bits.
 *   - Distances are centimetres, times milliseconds, unless a name says
 *     otherwise.
 *   - Angles in the robot frame are counter-clockwise positive: "left" is
 *     +90 degrees.  (The thesis listed sensor placements clockwise, right
 *     front at +15; the placement is the same, only the sign convention
 *     differs.)
 *   - Nothing here blocks.  "Blocking" calls start an action and report
 *     progress through MVIsBlocking() / SNRIsBlocking(); the AI polls.
 *
 * Additions to the thesis's list, each needed by a requirement the thesis
 * did not have, are marked "navbot:" below.
 */
#ifndef ROBOT_API_H
#define ROBOT_API_H

#include <stdbool.h>
#include <stdint.h>

/* ------------------------------------------------------------------------ */
/* Kernel (thesis 2.4.2)                                                     */

/* Milliseconds within the current second, 0..999.  The AI uses it to pace
 * itself at the rate the simulator runs it. */
uint16_t KRNLGetTicks(void);

/* Milliseconds since the robot was switched on (wraps after ~49 days). */
uint32_t KRNLGetTicksL(void);

/* navbot: the AI's step period.  Every body calls the AI's step this often
 * (the firmware's main loop, botsim by default), because a new IR reading
 * arrives this often (below). */
#define ROBOT_STEP_MS 35

/* ------------------------------------------------------------------------ */
/* Movement (thesis 2.4.3)                                                   */

/* Speed factors run -9..+9; each step is 5 cm/s (so 9 is 45 cm/s), negative
 * is backwards.  Values outside the range are clamped. */
#define MV_SPEED_MAX 9
#define MV_SPEED_CM_S 5

/* Rotation factors run -9..+9; +9 is +10 degrees per second (counter-
 * clockwise), i.e. each step is 10/9 deg/s.  Values outside are clamped. */
#define MV_ANGLE_MAX 9

/* One shaft-encoder tick is about 1.2 cm of track travel. */
#define SE_TICK_MM 12

/* Drive straight at speed factor `speed` until told otherwise.  The
 * platform ramps the tracks up to speed (no wheel-spinning start). */
void MVGoFoward(int8_t speed);

/* Drive at speed factor `speed` while turning at rotation factor `angle`
 * (counter-clockwise positive).  Used for small heading corrections. */
void MVGoFowardWA(int8_t speed, int8_t angle);

/* As MVGoFoward, but MVIsBlocking() stays true until the shaft encoders
 * have counted `ticks` (>0) ticks of travel; the robot then stops. */
void MVGoFowardT(int8_t speed, int16_t ticks);

/* Dead stop: motors off at once, no ramp down.  Clears nothing else: a
 * blocking move stopped this way stays blocking until MVReset (or its
 * timeout). */
void MVAllStop(void);

/* Rotate on the spot until each track has travelled |ticks| encoder ticks:
 * positive is counter-clockwise, negative clockwise.  Starts at the
 * platform's turning power at once (the real robot needs ~85% PWM duty to
 * start turning on carpet).  MVIsBlocking() is true until done. */
void MVTurn(int16_t ticks);

/* True while a MVGoFowardT or MVTurn has not finished. */
bool MVIsBlocking(void);

/* Abandon any blocking move (stops the robot) and clear the blocking flag;
 * used after a collision during a blocking move. */
void MVReset(void);

/* ------------------------------------------------------------------------ */
/* IR rangefinders, Sharp GP2D12 (thesis 2.4.4)                              */

/* Each returns the most recent reading in cm, 10..120, or IR_NONE when the
 * sensor detects nothing.  A new reading arrives about every 35 ms.  The
 * sensors are noisy, and noisier the further the target. */
#define IR_MIN_CM 10
#define IR_MAX_CM 120
#define IR_NONE 0xFF

uint8_t IRGetFrontD(void);  /* facing   0 degrees */
uint8_t IRGetRFrontD(void); /* facing -15 degrees (right of front) */
uint8_t IRGetLFrontD(void); /* facing +15 degrees (left of front) */
uint8_t IRGetLeftD(void);   /* facing +90 degrees */
uint8_t IRGetRightD(void);  /* facing -90 degrees */

/* ------------------------------------------------------------------------ */
/* Bump switches (thesis 2.4.5, table 2-2)                                   */

/* Bit set while that switch is pressed.  Two switches on each side. */
#define BMP_RIGHTFRONT 0x01u /* right side, front end */
#define BMP_RIGHTBACK  0x02u /* right side, back end */
#define BMP_REARRIGHT  0x04u /* rear, right end */
#define BMP_REARLEFT   0x08u /* rear, left end */
#define BMP_LEFTFRONT  0x10u /* left side, front end */
#define BMP_LEFTBACK   0x20u /* left side, back end */
#define BMP_FRONTRIGHT 0x40u /* front, right end */
#define BMP_FRONTLEFT  0x80u /* front, left end */

uint8_t BMPGetByte(void);

/* ------------------------------------------------------------------------ */
/* Shaft encoders (thesis 2.4.6)                                             */

/* Two independent software counters of encoder ticks (about 1.2 cm each):
 * counter 1 follows the left track, counter 2 the right track.  A tick
 * counts +1 when its track moves forwards and -1 backwards (the encoder
 * itself cannot tell direction; the motor driver knows which way it drives
 * the track).  Each counter wraps as an int16_t. */
int16_t SEGetTick1(void);
void SEResetTick1(void);
int16_t SEGetTick2(void);
void SEResetTick2(void);

/* ------------------------------------------------------------------------ */
/* Sonar, Polaroid 6500 on a stepper (thesis 2.4.7)                          */

#define SNR_MIN_CM 15
#define SNR_MAX_CM 1000

/* Pathway kinds reported by SNRGet3PointDistance. */
#define SNR_NONE    0 /* no scan taken yet */
#define SNR_HALLWAY 1 /* open path that continues: a hallway */
#define SNR_WALL    2 /* blocked close by */
#define SNR_UNKNOWN 3 /* an enclosed area: usually a room, maybe a short hall */

/* Order of the three directions in SNRGet3PointDistance's array. */
#define SNR_RIGHT   0
#define SNR_FORWARD 1
#define SNR_LEFT    2

/* True while a 3-point scan is under way. */
bool SNRIsBlocking(void);

/* Stop any scan, home the transducer to 0 degrees, clear results. */
void SNRReset(void);

/* Scan continuously straight ahead (the default mode), up to 10 readings
 * a second. */
void SNRSetFowardScan(void);

/* Latest forward reading in cm (15..1000).  Returns false, leaving
 * *distance alone, when there is no valid echo or no reading yet. */
bool SNRGetFowardDistance(int16_t *distance);

/* Start a 3-point scan: the transducer sweeps +-20 degrees in 3.6 degree
 * steps around -90 (right), 0 and +90 (left).  SNRIsBlocking() is true
 * until the scan is complete; then the forward scan resumes. */
void SNRSet3PointScan(void);

/* The pathway kind (SNR_HALLWAY, SNR_WALL, SNR_UNKNOWN) of the last
 * 3-point scan in each direction, in the order right, forward, left.
 * (The thesis typed the argument short *distance[]; it is an array of
 * three kinds.) */
void SNRGet3PointDistance(int16_t distance[3]);

/* ------------------------------------------------------------------------ */
/* Optical mouse (thesis 3.4.4.4) - an addition to the thesis's API          */

/* The PS/2 optical mouse between the treads, ahead of the turning centre,
 * counts the floor's motion under it: X along the robot's axis (+ when the
 * robot goes forwards), Y across it (+ to the left, so a counter-clockwise
 * turn on the spot counts up).  Counts since start, wrapping as int16_t;
 * take differences.  The thesis's robot could not use it (its mouse could
 * not keep up with a turn); a mouse that cannot track, or is absent, counts
 * too little or nothing, so a user should check it against the encoders. */
int16_t MSGetX(void);
int16_t MSGetY(void);

/* ------------------------------------------------------------------------ */
/* Miscellaneous (thesis 2.4.8)                                              */

/* Sound the piezo `numofbeeps` times, each `duration` ms on and off. */
void Beep(int16_t numofbeeps, int16_t duration);

/* The AI's topological graph, as it travels to the monitor.
 *
 * Positions are in the robot's own frame: the origin is where mapping
 * started and +x is the heading it started with.  Directions are the four
 * axis directions of that frame. */
#define ROBOT_DIR_E 0 /* +x: the initial heading */
#define ROBOT_DIR_N 1 /* +y */
#define ROBOT_DIR_W 2 /* -x */
#define ROBOT_DIR_S 3 /* -y */
#define ROBOT_DIRS 4

#define ROBOT_NODE_NONE 0xFFFFu

#define ROBOT_NODE_LANDMARK 1 /* a change in a side wall */
#define ROBOT_NODE_DECISION 2 /* a junction, with the pathway kinds around it */
#define ROBOT_NODE_UNKNOWN  3 /* an unexplored enclosed area (a room) */

#define ROBOT_SIDE_RIGHT 0
#define ROBOT_SIDE_LEFT  1

/* Landmark events: what the followed side wall did. */
#define ROBOT_LM_CLOSER  1 /* wall jumped closer by `size` cm */
#define ROBOT_LM_FURTHER 2 /* wall jumped further by `size` cm */
#define ROBOT_LM_GAIN    3 /* wall contact gained */
#define ROBOT_LM_LOSS    4 /* wall contact lost */

/* Decision nodes: state of the pathway in each direction (path[]). */
#define ROBOT_PATH_NONE     0 /* not known */
#define ROBOT_PATH_HALLWAY  1 /* a hallway not yet travelled */
#define ROBOT_PATH_WALL     2
#define ROBOT_PATH_UNKNOWN  3 /* a room */
#define ROBOT_PATH_EXPLORED 4 /* travelled: the link says where it leads */

typedef struct RobotNode {
    uint16_t id;
    uint8_t type;           /* ROBOT_NODE_* */
    uint8_t heading;        /* ROBOT_DIR_* the robot travelled when it made it */
    int16_t x, y;           /* cm, robot frame */
    uint16_t link[ROBOT_DIRS]; /* neighbour in each direction, or NONE */
    uint16_t loop;          /* id of the loop the node was mapped on */
    uint8_t side;           /* ROBOT_SIDE_* wall followed */
    uint8_t event;          /* landmark: ROBOT_LM_* */
    int16_t size;           /* landmark: size of the change in cm; decision: 0, or where the wall
                             * followed bends (a corner cut or rounded) how far the node stands
                             * to the left (+) or right of the lane along the wall before the
                             * bend, cm (never 0: the sign is the bend's) */
    uint8_t path[ROBOT_DIRS]; /* decision: ROBOT_PATH_* per direction */
    uint16_t parent;        /* unknown: its decision node; else NONE */
} RobotNode;

/* Send a new or changed node to the monitor.  Delivery is reliable: the
 * platform resends until the monitor acknowledges.  (The thesis passed an
 * index into the AI's global graph; navbot's AI keeps its graph private, so
 * the record itself is passed.) */
void SendNode(const RobotNode *node);

/* navbot: the AI's status path.  The AI reports what it is doing and why
 * it stopped; the simulator logs it, the firmware puts it in the periodic
 * status message.  `arg` is a node id or 0. */
#define ROBOT_STATUS_IDLE         0 /* waiting for a command */
#define ROBOT_STATUS_MAPPING      1
#define ROBOT_STATUS_LOOP_CLOSED  2 /* arg: node the loop closed on */
#define ROBOT_STATUS_NAVIGATING   3 /* arg: goal node */
#define ROBOT_STATUS_GOAL_REACHED 4 /* arg: goal node */
#define ROBOT_STATUS_POOL_FULL    5 /* graph pool exhausted; mapping stopped */
#define ROBOT_STATUS_LOST         6 /* gave up: could not follow the route */
#define ROBOT_STATUS_BAD_COMMAND  7 /* arg: the command's op */
#define ROBOT_STATUS_COLLISION    8 /* a bump switch fired */
#define ROBOT_STATUS_GAVE_UP      9 /* a loop given up: run past any plausible length (the AI's
                                     * bound, docs/ai.md) without coming back to where it began;
                                     * arg: the loop's first node (0 if none) */
#define ROBOT_STATUS_STUCK       10 /* mapping given up: no progress (scanned again and again at
                                     * one place); arg: the last node made (0 if none) */
#define ROBOT_STATUS_EXPLORED    11 /* explore all: no unexplored hallway is left; arg: the node
                                     * the robot then returns to (its start) */
void SendStatus(uint8_t status, uint16_t arg);

/* navbot: a short debug text for the monitor (at most 60 characters are
 * carried).  The AI's debug macro uses it; it never blocks. */
void SendText(const char *text);

/* navbot: a named number for the monitor, to watch any AI without writing
 * protocol code: botmon prints each as a JSON line and the live view plots
 * them over time.  `key` is 1 to ROBOT_VALUE_KEY_MAX printable ASCII
 * characters (no blank; longer keys are cut); a key with anything else is
 * dropped.  Best effort, like SendText: it never blocks, and a full queue
 * drops it (the status flags say so). */
#define ROBOT_VALUE_KEY_MAX 8
void SendValue(const char *key, int32_t value);

/* navbot: commands from the operator to the AI (the monitor's commands),
 * delivered through the AI's command entry point. */
#define ROBOT_CMD_NONE    0
#define ROBOT_CMD_MAP     1 /* start mapping here, following `side` */
#define ROBOT_CMD_EXPLORE 2 /* map a new loop from `node` heading `dir`, following `side` */
#define ROBOT_CMD_GOTO    3 /* navigate to `node` */
#define ROBOT_CMD_AT      4 /* the robot is at `node`, heading `dir` */
#define ROBOT_CMD_STOP    5 /* stop and wait */
#define ROBOT_CMD_SET     6 /* set tuning parameter `param` to `value` */

typedef struct RobotCommand {
    uint8_t op;     /* ROBOT_CMD_* */
    uint8_t dir;    /* ROBOT_DIR_* */
    uint8_t side;   /* ROBOT_SIDE_* */
    uint8_t param;  /* SET: parameter number */
    uint16_t node;  /* node id */
    int16_t value;  /* SET: new value */
} RobotCommand;

#endif /* ROBOT_API_H */
