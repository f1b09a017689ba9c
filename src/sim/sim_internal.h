/*
 * sim_internal.h - the simulator's state, shared by its modules (sim.c,
 * sim_robot.c, sim_drive.c, sim_collide.c, sim_ir.c, sim_sonar.c,
 * sim_rng.c, sim_trig.c) and nobody else.
 */
#ifndef SIM_INTERNAL_H
#define SIM_INTERNAL_H

#include "sim/sim.h"

#include <math.h>
#include <string.h>

#define SIM_HULL_MAX 64
#define SIM_BEAM_MAX 32
#define SIM_SKIN 0.001 /* cm kept between the body and any wall */
/* Degrees to radians and back by one multiplication: `x * M_PI / 180`
 * is a division (C evaluates left to right), a dozen cycles each on the
 * tick's path from the heading to the body's move. */
#define SIM_RAD (M_PI / 180)
#define SIM_DEG (180 / M_PI)

/* ---- random numbers: xoshiro256**, one stream per source ---------------- */

typedef struct SimRng {
    uint64_t s[4];
    double spare;   /* the second normal value of the last pair drawn */
    bool has_spare;
} SimRng;

void sim_rng_seed(SimRng *r, uint64_t seed, uint64_t stream);
uint64_t sim_rng_u64(SimRng *r);
double sim_rng_uniform(SimRng *r); /* [0, 1) */
double sim_rng_gauss(SimRng *r);   /* standard normal */

/* ---- cos and sin of a slowly moving angle (sim_trig.c) ------------------- */

#define SIM_TRIG_CELLS 128.0 /* cells a radian */

typedef struct SimTrig {
    bool valid;
    double a;      /* the kept cell's angle: a multiple of 1/128 rad */
    double c, s;   /* libm's cos and sin of it */
} SimTrig;

void sim_trig_cell(SimTrig *t, double x);          /* keep x's cell */
void sim_trig_libm(double x, double *c, double *s); /* beyond any cell */

/* A double's bits: what the kept answers (the drive's motion, the IR's
 * casts) are keyed by, so that they hold for the very same value only
 * (-0 and 0, say, are not). */
static inline uint64_t sim_bits(double v)
{
    uint64_t b;
    memcpy(&b, &v, sizeof b);
    return b;
}

/* cos and sin of x radians, within 1.1e-16 of libm's; a function of x
 * alone, the kept cell only saving time.  Inline, since the body's move
 * waits for it.  An angle strictly inside the kept cell has that cell's
 * angle as its nearest multiple (what sim_trig_cell would find); 1 - cos e
 * and sin e of the rest, |e| <= 1/256, to within 5e-18 (the next terms,
 * e^6 / 6! and e^7 / 7!); one minus the cosine, so that the sums add a
 * small correction to the kept values instead of scaling them. */
static inline void sim_trig(SimTrig *t, double x, double *c, double *s)
{
    if (!(fabs(x) < 1e12)) { /* no cell to round to (or not a number) */
        sim_trig_libm(x, c, s);
        return;
    }
    double e = x - t->a;
    if (!t->valid || !(fabs(e) < 0.5 / SIM_TRIG_CELLS)) {
        sim_trig_cell(t, x);
        e = x - t->a;
    }
    double e2 = e * e;
    double mc = e2 * (1.0 / 2 - e2 * (1.0 / 24)), se = e - e * e2 * (1.0 / 6 - e2 * (1.0 / 120));
    *c = t->c - (t->c * mc + t->s * se);
    *s = t->s - (t->s * mc - t->c * se);
}

/* ---- the robot model ------------------------------------------------------ */

struct SimRobot {
    MapWorld map;
    double hull[2 * SIM_HULL_MAX]; /* convex, counter-clockwise, robot frame */
    size_t nhull;
    double radius;                 /* farthest hull point from the origin */
    MapDrive drive;
    MapIr ir[RP_IR_COUNT];         /* indexed by RP_IR_* (same order as MAP_IR_*) */
    MapSonar sonar;
    double beam[2 * SIM_BEAM_MAX]; /* beam outline, transducer frame, ccw */
    size_t nbeam;
    double beam_range;             /* its farthest point */
    double beam_half;              /* its half angle, radians */
    MapBump bump[MAP_BUMP_MAX];
    int nbump;
    MapMouse mouse;
};

