/*
 * sim_drive.c - the skid-steer tracks, the shaft encoders and the mouse.
 *
 * Each track has a speed that ramps towards its target (MVTurn starts at
 * once, as the real robot's 85% PWM kick does; MVAllStop stops dead).  The
 * encoders count track travel, 1.2 cm a tick by default; the body does not
 * move exactly as the tracks do:
 *   - rotating, the tracks must travel (1 + turnslip) times the distance a
 *     rolling wheel would: skid steering drags the treads' contact patches
 *     sideways, so the effective track is wider than the treads' spacing.
 *     That is the chassis' geometry on its floor, not chance, so it holds
 *     at every noise level (and --slip, the fault knob, scales it);
 *   - straight, it loses a little to slip (the robot model's `slip`), and
 *     both slip and scrub vary slowly and randomly (an Ornstein-Uhlenbeck
 *     process with a 2 s memory), and the two tracks differ by a fixed
 *     fraction drawn per run, so going "straight" slowly curves.  These are
 *     the noise model: all scale with --noise (and --slip), so at noise 0
 *     the body goes exactly as far as the encoders count.
 * So dead reckoning from the encoders drifts a few per cent at noise 1, as
 * the thesis's robot did.  A body held by a wall does not stop its tracks: they
 * spin, and the encoders go on counting.  A tick moves the body along its
 * heading at mid-tick, whose cos and sin come from sim_trig.c (libm's for
 * the nearest 1/128 rad, kept, turned by a short series), since libm's
 * every tick cost a tenth of a run.
 *
 * The mouse sits between the treads in front; it sees the floor move under
 * it: a rotation alone moves the floor sideways under it (its Y), straight
 * motion along it (its X), and both together give both.  Faster than it
 * can track, it reports nothing.  Its counts are noisy as a real optical
 * sensor's are (scaled by --noise, its own random stream): the resolution
 * on each axis is off by a fixed fraction drawn per run (the floor's
 * texture and the lens height set it), and the count jitters around the
 * true motion (a fresh factor every 10 ms: drawn every tick it would cost
 * more than the rest of the mouse); at rest it counts nothing.
 *
 * A tick's motion (each track's travel, the body's travel and turn) is
 * a function of the tracks' speeds and of the deviations alone, and the
 * speeds stay put between the ramps (mostly at their targets), so it is
 * kept, the same products in the same order, until a speed (bit for bit)
 * or the deviations change.
 *
 * Under botsim --firmware the tracks are driven from outside instead: the
 * firmware's H-bridge duties go through a motor model (sim_drive_motors:
 * a dead band, a linear rise to full speed, and the load of skid steering)
 * into track speeds, and everything downstream - slip, scrub, encoders,
 * the body's sweep, the mouse - is the same as for the direct API.
 */
#include "sim/sim_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define DEV_TAU_MS 2000.0  /* memory of the slip deviations */
#define DEV_EVERY 10       /* ms between updates of the deviations */
#define SLIP_DEV 0.01      /* standard deviation of the straight slip at noise 1 */
#define TURN_DEV 0.03      /* ... of the turning slip */
#define ASYM_DEV 0.003     /* ... of the fixed track difference */
#define TURN_RAMP 2000.0   /* cm/s^2: MVTurn is at speed within ~10 ms */
#define MOUSE_STREAM 5     /* the mouse's random stream (sim.c's are 1-4 and 10+) */
#define MOUSE_SCALE_DEV 0.005 /* per-run resolution error of each axis at noise 1 */
#define MOUSE_JITTER 0.02  /* count jitter, a share of the motion, drawn every DEV_EVERY ms */

static int clamp9(int v) { return v < -9 ? -9 : v > 9 ? 9 : v; }

/* Effective track separation for rotation: the scrub of skid steering.
 * Kept as its inverse, since it changes only with the deviations (every
 * DEV_EVERY ms) and a division every tick would delay the heading. */
static void set_track_eff(Sim *s)
{
    double ts = s->r->drive.turn_slip * s->opt.slip + s->drive.turn_dev;
    if (ts < 0) ts = 0;
    s->drive.inv_track_eff = 1 / (s->r->drive.track * (1 + ts));
    s->drive.motion_kept = false; /* the turn rate and the slip with it */
}

