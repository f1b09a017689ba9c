/*
 * ai_nav.c - the navigation module (thesis chapter 4.3.7.2).
 *
 * The route from the current node to the goal comes from the shortest
 * path search; the robot then travels it hop by hop, each hop being the
 * same movement the mapper made between those two nodes, or its reverse:
 *   - landmark to landmark (or to the loss that ends a wall): follow the
 *     wall, on the side it was mapped from, or the other side when going
 *     the other way;
 *   - a landmark to the decision node after it: a blind move of the
 *     stored distance (the mapper's approach);
 *   - a decision node to the landmark where a wall begins: face the hop's
 *     direction and seek the wall;
 *   - decision node to decision node (a clone across a hallway): face it
 *     and move blind by the stored distance;
 *   - into an unknown node: face the room and enter it; out of one: back
 *     out by the distance in.
 * Localisation: every event the follower reports is compared with the
 * nodes ahead on the route, up to the next decision node.  A step in the
 * wall or a loss of contact that matches one (its kind, size and the
 * distance travelled) puts the robot at that node - skipping any it
 * missed.  Where the robot is comes from odometry; a node passed puts it
 * at the node's place along the way only when the two agree to within
 * SNAP_MM and a share of the distance since the last such fix, which
 * takes out odometry's drift - an event seen much earlier or later than
 * mapped (contact kept with furniture past a wall's end, or a wall found
 * early across a cubicle) says less about where the robot is than the
 * encoders over the last few metres do.  Blind moves go to the next
 * node's place from where the robot is.  An event that
 * matches nothing is a gap the mapper did not see, or the mapped loss
 * come early: the robot carries on blind towards where the next loss is
 * expected, seeking the wall on the way - a wall found again is followed
 * on; none by then, and the robot is at that loss.  A loss later than
 * expected is that loss too.  Going the other way, a mapped loss is felt
 * as a gain and the reverse; steps count alike whichever way they face.
 * Something close ahead or a bump while following or seeking a wall is
 * not on the map (the mapper would have made a node of it): the robot has
 * drifted too near the wall, so it backs off, turns a little away and
 * carries on along the same wall - a few times a hop before it gives up.
 */
#include "ai_internal.h"

#include <string.h>

#define ROUTE_MAX 400
#define RESEEK_CM 80
#define RECOVER_MAX 4   /* back-offs a hop may take */
#define SNAP_MM 150     /* odometry and a node agreeing this well: fix the position */
#define SNAP_SHARE 25   /* ... or to 1/25 of the way since the last fix */
#define BACK_OFF_CM 10

typedef enum {
    NS_IDLE,
    NS_PLAN,
    NS_TURN,
    NS_FOLLOW,
    NS_RESEEK,
    NS_SEEK,
    NS_MOVE,
    NS_ENTER,
    NS_LEAVE,
    NS_BACK,    /* recovering: backing off */
    NS_NUDGE,   /* recovering: turning a little away */
} NavState;

typedef struct Nav {
    NavState state;
    uint16_t current;   /* the node the robot is at (or last passed) */
    uint16_t goal;
    uint16_t route[ROUTE_MAX];
    uint16_t nroute, at; /* route[at] is the next node */
    uint8_t side;       /* side followed on this hop */
    uint8_t recoveries; /* back-offs on this hop */
    bool following;     /* the hop just ended was along a wall, still in contact */
    int32_t expect;     /* reseeking: the route index of the loss expected, or -1 */
    bool seeking;       /* recovering on the way to a hop's first wall */
    uint8_t away;       /* the side to turn away from */
    int32_t hop_start;  /* odometer at the current node */
    int32_t hop_along;  /* position along the hop's direction at its start, mm */
    int32_t fixed_at;   /* odometer at the last position fix */
    bool ok;
    bool known;         /* the robot's node is known */
} Nav;

static Nav nv;

void ai_nav_init(void)
{
    memset(&nv, 0, sizeof nv);
    nv.current = AI_NONE;
}

uint16_t ai_nav_current(void) { return nv.current; }
bool ai_nav_succeeded(void) { return nv.ok; }