/* ---- drive ------------------------------------------------------------------ */

typedef enum { DRIVE_IDLE, DRIVE_GO, DRIVE_TICKS, DRIVE_TURN, DRIVE_EXTERNAL } DriveMode;

typedef struct Drive {
    DriveMode mode;
    double target_l, target_r; /* track speed targets, cm/s */
    double vl, vr;             /* track speeds now */
    double ramp;               /* cm/s^2 towards the targets */
    bool blocking;
    int32_t goal;              /* ticks the blocking move must count */
    int32_t start_l, start_r;
    uint32_t deadline;
    double travel_l, travel_r; /* track travel not yet counted as a tick, cm */
    int32_t ticks_l, ticks_r;  /* encoder ticks since start */
    int32_t base1, base2;      /* where SEReset put the API counters */
    double slip_dev, turn_dev; /* slowly varying slip deviations */
    double asym;               /* fixed left/right track difference */
    double inv_track_eff;      /* 1 / the effective track separation for rotation, 1/cm */
    /* fixed for the run, worked out once instead of every tick (the same
     * products, so the same values) */
    double tick_cm;            /* an encoder tick's travel (--robot-scale) */
    double slip_base;          /* the model's slip at this noise and --slip */
    uint32_t next_dev;         /* the next update of the deviations (every DEV_EVERY ms) */
    /* a tick's motion at the tracks' present speeds (sim_drive.c's
     * tick_motion), the same products as worked out every tick, kept
     * while the speeds and the deviations stay as they are */
    bool motion_kept;          /* cleared whenever the deviations move */
    uint64_t motion_speeds[2]; /* the bits of vl and vr it is for */
    double step_l, step_r;     /* each track's travel a tick, cm */
    double step_v;             /* the body's travel a tick, cm */
    double step_th, half_th;   /* its turn a tick, and half that, radians */
    double step_deg;           /* its turn a tick, degrees */
} Drive;

/* ---- sensors ---------------------------------------------------------------- */

typedef struct IrState {
    uint32_t next_ms;
    uint8_t value;
    double mv; /* the sensor's output voltage for this reading */
    bool hit;
    double ox, oy, hx, hy; /* beam origin and hit point, world */
    double cos_a, sin_a;   /* of the sensor's angle on the body */
    /* the last cast's answer (hit, ox..hy above, best, refl) and the body
     * pose it was cast from, bit for bit: the world is static, so the
     * same pose gives the same hit (sim_ir.c) */
    bool cast_kept;
    uint64_t cast_pose[3];
    double best, refl;     /* the nearest hit's distance, its reflectivity */
} IrState;

typedef enum { SONAR_FORWARD, SONAR_SCAN } SonarMode;

typedef struct SonarState {
    SonarMode mode;
    double angle;         /* transducer angle in the robot frame, degrees */
    uint32_t busy_until;  /* stepper moving or ping in flight */
    int step;             /* scan: index into the plan */
    int16_t readings[3][11];
    int16_t kinds[3];
    bool have_scan;
    int16_t fwd;          /* last forward reading, cm */
    bool fwd_valid;
    uint32_t next_fwd;    /* earliest next forward ping */
    double pending;       /* the ping in flight: its range (-1: none) */
    int pending_dir, pending_idx;
    double last_x, last_y, last_dir, last_range; /* for frames */
    bool have_last;
} SonarState;

typedef struct MouseState {
    double fx, fy; /* counts not yet whole */
    double max2;   /* the square of its top speed, cm/s (fixed for the run) */
    double scale_x, scale_y; /* this run's resolution error (1 at noise 0) */
    double jitter_x, jitter_y; /* the count jitter of the current 10 ms */
    uint32_t next_jitter;      /* when it is drawn again */
    SimRng rng;
} MouseState;

