/*
 * ai.h - the AI's entry points, called by whichever body runs it.
 *
 * The AI is a step function: the body calls ai_step() every ROBOT_STEP_MS
 * milliseconds (the IR refresh period) from its main loop, never from an
 * interrupt, and each call returns quickly.  Everything the AI learns about
 * the world comes through robot_api.h.  Operator commands arrive through
 * ai_command(); a graph made earlier can be handed in with ai_load()
 * (the thesis navigated the real robot on the simulator's graph).
 */
#ifndef AI_H
#define AI_H

#include <stdbool.h>
#include <stdint.h>

#include "robot_api.h"

/* Reset all AI state.  Mapping starts only when a command says so. */
void ai_init(void);

/* One step of the AI: read the sensors, decide, command the motors. */
void ai_step(void);

/* An operator command (see robot_api.h, ROBOT_CMD_*).  Takes effect at
 * the next step.  A command the AI cannot obey is refused with
 * SendStatus(ROBOT_STATUS_BAD_COMMAND, op). */
void ai_command(const RobotCommand *cmd);

/* Replace the AI's graph with `count` nodes (ids need not be dense).
 * Returns false, leaving the graph empty, if they do not fit the pool or
 * do not form a consistent graph.  Follow with ROBOT_CMD_AT. */
bool ai_load(const RobotNode *nodes, uint16_t count);

#endif