/* A node's place along axis direction d, mm. */
static int32_t node_along(const AiNode *n, uint8_t d)
{
    int32_t v = (d & 1) ? n->y : n->x;
    return ((d & 3) >= ROBOT_DIR_W ? -v : v) * 10;
}

static void place_at(uint16_t id)
{
    const AiNode *n = ai_graph_node(id);
    if (n == 0) return;
    nv.current = id;
    nv.known = true;
    ai_odo_set_pos((int32_t)n->x * 10, (int32_t)n->y * 10);
    nv.hop_start = nv.fixed_at = ai_odo_meter();
}

/* Passing node `id`: it is the current node; the position is fixed to
 * its place along the way if odometry agrees closely enough. */
static void pass_node(uint16_t id)
{
    const AiNode *n = ai_graph_node(id);
    uint8_t d = ai_odo_dir();
    int32_t want = node_along(n, d), off = want - ai_odo_along(d);
    int32_t window = SNAP_MM + (ai_odo_meter() - nv.fixed_at) / SNAP_SHARE;
    if (off <= window && off >= -window) {
        ai_odo_set_along(d, want);
        nv.fixed_at = ai_odo_meter();
    }
    /* Across the way the robot is where the mapper was: it keeps the same
     * lane along the same wall, give or take the lane's width.  Odometry
     * would instead carry its drift across, where no event along the way
     * can see it, until a turn makes it an error along the next hop. */
    if (n->type != ROBOT_NODE_UNKNOWN) {
        uint8_t across = (uint8_t)((d + 1) & 3);
        ai_odo_set_along(across, node_along(n, across));
    }
    nv.current = id;
    nv.known = true;
    nv.hop_start = ai_odo_meter();
}

void ai_nav_at(uint16_t node, uint8_t dir)
{
    ai_odo_set_dir(dir);
    place_at(node);
}

/* The mapper stopped at `node`: a loop just closed there, which fixed
 * the position. */
void ai_nav_set_current(uint16_t node)
{
    nv.current = node;
    nv.known = node != AI_NONE;
    nv.hop_start = nv.fixed_at = ai_odo_meter();
}

static uint8_t link_dir(uint16_t from, uint16_t to)
{
    const AiNode *n = ai_graph_node(from);
    for (uint8_t d = 0; d < ROBOT_DIRS && n; d++) {
        if (n->link[d] == to) return d;
    }
    return 0xFF;
}

static int16_t dist_cm(uint16_t a, uint16_t b)
{
    const AiNode *na = ai_graph_node(a), *nb = ai_graph_node(b);
    int32_t dx = (int32_t)na->x - nb->x, dy = (int32_t)na->y - nb->y;
    if (dx < 0) dx = -dx;
    if (dy < 0) dy = -dy;
    return (int16_t)(dx + dy);
}

/* How far node `id` lies ahead of the robot along direction d, cm. */
static int16_t ahead_cm(uint16_t id, uint8_t d)
{
    int32_t cm = (node_along(ai_graph_node(id), d) - ai_odo_along(d)) / 10;
    return (int16_t)(cm < 0 ? 0 : cm > 30000 ? 30000 : cm);
}

static void finish(bool ok)
{
    AI_SAY3("nav finish", ok, nv.current, nv.goal);
    ai_motion_motor_stop();
    nv.state = NS_IDLE;
    nv.ok = ok;
}

void ai_nav_goto(uint16_t goal)
{
    nv.goal = goal;
    nv.ok = false;
    if (!nv.known || ai_graph_node(goal) == 0 || ai_graph_node(nv.current) == 0) {
        nv.state = NS_IDLE;
        return;
    }
    if (goal == nv.current) {
        nv.ok = true;
        nv.state = NS_IDLE;
        return;
    }
    ai_path_start(nv.current, goal);
    nv.state = NS_PLAN;
}