/* ---- collision cache ---------------------------------------------------------- */

typedef struct CollideCache {
    QtList cand;       /* segments near the robot */
    double cx, cy;     /* where the list was gathered */
    double reach;      /* half size of the gathered box */
    double clear;      /* a lower bound on the body's clearance */
    bool valid;
    bool oom;          /* a gathering ran out of memory: the run must fail */
} CollideCache;

/* ---- the simulator ------------------------------------------------------------ */

struct Sim {
    const MapWorld *w;
    Qt *qt;
    const SimRobot *r;
    SimOptions opt;
    bool external;     /* the body is driven from outside (sim_external) */
    uint32_t t;
    SimPose pose, start;
    SimTrig trig;      /* the heading's cos and sin (the drive's, the sensors' poses) */
    RobotPlatform plat;
    SimListener listener;
    void *lctx;
    Drive drive;
    CollideCache cc;
    bool touching;
    uint8_t bumps;
    IrState ir[RP_IR_COUNT];
    uint32_t ir_due;   /* the first tick a sensor is due (the least next_ms) */
    SonarState sonar;
    MouseState mouse;
    SimStats stats;
    double *seg_ir;    /* IR reflectivity per segment (surfaces, dark faults) */
    SimRng rng_drive, rng_ir[RP_IR_COUNT], rng_sonar;
    QtList scratch;    /* sonar candidates */
    uint32_t *sonar_seen; /* per segment: the last sonar band search that met it */
    uint32_t sonar_search;
};

void sim_emit(Sim *s, SimEventKind kind, int32_t arg, int32_t arg2, const RobotNode *node, const char *text);

/* sim_drive.c */
void sim_drive_init(Sim *s);
void sim_drive_go(Sim *s, int8_t speed, int8_t angle);
void sim_drive_go_ticks(Sim *s, int8_t speed, int16_t ticks);
void sim_drive_turn(Sim *s, int16_t ticks);
void sim_drive_stop(Sim *s);
void sim_drive_all_stop(Sim *s); /* MVAllStop: stop, a blocking move stays blocking */
void sim_drive_tick(Sim *s); /* tracks, encoders, body motion (through collide) */
int16_t sim_drive_counter(const Sim *s, int counter);
void sim_drive_targets(Sim *s, double vl, double vr); /* external: track speed targets */
void sim_drive_brake(Sim *s, int track);             /* external: stop a track dead */
void sim_drive_reset_counter(Sim *s, int counter);

/* sim_collide.c */
void sim_collide_init(Sim *s);
void sim_collide_free(Sim *s);
/* Move the body from s->pose by (dx, dy, dth); stops at first contact and
 * slides along it.  Updates s->pose, s->touching, s->bumps. */
void sim_collide_move(Sim *s, double dx, double dy, double dth);
bool sim_collide_intersects(const Sim *s, SimPose p);

/* sim_ir.c */
void sim_ir_init(Sim *s);
void sim_ir_tick(Sim *s);

/* sim_sonar.c */
void sim_sonar_init(Sim *s);
void sim_sonar_tick(Sim *s);
void sim_sonar_set_forward(Sim *s);
void sim_sonar_start_scan(Sim *s);
void sim_sonar_reset(Sim *s);
/* Range of one ping from (x, y) along dir_deg: cm, or 0 for no echo. */
double sim_sonar_ping(Sim *s, double x, double y, double dir_deg, bool noisy);
/* The nearest echo's exact range (INFINITY: none) from (x, y) facing
 * dir_deg, without noise: by the ping's band search, or (every) from every
 * segment of the world at once with none of the search's shortcuts, the
 * reference the search must equal. */
double sim_sonar_nearest(Sim *s, double x, double y, double dir_deg, bool every);

/* small geometry shared by the modules */
double sim_collide_seg_point_dist(double ax, double ay, double bx, double by, double px, double py);
double sim_collide_seg_seg_dist(double ax, double ay, double bx, double by, double cx, double cy, double dx, double dy);

#endif
