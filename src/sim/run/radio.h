/*
 * radio.h - the simulated radio: two half-duplex 32-byte-packet modules
 * and the air between them, owned by botsim.
 *
 * A Radio carries packets between a robot-side port and a PC-side port
 * under a channel model: limited bandwidth, a fixed latency, packet loss,
 * byte corruption and the modules' half-duplex turnaround.  Everything
 * random comes from one seeded generator, so a run is repeatable from its
 * seed.  The caller owns time: radio_step() once per simulated millisecond.
 *
 * Ports
 *   robot side   RADIO_ROBOT_ENDPOINT (default): an internal LinkRobot that
 *                answers at once; the simulator's SendNode/SendStatus/
 *                SendText feed it through radio_robot().
 *                RADIO_ROBOT_UART: raw bytes to and from a simulated C167's
 *                ASC0 in the module's UART framing (link.h, link_uart_*):
 *                radio_uart_from_robot() / radio_uart_to_robot().
 *   PC side      RADIO_PC_MONITOR (default): an internal LinkMaster, the
 *                simulated monitor; radio_set_monitor() gives it a function
 *                that sees every message (to rebuild the graph).
 *                RADIO_PC_PTY: a pseudo-terminal; a live botmon opens its
 *                slave path and is the master (radio_open_pty()).
 *
 * Channel model, per packet of n bytes:
 *   airtime  = ceil((n + overhead) * 1000 / bandwidth) ms, the air is busy
 *              and both modules deaf to anything else meanwhile;
 *   arrival  = end of airtime + latency;
 *   the receiving module can transmit again turnaround ms after arrival;
 *   lost with probability `loss` (the log still records it);
 *   each byte replaced (XOR with a random non-zero byte) with probability
 *   `corrupt`.
 * A module holds one packet that its host gave it while it could not
 * transmit (air busy, turnaround) and sends it when it can; a second one
 * given meanwhile is dropped, as the thesis's module ignored a request it
 * could not serve (counted as lost and in RadioStats.busy_drops).
 *
 * Cost: radio_step with nothing due is one comparison (radio_due; a
 * non-blocking read() in pty mode), so calling it every ms is cheap.
 *
 * Integration in botsim, in short:
 *     RadioConfig rc = radio_config_default();
 *     radio_config_set(&rc, "loss", "0.2", err, sizeof err);  // per option
 *     Radio *radio = radio_new(&rc, err, sizeof err);
 *     radio_record_open(radio, "run.rlog", err, sizeof err);    // --radio-log
 *     radio_open_pty(radio, path, sizeof path, err, sizeof err); // --radio-pty
 *     body's send_node(ctx, n):  link_robot_send_node(radio_robot(radio), n);
 *     each ms:                   radio_step(radio, now_ms, err, sizeof err);
 *                                RobotCommand c;
 *                                while (link_robot_command(radio_robot(radio), &c))
 *                                    ai_command(&c);
 *     at the end:                radio_close(radio, err, sizeof err);
 */
#ifndef RADIO_H
#define RADIO_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "api/host/outfile.h"
#include "api/link/link.h"
#include "api/odo.h"

typedef struct RadioConfig {
    uint32_t bandwidth;     /* bytes per second on the air (default 1200) */
    uint32_t latency_ms;    /* default 5 */
    double loss;            /* probability a packet is lost, 0..1 */
    double corrupt;         /* probability a byte is corrupted, 0..1 */
    uint32_t turnaround_ms; /* receive-to-transmit switch time (default 5) */
    uint32_t overhead;      /* preamble and sync bytes per packet on air (default 4) */
    uint32_t timeout_ms;    /* internal master's answer timeout; 0 derives it */
    uint32_t resend_ms;     /* internal robot's node resend time; 0 default */
    uint32_t uart_baud;     /* robot side on UART (a C167's ASC0): its line rate,
                               whose two legs a derived timeout allows for;
                               0: the internal endpoint, no UART leg */
    uint64_t seed;
} RadioConfig;

RadioConfig radio_config_default(void);

/* Set one option by name: bandwidth, latency, loss, corrupt, turnaround,
 * overhead, timeout, resend, seed (botsim's --loss P and friends).
 * Returns 0, or -1 with "NAME: message" in err. */
int radio_config_set(RadioConfig *cfg, const char *name, const char *value, char *err,
                     size_t errlen);

/* The options as "name=value ..." (written into the log's note). */
int radio_config_format(const RadioConfig *cfg, char *buf, size_t len);

/* The master timeout the channel needs (timeout_ms, or derived: two
 * full packets' airtime, latency and turnaround each way, the UART legs
 * to and from a robot on ASC0 at uart_baud, and 10 ms of slack). */
uint32_t radio_timeout_ms(const RadioConfig *cfg);

typedef struct Radio Radio;

Radio *radio_new(const RadioConfig *cfg, char *err, size_t errlen);

/* Write the log's end record and rename it into place, close the pty.
 * Returns 0, or -1 with a message if the log could not be finished. */
int radio_close(Radio *r, char *err, size_t errlen);

