/*
 * os_move.c - movement state, the ramp, and blocking-move supervision.
 *
 * The API functions run in the main loop and only change the target; the
 * kernel block (every tick) polls the encoders, steps the ramp, and ends
 * blocking moves.  Ending a move at interrupt level keeps the stopping
 * point within one millisecond of the encoder count however busy the AI
 * is.
 */
#include "os/os_move.h"

#include "robot_api.h"
#include "os/os_enc.h"
#include "os/os_hbridge.h"
#include "os/os_krnl.h"
#include "os/os_monitor.h"
#include "os/os_mouse.h"
#include "os/port/os_port.h"

#define MV_IDLE 0u
#define MV_GO 1u
#define MV_GO_TICKS 2u
#define MV_TURN 3u

static struct {
    volatile uint8_t mode;
    volatile bool blocking;
    int16_t target[2];  /* signed permille per track */
    int16_t current[2]; /* ramped value actually driven */
    uint16_t goal;      /* ticks to travel */
    int16_t goal_deg10; /* mouse angle that ends a turn */
    bool turn_done[2];
    uint32_t deadline;
    uint8_t ramp_count;
    bool mouse_turns;
    volatile uint16_t timeouts;
} mv;

static int8_t clamp9(int8_t v)
{
    return v > MV_SPEED_MAX ? (int8_t)MV_SPEED_MAX : (v < -MV_SPEED_MAX ? (int8_t)-MV_SPEED_MAX : v);
}

uint16_t os_mv_duty_for(int8_t speed)
{
    int8_t s = clamp9(speed);
    uint8_t n = (uint8_t)(s < 0 ? -s : s);
    return n == 0u ? 0u : (uint16_t)(100u + 100u * n);
}

int16_t os_mv_wa_offset(int8_t angle)
{
    int32_t a = (int32_t)clamp9(angle) * OS_MV_WA_MILLIPERMILLE;
    return (int16_t)((a + (a < 0 ? -500 : 500)) / 1000);
}

static void mv_drive(uint8_t track, int16_t signed_duty)
{
    if (signed_duty > 0) {
        os_hb_set(track, OS_HB_FORWARD, (uint16_t)signed_duty);
    } else if (signed_duty < 0) {
        os_hb_set(track, OS_HB_REVERSE, (uint16_t)-signed_duty);
    } else {
        os_hb_set(track, OS_HB_FREEWHEEL, 0);
    }
}

static void mv_brake_all(void)
{
    mv.target[0] = mv.target[1] = 0;
    mv.current[0] = mv.current[1] = 0;
    os_hb_set(OS_HB_LEFT, OS_HB_BRAKE, 0);
    os_hb_set(OS_HB_RIGHT, OS_HB_BRAKE, 0);
}

static void mv_finish(void)
{
    mv_brake_all();
    mv.mode = MV_IDLE;
    mv.blocking = false;
}

/* One ramp step of one track towards its target.  Reversing restarts
 * from standstill, and any decrease in magnitude is taken at once.  Below
 * the floor the tracks do not move, so the ramp starts there. */
static void mv_ramp_track(uint8_t t)
{
    int16_t tgt = mv.target[t];
    int16_t cur = mv.current[t];
    const int16_t lo = (int16_t)OS_MV_RAMP_FLOOR;
    if ((tgt > 0 && cur < 0) || (tgt < 0 && cur > 0) || tgt == 0) cur = 0;
    if (tgt > 0 && cur < lo) cur = lo;
    if (tgt < 0 && cur > -lo) cur = (int16_t)-lo;
    if (tgt > 0) {
        cur = (int16_t)(cur + (int16_t)OS_MV_RAMP_STEP > tgt ? tgt : cur + (int16_t)OS_MV_RAMP_STEP);
    } else if (tgt < 0) {
        cur = (int16_t)(cur - (int16_t)OS_MV_RAMP_STEP < tgt ? tgt : cur - (int16_t)OS_MV_RAMP_STEP);
    }
    if (tgt > 0 && cur > tgt) cur = tgt;
    if (tgt < 0 && cur < tgt) cur = tgt;
    mv.current[t] = cur;
    mv_drive(t, cur);
}

