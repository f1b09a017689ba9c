/*
 * os.h - booting the firmware and its main loop.
 *
 * The firmware has two priority levels (thesis 3.4.1).  Interrupt level:
 * the kernel's 1 ms blocks and the device interrupts, which only sample
 * hardware and queue raw data (and sequence the sonar and the PS/2 start,
 * which need hardware timing).  Main loop: everything that processes -
 * IR averaging, sonar ranges and classification, mouse packets, the radio
 * link - and the application, called through a table of hooks.  The
 * target's main() wires the hooks to the AI (ai.h); tests wire fakes.
 */
#ifndef OS_H
#define OS_H

#include <stdint.h>

#include "robot_api.h"

typedef struct OsAppHooks {
    void (*init)(void);                       /* once, after boot */
    void (*step)(void);                       /* every ROBOT_STEP_MS */
    void (*command)(const RobotCommand *cmd); /* an operator command */
} OsAppHooks;

/* Initialise every module, enable interrupts, call hooks->init.  `hooks`
 * (which may be NULL, as may any entry) must outlive the firmware. */
void os_boot(const OsAppHooks *hooks);

/* One pass of the main loop; the target calls it forever, the host board
 * once per simulated millisecond. */
void os_main_loop_once(void);

/* Hand an operator command to the application (the link calls it). */
void os_main_command(const RobotCommand *cmd);

/* Application steps taken since boot. */
uint32_t os_main_steps(void);

#endif /* OS_H */
