/*
 * ai_explore.c - explore all: every loop reachable, the AI choosing.
 *
 * Frontier exploration over the topological graph.  A decision node's
 * pathway kinds say, direction by direction, what its 3-point scan found;
 * a hallway not yet travelled (ROBOT_PATH_HALLWAY, no link that way) is a
 * frontier: a loop the graph does not hold yet may lie that way; so, when
 * no such hallway is left, is the way straight on at a corner where the
 * scan found something a few metres off (rank(), below).  The
 * robot maps the loop around it where it stands (as `map right`, if it
 * is not on a graph yet), then, again and again, takes the frontier
 * nearest by the graph's shortest routes (one search from where it
 * stands settles every node's distance) and explores it, following the
 * right wall (the smallest loop that way).  A frontier whose right side
 * holds none of the graph (nothing mapped beyond a hallway's width that
 * side of the line it starts along) is taken only when no other is left:
 * its right wall is likely the building's outer wall, a loop given up
 * only after half a turn round the outside, which leaves the robot off
 * the graph with a long way's drift.  A frontier taken is marked
 * travelled whether its loop closes or not, so none is tried twice.  A
 * loop given up leaves the robot off the graph: it maps the loop round
 * where it then stands, a graph of its own until its frontiers lead back
 * (a few times at most).  When no frontier is left that a route reaches,
 * it says so (ROBOT_STATUS_EXPLORED) and goes back to where it started.
 */
#include "ai_internal.h"

#include <string.h>

#define RESTARTS_MAX 3 /* loops begun afresh off the graph */

#define OUTWARD_CM 100 /* the graph no further than this right of a frontier's line: outward */

typedef enum { EX_IDLE, EX_MAP, EX_PLAN, EX_BOX, EX_HOME } ExState;

typedef struct Explore {
    ExState state;
    uint16_t start;   /* the node to come back to */
    uint8_t restarts;
    bool ok;
    int16_t lo[2], hi[2]; /* the graph's extent, x and y, cm */
} Explore;

static Explore ex;

void ai_explore_init(void)
{
    memset(&ex, 0, sizeof ex);
    ex.start = AI_NONE;
}

bool ai_explore_succeeded(void) { return ex.ok; }

static void map_here(void)
{
    if (ai_graph_used() == 0) {
        ai_odo_set_pos(0, 0);
        ai_odo_set_dir(ROBOT_DIR_E);
    }
    ai_map_start(ROBOT_SIDE_RIGHT);
    ex.state = EX_MAP;
}

static void plan(void)
{
    ai_path_start(ai_nav_current(), AI_NONE);
    ex.state = EX_PLAN;
}

void ai_explore_start(void)
{
    ex.ok = false;
    ex.restarts = 0;
    ex.start = ai_nav_current();
    if (ex.start == AI_NONE) map_here();
    else plan();
}

/* A frontier's rank (lower first), or -1 for none: a hallway not
 * travelled; else, at a corner (the robot turned there: the way it left
 * is not straight on), the way straight on if the scan found something a
 * few metres off - across a crossing the next block's corner stands in
 * the beam - never a room beside the wall followed, which was looked
 * into. */
static int8_t rank(const AiNode *n, uint8_t d)
{
    if (n->link[d] != AI_NONE) return -1;
    if (n->path[d] == ROBOT_PATH_HALLWAY) return 0;
    if (n->path[d] != ROBOT_PATH_UNKNOWN || d != n->heading) return -1;
    for (uint8_t o = 0; o < ROBOT_DIRS; o++) {
        if (o == d || o == ai_odo_dir_add(d, 2) || n->link[o] == AI_NONE) continue;
        const AiNode *m = ai_graph_node(n->link[o]);
        if (m && m->type != ROBOT_NODE_UNKNOWN) return 1; /* turned that way */
    }
    return -1;
}

/* Is the way d from node n already mapped across?  Another loop's node
 * (its far side's) lies ahead that way, within a hallway's width and a
 * little, and not far off the line: what lies there is known, and a loop
 * begun into it would map what the graph holds again (or, past the last
 * block, the building's outer wall).  One pass over the pool, for the
 * frontier chosen only. */
