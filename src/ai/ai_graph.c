/*
 * ai_graph.c - the topological graph in a fixed pool (thesis 4.3.8).
 *
 * The thesis pre-allocated its nodes in an array chained into a free list,
 * because the robot has no heap; so does this: AI_POOL nodes (400 unless
 * compiled otherwise), allocation pops the free list, a node's id is its
 * place in the pool.  Every node has the same layout whatever its type;
 * four links, one per axis direction; and a dirty mark, so that nodes that
 * are new or have changed go to the monitor by SendNode a few at a time
 * (a loop closing moves dozens at once, and the radio is slow).
 */
#include "ai_internal.h"

#include <string.h>

typedef struct Graph {
    AiNode pool[AI_POOL];
    uint16_t free_head;
    uint16_t used;
    uint16_t send_from; /* where the dirty scan resumes */
    uint16_t pending;   /* nodes marked dirty */
} Graph;

static Graph g;

void ai_graph_init(void)
{
    memset(&g, 0, sizeof g);
    for (uint16_t i = 0; i < AI_POOL; i++) g.pool[i].next = i + 1 < AI_POOL ? (uint16_t)(i + 1) : (uint16_t)AI_NONE;
    g.free_head = 0;
}

/* Mark a node to be sent; the count spares each step a scan of the pool
 * when nothing waits. */
static void mark(AiNode *n)
{
    if (n->dirty) return;
    n->dirty = true;
    g.pending++;
}

static void node_clear(AiNode *n)
{
    uint16_t next = n->next;
    memset(n, 0, sizeof *n);
    n->next = next;
    for (uint8_t d = 0; d < ROBOT_DIRS; d++) n->link[d] = AI_NONE;
    n->parent = AI_NONE;
}

uint16_t ai_graph_new(uint8_t type)
{
    if (g.free_head == AI_NONE) return AI_NONE;
    uint16_t id = g.free_head;
    AiNode *n = &g.pool[id];
    g.free_head = n->next;
    node_clear(n);
    n->next = AI_NONE;
    n->type = type;
    mark(n);
    g.used++;
    return id;
}

AiNode *ai_graph_pool(void) { return g.pool; }

AiNode *ai_graph_node(uint16_t id)
{
    if (id >= AI_POOL || g.pool[id].type == 0) return (AiNode *)0;
    return &g.pool[id];
}

uint16_t ai_graph_used(void) { return g.used; }

void ai_graph_link(uint16_t a, uint8_t dir, uint16_t b)
{
    AiNode *na = ai_graph_node(a), *nb = ai_graph_node(b);
    if (na == 0 || nb == 0 || a == b) return;
    na->link[dir & 3] = b;
    nb->link[ai_odo_dir_add(dir, 2)] = a;
    /* a link made here is a way travelled, unless clone_link marks it */
    na->clone = (uint8_t)(na->clone & ~(1u << (dir & 3)));
    nb->clone = (uint8_t)(nb->clone & ~(1u << ai_odo_dir_add(dir, 2)));
    mark(na);
    mark(nb);
}

void ai_graph_unlink(uint16_t a, uint8_t dir)
{
    AiNode *na = ai_graph_node(a);
    if (na == 0) return;
    AiNode *nb = ai_graph_node(na->link[dir & 3]);
    uint8_t back = ai_odo_dir_add(dir, 2);
    if (nb && nb->link[back] == a) {
        nb->link[back] = AI_NONE;
        nb->clone = (uint8_t)(nb->clone & ~(1u << back));
        mark(nb);
    }
    na->link[dir & 3] = AI_NONE;
    na->clone = (uint8_t)(na->clone & ~(1u << (dir & 3)));
    mark(na);
}

void ai_graph_touch(uint16_t id)
{
    AiNode *n = ai_graph_node(id);
    if (n) mark(n);
}

bool ai_graph_dirty(void) { return g.pending > 0; }

void ai_graph_to_robot(uint16_t id, RobotNode *out)
{
    const AiNode *n = &g.pool[id];
    out->id = id;
    out->type = n->type;
    out->heading = n->heading;
    out->x = n->x;
    out->y = n->y;
    for (uint8_t d = 0; d < ROBOT_DIRS; d++) {
        out->link[d] = n->link[d];
        out->path[d] = n->path[d];
    }
    out->loop = n->loop;
    out->side = n->side;
    out->event = n->event;
    out->size = n->size;
    out->parent = n->parent;
}

