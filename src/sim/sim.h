/*
 * sim.h - the tick-stepped robot simulator.
 *
 * A Sim is one robot in one world, advanced in fixed 1 ms ticks (the robot
 * kernel's tick).  Each tick moves the tracks (ramps, slip), sweeps the
 * body against the walls (libccd, never passing through, stopping at the
 * contact), updates the encoders, bump switches and mouse, and lets the
 * rangefinders and the sonar take their readings when they are due.  The
 * AI never sees any of this: it gets sim_platform(), the robot_api.h body,
 * whose calls only read the latest readings or start an action.  The caller
 * (botsim, tests) decides when the AI steps.
 *
 * Everything random comes from the seed, split into one stream per
 * source (drive, each IR, sonar) so that changing one model's noise does
 * not change another's.  The same world, robot, seed and calls give the
 * same results, bit for bit.
 */
#ifndef SIM_H
#define SIM_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "api/host/robot_platform.h"
#include "sim/world/map.h"
#include "sim/world/qt.h"

typedef struct Sim Sim;
typedef struct SimRobot SimRobot;

typedef struct SimPose {
    double x, y, heading; /* cm, cm, degrees ccw */
} SimPose;

/* Fault and noise knobs.  `noise` scales every random effect: 0 exact,
 * 1 the default realistic level, higher harsher.  The others are extra
 * faults for sweeps (docs/simulator.md); their defaults are 1 (as the
 * robot model says) or 0 (off). */
typedef struct SimOptions {
    uint64_t seed;
    double noise;
    double ir_noise;      /* scales the IR output noise (default 1) */
    double dark;          /* share of surfaces made dark (ir=0.1) at random, 0..1 */
    double slip;          /* scales the encoder slip (default 1) */
    double robot_scale;   /* track travel a tick, against the model's (default 1): a robot that differs from its model */
    double sonar_loss;    /* extra probability a sonar echo is lost, 0..1 */
    double jitter_cm;     /* start displaced by up to this far, at random (default 0) */
    double jitter_deg;    /* and turned by up to this much either way (default 0) */
    /* Gaps in the walls (default 0 per metre, 3 cm wide) change the world
     * itself, so sim_create does not apply them: the caller cuts them with
     * map_cut_gaps() before building the tree (botsim does).  They are
     * here so the report can say what the run's world was. */
    double gaps;          /* probability of a gap per metre of wall, 0..1 */
    double gap_cm;        /* gap width, cm */
} SimOptions;

SimOptions sim_options_default(void);

/* ---- the robot model -------------------------------------------------- */

/* Build a robot from its map (maps/robot.map); the beam file named by its
 * sonar statement is read relative to `dir`.  Checks that the model is
 * complete (body, drive, the five IR, sonar, bumps).  Returns NULL with a
 * message on error. */
SimRobot *sim_robot_load(const char *path, char *err, size_t errlen);
void sim_robot_free(SimRobot *r);
const MapWorld *sim_robot_map(const SimRobot *r); /* its geometry, for drawing */
/* The body outline in the robot frame: n points, counter-clockwise. */
const double *sim_robot_hull(const SimRobot *r, size_t *n);
double sim_robot_radius(const SimRobot *r);

/* ---- the simulator ---------------------------------------------------- */

/* A world (with its tree) and a robot, which must outlive the Sim.  The
 * robot starts at `start` (the map's placement if NULL).  With a start
 * jitter (opt->jitter_cm or jitter_deg) that pose is displaced by a random
 * offset, uniform over the disc of radius jitter_cm, and turned by a
 * uniform angle within +-jitter_deg, drawn from the seed (a stream of its
 * own), and drawn again (up to 100 times) while the body would overlap a
 * wall.  Fails if the start pose collides. */
Sim *sim_create(const MapWorld *world, Qt *tree, const SimRobot *robot, const SimPose *start,
                const SimOptions *opt, char *err, size_t errlen);
void sim_free(Sim *s);

/* Advance one 1 ms tick. */
void sim_step(Sim *s);
/* What went wrong inside the simulator (no memory for the collision
 * cache; the body then stands still), or NULL.  A run must stop on it. */
const char *sim_error(const Sim *s);

uint32_t sim_time_ms(const Sim *s);
SimPose sim_pose(const Sim *s);
SimPose sim_start(const Sim *s);
const RobotPlatform *sim_platform(Sim *s);

/* Events for the log and the report, called as they happen. */
typedef enum {
    SIM_EV_COLLISION, /* a contact began; arg = bump bits */
    SIM_EV_BEEP,      /* arg = count, arg2 = duration */
    SIM_EV_NODE,      /* node = the record */
    SIM_EV_STATUS,    /* arg = status, arg2 = argument */
    SIM_EV_TEXT,      /* text */
    SIM_EV_VALUE,     /* text = the key, arg = the value (SendValue) */
    SIM_EV_SCAN,      /* a 3-point scan finished; kinds in arg (r | f<<4 | l<<8) */
    SIM_EV_TIMEOUT,   /* a blocking move gave up */
} SimEventKind;