/* The event a node is felt as when it is reached going in direction d. */
static uint8_t felt_event(const AiNode *n, uint8_t d)
{
    bool reversed = n->heading != d;
    if (!reversed) return n->event;
    switch (n->event) {
    case ROBOT_LM_LOSS: return ROBOT_LM_GAIN;
    case ROBOT_LM_GAIN: return ROBOT_LM_LOSS;
    case ROBOT_LM_CLOSER: return ROBOT_LM_FURTHER; /* a step passed the other way */
    case ROBOT_LM_FURTHER: return ROBOT_LM_CLOSER;
    default: return n->event;
    }
}

static uint8_t hop_side(const AiNode *mapped, uint8_t d)
{
    if (mapped->heading == d) return mapped->side;
    return mapped->side == ROBOT_SIDE_RIGHT ? ROBOT_SIDE_LEFT : ROBOT_SIDE_RIGHT;
}

static void begin_hop(void);

static void arrive(uint16_t id, uint16_t index)
{
    nv.following = nv.state == NS_FOLLOW && ai_ir_wall(nv.side);
    AI_SAY3("nav arrive", id, index, node_along(ai_graph_node(id), ai_odo_dir()) - ai_odo_along(ai_odo_dir()));
    pass_node(id);
    nv.at = (uint16_t)(index + 1);
    if (id == nv.goal) {
        finish(true);
        return;
    }
    begin_hop();
}

/* The move a hop needs, once the robot faces its direction. */
static void start_move(uint16_t from, uint16_t to, uint8_t d)
{
    const AiNode *a = ai_graph_node(from), *b = ai_graph_node(to);
    if (a->type == ROBOT_NODE_UNKNOWN) {
        ai_room_leave_start(dist_cm(from, to));
        nv.state = NS_LEAVE;
    } else if (b->type == ROBOT_NODE_UNKNOWN) {
        ai_room_enter_start((int16_t)(dist_cm(from, to) + 10));
        nv.state = NS_ENTER;
    } else if (b->type == ROBOT_NODE_DECISION) {
        ai_motion_move_start(ahead_cm(to, d));
        nv.state = NS_MOVE;
    } else if (a->type == ROBOT_NODE_DECISION) {
        nv.side = hop_side(b, d);
        ai_motion_seek_start(nv.side, (int16_t)(dist_cm(from, to) + 150));
        nv.state = NS_SEEK;
    } else {
        /* along the wall already followed (after a step), its lane is
         * kept, as the mapper kept it; else a new wall */
        uint8_t side = hop_side(a, d);
        bool same = nv.following && side == nv.side;
        nv.side = side;
        if (same) ai_wall_resume(side);
        else ai_wall_start(side);
        nv.state = NS_FOLLOW;
    }
}

static void begin_hop(void)
{
    if (nv.at >= nv.nroute) {
        finish(nv.current == nv.goal);
        return;
    }
    uint16_t next = nv.route[nv.at];
    uint8_t d = link_dir(nv.current, next);
    if (d == 0xFF) {
        finish(false);
        return;
    }
    nv.hop_start = ai_odo_meter();
    nv.hop_along = ai_odo_along(d);
    nv.recoveries = 0;
    nv.seeking = false;
    AI_SAY3("nav hop", nv.current, next, ai_odo_yaw());
    const AiNode *a = ai_graph_node(nv.current);
    /* out of a room backwards, without turning */
    if (a->type != ROBOT_NODE_UNKNOWN) {
        int8_t q = (int8_t)((d - ai_odo_dir() + 4) % 4);
        if (q == 3) q = -1;
        if (q != 0) {
            ai_motion_turn_start(q);
            nv.state = NS_TURN;
            return;
        }
    }
    start_move(nv.current, next, d);
}

/* Is the robot's place a plausible one for an event of node `id`?  The
 * graph's distances came from odometry too, so early by a quarter of the
 * way and 30 cm is generous: any earlier, and a gap in a wall a metre
 * short passes for the loss mapped at its end.  Late is allowed more:
 * furniture inside a cubicle can keep the side sensor in contact past a
 * wall's end when the robot runs a little nearer to it. */