void sim_drive_init(Sim *s)
{
    Drive *d = &s->drive;
    memset(d, 0, sizeof *d);
    d->ramp = s->r->drive.accel;
    d->asym = sim_rng_gauss(&s->rng_drive) * ASYM_DEV * s->opt.noise * s->opt.slip;
    d->tick_cm = s->r->drive.tick * (s->opt.robot_scale > 0 ? s->opt.robot_scale : 1.0);
    d->slip_base = s->r->drive.slip * s->opt.noise * s->opt.slip;
    d->next_dev = s->t - s->t % DEV_EVERY + (s->t % DEV_EVERY ? DEV_EVERY : 0);
    /* the mouse draws from its own stream, so its noise leaves the
     * drive's draws alone */
    MouseState *m = &s->mouse;
    sim_rng_seed(&m->rng, s->opt.seed, MOUSE_STREAM);
    m->scale_x = 1 + MOUSE_SCALE_DEV * s->opt.noise * sim_rng_gauss(&m->rng);
    m->scale_y = 1 + MOUSE_SCALE_DEV * s->opt.noise * sim_rng_gauss(&m->rng);
    m->jitter_x = m->jitter_y = 1;
    m->max2 = s->r->mouse.max_speed * s->r->mouse.max_speed;
    m->next_jitter = 0;
    set_track_eff(s);
}


static void set_targets(Sim *s, double v, double w_deg)
{
    /* the tracks are set to give the commanded rotation on average */
    double half = w_deg * M_PI / 180 * s->r->drive.track * (1 + s->r->drive.turn_slip * s->opt.slip) / 2;
    s->drive.target_l = v - half;
    s->drive.target_r = v + half;
}

static void end_blocking(Sim *s)
{
    s->drive.blocking = false;
    s->drive.mode = DRIVE_IDLE;
    s->drive.target_l = s->drive.target_r = 0;
    s->drive.vl = s->drive.vr = 0;
}

void sim_drive_go(Sim *s, int8_t speed, int8_t angle)
{
    Drive *d = &s->drive;
    d->blocking = false;
    d->mode = DRIVE_GO;
    d->ramp = s->r->drive.accel;
    set_targets(s, clamp9(speed) * s->r->drive.speed_step, clamp9(angle) * s->r->drive.rate_step);
}

static void start_blocking(Sim *s, DriveMode mode, int16_t ticks)
{
    Drive *d = &s->drive;
    d->mode = mode;
    d->blocking = true;
    d->goal = ticks < 0 ? -(int32_t)ticks : ticks;
    d->start_l = d->ticks_l;
    d->start_r = d->ticks_r;
    d->deadline = s->t + (uint32_t)(s->r->drive.timeout * 1000);
}

void sim_drive_go_ticks(Sim *s, int8_t speed, int16_t ticks)
{
    sim_drive_go(s, speed, 0);
    start_blocking(s, DRIVE_TICKS, ticks);
    if (s->drive.goal == 0 || clamp9(speed) == 0) end_blocking(s);
}

void sim_drive_turn(Sim *s, int16_t ticks)
{
    Drive *d = &s->drive;
    start_blocking(s, DRIVE_TURN, ticks);
    if (d->goal == 0) {
        end_blocking(s);
        return;
    }
    double v = s->r->drive.turn_speed * (ticks > 0 ? 1 : -1);
    d->target_l = -v;
    d->target_r = v;
    d->ramp = TURN_RAMP;
}

void sim_drive_stop(Sim *s) { end_blocking(s); }

/* MVAllStop: a dead stop that clears nothing else, as on the robot: a
 * blocking move stays blocking until MVReset or its timeout. */
void sim_drive_all_stop(Sim *s)
{
    bool blocking = s->drive.blocking;
    end_blocking(s);
    s->drive.blocking = blocking;
}

/* ---- driven from outside (hardware in the loop) -------------------------- */

void sim_drive_targets(Sim *s, double vl, double vr)
{
    Drive *d = &s->drive;
    d->mode = DRIVE_EXTERNAL;
    d->blocking = false;
    d->target_l = vl;
    d->target_r = vr;
    d->ramp = TURN_RAMP; /* the motors follow their drive within a few ms */
}

void sim_drive_brake(Sim *s, int track)
{
    Drive *d = &s->drive;
    if (track == 0) d->target_l = d->vl = 0;
    else d->target_r = d->vr = 0;
}

SimMotorModel sim_motor_model_default(const Sim *s)
{
    SimMotorModel m = { .dead = 0.1, .full_cm_s = MV_SPEED_MAX * s->r->drive.speed_step, .spin_duty = 0.85 };
    return m;
}

