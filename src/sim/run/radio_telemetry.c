/*
 * radio_telemetry.c - what the default botsim robot (the internal
 * LinkRobot, no firmware) reports about itself: status, pose and sensors.
 *
 * It mirrors the firmware's os_link.c, so that a plain botsim run shows
 * the same telemetry botmon sees from a robot with firmware: a status each
 * OS_MON_STATUS_MS (and at once when the AI's status changes), pose and
 * sensors each OS_LINK_TELEMETRY_MS.  Everything comes from what the robot
 * itself could know: the sensors as read through the API (robot_api.h's
 * body), the API's encoder counters, and a pose dead-reckoned from the
 * tracks' cumulative encoder ticks by the firmware's own odometry
 * (src/api/odo.h), folded in every ODO_PERIOD_MS as the firmware does, so
 * that the same ticks give the same pose bit for bit.  Never the
 * simulator's true pose: the point is to watch the robot's own belief
 * drift from the world.  The sonar's kinds are packed by the link's own
 * link_kinds_pack, as the firmware packs them.
 */
#include "sim/run/radio.h"

#include <string.h>

#include "api/host/robot_platform.h"
#include "os/os_link.h"
#include "os/os_monitor.h"

/* The simulated board reads its H-bridge sensor at this (hil.c's TEMP_MV,
 * 25 C); the direct robot has no thermometer of its own, so it reports the
 * same room temperature rather than 0. */
#define TELEMETRY_TEMP_C 25

/* The earliest of the three timers, kept whenever one moves, so that
 * the millisecond with nothing due (most of them) costs one test. */
static void set_due(RadioTelemetry *t)
{
    uint32_t due = t->next_odo;
    if ((int32_t)(t->next_status - due) < 0) due = t->next_status;
    if ((int32_t)(t->next_pose - due) < 0) due = t->next_pose;
    t->due = due;
}

bool radio_telemetry_due(const RadioTelemetry *t, uint32_t now) { return (int32_t)(now - t->due) >= 0; }
uint32_t radio_telemetry_due_at(const RadioTelemetry *t) { return t->due; }

void radio_telemetry_init(RadioTelemetry *t)
{
    memset(t, 0, sizeof *t);
    t->next_status = OS_MON_STATUS_MS;
    t->next_pose = OS_LINK_TELEMETRY_MS;
    t->next_odo = ODO_PERIOD_MS;
    t->odo = odo_start();
    set_due(t);
}

static void send_status(RadioTelemetry *t, LinkRobot *r, uint32_t now)
{
    LinkStatus ls;
    memset(&ls, 0, sizeof ls); /* flags and txq: the endpoint's own */
    ls.temp = TELEMETRY_TEMP_C;
    ls.ai_status = t->ai_status;
    ls.ai_arg = t->ai_arg;
    ls.ticks = now;
    link_robot_send_status(r, &ls);
    t->next_status = now + OS_MON_STATUS_MS;
    set_due(t);
}

void radio_telemetry_status(RadioTelemetry *t, LinkRobot *r, uint8_t status, uint16_t arg, uint32_t now)
{
    t->ai_status = status;
    t->ai_arg = arg;
    send_status(t, r, now);
}

void radio_telemetry_step(RadioTelemetry *t, LinkRobot *r, const RobotPlatform *p, int32_t enc_left,
                          int32_t enc_right, uint32_t now)
{
    if (!radio_telemetry_due(t, now)) return;
    if ((int32_t)(now - t->next_odo) >= 0) {
        odo_update(&t->odo, enc_left, enc_right);
        t->next_odo = now + ODO_PERIOD_MS;
        set_due(t);
    }
    if ((int32_t)(now - t->next_status) >= 0) send_status(t, r, now);
    if ((int32_t)(now - t->next_pose) < 0) return;
    t->next_pose = now + OS_LINK_TELEMETRY_MS;
    set_due(t);
    LinkSensors s;
    memset(&s, 0, sizeof s);
    for (int i = 0; i < 5; i++) s.ir[i] = p->ir ? p->ir(p->ctx, i) : IR_NONE;
    int16_t d = 0;
    s.sonar = p->snr_distance && p->snr_distance(p->ctx, &d) && d > 0 ? (uint16_t)d : 0;
    s.bumps = p->bumps ? p->bumps(p->ctx) : 0;
    int16_t kinds[3] = {SNR_NONE, SNR_NONE, SNR_NONE};
    if (p->snr_kinds) p->snr_kinds(p->ctx, kinds);
    s.kinds = link_kinds_pack(kinds);
    LinkPose pose = {
        .x = odo_x_cm(&t->odo),
        .y = odo_y_cm(&t->odo),
        .heading = odo_heading10(&t->odo),
        .enc1 = p->se_get ? p->se_get(p->ctx, 1) : 0,
        .enc2 = p->se_get ? p->se_get(p->ctx, 2) : 0,
    };
    link_robot_send_sensors(r, &s);
    link_robot_send_pose(r, &pose);
}
