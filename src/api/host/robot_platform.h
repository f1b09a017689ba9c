/*
 * robot_platform.h - host-side dispatch of robot_api.h.
 *
 * On the host one process can hold two bodies for the same AI: the
 * simulator's direct implementation and the C167 firmware running on a
 * simulated C167 (botsim --firmware).  Both cannot define IRGetFrontD() at
 * once, so on the host the API functions are defined once, in
 * robot_platform.c, and call through the table installed here.  A body
 * fills a RobotPlatform with its own functions and installs it before it
 * runs the AI.  On the real robot the firmware defines the API functions
 * directly and this file is not linked.
 *
 * Every entry receives the body's context pointer first.  An entry left
 * NULL makes the matching API call a harmless no-op returning "nothing"
 * (IR_NONE, false, 0), so a test can install a partial body.
 */
#ifndef ROBOT_PLATFORM_H
#define ROBOT_PLATFORM_H

#include "robot_api.h"

/* The five IR rangefinders, in the order the table takes them. */
enum { RP_IR_FRONT, RP_IR_RFRONT, RP_IR_LFRONT, RP_IR_LEFT, RP_IR_RIGHT, RP_IR_COUNT };

typedef struct RobotPlatform {
    void *ctx;
    uint32_t (*ticks)(void *ctx); /* ms since start; KRNLGetTicks derives from it */
    void (*go)(void *ctx, int8_t speed, int8_t angle);
    void (*go_ticks)(void *ctx, int8_t speed, int16_t ticks);
    void (*all_stop)(void *ctx);
    void (*turn)(void *ctx, int16_t ticks);
    bool (*mv_blocking)(void *ctx);
    void (*mv_reset)(void *ctx);
    uint8_t (*ir)(void *ctx, int which);
    uint8_t (*bumps)(void *ctx);
    int16_t (*se_get)(void *ctx, int counter); /* counter 1 or 2 */
    void (*se_reset)(void *ctx, int counter);
    bool (*snr_blocking)(void *ctx);
    void (*snr_reset)(void *ctx);
    void (*snr_forward)(void *ctx);
    bool (*snr_distance)(void *ctx, int16_t *distance);
    void (*snr_3point)(void *ctx);
    void (*snr_kinds)(void *ctx, int16_t kinds[3]);
    void (*beep)(void *ctx, int16_t count, int16_t duration);
    void (*send_node)(void *ctx, const RobotNode *node);
    void (*send_status)(void *ctx, uint8_t status, uint16_t arg);
    void (*send_text)(void *ctx, const char *text);
    void (*send_value)(void *ctx, const char *key, int32_t value);
    int16_t (*mouse)(void *ctx, int axis); /* 0 X, 1 Y */
} RobotPlatform;

/* Install `p` (which must outlive its use) as the body behind the API;
 * NULL uninstalls.  Returns the previous one. */
const RobotPlatform *robot_platform_set(const RobotPlatform *p);
const RobotPlatform *robot_platform_get(void);

#endif