static double free_speed(const SimMotorModel *m, double share)
{
    return share <= m->dead ? 0 : m->full_cm_s * (share - m->dead) / (1 - m->dead);
}

void sim_motor_speeds(const Sim *s, const SimMotorModel *m, const uint8_t mode[2], const uint16_t duty[2], double v[2])
{
    for (int k = 0; k < 2; k++) {
        double f = free_speed(m, (duty[k] > 1000 ? 1000 : duty[k]) / 1000.0);
        v[k] = mode[k] == SIM_MOTOR_FORWARD ? f : mode[k] == SIM_MOTOR_REVERSE ? -f : 0;
    }
    /* the share of rotation in the motion loads the motors: at spin_duty
     * on the spot (all rotation) each track runs at the turn speed */
    double spin = free_speed(m, m->spin_duty), load = spin > s->r->drive.turn_speed ? 1 - s->r->drive.turn_speed / spin : 0;
    double c = fabs(v[0] + v[1]) / 2, w = fabs(v[1] - v[0]) / 2;
    if (c + w > 0) {
        double k = 1 - load * w / (c + w);
        v[0] *= k;
        v[1] *= k;
    }
}

void sim_drive_motors(Sim *s, const SimMotorModel *m, const uint8_t mode[2], const uint16_t duty[2])
{
    double v[2];
    sim_motor_speeds(s, m, mode, duty, v);
    sim_drive_targets(s, v[0], v[1]);
    for (int k = 0; k < 2; k++)
        if (mode[k] == SIM_MOTOR_BRAKE) sim_drive_brake(s, k);
}

void sim_drive_tracks(Sim *s, double left, double right) { sim_drive_targets(s, left, right); }

void sim_encoders(const Sim *s, int32_t *left, int32_t *right)
{
    *left = s->drive.ticks_l;
    *right = s->drive.ticks_r;
}

int16_t sim_drive_counter(const Sim *s, int counter)
{
    int32_t v = counter == 1 ? s->drive.ticks_l - s->drive.base1 : s->drive.ticks_r - s->drive.base2;
    return (int16_t)(uint16_t)(uint32_t)v; /* wraps as the firmware's counter does */
}

void sim_drive_reset_counter(Sim *s, int counter)
{
    if (counter == 1) s->drive.base1 = s->drive.ticks_l;
    else s->drive.base2 = s->drive.ticks_r;
}

static double approach(double v, double target, double step)
{
    if (v < target) return v + step < target ? v + step : target;
    return v - step > target ? v - step : target;
}

/* Both tracks at their targets, bit for bit: approach would return each
 * target itself (its step is never negative), so the ramp is skipped. */
static bool settled(const Drive *d)
{
    return sim_bits(d->vl) == sim_bits(d->target_l) && sim_bits(d->vr) == sim_bits(d->target_r);
}

/* Whole ticks out of a track's accumulated travel. */
static int32_t count_ticks(double *travel, double tick)
{
    int32_t n = 0;
    while (*travel >= tick) *travel -= tick, n++;
    while (*travel <= -tick) *travel += tick, n--;
    return n;
}

static void update_deviations(Sim *s)
{
    Drive *d = &s->drive;
    double a = exp(-DEV_EVERY / DEV_TAU_MS), b = sqrt(1 - a * a), k = s->opt.noise * s->opt.slip;
    d->slip_dev = a * d->slip_dev + b * SLIP_DEV * k * sim_rng_gauss(&s->rng_drive);
    d->turn_dev = a * d->turn_dev + b * TURN_DEV * k * sim_rng_gauss(&s->rng_drive);
    set_track_eff(s);
}

/* trunc(v), the common case (a count's fraction and a tick's motion) by
 * a conversion instead of the library's general one; only the sign of a
 * zero may differ, which nothing downstream can see. */
static double whole(double v) { return fabs(v) < 1e15 ? (double)(int64_t)v : trunc(v); }

