/*
 * os.h - booting the firmware and its main loop.
 *
 * The firmware has two priority levels (thesis 3.4.1).  Interrupt level:
 * the kernel's 1 ms blocks and the device interrupts, which only sample
 * hardware and queue raw data (and sequence the sonar and the PS/2 start,
 * which need hardware timing).  Main loop: everything that processes -
 * IR averaging, sonar ranges and classification, mouse packets, the radio
 * link - and the application: the AI's table (robot_ai.h), as every body
 * calls it.  The target's main() hands in the robot_ai the image was
 * linked with; tests hand in fakes.
 */
#ifndef OS_H
#define OS_H

#include <stdint.h>

#include "robot_ai.h"
#include "robot_api.h"

/* Initialise every module, enable interrupts, call ai->init.  `ai` (which
 * may be NULL, as may any entry but for what it then cannot do) must
 * outlive the firmware: init once, step every ROBOT_STEP_MS, command for
 * each operator command (robot_ai.h). */
void os_boot(const RobotAi *ai);

/* One pass of the main loop; the target calls it forever, the host board
 * once per simulated millisecond. */
void os_main_loop_once(void);

/* Hand an operator command to the application (the link calls it). */
void os_main_command(const RobotCommand *cmd);

/* Application steps taken since boot. */
uint32_t os_main_steps(void);

#endif /* OS_H */
