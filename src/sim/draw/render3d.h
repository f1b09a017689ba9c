/*
 * render3d.h - botsim's 3D frames, rendered offscreen with OSMesa.
 *
 * No display or GPU is needed: Mesa renders into memory and the picture is
 * written as PNG (through cairo, like the 2D frames).  Walls are the
 * world's segments extruded to their height, with the roof triangles that
 * `depth` made on top; the robot is its model's outline extruded; the IR
 * rays and the sonar beam are drawn as translucent shapes.  The camera
 * follows the robot from behind and above, or looks over the whole floor.
 */
#ifndef RENDER3D_H
#define RENDER3D_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "sim/world/map.h"
#include "sim/sim.h"

typedef enum { RENDER3D_FOLLOW, RENDER3D_OVERVIEW } Render3dCamera;

typedef struct Render3dScene {
    const MapWorld *world;
    const MapWorld *robot;   /* the robot model's geometry (robot frame) */
    SimPose pose;            /* where the robot is */
    const double *beam;      /* sonar beam outline, transducer frame, n points */
    size_t nbeam;
    bool have_sonar;         /* the last ping: transducer and range (0: none) */
    double sonar_x, sonar_y, sonar_dir, sonar_range;
    bool ir_hit[5];          /* each IR ray: origin and hit point (world) */
    double ir[5][4];
    Render3dCamera camera;
    double follow_back;      /* RENDER3D_FOLLOW: camera this far behind (cm); 0: the default 250 */
} Render3dScene;

/* Render `sc` at width x height pixels and write it to `path` (PNG,
 * atomically).  Returns 0, or -1 with a message. */
int render3d_png(const Render3dScene *sc, int width, int height, const char *path, char *err, size_t errlen);

/* Render into memory (a video's frames): width x height pixels of R, G,
 * B, A bytes, rows bottom-up as GL gives them.  Returns 0, or -1. */
int render3d_rgba(const Render3dScene *sc, int width, int height, uint8_t *rgba, char *err, size_t errlen);

#endif
