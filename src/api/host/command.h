/*
 * command.h - operator commands to the AI as text.
 *
 * The words a user types into botsim's --commands file and botmon's
 * --send/stdin, turned into the RobotCommand of robot_api.h and back:
 *
 *   map SIDE                   start mapping here following SIDE
 *   explore NODE DIR SIDE      map a new loop from NODE heading DIR
 *   explore all                map every loop reachable, the AI choosing (node NONE)
 *   goto NODE                  navigate to NODE
 *   at NODE DIR                the robot stands at NODE heading DIR
 *   stop                       stop and wait
 *   set PARAM VALUE            set AI tuning parameter number PARAM
 *
 * SIDE is left or right; DIR is east, north, west or south (the robot
 * frame's +x, +y, -x, -y; e/n/w/s also do).  '#' starts a comment.
 */
#ifndef COMMAND_H
#define COMMAND_H

#include <stddef.h>

#include "robot_api.h"

/* Parse one line.  Returns 1 and fills *out for a command, 0 for a blank
 * or comment line, -1 with a message (no file/line prefix) in err. */
int command_parse(const char *line, RobotCommand *out, char *err, size_t errlen);

/* Format a command as the text command_parse reads.  Returns the length (as
 * snprintf does). */
int command_format(const RobotCommand *cmd, char *buf, size_t len);

/* Names used by both directions of the conversion. */
const char *command_dir_name(unsigned dir);   /* "east"...; "?" if out of range */
const char *command_side_name(unsigned side); /* "right"/"left"; "?" */

#endif