static void mv_ramp(void)
{
    if (++mv.ramp_count >= OS_MV_RAMP_MS) {
        mv.ramp_count = 0;
        mv_ramp_track(0);
        mv_ramp_track(1);
    }
}

/* A turn ends on the mouse's angle when the mouse is following it, and on
 * each track's encoder count otherwise.  The mouse is taken as following
 * once it has seen half the turn by the time a track has done its ticks;
 * a mouse that is unplugged, failed its start, or cannot keep up (the
 * thesis's carpet) has not, and the encoders end the turn as before.  A
 * following mouse may carry a track past its count (the tracks slipped
 * more than usual), but not past half as much again. */
static void mv_check_turn(void)
{
    uint8_t t;
    int16_t a = 0;
    bool mouse = mv.mouse_turns && os_mouse_streaming();
    if (mouse) {
        a = os_mouse_turn_deg10();
        if (a < 0) a = (int16_t)-a;
        if (a >= mv.goal_deg10) {
            mv_finish();
            return;
        }
    }
    for (t = 0; t < 2u; t++) {
        uint16_t travel = os_enc_travel(t);
        if (mv.turn_done[t] || travel < mv.goal) continue;
        if (!mouse || a < mv.goal_deg10 / 2 || travel >= mv.goal + mv.goal / 2u) {
            mv.turn_done[t] = true;
            os_hb_set(t, OS_HB_BRAKE, 0);
        }
    }
    if (mv.turn_done[0] && mv.turn_done[1]) mv_finish();
}

/* Kernel block, every tick. */
static void mv_tick(void)
{
    os_enc_poll();
    if (mv.blocking && (int32_t)(os_krnl_ticks() - mv.deadline) >= 0) {
        mv.timeouts++;
        os_mon_flag(OS_MON_F_MV_TIMEOUT);
        mv_finish();
        return;
    }
    switch (mv.mode) {
    case MV_GO_TICKS:
        if ((uint16_t)(((uint32_t)os_enc_travel(0) + os_enc_travel(1)) / 2u) >= mv.goal) {
            mv_finish();
            return;
        }
        mv_ramp();
        break;
    case MV_GO:
        mv_ramp();
        break;
    case MV_TURN:
        mv_check_turn();
        break;
    default:
        break;
    }
}

void os_mv_init(void)
{
    mv.mode = MV_IDLE;
    mv.blocking = false;
    mv.target[0] = mv.target[1] = 0;
    mv.current[0] = mv.current[1] = 0;
    mv.goal = 0;
    mv.goal_deg10 = 0;
    mv.turn_done[0] = mv.turn_done[1] = false;
    mv.deadline = 0;
    mv.ramp_count = 0;
    mv.mouse_turns = true; /* the robot has its mouse: see mv_check_turn */
    mv.timeouts = 0;
    os_krnl_add(mv_tick, 1, 1);
}

/* Set the targets of a straight or corrected move; the next ramp step
 * (at most OS_MV_RAMP_MS away) starts the motors. */
static void mv_set_go(int8_t speed, int8_t angle)
{
    int8_t s = clamp9(speed);
    int16_t base = (int16_t)os_mv_duty_for(s);
    int16_t diff = os_mv_wa_offset(angle);
    int16_t l;
    int16_t r;
    if (s < 0) base = (int16_t)-base;
    /* counter-clockwise positive: the right track runs faster */
    l = (int16_t)(base - diff);
    r = (int16_t)(base + diff);
    mv.target[0] = l > 1000 ? 1000 : (l < -1000 ? -1000 : l);
    mv.target[1] = r > 1000 ? 1000 : (r < -1000 ? -1000 : r);
    mv.ramp_count = (uint8_t)(OS_MV_RAMP_MS - 1u);
}