static bool plausible(uint16_t id)
{
    uint8_t d = ai_odo_dir();
    int32_t at = node_along(ai_graph_node(id), d);
    int32_t want = at - nv.hop_along, ahead = at - ai_odo_along(d);
    if (want < 0) want = -want;
    return ahead <= want / 4 + 300 && -ahead <= want / 2 + 800;
}

/* An event on the way: which node ahead (before the next decision node)
 * does it match?  Returns the route index, or -1. */
static int32_t match(uint8_t event, int16_t size)
{
    for (uint16_t i = nv.at; i < nv.nroute; i++) {
        uint16_t id = nv.route[i];
        const AiNode *n = ai_graph_node(id);
        if (n->type != ROBOT_NODE_LANDMARK) break;
        uint8_t d = link_dir(i == nv.at ? nv.current : nv.route[i - 1], id);
        uint8_t felt = felt_event(n, d);
        bool step = event == ROBOT_LM_CLOSER || event == ROBOT_LM_FURTHER;
        bool kind = felt == event;
        if (kind && step) {
            int16_t diff = (int16_t)(size - n->size);
            if (diff < 0) diff = (int16_t)-diff;
            int16_t tol = n->size / 2 > 6 ? (int16_t)(n->size / 2) : 6;
            kind = diff <= tol;
        }
        if (kind && plausible(id)) return i;
    }
    return -1;
}

#define RIGHT_BUMPS (BMP_RIGHTFRONT | BMP_RIGHTBACK | BMP_FRONTRIGHT | BMP_REARRIGHT)
#define LEFT_BUMPS (BMP_LEFTFRONT | BMP_LEFTBACK | BMP_FRONTLEFT | BMP_REARLEFT)

/* Off the mapped way along a wall: back off and turn a little away - from
 * the side that bumped, else from the wall - then carry on. */
static void recover(MoveResult r)
{
    if (++nv.recoveries > RECOVER_MAX) {
        finish(false);
        return;
    }
    uint8_t b = BMPGetByte();
    nv.away = nv.side;
    if (r == MOVE_BUMP && (b & (RIGHT_BUMPS | LEFT_BUMPS)) != 0)
        nv.away = (b & RIGHT_BUMPS) ? ROBOT_SIDE_RIGHT : ROBOT_SIDE_LEFT;
    ai_motion_move_start(-BACK_OFF_CM);
    nv.state = NS_BACK;
}

/* The first node ahead, before the next decision node, that is felt as
 * a loss: its route index, or -1. */
static int32_t next_loss(void)
{
    for (uint16_t i = nv.at; i < nv.nroute; i++) {
        const AiNode *n = ai_graph_node(nv.route[i]);
        if (n->type != ROBOT_NODE_LANDMARK) break;
        uint8_t d = link_dir(i == nv.at ? nv.current : nv.route[i - 1], nv.route[i]);
        if (felt_event(n, d) == ROBOT_LM_LOSS) return i;
    }
    return -1;
}


static void on_follow(MoveResult r)
{
    bool closer;
    int16_t size;
    int32_t i;
    if (r != MOVE_RUNNING) AI_SAY3("nav event", r, nv.at < nv.nroute ? nv.route[nv.at] : -1, ai_odo_meter() - nv.hop_start);
    switch (r) {
    case MOVE_STEP:
        ai_wall_last_step(&closer, &size);
        i = match(closer ? ROBOT_LM_CLOSER : ROBOT_LM_FURTHER, size);
        if (i >= 0) {
            arrive(nv.route[i], (uint16_t)i);
        } else {
            ai_wall_resume(nv.side);
        }
        break;
    case MOVE_LOST:
        i = match(ROBOT_LM_LOSS, 0);
        if (i >= 0) {
            arrive(nv.route[i], (uint16_t)i);
            break;
        }
        i = next_loss();
        nv.expect = i;
        if (i >= 0) {
            int32_t left = node_along(ai_graph_node(nv.route[i]), ai_odo_dir()) - ai_odo_along(ai_odo_dir());
            if (left <= 0) {
                arrive(nv.route[i], (uint16_t)i); /* late: the wall ran on a little */
                break;
            }
            ai_motion_seek_start(nv.side, (int16_t)(left / 10 + 1));
        } else {
            ai_motion_seek_start(nv.side, RESEEK_CM);
        }
        nv.state = NS_RESEEK;
        break;
    case MOVE_RUNNING:
        break;
    case MOVE_FRONT:
    case MOVE_BUMP:
        recover(r);
        break;
    default:
        finish(false);
        break;
    }
}

