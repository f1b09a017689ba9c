/*
 * robot_api_mock.h - a scripted fake body for the AI's unit suites.
 *
 * tests/mocks/robot_api_mock.c defines every function of robot_api.h over
 * one global, `mock`: a fake world that a test sets directly (the clock,
 * the five IR readings, the bump byte, the encoder counters, the mouse,
 * the sonar's busy flag and pathway kinds) and a record of what the AI did
 * with it (the last drive command, turns, stops, scans, and a log of every
 * SendNode and SendStatus).  Nothing moves by itself: mock_world_step()
 * advances the world by some milliseconds under the last drive command
 * (see the .c file's top comment for its kinematics), so a suite can run
 * a tiny closed loop, or none at all and set every reading by hand.
 *
 * cmocka hooks, off unless a test turns them on:
 *   mock.check |= MOCK_CHECK_GO;   MVGoFowardWA/MVGoFoward check_expected(speed), (angle)
 *   mock.check |= MOCK_CHECK_TURN; MVTurn check_expected(ticks)
 *   mock.check |= MOCK_CHECK_STATUS; SendStatus check_expected(status), (arg)
 *   mock.script |= MOCK_SCRIPT_IR(MOCK_IR_RIGHT); IRGetRightD() returns mock_type(uint8_t)
 *   mock.script |= MOCK_SCRIPT_TICKS; KRNLGetTicksL() returns mock_type(uint32_t)
 * so a test writes expect_value(SendStatus, status, ROBOT_STATUS_POOL_FULL)
 * or will_return_count(IRGetRightD, IR_NONE, 5).  With a check on and
 * nothing queued, any such call fails the test (cmocka's "no more values"):
 * a way to assert that a call does not happen.
 */
#ifndef ROBOT_API_MOCK_H
#define ROBOT_API_MOCK_H

#include <stdbool.h>
#include <stdint.h>

#include "robot_api.h"

/* The IR sensors, in the order of mock.ir[]. */
enum { MOCK_IR_FRONT, MOCK_IR_RFRONT, MOCK_IR_LFRONT, MOCK_IR_LEFT, MOCK_IR_RIGHT, MOCK_IR_N };

#define MOCK_CHECK_GO     0x01u
#define MOCK_CHECK_TURN   0x02u
#define MOCK_CHECK_STATUS 0x04u
#define MOCK_SCRIPT_IR(which) (1u << (which))
#define MOCK_SCRIPT_TICKS (1u << MOCK_IR_N)

#define MOCK_NODES_MAX 4096 /* SendNode calls logged */
#define MOCK_STATUS_MAX 512 /* SendStatus calls logged */

/* The fake robot's kinematics (mock_world_step), as the API promises. */
#define MOCK_TICKS90 19          /* encoder ticks of a 90-degree turn on the spot (P_TICKS90's default) */
#define MOCK_MOUSE_UDEG 26068    /* micro-degrees of turn per mouse Y count (P_MOUSE_UDEG's default) */
#define MOCK_MOUSE_CPCM 157      /* mouse counts per cm of floor (P_MOUSE_CPCM's default) */

typedef struct MockStatus {
    uint8_t status;
    uint16_t arg;
} MockStatus;

typedef struct Mock {
    /* ---- the world, as the AI reads it ---- */
    uint32_t now_ms;          /* KRNLGetTicksL; KRNLGetTicks is it mod 1000 */
    uint8_t ir[MOCK_IR_N];    /* cm, or IR_NONE */
    uint8_t bumps;            /* BMPGetByte */
    int16_t tick1, tick2;     /* SEGetTick1 (left track), SEGetTick2 (right) */
    int16_t mouse_x, mouse_y; /* MSGetX, MSGetY */
    bool mv_blocking;         /* MVIsBlocking */
    bool snr_blocking;        /* SNRIsBlocking */
    int16_t kinds[3];         /* SNRGet3PointDistance: right, forward, left */
    bool snr_valid;           /* SNRGetFowardDistance has a reading */
    int16_t snr_cm;

    /* ---- what the AI did ---- */
    int8_t speed, angle;      /* the drive in force: last MVGoFoward(WA); 0, 0 after a stop */
    uint32_t n_go;            /* MVGoFoward + MVGoFowardWA calls */
    uint32_t n_stop;          /* MVAllStop */
    uint32_t n_reset;         /* MVReset */
    uint32_t n_turn;          /* MVTurn */
    int16_t last_turn;        /* MVTurn's argument, last call */
    int16_t go_ticks;         /* MVGoFowardT's argument, last call */
    uint32_t n_scan;          /* SNRSet3PointScan */
    uint32_t n_snr_reset, n_snr_forward, n_beep, n_text, n_value;
    uint32_t n_nodes;         /* SendNode calls; the first MOCK_NODES_MAX are in nodes[] */
    RobotNode nodes[MOCK_NODES_MAX];
    uint32_t n_status;        /* SendStatus calls; the first MOCK_STATUS_MAX in status[] */
    MockStatus status[MOCK_STATUS_MAX];

    /* ---- hooks (see above) ---- */
    unsigned check;
    unsigned script;

    /* ---- mock_world_step's settings and state ---- */
    uint8_t scan_steps;       /* world steps a 3-point scan takes (default 3) */
    uint8_t turn_rate;        /* encoder ticks per track per world step of a turn (default 1) */
    int16_t mouse_permille;   /* the share of the floor's motion the mouse counts (default 0: no mouse) */
    int16_t rot_permille;     /* the share of a commanded rotation the robot really turns (default 1000) */
    double x_mm, y_mm;        /* the true pose (world frame, starts 0, 0) */
    double heading_deg;       /* ... counter-clockwise, starts 0 (facing +x) */
    int16_t turn_left;        /* ticks of the current MVTurn still to go, signed */
    int16_t go_left;          /* ticks of the current MVGoFowardT still to go */
    uint8_t scan_left;        /* world steps the current scan still takes */
    double enc_frac, mx_frac, my_frac; /* motion not yet a whole tick / count */
} Mock;

extern Mock mock;

/* Zero the world (every IR reading IR_NONE, no bumps, counters 0, no
 * scan) and the records; hooks off; defaults for world stepping. */
void mock_reset(void);

/* Advance the world by `ms` under the drive in force (and any turn, move
 * or scan under way): the clock, the pose, the encoders and the mouse. */
void mock_world_step(uint32_t ms);

/* The last SendNode of node `id`, or NULL if it was never sent. */
const RobotNode *mock_node(uint16_t id);
/* A node to hand to ai_load: `id` of `type` at (x, y) on loop 1, heading
 * east, with no parent, no links and no pathway kinds. */
RobotNode mock_new_node(uint16_t id, uint8_t type, int16_t x, int16_t y);
/* How many SendStatus(status, ...) calls there were. */
uint32_t mock_status_count(uint8_t status);
/* The last status sent (ROBOT_STATUS_IDLE, arg 0 when none was). */
MockStatus mock_last_status(void);

#endif
