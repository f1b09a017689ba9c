/*
 * os_link.h - the wireless link on the robot (thesis 3.4.2.3), the codec
 * of src/api/link/link.h over ASC0.
 *
 * The radio module hands the C167 whole packets in UART frames (A5 LEN
 * DATA CRC8).  A kernel block takes received bytes from the ASC0 queue,
 * rebuilds packets, and gives each one from the PC (the master) to the
 * link's robot endpoint, which answers every packet with exactly one
 * (a blank one when there is nothing to send); the answer goes back
 * through the ASC0 transmit queue.  That happens at interrupt level, as
 * in the thesis, so a long AI step cannot make the master time out.  Nodes (SendNode) stay in the
 * endpoint's table and are framed again on each answer after
 * LINK_RESEND_MS without an acknowledgement: the robot never speaks
 * first, so resending rides on the master's polling.  The monitor's status
 * record, the sensors and the dead-reckoned pose are handed to the
 * endpoint as latest values.
 *
 * Status flags: LinkStatus.flags carries the LINK_SF_* of link.h; the
 * monitor events link.h has no flag for travel in the spare high bits
 * below (to be adopted into link.h).
 */
#ifndef OS_LINK_H
#define OS_LINK_H

#include <stdbool.h>
#include <stdint.h>

#include "robot_api.h"
#include "api/link/link.h"

#define OS_LINK_SF_MV_TIMEOUT 0x0400u /* a blocking move timed out */
#define OS_LINK_SF_MOUSE      0x0800u /* the PS/2 start sequence failed */
#define OS_LINK_SF_OVERRUN    0x1000u /* ASC0 receive overrun */
#define OS_LINK_SF_BAD_PACKET 0x2000u /* a corrupt packet from the radio */

#define OS_LINK_TELEMETRY_MS 250u /* sensors and pose */
#define OS_LINK_IDLE_MS 3u        /* line quiet: flush the UART deframer */
#define OS_LINK_FLUSH_PERCENT 75u /* endpoint queue level the monitor flushes at */

/* SendNode is reliable, but the endpoint's node table holds only
 * LINK_NODE_SLOTS nodes awaiting acknowledgement, and the AI sends a few
 * every step - at a loop closing every node it has moved, faster than the
 * radio can carry them.  Nodes that find the table full wait here (a newer
 * version of one replacing it in place) and go into the table as slots
 * free.  Only with this full too is a node refused (LINK_SF_NODES_FULL). */
#define OS_LINK_BACKLOG 128u

void os_link_init(void);

/* Main loop: commands -> the application; status and telemetry -> the
 * endpoint.  (Packets are answered by the link's kernel block.) */
void os_link_process(void);

/* SendNode / SendText */
void os_link_send_node(const RobotNode *node);
/* Nodes waiting for a slot in the endpoint's table. */
uint16_t os_link_backlog(void);
/* Nodes sent so far (first sends) and nodes not yet acknowledged (in the
 * endpoint's table or its backlog), read consistently with the kernel. */
void os_link_node_counts(uint32_t *sent, uint16_t *waiting);
void os_link_send_text(const char *text);
void os_link_send_value(const char *key, int32_t value); /* SendValue: best effort, as a text */

/* The endpoint and the UART deframer, for tests and diagnostics. */
const LinkRobot *os_link_robot(void);
const LinkUartStats *os_link_uart_stats(void);

#endif /* OS_LINK_H */