/* Robot side */
LinkRobot *radio_robot(Radio *r);            /* the internal endpoint */
void radio_robot_use_uart(Radio *r);         /* switch to raw UART bytes */
void radio_uart_from_robot(Radio *r, uint8_t byte); /* C167 TX -> module */
bool radio_uart_to_robot(Radio *r, uint8_t *byte);  /* module -> C167 RX */

/* PC side */
LinkMaster *radio_master(Radio *r);          /* the internal monitor */
void radio_set_monitor(Radio *r, LinkMasterFn fn, void *user);
/* Switch the PC side to a new pseudo-terminal; its slave path goes to
 * `path`.  The line is raw 8-bit, the UART framing of link.h. */
int radio_open_pty(Radio *r, char *path, size_t len, char *err, size_t errlen);

/* Record every packet in a radio log (radio_log.h) at `path`. */
int radio_record_open(Radio *r, const char *path, char *err, size_t errlen);
/* End the log now: write its end record and rename it into place (0, or -1
 * with a message); or drop it, leaving no file.  Either is a no-op without
 * a log, and radio_close() finishes a log left open. */
int radio_record_finish(Radio *r, char *err, size_t errlen);
/* The log's end record written, its output handed over uncommitted
 * (*out NULL when not recording) for the session to commit with its
 * other outputs.  Returns 0, or -1 with a message. */
int radio_record_end(Radio *r, OutFile **out, char *err, size_t errlen);
void radio_record_abandon(Radio *r);

/* Advance to now_ms (never backwards).  Returns 0, or -1 with a message
 * when the log cannot be written or the pty fails. */
int radio_step(Radio *r, uint32_t now_ms, char *err, size_t errlen);

/* Whether radio_step at now_ms would do anything but note the time: a
 * flight arriving, a held packet free to go, the internal master's poll
 * (pty and UART sides: every ms).  Worked out at the end of each step,
 * since nothing else changes it, so that most ms cost one comparison. */
bool radio_due(const Radio *r, uint32_t now_ms);
/* The ms radio_due turns true at (a wrapping time: due at any now_ms with
 * (int32_t)(now_ms - it) >= 0). */
uint32_t radio_due_at(const Radio *r);

typedef struct RadioDirStats {
    uint32_t packets;      /* transmissions started */
    uint32_t bytes;        /* data bytes in them */
    uint32_t lost;
    uint32_t corrupted;    /* packets with at least one corrupted byte */
    uint32_t corrupt_bytes;
    uint32_t delivered;
} RadioDirStats;

typedef struct RadioStats {
    RadioDirStats to_robot, to_pc;
    uint32_t busy_drops;   /* packets a busy module could not take */
    uint32_t pty_drops;    /* packets the pty could not take (nobody reading) */
    uint32_t air_ms;       /* ms the air was busy */
} RadioStats;

const RadioStats *radio_stats(const Radio *r);

/* True when nothing of value waits: every node acknowledged, the robot's
 * tx queue empty and no robot packet on its way, every command done.  (The
 * master polls for ever, so the air itself is never quiet for long.) */
bool radio_idle(const Radio *r);

/* ---- the internal robot's own telemetry (radio_telemetry.c) --------------- */

/* The default botsim robot reports itself as the firmware does (os_link.c):
 * a status each OS_MON_STATUS_MS and whenever the AI's status changes,
 * pose and sensors each OS_LINK_TELEMETRY_MS; the pose dead-reckoned from
 * the encoders, never the simulator's truth.  Each ms the session calls
 * radio_telemetry_step() with the API body (sensors and SEGetTick as the
 * AI reads them) and the tracks' cumulative encoder ticks (sim_encoders,
 * which the AI's SEResetTick cannot touch, like the firmware's odometry
 * counters). */
struct RobotPlatform;
typedef struct RadioTelemetry {
    uint32_t next_status, next_pose;
    uint8_t ai_status;  /* of the latest SendStatus */
    uint16_t ai_arg;
    uint32_t next_odo;  /* the next odometry update, as the firmware's */
    uint32_t due;       /* the earliest of the three: a step before it does nothing */
    Odo odo;            /* dead reckoning, the firmware's own (api/odo.h) */
} RadioTelemetry;

void radio_telemetry_init(RadioTelemetry *t);
/* SendStatus: remember it and send a status now. */
void radio_telemetry_status(RadioTelemetry *t, LinkRobot *r, uint8_t status, uint16_t arg, uint32_t now_ms);
void radio_telemetry_step(RadioTelemetry *t, LinkRobot *r, const struct RobotPlatform *p, int32_t enc_left,
                          int32_t enc_right, uint32_t now_ms);
/* Whether a step at now_ms has anything to do (a caller can spare
 * itself gathering the step's arguments when not). */
bool radio_telemetry_due(const RadioTelemetry *t, uint32_t now_ms);
/* The ms radio_telemetry_due turns true at (wrapping, as radio_due_at). */
uint32_t radio_telemetry_due_at(const RadioTelemetry *t);
/* The internal robot's (initialised by radio_new). */
RadioTelemetry *radio_telemetry(Radio *r);

#endif
