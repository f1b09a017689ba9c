/*
 * robot_ai.h - what an AI hands the body that runs it.
 *
 * An AI is a step function and a few optional entries, gathered in one
 * table named robot_ai.  Every body finds the AI by that one name: botsim
 * looks it up in the shared object it loads (`--ai FILE.so`, `--ai FILE.c`,
 * the built-in `--ai topo`), the firmware's main() on the C167 links it
 * (`make firmware AI=DIR`), and the simulated C167 under `botsim
 * --firmware` is handed it.  So an AI is written once, against this header
 * and robot_api.h, and runs unchanged on all three; the project's own
 * topological AI (src/ai) is one more such AI, with no special case.
 *
 * The body calls, never from an interrupt:
 *   init()     once, before the first step (and again only if the body
 *              restarts the AI);
 *   step()     every ROBOT_STEP_MS milliseconds, from the main loop; it
 *              reads sensors, decides, commands the motors and returns at
 *              once: blocking moves and scans are polled, never waited
 *              for (robot_api.h);
 *   command()  an operator command (ROBOT_CMD_*), between steps; NULL if
 *              the AI takes none (the body then refuses commands);
 *   load()     a graph made earlier, before the first command; NULL if
 *              the AI keeps no graph.  It returns false to refuse it.
 *
 * C99, fixed-width types only: the header compiles for the C167 as for
 * the host.  ROBOT_AI_ABI changes whenever the table or robot_api.h
 * change incompatibly; a body refuses an AI built against another.
 */
#ifndef ROBOT_AI_H
#define ROBOT_AI_H

#include <stdbool.h>
#include <stddef.h> /* NULL, for an entry an AI has not */
#include <stdint.h>

#include "robot_api.h"

#define ROBOT_AI_ABI 1

typedef struct RobotAi {
    uint16_t abi;     /* ROBOT_AI_ABI as the AI was built */
    const char *name; /* a short name, for reports and the LCD */
    void (*init)(void);
    void (*step)(void);
    void (*command)(const RobotCommand *cmd);             /* or NULL */
    bool (*load)(const RobotNode *nodes, uint16_t count); /* or NULL */
} RobotAi;

/* The one table every AI defines, with ROBOT_AI below. */
extern const RobotAi robot_ai;

/* Define the AI's table: ROBOT_AI("wallfollow", wf_init, wf_step, NULL, NULL); */
#define ROBOT_AI(name_, init_, step_, command_, load_) \
    const RobotAi robot_ai = { .abi = ROBOT_AI_ABI, .name = (name_), .init = (init_), .step = (step_), \
                               .command = (command_), .load = (load_) }

#endif /* ROBOT_AI_H */