bool ai_nav_step(void)
{
    MoveResult r;
    switch (nv.state) {
    case NS_IDLE:
        return false;
    case NS_PLAN:
        if (!ai_path_step()) break;
        nv.nroute = ai_path_route(nv.route, ROUTE_MAX);
        nv.at = 0;
        if (!ai_path_found() || nv.nroute == 0) {
            finish(false);
            break;
        }
        begin_hop();
        break;
    case NS_TURN:
        if (ai_motion_turn_step() != MOVE_DONE) break;
        start_move(nv.current, nv.route[nv.at], ai_odo_dir());
        break;
    case NS_FOLLOW:
        on_follow(ai_wall_step());
        break;
    case NS_RESEEK:
        r = ai_motion_seek_step();
        if (r == MOVE_DONE) {
            ai_wall_regain(nv.side);
            nv.state = NS_FOLLOW;
        } else if (r == MOVE_LIMIT && nv.expect >= 0) {
            arrive(nv.route[nv.expect], (uint16_t)nv.expect); /* no wall: that loss it was */
        } else if (r == MOVE_FRONT || r == MOVE_BUMP) {
            recover(r);
        } else if (r != MOVE_RUNNING) {
            finish(false);
        }
        break;
    case NS_SEEK:
        r = ai_motion_seek_step();
        if (r == MOVE_DONE) {
            /* Not matched like the events along a wall, on purpose: this
             * hop is decision node to the landmark the mapper made where
             * its own seek from there first met a wall, so the first wall
             * this seek meets is that landmark - there is no other node
             * between to take it for, and nothing to do instead (seeking
             * on would stop at once, beside the wall).  Where it is met
             * early or late, odometry has drifted or the wall is seen
             * from a little further over; pass_node() fixes the position
             * only if the two agree, as for any other node. */
            arrive(nv.route[nv.at], nv.at);
        } else if (r == MOVE_FRONT || r == MOVE_BUMP) {
            nv.seeking = true;
            recover(r);
        } else if (r != MOVE_RUNNING) {
            finish(false);
        }
        break;
    case NS_BACK:
        if (ai_motion_move_step() == MOVE_RUNNING) break;
        ai_motion_nudge_start((int8_t)nv.away);
        nv.state = NS_NUDGE;
        break;
    case NS_NUDGE:
        if (ai_motion_turn_step() != MOVE_DONE) break;
        if (nv.seeking) {
            /* still on the way to the wall the hop begins at */
            nv.seeking = false;
            ai_motion_seek_start(nv.side, (int16_t)(dist_cm(nv.current, nv.route[nv.at]) + 150));
            nv.state = NS_SEEK;
            break;
        }
        /* the same wall as before the back-off */
        if (ai_ir_wall(nv.side)) {
            ai_wall_regain(nv.side);
            nv.state = NS_FOLLOW;
        } else {
            nv.expect = -1;
            ai_motion_seek_start(nv.side, RESEEK_CM);
            nv.state = NS_RESEEK;
        }
        break;
    case NS_MOVE:
        r = ai_motion_move_step();
        if (r == MOVE_DONE) arrive(nv.route[nv.at], nv.at);
        else if (r != MOVE_RUNNING) finish(false);
        break;
    case NS_ENTER:
        r = ai_room_enter_step();
        if (r == MOVE_DONE) arrive(nv.route[nv.at], nv.at);
        else if (r != MOVE_RUNNING) finish(false);
        break;
    case NS_LEAVE:
        r = ai_room_leave_step();
        if (r == MOVE_DONE) arrive(nv.route[nv.at], nv.at);
        else if (r != MOVE_RUNNING) finish(false);
        break;
    }
    return nv.state != NS_IDLE;
}
