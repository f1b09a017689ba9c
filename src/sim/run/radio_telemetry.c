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
 * tracks' cumulative encoder ticks as os_odo.c does it (mid-step heading,
 * SE_TICK_MM of track a tick, OS_MV_TRACK_MM between the tracks).  Never
 * the simulator's true pose: the point is to watch the robot's own belief
 * drift from the world.  This is host code, so the odometry is in double
 * where the firmware uses a sine table; the two agree to the centimetre
 * over a run of a few metres.
 */
#include "sim/run/radio.h"

#include <math.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#include <string.h>

#include "api/host/robot_platform.h"
#include "os/os_link.h"
#include "os/os_monitor.h"
#include "os/os_move.h"

/* The simulated board reads its H-bridge sensor at this (hil.c's TEMP_MV,
 * 25 C); the direct robot has no thermometer of its own, so it reports the
 * same room temperature rather than 0. */
#define TELEMETRY_TEMP_C 25

void radio_telemetry_init(RadioTelemetry *t)
{
    memset(t, 0, sizeof *t);
    t->next_status = OS_MON_STATUS_MS;
    t->next_pose = OS_LINK_TELEMETRY_MS;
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
}

void radio_telemetry_status(RadioTelemetry *t, LinkRobot *r, uint8_t status, uint16_t arg, uint32_t now)
{
    t->ai_status = status;
    t->ai_arg = arg;
    send_status(t, r, now);
}

/* os_odo_update in double: move along the heading at the middle of the
 * step. */
static void odometry(RadioTelemetry *t, int32_t left, int32_t right)
{
    int32_t dl = left - t->last[0], dr = right - t->last[1];
    t->last[0] = left;
    t->last[1] = right;
    if (dl == 0 && dr == 0) return;
    double turn = (double)(dr - dl) * SE_TICK_MM / OS_MV_TRACK_MM; /* rad */
    double mid = t->heading + turn / 2, d = (double)(dl + dr) * SE_TICK_MM / 2;
    t->x_mm += d * cos(mid);
    t->y_mm += d * sin(mid);
    t->heading = fmod(t->heading + turn, 2 * M_PI);
    if (t->heading < 0) t->heading += 2 * M_PI;
}

void radio_telemetry_step(RadioTelemetry *t, LinkRobot *r, const RobotPlatform *p, int32_t enc_left,
                          int32_t enc_right, uint32_t now)
{
    odometry(t, enc_left, enc_right);
    if ((int32_t)(now - t->next_status) >= 0) send_status(t, r, now);
    if ((int32_t)(now - t->next_pose) < 0) return;
    t->next_pose = now + OS_LINK_TELEMETRY_MS;
    LinkSensors s;
    memset(&s, 0, sizeof s);
    for (int i = 0; i < 5; i++) s.ir[i] = p->ir ? p->ir(p->ctx, i) : IR_NONE;
    int16_t d = 0;
    s.sonar = p->snr_distance && p->snr_distance(p->ctx, &d) && d > 0 ? (uint16_t)d : 0;
    s.bumps = p->bumps ? p->bumps(p->ctx) : 0;
    int16_t kinds[3] = {SNR_NONE, SNR_NONE, SNR_NONE};
    if (p->snr_kinds) p->snr_kinds(p->ctx, kinds);
    s.kinds = (uint8_t)((kinds[0] & 3) | ((kinds[1] & 3) << 2) | ((kinds[2] & 3) << 4));
    LinkPose pose;
    pose.x = (int16_t)(t->x_mm / 10);
    pose.y = (int16_t)(t->y_mm / 10);
    pose.heading = (int16_t)(t->heading * 1800 / M_PI);
    if (pose.heading > 3599) pose.heading = 0;
    pose.enc1 = p->se_get ? p->se_get(p->ctx, 1) : 0;
    pose.enc2 = p->se_get ? p->se_get(p->ctx, 2) : 0;
    link_robot_send_sensors(r, &s);
    link_robot_send_pose(r, &pose);
}