/* Up to `max` waiting nodes, in pool order from where the last call
 * stopped, so that every node gets its turn. */
void ai_graph_send_some(uint8_t max)
{
    uint16_t start = g.send_from;
    for (uint16_t k = 0; k < AI_POOL && max > 0 && g.pending > 0; k++) {
        uint16_t i = (uint16_t)((start + k) % AI_POOL);
        AiNode *n = &g.pool[i];
        if (n->type == 0 || !n->dirty) continue;
        RobotNode r;
        ai_graph_to_robot(i, &r);
        n->dirty = false;
        g.pending--;
        SendNode(&r);
        max--;
        g.send_from = (uint16_t)((i + 1) % AI_POOL);
    }
}

uint16_t ai_graph_max_loop(void)
{
    uint16_t top = 0;
    for (uint16_t i = 0; i < AI_POOL; i++) {
        if (g.pool[i].type != 0 && g.pool[i].loop > top) top = g.pool[i].loop;
    }
    return top;
}

/* One loaded node on its own: a known type, heading, side, landmark
 * event (or none) and pathway kinds, and a loop id no larger than the pool (each
 * loop has a node; ids past AI_POOL cannot be the AI's). */
static bool node_ok(const RobotNode *r)
{
    if (r->id >= AI_POOL || g.pool[r->id].type != 0) return false;
    if (r->type < ROBOT_NODE_LANDMARK || r->type > ROBOT_NODE_UNKNOWN || r->heading > 3 || r->side > 1) return false;
    if (r->event > ROBOT_LM_LOSS) return false;
    for (uint8_t d = 0; d < ROBOT_DIRS; d++) {
        if (r->path[d] > ROBOT_PATH_EXPLORED) return false;
    }
    return r->loop <= AI_POOL;
}

/* Node i among the loaded: every link goes to a loaded node other than
 * itself, which links back the opposite way; a parent only for a room,
 * and then a loaded decision node. */
static bool links_ok(uint16_t i)
{
    const AiNode *n = &g.pool[i];
    for (uint8_t d = 0; d < ROBOT_DIRS; d++) {
        uint16_t l = n->link[d];
        if (l == AI_NONE) continue;
        const AiNode *m = ai_graph_node(l);
        if (m == 0 || l == i || m->link[ai_odo_dir_add(d, 2)] != i) return false;
    }
    if (n->parent == AI_NONE) return true;
    const AiNode *p = ai_graph_node(n->parent);
    return n->type == ROBOT_NODE_UNKNOWN && p != 0 && p->type == ROBOT_NODE_DECISION;
}

/* A loaded graph: ids are kept (so the operator's node numbers still hold)
 * and must fit the pool; it must be a consistent graph (node_ok, links_ok),
 * else nothing is loaded.  Every node is marked to be sent, so a monitor
 * watching sees the graph the robot now navigates on. */
bool ai_graph_load(const RobotNode *nodes, uint16_t count)
{
    ai_graph_init();
    for (uint16_t k = 0; k < count; k++) {
        const RobotNode *r = &nodes[k];
        if (!node_ok(r)) {
            ai_graph_init();
            return false;
        }
        AiNode *n = &g.pool[r->id];
        node_clear(n);
        n->type = r->type;
        n->heading = r->heading;
        n->side = r->side;
        n->event = r->event;
        n->x = r->x;
        n->y = r->y;
        n->size = r->size;
        n->loop = r->loop;
        n->parent = r->parent;
        n->th = (int16_t)((r->heading & 3) * 9000); /* a loaded node's heading: its axis */
        n->meter = (int32_t)k;
        for (uint8_t d = 0; d < ROBOT_DIRS; d++) {
            n->link[d] = r->link[d];
            n->path[d] = r->path[d];
        }
        mark(n);
        g.used++;
    }
    for (uint16_t i = 0; i < AI_POOL; i++) {
        if (g.pool[i].type != 0 && !links_ok(i)) {
            ai_graph_init();
            return false;
        }
    }
    /* rebuild the free list over what is left */
    g.free_head = AI_NONE;
    for (uint16_t i = AI_POOL; i-- > 0;) {
        if (g.pool[i].type == 0) {
            g.pool[i].next = g.free_head;
            g.free_head = i;
        }
    }
    return true;
}
