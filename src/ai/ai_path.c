/*
 * ai_path.c - the shortest route between two nodes (thesis 4.3.10).
 *
 * Dijkstra's algorithm with a binary heap, in place of the thesis's
 * two-stage queue search (the same result: every node's distance from the
 * start, then the way back from the goal by the lower distances).  A link's
 * length is the axis distance between its nodes (links run along the axes)
 * plus a small cost per hop, so that hops of no length still count.
 *
 * So that no AI step runs long on the C167, the search is spread over
 * steps: ai_path_step() settles at most PATH_PER_STEP nodes each call.  A
 * 400-node graph takes a few steps (a few tenths of a second) to plan.
 */
#include "ai_internal.h"

#define PATH_PER_STEP 24
#define HOP_COST 10
#define HEAP_CAP (4 * AI_POOL + 4)
#define FAR 0xFFFFFFFFul

typedef struct Search {
    uint32_t dist[AI_POOL];
    uint16_t prev[AI_POOL];
    uint8_t done[(AI_POOL + 7) / 8];
    uint16_t heap[HEAP_CAP];
    uint16_t nheap;
    uint16_t from, to;
    bool finished, found;
} Search;

static Search ps;

static bool is_done(uint16_t i) { return (ps.done[i >> 3] >> (i & 7)) & 1; }
static void set_done(uint16_t i) { ps.done[i >> 3] = (uint8_t)(ps.done[i >> 3] | (1u << (i & 7))); }

static void heap_push(uint16_t id)
{
    if (ps.nheap >= HEAP_CAP) return; /* cannot happen: one push per relaxed link */
    uint16_t i = ps.nheap++;
    while (i > 0) {
        uint16_t p = (uint16_t)((i - 1) / 2);
        if (ps.dist[ps.heap[p]] <= ps.dist[id]) break;
        ps.heap[i] = ps.heap[p];
        i = p;
    }
    ps.heap[i] = id;
}

static uint16_t heap_pop(void)
{
    uint16_t top = ps.heap[0];
    uint16_t last = ps.heap[--ps.nheap];
    uint16_t i = 0;
    for (;;) {
        uint16_t c = (uint16_t)(2 * i + 1);
        if (c >= ps.nheap) break;
        if (c + 1 < ps.nheap && ps.dist[ps.heap[c + 1]] < ps.dist[ps.heap[c]]) c++;
        if (ps.dist[ps.heap[c]] >= ps.dist[last]) break;
        ps.heap[i] = ps.heap[c];
        i = c;
    }
    if (ps.nheap > 0) ps.heap[i] = last;
    return top;
}

static uint32_t link_cost(const AiNode *a, const AiNode *b)
{
    int32_t dx = (int32_t)a->x - b->x, dy = (int32_t)a->y - b->y;
    if (dx < 0) dx = -dx;
    if (dy < 0) dy = -dy;
    return (uint32_t)(dx + dy + HOP_COST);
}

void ai_path_start(uint16_t from, uint16_t to)
{
    for (uint16_t i = 0; i < AI_POOL; i++) {
        ps.dist[i] = FAR;
        ps.prev[i] = AI_NONE;
    }
    for (uint16_t i = 0; i < sizeof ps.done; i++) ps.done[i] = 0;
    ps.nheap = 0;
    ps.from = from;
    ps.to = to;
    ps.found = false;
    ps.finished = ai_graph_node(from) == 0 || (to != AI_NONE && ai_graph_node(to) == 0);
    if (ps.finished) return;
    ps.dist[from] = 0;
    heap_push(from);
}

bool ai_path_step(void)
{
    for (uint8_t k = 0; k < PATH_PER_STEP && !ps.finished; k++) {
        if (ps.nheap == 0) {
            ps.finished = true;
            break;
        }
        uint16_t u = heap_pop();
        if (is_done(u)) continue; /* a stale entry */
        set_done(u);
        if (u == ps.to) {
            ps.found = true;
            ps.finished = true;
            break;
        }
        const AiNode *nu = ai_graph_node(u);
        for (uint8_t d = 0; d < ROBOT_DIRS; d++) {
            uint16_t v = nu->link[d];
            const AiNode *nv = ai_graph_node(v);
            if (nv == 0 || is_done(v)) continue;
            uint32_t c = ps.dist[u] + link_cost(nu, nv);
            if (c < ps.dist[v]) {
                ps.dist[v] = c;
                ps.prev[v] = u;
                heap_push(v);
            }
        }
    }
    return ps.finished;
}

bool ai_path_found(void) { return ps.found; }
uint32_t ai_path_dist(uint16_t id) { return id < AI_POOL && is_done(id) ? ps.dist[id] : FAR; }
uint32_t ai_path_cost(void) { return ps.found ? ps.dist[ps.to] : FAR; }

uint16_t ai_path_route(uint16_t *route, uint16_t cap)
{
    if (!ps.found) return 0;
    uint16_t n = 0;
    for (uint16_t v = ps.to; v != ps.from && v != AI_NONE; v = ps.prev[v]) n++;
    if (n > cap) return 0;
    uint16_t i = n;
    for (uint16_t v = ps.to; v != ps.from && v != AI_NONE; v = ps.prev[v]) route[--i] = v;
    return n;
}
