/*
 * graph_io.h - the graph dump: a robot's topological graph as text.
 *
 * One format for everybody who writes or reads a graph: botsim (--graph,
 * --graph-in), botmon (--graph) and the tests.  It is line-based so that
 * shell tools can grep and diff it; docs/graph-format.md is the reference.
 * The simulator may add each node's true pose at the moment the robot made
 * it ("truth"); readers that feed a graph back into the AI drop it, since
 * the AI must never see ground truth.
 */
#ifndef GRAPH_IO_H
#define GRAPH_IO_H

/* The world's extent, cm (sim/world/map.h's MAP_WORLD_CM): a truth or
 * origin pose outside [0, GRAPH_IO_WORLD_CM) is refused. */
#define GRAPH_IO_WORLD_CM 12800.0

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "robot_api.h"

/* The simulator's record of where the robot truly was when it sent a node:
 * world frame, cm and degrees counter-clockwise from +x. */
typedef struct GraphTruth {
    bool valid;
    double x, y, heading;
} GraphTruth;

/* Write `count` nodes to `f`.  `truth` is NULL or parallel to `nodes`;
 * `origin` is NULL or the world pose of the robot's frame (where mapping
 * started), which the header then carries so that a later run can relate
 * the graph to the world again.  Returns 0, or -1 if the stream failed. */
int graph_io_write(FILE *f, const RobotNode *nodes, size_t count, const GraphTruth *truth,
                const GraphTruth *origin);

/* Read a dump from `f` (named `name` in messages) into `nodes` (room for
 * `cap`), setting *count.  `truth` is NULL or has room for `cap`; `origin`
 * is NULL or receives the header's origin (valid false without one).
 * Every field is checked: node ids unique, links pointing at nodes in the
 * file, values in range.  Returns 0, or -1 with "NAME:LINE: message". */
int graph_io_read(FILE *f, const char *name, RobotNode *nodes, size_t cap, size_t *count,
               GraphTruth *truth, GraphTruth *origin, char *err, size_t errlen);

/* One node as the text after "node " on a dump line (no newline), with
 * its truth when `truth` is non-NULL and valid.  Returns the length as
 * snprintf does.  botmon prints nodes in this form too. */
int graph_io_node_format(const RobotNode *node, const GraphTruth *truth, char *buf, size_t len);

/* Parse such a text into *node (and *truth if non-NULL; valid is false
 * when the line has none).  Checks the fields of this node only; links are
 * checked by graph_io_read.  Returns 0, or -1 with a message (no prefix). */
int graph_io_node_parse(const char *text, RobotNode *node, GraphTruth *truth, char *err,
                     size_t errlen);

#endif
