/*
 * map.h - text line maps and the flat world they describe.
 *
 * A map is a text file of statements (docs/mapformat.md).  Parsing builds a
 * scene: a tree of groups placed in each other's frames, holding lines and
 * roof triangles, edited by later statements (move, rotate, ungroup, delete,
 * depth).  At the end the scene is flattened into a MapWorld: every segment
 * in world coordinates with its surface, which is all the quad tree, the
 * simulator and the renderers need.  A robot model is a map too: its
 * geometry is the body and its sensor statements fill MapRobotModel.
 *
 * Host code (C11, may allocate).  Errors come back as "FILE:LINE: message".
 */
#ifndef MAP_H
#define MAP_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define MAP_WORLD_CM 12800.0 /* the world is [0, 12800) cm on both axes */
#define MAP_NAME_MAX 64      /* group and surface names, including NUL */
#define MAP_ERR_MAX 256      /* room for one error message */

typedef struct MapSurface {
    char name[MAP_NAME_MAX];
    double ir;       /* IR reflectivity relative to white paper (1.0) */
    double sonar;    /* sonar echo strength 0..1 */
    double height;   /* default wall height in cm (3D frames) */
    uint32_t color;  /* 0xRRGGBB */
} MapSurface;

typedef struct MapSeg {
    double x1, y1, x2, y2;
    double height;    /* cm */
    uint16_t surface; /* index into surfaces */
    uint16_t group;   /* index into groups; 0 is the top level */
    uint32_t line;    /* source line of its statement (0 if unknown) */
} MapSeg;

/* A roof triangle made by `depth`, for 3D rendering only. */
typedef struct MapTri {
    double x[3], y[3];
    double height;
    uint16_t surface;
} MapTri;

/* ---- robot model statements (maps/robot.map) ---------------------------- */

#define MAP_IR_MAX 8
#define MAP_BUMP_MAX 8

enum { MAP_IR_FRONT, MAP_IR_RFRONT, MAP_IR_LFRONT, MAP_IR_LEFT, MAP_IR_RIGHT, MAP_IR_KINDS };

typedef struct MapIr {
    int kind;            /* MAP_IR_* : which API function reads it */
    double x, y, angle;  /* pose in the robot frame (cm, degrees ccw) */
    double min, max;     /* cm */
    double period;       /* ms between readings */
    double width;        /* beam width in cm */
    double noise;        /* output noise, mV standard deviation at level 1 */
} MapIr;

typedef struct MapSonar {
    bool present;
    double x, y, angle;
    double min, max;     /* cm */
    double rate;         /* forward readings a second, at most */
    double step;         /* stepper degrees a step */
    double noise;        /* range noise, percent of the range at level 1 */
    double critical;     /* incidence (degrees) beyond which a wall is mirror-like */
    double threshold;    /* echo strength below which nothing is heard, 0..1 */
    char beam[256];      /* beam shape map file, relative to the robot map */
} MapSonar;

typedef struct MapBump {
    uint8_t bit;
    double x1, y1, x2, y2; /* the stretch of outline the switch covers */
} MapBump;

typedef struct MapMouse {
    bool present;
    double x, y;
    double max_speed;    /* cm/s it can track */
    double counts_per_cm;
} MapMouse;

typedef struct MapDrive {
    double track;        /* cm between track centres */
    double tick;         /* cm of track travel per encoder tick */
    double speed_step;   /* cm/s per speed factor */
    double rate_step;    /* deg/s per rotation factor */
    double accel;        /* cm/s^2 ramp of the track speeds */
    double turn_speed;   /* cm/s of each track during MVTurn */
    double slip;         /* longitudinal slip fraction (straight) */
    double turn_slip;    /* extra track travel fraction needed to rotate */
    double timeout;      /* s before a blocking move gives up */
} MapDrive;

typedef struct MapRobotModel {
    bool present;        /* any robot statement seen */
    MapDrive drive;
    MapIr ir[MAP_IR_MAX];
    int nir;
    MapSonar sonar;
    MapBump bump[MAP_BUMP_MAX];
    int nbump;
    MapMouse mouse;
} MapRobotModel;

/* ---- the flat world ------------------------------------------------------ */

typedef struct MapWorld {
    char source[256];  /* file it came from, for messages */
    MapSurface *surfaces;
    size_t nsurf;
    MapSeg *segs;
    size_t nseg;
    MapTri *tris;
    size_t ntri;
    char (*groups)[MAP_NAME_MAX]; /* group names; [0] is "" (top level) */
    size_t ngroup;
    bool has_robot;
    double robot_x, robot_y, robot_heading; /* `robot` placement */
    MapRobotModel model;
} MapWorld;

/* Parse map text from `f` (named `name` in messages).  On success fills
 * *out (free with map_world_free) and returns 0; on error returns -1 with
 * "NAME:LINE: message" in err and *out left empty. */
int map_parse_file(FILE *f, const char *name, MapWorld *out, char *err, size_t errlen);
int map_parse_string(const char *text, const char *name, MapWorld *out, char *err, size_t errlen);
/* Parse several map texts in order as one map (a base and files of edits):
 * each keeps its own name, line numbers and include directory. */
int map_parse_files(FILE *const *fs, const char *const *names, size_t n, MapWorld *out, char *err, size_t errlen);

/* Load a .map or a .qt file by its name ("-" is a map on stdin). */
int map_load(const char *path, MapWorld *out, char *err, size_t errlen);
/* Load n inputs as one map: one .map or .qt alone, or several text maps
 * ("-" at most once) parsed in order, so that edits apply to the base. */
int map_load_many(const char *const *paths, size_t n, MapWorld *out, char *err, size_t errlen);

void map_world_free(MapWorld *w);

/* Index of the surface called `name`, or -1. */
int map_surface_find(const MapWorld *w, const char *name);

/* Bounding box of all segments; false if there are none. */
bool map_bounds(const MapWorld *w, double *x0, double *y0, double *x1, double *y1);

/* The gaps fault (botsim --gaps, map_gaps.c): cut gaps of gap_cm into the
 * world's segments, as joints between wall panels.  Each segment at least
 * 40 cm long gets, for every metre of its length, a gap with probability
 * per_m (0..1), at a random place at least 10 cm from its ends; the same
 * seed gives the same gaps.  Cut segments are replaced by their pieces,
 * so a quad tree built before must be built again.  Returns the number of
 * gaps cut, or -1 when out of memory (the world is then unchanged). */
long map_cut_gaps(MapWorld *w, double per_m, double gap_cm, uint64_t seed);

/* Write the world as plain statements (mapedit flatten): surfaces, one
 * `line` per segment, roof triangles, the robot placement and any robot
 * model statements.  Reading the output back gives the same world. */
int map_write_flat(FILE *f, const MapWorld *w);

/* The world as the members of a JSON object (map_json.c: source, bounds,
 * surfaces with their colours, groups, segments, roofs, placement), for
 * the live view's /world; the caller writes the braces and may add
 * members.  map_json_model: a robot model's segments as [[x1,y1,x2,y2]].
 * Return 0, or -1 if the stream failed. */
int map_json_world(FILE *f, const MapWorld *w);
int map_json_model(FILE *f, const MapWorld *model);

/* The shortest decimal form of v that reads back as exactly v. */
const char *map_format_num(char *buf, size_t n, double v);

/* Defaults of the robot model statements (also used when a robot map
 * leaves a field out). */
MapDrive map_drive_default(void);

#endif