static void mouse_tick(Sim *s, double fwd, double lat, double dth_rad)
{
    const MapMouse *m = &s->r->mouse;
    if (!m->present) return;
    /* the floor's motion under the mouse, in the robot frame */
    double mx = fwd - dth_rad * m->y, my = lat + dth_rad * m->x;
    if ((mx * mx + my * my) * 1e6 > s->mouse.max2) {
        s->stats.mouse_lost_ms++;
        return;
    }
    MouseState *ms = &s->mouse;
    if (s->opt.noise > 0 && s->t >= ms->next_jitter) {
        ms->jitter_x = 1 + MOUSE_JITTER * s->opt.noise * sim_rng_gauss(&ms->rng);
        ms->jitter_y = 1 + MOUSE_JITTER * s->opt.noise * sim_rng_gauss(&ms->rng);
        ms->next_jitter = s->t + DEV_EVERY;
    }
    ms->fx += mx * m->counts_per_cm * ms->scale_x * ms->jitter_x;
    ms->fy += my * m->counts_per_cm * ms->scale_y * ms->jitter_y;
    double wx = whole(s->mouse.fx), wy = whole(s->mouse.fy);
    s->stats.mouse_x += (int64_t)wx;
    s->stats.mouse_y += (int64_t)wy;
    s->mouse.fx -= wx;
    s->mouse.fy -= wy;
}

#define DT 0.001 /* s a tick */

/* A tick's motion at speeds vl, vr: each track's travel, and the body's
 * (slip going straight, scrub turning, the tracks' difference), kept in
 * d with the speeds' bits. */
static void tick_motion(Drive *d, uint64_t bits_l, uint64_t bits_r)
{
    double l = d->vl * (1 + d->asym), r = d->vr * (1 - d->asym);
    double slip = d->slip_base + d->slip_dev;
    if (slip < 0) slip = 0;
    double v = (l + r) / 2 * (1 - slip);
    double w = (r - l) * d->inv_track_eff; /* rad/s */
    d->step_l = d->vl * DT;
    d->step_r = d->vr * DT;
    d->step_v = v * DT;
    d->step_th = w * DT;
    d->half_th = d->step_th / 2;
    d->step_deg = d->step_th * SIM_DEG;
    d->motion_speeds[0] = bits_l, d->motion_speeds[1] = bits_r;
    d->motion_kept = true;
}

/* The kept motion, worked out again if the speeds are not its own. */
static void current_motion(Drive *d)
{
    uint64_t l = sim_bits(d->vl), r = sim_bits(d->vr);
    if (!d->motion_kept || l != d->motion_speeds[0] || r != d->motion_speeds[1]) tick_motion(d, l, r);
}

void sim_drive_tick(Sim *s)
{
    Drive *d = &s->drive;
    /* the deviations every DEV_EVERY ms (at ms 0, 10, 20...) */
    if (s->t >= d->next_dev) {
        d->next_dev = s->t - s->t % DEV_EVERY + DEV_EVERY;
        if (s->t % DEV_EVERY == 0 && s->opt.noise > 0) update_deviations(s);
    }
    if (!settled(d)) {
        d->vl = approach(d->vl, d->target_l, d->ramp * DT);
        d->vr = approach(d->vr, d->target_r, d->ramp * DT);
    }
    if (d->vl == 0 && d->vr == 0 && !s->touching) goto blocking;
    current_motion(d);
    /* encoders count the tracks */
    d->travel_l += d->step_l;
    d->travel_r += d->step_r;
    /* --robot-scale: the tracks go further (or less far) a tick than the model says */
    d->ticks_l += count_ticks(&d->travel_l, d->tick_cm);
    d->ticks_r += count_ticks(&d->travel_r, d->tick_cm);
    double c, sn;
    sim_trig(&s->trig, s->pose.heading * SIM_RAD + d->half_th, &c, &sn); /* the mid-tick heading */
    double dx = d->step_v * c, dy = d->step_v * sn;
    SimPose before = s->pose;
    sim_collide_move(s, dx, dy, d->step_deg);
    double mdx = s->pose.x - before.x, mdy = s->pose.y - before.y;
    double mth = (s->pose.heading - before.heading) * SIM_RAD;
    s->stats.distance_cm += sqrt(mdx * mdx + mdy * mdy);
    mouse_tick(s, mdx * c + mdy * sn, -mdx * sn + mdy * c, mth);
blocking:
    if (!d->blocking) return;
    int32_t done = (abs(d->ticks_l - d->start_l) + abs(d->ticks_r - d->start_r)) / 2;
    if (done >= d->goal) {
        end_blocking(s);
    } else if (s->t >= d->deadline) {
        end_blocking(s);
        sim_emit(s, SIM_EV_TIMEOUT, d->goal, done, NULL, NULL);
    }
}