#define COVER_AHEAD 400 /* cm */
#define COVER_SKEW 120  /* cm */
static bool covered(const AiNode *n, uint8_t d)
{
    const AiNode *m = ai_graph_pool();
    for (uint16_t i = 0; i < AI_POOL; i++, m++) {
        if (m->type == 0 || m->loop == n->loop) continue;
        int32_t dx = (int32_t)m->x - n->x, dy = (int32_t)m->y - n->y;
        int32_t gap = d == ROBOT_DIR_E ? dx : d == ROBOT_DIR_N ? dy : d == ROBOT_DIR_W ? -dx : -dy;
        int32_t skew = (d & 1) ? dx : dy;
        if (skew < 0) skew = -skew;
        if (gap > 20 && gap <= COVER_AHEAD && skew <= COVER_SKEW) return true;
    }
    return false;
}

/* The graph's extent (a step of its own: one pass over the pool). */
static void box(void)
{
    ex.lo[0] = ex.lo[1] = INT16_MAX;
    ex.hi[0] = ex.hi[1] = INT16_MIN;
    const AiNode *m = ai_graph_pool();
    for (uint16_t i = 0; i < AI_POOL; i++, m++) {
        if (m->type == 0) continue;
        if (m->x < ex.lo[0]) ex.lo[0] = m->x;
        if (m->x > ex.hi[0]) ex.hi[0] = m->x;
        if (m->y < ex.lo[1]) ex.lo[1] = m->y;
        if (m->y > ex.hi[1]) ex.hi[1] = m->y;
    }
}

/* Does the way d from node n have none of the graph on its right? */
static bool outward(const AiNode *n, uint8_t d)
{
    switch (d) {
    case ROBOT_DIR_E: return ex.lo[1] >= n->y - OUTWARD_CM;
    case ROBOT_DIR_N: return ex.hi[0] <= n->x + OUTWARD_CM;
    case ROBOT_DIR_W: return ex.hi[1] <= n->y + OUTWARD_CM;
    default: return ex.lo[0] >= n->x - OUTWARD_CM;
    }
}

/* The nearest frontier of the best rank (an outward one two ranks
 * down): its node and direction; false if none is reached. */
static bool frontier(uint16_t *node, uint8_t *dir)
{
    uint32_t best = 0xFFFFFFFFul;
    int8_t best_rank = 4;
    for (uint16_t i = 0; i < AI_POOL; i++) {
        const AiNode *n = ai_graph_node(i);
        if (n == 0 || n->type != ROBOT_NODE_DECISION) continue;
        uint32_t dist = ai_path_dist(i);
        if (dist == 0xFFFFFFFFul) continue;
        for (uint8_t d = 0; d < ROBOT_DIRS; d++) {
            int8_t r = rank(n, d);
            if (r >= 0 && outward(n, d)) r = (int8_t)(r + 2);
            if (r < 0 || r > best_rank || (r == best_rank && dist >= best)) continue;
            best = dist;
            best_rank = r;
            *node = i;
            *dir = d;
        }
    }
    return best_rank < 4;
}

bool ai_explore_step(void)
{
    switch (ex.state) {
    case EX_MAP:
        if (ai_map_step()) return true;
        ai_nav_set_current(ai_map_last_node());
        if (ai_nav_current() == AI_NONE) {
            /* given up (lost, gave up, stuck) or the pool full */
            if (ai_graph_used() >= AI_POOL || ++ex.restarts > RESTARTS_MAX) {
                ex.state = EX_IDLE;
                return false;
            }
            map_here();
            return true;
        }
        if (ex.start == AI_NONE) ex.start = ai_nav_current();
        plan();
        return true;
    case EX_PLAN:
        if (!ai_path_step()) return true;
        box();
        ex.state = EX_BOX;
        return true;
    case EX_BOX: {
        uint16_t node = AI_NONE;
        uint8_t dir = 0;
        if (!frontier(&node, &dir)) {
            ai_status(ROBOT_STATUS_EXPLORED, ex.start);
            ai_nav_goto(ex.start);
            ex.state = EX_HOME;
            return true;
        }
        AiNode *n = ai_graph_node(node);
        n->path[dir] = ROBOT_PATH_EXPLORED; /* taken: never again, whatever comes of it */
        ai_graph_touch(node);
        AI_SAY3("frontier", node, dir, covered(n, dir));
        if (covered(n, dir)) return true; /* known across: the next frontier, next step */
        ai_map_explore(node, dir, ROBOT_SIDE_RIGHT);
        ai_map_blocks_only(true);
        ex.state = EX_MAP;
        return true;
    }
    case EX_HOME:
        if (ai_nav_step()) return true;
        ex.ok = ai_nav_succeeded();
        ex.state = EX_IDLE;
        return false;
    default:
        return false;
    }
}