void os_mv_go(int8_t speed, int8_t angle)
{
    uint16_t irq;
    OS_IRQ_SAVE(irq);
    mv_set_go(speed, angle);
    mv.mode = MV_GO;
    mv.blocking = false;
    OS_IRQ_RESTORE(irq);
}

void os_mv_go_ticks(int8_t speed, int16_t ticks)
{
    uint16_t irq;
    int8_t s = clamp9(speed);
    uint8_t n = (uint8_t)(s < 0 ? -s : s);
    uint32_t expect;
    if (ticks <= 0 || n == 0u) {
        os_mv_all_stop();
        return;
    }
    expect = (uint32_t)ticks * ((uint32_t)SE_TICK_MM * 1000u / MV_SPEED_CM_S / 10u) / n;
    OS_IRQ_SAVE(irq);
    os_enc_travel_reset();
    mv_set_go(s, 0);
    mv.goal = (uint16_t)ticks;
    mv.mode = MV_GO_TICKS;
    mv.blocking = true;
    mv.deadline = os_krnl_ticks() + 2u * expect + OS_MV_TIMEOUT_SLACK_MS;
    OS_IRQ_RESTORE(irq);
}

void os_mv_all_stop(void)
{
    uint16_t irq;
    OS_IRQ_SAVE(irq);
    /* A blocking move stays blocking (the API clears nothing else): it
     * ends by MVReset or by its timeout, which reports it. */
    mv_brake_all();
    mv.mode = MV_IDLE;
    OS_IRQ_RESTORE(irq);
}

/* The angle, in tenths of a degree, that `n` ticks of each track turn
 * the robot through: 2 n ticks of track difference over the track
 * separation, with pi as 355/113.  Ordered so that no product leaves 32
 * bits for any int16 tick count. */
/* The body's turn for `n` ticks of each track: the tracks' arc over half
 * their separation, less the skid-steer scrub (the tracks travel 1.3
 * times the body's arc on carpet, robot.map's turnslip), so that the
 * mouse ends a turn where the encoders would on the usual floor. */
static int16_t mv_turn_deg10(uint16_t n)
{
    uint32_t a = (uint32_t)n * (SE_TICK_MM * 3600u) / OS_MV_TRACK_MM;
    a = a * 113u / 355u;
    a = a * 10u / OS_MV_TURN_SCRUB_TENTHS;
    return (int16_t)(a > 32767u ? 32767u : a);
}

void os_mv_turn(int16_t ticks)
{
    uint16_t irq;
    uint16_t n;
    if (ticks == 0) return;
    n = (uint16_t)(ticks < 0 ? -(int32_t)ticks : ticks);
    OS_IRQ_SAVE(irq);
    os_enc_travel_reset();
    os_mouse_turn_reset();
    mv.goal = n;
    mv.goal_deg10 = mv_turn_deg10(n);
    mv.turn_done[0] = mv.turn_done[1] = false;
    mv.target[0] = mv.target[1] = 0;
    mv.current[0] = mv.current[1] = 0;
    mv.mode = MV_TURN;
    mv.blocking = true;
    mv.deadline = os_krnl_ticks() + (uint32_t)n * OS_MV_TURN_MS_PER_TICK + OS_MV_TIMEOUT_SLACK_MS;
    /* counter-clockwise: left track back, right track forward */
    os_hb_set(OS_HB_LEFT, ticks > 0 ? OS_HB_REVERSE : OS_HB_FORWARD, OS_MV_TURN_DUTY);
    os_hb_set(OS_HB_RIGHT, ticks > 0 ? OS_HB_FORWARD : OS_HB_REVERSE, OS_MV_TURN_DUTY);
    OS_IRQ_RESTORE(irq);
}

bool os_mv_blocking(void) { return mv.blocking; }

void os_mv_reset(void)
{
    uint16_t irq;
    OS_IRQ_SAVE(irq);
    mv_finish();
    OS_IRQ_RESTORE(irq);
}

void os_mv_set_mouse_turns(bool on) { mv.mouse_turns = on; }
uint16_t os_mv_timeouts(void) { return mv.timeouts; }