typedef struct SimEvent {
    SimEventKind kind;
    uint32_t time_ms;
    SimPose pose;     /* the true pose at that moment */
    int32_t arg, arg2;
    const RobotNode *node;
    const char *text;
} SimEvent;

typedef void (*SimListener)(void *ctx, const SimEvent *ev);
void sim_set_listener(Sim *s, SimListener fn, void *ctx);

/* ---- what tests, frames and the report look at ----------------------- */

typedef struct SimStats {
    double distance_cm;   /* true distance travelled by the centre */
    uint32_t collisions;  /* contacts begun */
    uint32_t contact_ms;  /* ticks spent touching a wall */
    uint32_t ir_readings, sonar_pings;
    int64_t mouse_x, mouse_y; /* mouse counts since start */
    uint32_t mouse_lost_ms;   /* ticks the mouse could not track */
} SimStats;

const SimStats *sim_stats(const Sim *s);
bool sim_touching(const Sim *s); /* the body is in contact this tick */

/* The last IR reading of sensor `which` (RP_IR_*) as the API reports it,
 * and where its beam hit (false if nothing within reach). */
uint8_t sim_ir_value(const Sim *s, int which);
bool sim_ir_ray(const Sim *s, int which, double *x0, double *y0, double *x1, double *y1);

/* The sonar's last ping: transducer pose and range (0: no echo). */
bool sim_sonar_last(const Sim *s, double *x, double *y, double *dir_deg, double *range);
/* The raw readings of the last finished 3-point scan. */
bool sim_sonar_scan(const Sim *s, int16_t readings[3][11]);

/* One sonar ping from an arbitrary pose, without noise (for tests):
 * the range in cm or 0 for no echo. */
double sim_sonar_probe(const Sim *s, double x, double y, double dir_deg);

/* How far from (x, y) towards dir_deg the way is clear of walls, up to
 * `max` cm (for placing a camera). */
double sim_clear_distance(const Sim *s, double x, double y, double dir_deg, double max);

/* Does the body at `pose` overlap any wall (exact 2D test)? */
bool sim_body_intersects(const Sim *s, SimPose pose);

/* ---- hardware in the loop (botsim --firmware) -------------------------- */

/* Hand the robot's body to an outside controller, a firmware on its board
 * (src/sim/run/hil.h): from now on the tracks follow sim_drive_motors() or
 * sim_drive_tracks(), and the sonar pings only when sim_sonar_ping_at()
 * asks, wherever the caller's stepper points.  The IR sensors, bumps,
 * encoders and mouse go on as before; read them with the queries below.
 * sim_platform() is not for use afterwards. */
void sim_external(Sim *s);
bool sim_is_external(const Sim *s);

/* The H-bridge of each track as the board reads it back. */
enum { SIM_MOTOR_FREE, SIM_MOTOR_FORWARD, SIM_MOTOR_REVERSE, SIM_MOTOR_BRAKE };

/* Duty to track speed.  A track does not move below `dead` (a share of
 * full duty: the standstill of the firmware's duty table) and rises
 * linearly to `full_cm_s` at full duty.  Skid steering loads the motors:
 * the more of the motion is rotation, the harder they work, so that a turn
 * on the spot at `spin_duty` runs each track at the robot's turn speed
 * (robot.map's `turn`) while a gentle correction is hardly slowed. */
typedef struct SimMotorModel {
    double dead;      /* 0.1 */
    double full_cm_s; /* 9 speed steps of robot.map (45 cm/s) */
    double spin_duty; /* share of full duty; 0.85, where MVTurn drives */
} SimMotorModel;

SimMotorModel sim_motor_model_default(const Sim *s);

/* The track speeds (cm/s, [0] left) the model gives for these bridges. */
void sim_motor_speeds(const Sim *s, const SimMotorModel *m, const uint8_t mode[2], const uint16_t duty_permille[2],
                      double v[2]);

/* Drive the tracks from their bridges: forward and reverse through the
 * model; brake stops a track at once; freewheel lets it coast to rest. */
void sim_drive_motors(Sim *s, const SimMotorModel *m, const uint8_t mode[2], const uint16_t duty_permille[2]);

/* Or set the track speeds to approach directly, cm/s (the motors take a
 * few ms to follow). */
void sim_drive_tracks(Sim *s, double left, double right);

/* Encoder ticks of each track since the start, signed by the direction
 * the track really moved (a real encoder sees only the edges). */
void sim_encoders(const Sim *s, int32_t *left, int32_t *right);

/* The bump switches pressed now (BMP_* bits). */
uint8_t sim_bumps(const Sim *s);

/* The output voltage of IR sensor `which` (RP_IR_*), mV, as of its latest
 * reading, noise included: what an A/D converter on its line samples. */
double sim_ir_mv(const Sim *s, int which);

/* One ping now with the transducer at `angle_deg` in the robot frame
 * (counter-clockwise from straight ahead): the range in cm, 0 for no
 * echo, with the sonar's noise.  It counts as the last ping for frames. */
double sim_sonar_ping_at(Sim *s, double angle_deg);

#endif
