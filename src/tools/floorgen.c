/*
 * floorgen.c - seeded office floors for the floor suite (docs/floors.md).
 *
 *   floorgen --seed N [--blocks COLSxROWS] [--hall MIN:MAX]
 *            [--style rect|angled|curved|mixed] [--furniture DENSITY]
 *            [--pillars N] [--doors P] -o FLOOR.map [--truth FLOOR.truth]
 *            [--commands FLOOR.commands]
 *
 * Design.  A floor is a grid of COLS x ROWS blocks inside one outer wall,
 * every block ringed by hallways: the column gaps are vertical hallways,
 * the row gaps horizontal ones, and the outermost gaps the hallway along
 * the outer wall.  Every gap gets its own seeded width in MIN..MAX, as a
 * real floor's corridors differ, and keeps it along its whole length.  A
 * block is either two rows of drywall offices back to back (doors on the
 * two long faces, the short faces solid) or two rows of cubicles in the
 * style of maps/cubicles.map.  Then, in this order, each drawn from the
 * one random stream: the block corners (square, cut at 45 degrees, cut at
 * 30/60 degrees, or rounded, as the style asks), curved bays on short
 * faces, the rooms and their doors (plain, framed by 10 cm jambs, or set in
 * a recess; leaves open into the room, or shut), furniture against the
 * faces in the hallway (light shelves, black cabinets, a black cabinet
 * standing proud of a light shelf beside it, or the wall set back), and
 * pillars (free-standing in wide hallways, or close to a block face).
 *
 * Everything is placed in a face's own frame (s along the face, t into
 * the block), so one routine draws all four faces of a block.  Coordinates
 * are whole centimetres where the geometry allows, so the output reads
 * well.  The same seed and options give byte-identical files: every draw
 * comes from one splitmix64 stream in a fixed order, and the few values
 * libm computes (cuts, leaves, bays) are printed to 0.1 cm, where a
 * last-digit difference between libm versions would not show.
 *
 * The truth file lists what the AI should find: one junction at every
 * block corner (at min(half the hallway, 60 cm) from the corner's walls,
 * in front of a cut or a rounding; junctions closer than 50 cm merge), an
 * opening at every open door and cubicle entrance, one loop per block,
 * the start and the class.  The commands file maps the start block with
 * "map right" and every other block with one explore from a corner of a
 * block already mapped (docs/floors.md says why in that order).
 *
 * It uses libc and libm only, on purpose: the floor suite must not depend
 * on the project's libraries, which are being restructured.
 */
#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define WORLD 12800
#define ORIGIN 400   /* the floor's south-west inside corner, as on vansco */
#define WALL 12      /* drywall thickness */
#define LANE 40      /* where the robot drives beside a face: for the script's node guesses */
#define MAX_GRID 8
#define MAX_BLOCKS (MAX_GRID * MAX_GRID)
#define MAX_FEAT 48  /* features (doors, recesses, bays) on one face */
#define MAX_JUNC (MAX_BLOCKS * 4)
#define MAX_OPEN (MAX_BLOCKS * 16)
#define MAX_PILLARS 100
#define MAX_BUSY 64
#define PI 3.14159265358979323846

/* ---- options ------------------------------------------------------------------- */

typedef enum { STYLE_RECT, STYLE_ANGLED, STYLE_CURVED, STYLE_MIXED } Style;

typedef struct {
    uint64_t seed;
    int cols, rows;
    int hall_min, hall_max;
    Style style;
    double furniture;
    int pillars;
    double doors;
    const char *map, *truth, *cmds;
} Opts;

static const char *const style_names[] = { "rect", "angled", "curved", "mixed" };

/* ---- the random stream (splitmix64: tiny, and the same on every machine) ---------- */

static uint64_t rng_state;

static uint64_t rng_next(void)
{
    uint64_t z = (rng_state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

/* lo..hi inclusive; the slight modulo bias does not matter for floors */
static int rnd(int lo, int hi) { return hi <= lo ? lo : lo + (int)(rng_next() % (uint64_t)(hi - lo + 1)); }

/* lo..hi in steps of `step` (walls and furniture come in round sizes) */
static int rnd_step(int lo, int hi, int step) { return lo + step * rnd(0, (hi - lo) / step); }

static bool chance(double p) { return (double)(rng_next() >> 11) * (1.0 / 9007199254740992.0) < p; }

/* ---- the floor's model ------------------------------------------------------------------ */

typedef enum { C_SQUARE, C_CH45, C_CH3060, C_ROUND } CornerKind;

/* A block corner.  a: how far the cut reaches along the horizontal face,
 * b: along the vertical one; a rounded corner has a == b == its radius. */
typedef struct {
    CornerKind kind;
    int a, b;
} Corner;

typedef enum { F_DOOR, F_RECESS, F_BAY } FeatKind;
typedef enum { J_PLAIN, J_FRAMED, J_RECESSED } JambKind;

/* Something that interrupts a face's wall, s0..s1 along it. */
typedef struct {
    FeatKind kind;
    int s0, s1;
    JambKind jamb;   /* doors */
    int depth;       /* recesses (and a recessed door's recess) */
    int leaf;        /* doors: the open leaf's angle from the wall (0: shut, -1: no leaf) */
    bool hinge_end;  /* doors: the leaf hangs at s1 rather than s0 */
    int radius;      /* bays */
} Feat;

/* One face of a block: its frame (origin at the corner it starts from, u
 * along it, v into the block), its length, the cuts of the corners at its
 * ends, the hallway in front of it, and what interrupts it. */
typedef struct {
    int ox, oy, ux, uy, vx, vy, len;
    int cut0, cut1;
    int hall;
    Feat feat[MAX_FEAT];
    int nfeat;
    int busy[MAX_BUSY][2]; /* stretches (s) already holding something, for furniture and pillars */
    int nbusy;
    int inner[16];         /* where walls inside the block meet this face: no recess there */
    int ninner;
} Face;

enum { SOUTH, EAST, NORTH, WEST };

typedef struct {
    int col, row;
    int x0, y0, x1, y1;
    bool cubicles;
    Corner corner[4]; /* SW, SE, NE, NW: corner k lies where face k-1 ends and face k begins */
    Face face[4];     /* S, E, N, W: counter-clockwise round the block */
    int rooms[2][16]; /* offices: the room boundaries along the south and north faces */
    int nrooms[2];
    char label[8];
} Block;

typedef struct {
    double x, y;
    char name[24];
    int n; /* corners merged into it */
} Junction;

typedef struct {
    double x, y;
    char block[8];
    char face;
} Opening;

typedef struct {
    int cols, rows;
    int bw[MAX_GRID], bd[MAX_GRID];          /* block widths per column, depths per row */
    int hv[MAX_GRID + 1], hh[MAX_GRID + 1];  /* hallway widths: vertical, horizontal */
    int width, height;                      /* inside the outer wall */
    Block block[MAX_BLOCKS];
    int nblocks;
    Junction junc[MAX_JUNC];
    int njunc;
    Opening open[MAX_OPEN];
    int nopen;
    int sx, sy; /* the start, heading east */
    bool angled;
    /* what was drawn, for the header */
    int n_corner[4], n_bays, n_doors[3], n_shut, n_leaves, n_shelf, n_cabinet, n_pair, n_recess;
    int n_free_pillars, n_wall_pillars, n_cubicle_blocks;
    int min_radius, max_radius;
} Floor;

static Floor fl;
static FILE *out; /* the map being written */

/* ---- printing ------------------------------------------------------------------------ */

/* A coordinate to 0.1 cm, without a trailing ".0" or a "-0". */
static const char *num(double v, char buf[24])
{
    long t = lround(v * 10.0);
    if (t % 10 == 0) snprintf(buf, 24, "%ld", t / 10);
    else snprintf(buf, 24, "%s%ld.%ld", t < 0 ? "-" : "", labs(t) / 10, labs(t) % 10);
    return buf;
}

static void face_pt(const Face *f, double s, double t, double *x, double *y)
{
    *x = f->ox + s * f->ux + t * f->vx;
    *y = f->oy + s * f->uy + t * f->vy;
}

/* An axis-aligned box given in a face's frame. */
static void face_rect(const Face *f, double s0, double t0, double s1, double t1, const char *surface)
{
    double ax, ay, bx, by;
    char b1[24], b2[24], b3[24], b4[24];
    face_pt(f, s0, t0, &ax, &ay);
    face_pt(f, s1, t1, &bx, &by);
    double x = fmin(ax, bx), y = fmin(ay, by);
    fprintf(out, "rect %s %s %s %s surface=%s\n", num(x, b1), num(y, b2), num(fabs(bx - ax), b3), num(fabs(by - ay), b4),
            surface);
}

/* A closed polygon of n points (x, y pairs). */
static void poly(const double *p, int n, const char *surface)
{
    char b[24];
    fputs("poly", out);
    for (int i = 0; i < 2 * n; i++) fprintf(out, " %s", num(p[i], b));
    fprintf(out, " closed surface=%s\n", surface);
}

/* ---- layout --------------------------------------------------------------------------- */

static void layout_grid(const Opts *o)
{
    fl.cols = o->cols;
    fl.rows = o->rows;
    for (int c = 0; c < fl.cols; c++) fl.bw[c] = rnd_step(900, 1400, 10);
    for (int r = 0; r < fl.rows; r++) fl.bd[r] = rnd_step(620, 760, 10);
    for (int i = 0; i <= fl.cols; i++) fl.hv[i] = rnd_step(o->hall_min, o->hall_max, 5);
    for (int i = 0; i <= fl.rows; i++) fl.hh[i] = rnd_step(o->hall_min, o->hall_max, 5);
    fl.width = fl.hv[0];
    for (int c = 0; c < fl.cols; c++) fl.width += fl.bw[c] + fl.hv[c + 1];
    fl.height = fl.hh[0];
    for (int r = 0; r < fl.rows; r++) fl.height += fl.bd[r] + fl.hh[r + 1];
}

static void set_face(Face *f, int ox, int oy, int ux, int uy, int len, int hall)
{
    memset(f, 0, sizeof *f);
    f->ox = ox;
    f->oy = oy;
    f->ux = ux;
    f->uy = uy;
    f->vx = -uy; /* the interior is to the left: faces run counter-clockwise */
    f->vy = ux;
    f->len = len;
    f->hall = hall;
}

static void block_label(Block *b)
{
    snprintf(b->label, sizeof b->label, "%c%d", 'A' + b->col, b->row + 1);
}

/* Where every block stands, and its faces' frames and hallways. */
static void place_blocks(void)
{
    int y = ORIGIN + fl.hh[0];
    for (int r = 0; r < fl.rows; r++) {
        int x = ORIGIN + fl.hv[0];
        for (int c = 0; c < fl.cols; c++) {
            Block *b = &fl.block[fl.nblocks++];
            b->col = c;
            b->row = r;
            b->x0 = x;
            b->y0 = y;
            b->x1 = x + fl.bw[c];
            b->y1 = y + fl.bd[r];
            block_label(b);
            set_face(&b->face[SOUTH], b->x0, b->y0, 1, 0, b->x1 - b->x0, fl.hh[r]);
            set_face(&b->face[EAST], b->x1, b->y0, 0, 1, b->y1 - b->y0, fl.hv[c + 1]);
            set_face(&b->face[NORTH], b->x1, b->y1, -1, 0, b->x1 - b->x0, fl.hh[r + 1]);
            set_face(&b->face[WEST], b->x0, b->y1, 0, -1, b->y1 - b->y0, fl.hv[c]);
            x = b->x1 + fl.hv[c + 1];
        }
        y += fl.bd[r] + fl.hh[r + 1];
    }
}

/* ---- corners ----------------------------------------------------------------------------- */

static CornerKind pick_corner(Style s)
{
    int k = rnd(0, 99);
    switch (s) {
    case STYLE_RECT: return C_SQUARE;
    case STYLE_ANGLED: return k < 20 ? C_SQUARE : k < 65 ? C_CH45 : C_CH3060;
    case STYLE_CURVED: return k < 20 ? C_SQUARE : C_ROUND;
    default: return k < 40 ? C_SQUARE : k < 60 ? C_CH45 : k < 70 ? C_CH3060 : C_ROUND;
    }
}

/* A 30/60 cut's legs: the short one and the short one times tan 60, the
 * long leg along either face. */
static void make_corner(Corner *c, CornerKind k)
{
    c->kind = k;
    c->a = c->b = 0;
    if (k == C_CH45) {
        c->a = c->b = rnd_step(50, 120, 10);
    } else if (k == C_CH3060) {
        int s = rnd_step(40, 70, 5), l = (int)lround(s * sqrt(3.0));
        bool flip = chance(0.5);
        c->a = flip ? l : s;
        c->b = flip ? s : l;
    } else if (k == C_ROUND) {
        c->a = c->b = rnd_step(100, 150, 10);
    }
}

static void block_corners(Block *b, Style s)
{
    for (int k = 0; k < 4; k++) {
        make_corner(&b->corner[k], b->cubicles ? C_SQUARE : pick_corner(s));
        fl.n_corner[b->corner[k].kind]++;
        if (b->corner[k].kind == C_ROUND) {
            if (fl.min_radius == 0 || b->corner[k].a < fl.min_radius) fl.min_radius = b->corner[k].a;
            if (b->corner[k].a > fl.max_radius) fl.max_radius = b->corner[k].a;
        }
        if (b->corner[k].kind != C_SQUARE) fl.angled = true;
    }
    /* face k starts at corner k and ends at corner k+1; horizontal faces
     * (S, N) take a corner's a leg, vertical ones its b leg */
    for (int f = 0; f < 4; f++) {
        const Corner *c0 = &b->corner[f], *c1 = &b->corner[(f + 1) % 4];
        bool horiz = f == SOUTH || f == NORTH;
        b->face[f].cut0 = horiz ? c0->a : c0->b;
        b->face[f].cut1 = horiz ? c1->a : c1->b;
    }
}

/* ---- faces: features, and what is busy --------------------------------------------------- */

static void busy(Face *f, int s0, int s1)
{
    if (f->nbusy < MAX_BUSY) {
        f->busy[f->nbusy][0] = s0;
        f->busy[f->nbusy][1] = s1;
        f->nbusy++;
    }
}

static bool is_free(const Face *f, int s0, int s1)
{
    if (s0 < 0 || s1 > f->len) return false;
    for (int i = 0; i < f->nbusy; i++)
        if (s0 < f->busy[i][1] && f->busy[i][0] < s1) return false;
    return true;
}

static Feat *add_feat(Face *f, FeatKind k, int s0, int s1)
{
    if (f->nfeat == MAX_FEAT) return NULL;
    Feat *e = &f->feat[f->nfeat++];
    memset(e, 0, sizeof *e);
    e->kind = k;
    e->s0 = s0;
    e->s1 = s1;
    return e;
}

static int feat_cmp(const void *a, const void *b)
{
    return ((const Feat *)a)->s0 - ((const Feat *)b)->s0;
}

/* The corners (and a clear run past each, where the robot turns) hold
 * nothing else. */
static void reserve_corners(Face *f)
{
    busy(f, 0, f->cut0 + 120);
    busy(f, f->len - f->cut1 - 120, f->len);
}

/* ---- offices ---------------------------------------------------------------------------- */

/* Room boundaries along a long face: rooms of 250 to 350 cm. */
static void split_rooms(Block *b, int side)
{
    int len = b->x1 - b->x0, n = (len + 150) / 300;
    if (n < 2) n = 2;
    int *r = b->rooms[side];
    r[0] = 0;
    for (int i = 1; i < n; i++) r[i] = i * len / n + rnd(-6, 6) * 5;
    r[n] = len;
    b->nrooms[side] = n;
    Face *f = &b->face[side == 0 ? SOUTH : NORTH];
    for (int i = 1; i < n && f->ninner < 16; i++) f->inner[f->ninner++] = r[i];
}

/* One room's door on its face, if it has one: 90 cm, 30 cm from the room's
 * left or right wall, never in a corner's cut. */
static void room_door(Face *f, int r0, int r1, double p_door)
{
    if (!chance(p_door)) return;
    int w = 90, s0 = chance(0.5) ? r0 + 30 : r1 - 30 - w;
    if (s0 < f->cut0 + 40) s0 = r1 - 30 - w;
    if (s0 + w > f->len - f->cut1 - 40) s0 = r0 + 30;
    if (s0 < f->cut0 + 40 || s0 + w > f->len - f->cut1 - 40) return;
    int k = rnd(0, 99);
    Feat *d = add_feat(f, F_DOOR, s0, s0 + w);
    if (d == NULL) return;
    d->jamb = k < 50 ? J_PLAIN : k < 75 ? J_FRAMED : J_RECESSED;
    d->depth = d->jamb == J_RECESSED ? rnd_step(15, 30, 5) : 0;
    k = rnd(0, 99);
    d->leaf = k < 10 ? 0 : k < 55 ? 90 : k < 85 ? rnd_step(60, 80, 5) : -1;
    d->hinge_end = chance(0.5);
    int pad = d->jamb == J_PLAIN ? 0 : 20;
    busy(f, s0 - pad - 30, s0 + w + pad + 30);
}

static void office_faces(Block *b, const Opts *o)
{
    for (int side = 0; side < 2; side++) {
        Face *f = &b->face[side == 0 ? SOUTH : NORTH];
        split_rooms(b, side);
        reserve_corners(f);
        for (int i = 0; i < b->nrooms[side]; i++) room_door(f, b->rooms[side][i], b->rooms[side][i + 1], o->doors);
    }
    for (int f = EAST; f <= WEST; f += 2) {
        reserve_corners(&b->face[f]);
        b->face[f].inner[b->face[f].ninner++] = (b->y1 - b->y0) / 2; /* the wall between the rows */
    }
}

/* A curved bay on a short face, bulging into its hallway: an arc of
 * radius 300 to 500 cm over a chord that keeps the hallway 100 cm wide. */
static void maybe_bay(Face *f, double p)
{
    if (!chance(p)) return;
    int r = rnd_step(300, 500, 50), chord = rnd_step(260, 420, 20);
    double sag = r - sqrt((double)r * r - chord * chord / 4.0);
    if (f->hall - sag < 100 || chord > f->len - f->cut0 - f->cut1 - 200) return;
    int s0 = (f->len - chord) / 2;
    Feat *e = add_feat(f, F_BAY, s0, s0 + chord);
    if (e == NULL) return;
    e->radius = r;
    busy(f, s0 - 40, s0 + chord + 40);
    fl.n_bays++;
    fl.angled = true;
    if (fl.min_radius == 0 || r < fl.min_radius) fl.min_radius = r;
    if (r > fl.max_radius) fl.max_radius = r;
}

/* ---- furniture in the hallway -------------------------------------------------------------- */

/* How far furniture may stand out of a face: 40 cm at most, and never so
 * far that the hallway (with as much on its other side) is under 90 cm. */
static int furniture_depth_max(const Face *f)
{
    int d = (f->hall - 90) / 2;
    d = d > 40 ? 40 : d;
    return d - d % 5;
}

static void place_piece(Face *f, double s0, int len, int depth, const char *surface)
{
    face_rect(f, s0, -depth, s0 + len, 0, surface);
}

/* What one piece of hallway furniture is: a light shelf, a black cabinet
 * or bookshelf, a black cabinet standing prouder than the light shelf
 * beside it, or the wall set back (a recess). */
typedef enum { P_SINGLE, P_PAIR, P_RECESS } PieceKind;

static PieceKind pick_piece(int dmax)
{
    int k = rnd(0, 99);
    if (k >= 80) return P_RECESS;
    return k >= 50 && dmax >= 25 ? P_PAIR : P_SINGLE;
}

static bool recess_fits(const Face *f, int at, int len)
{
    for (int i = 0; i < f->ninner; i++)
        if (f->inner[i] > at - 30 && f->inner[i] < at + len + 30) return false;
    return true;
}

static void draw_piece(Face *f, PieceKind kind, int at, int len, int dmax)
{
    if (kind == P_RECESS) {
        Feat *e = add_feat(f, F_RECESS, at, at + len);
        if (e) e->depth = rnd_step(10, 40, 5);
        fl.n_recess++;
    } else if (kind == P_PAIR) {
        /* a black cabinet standing 15-25 cm prouder than the light shelf beside it */
        int light = rnd_step(10, dmax - 15, 5), dark = light + rnd_step(15, 25, 5);
        if (dark > dmax) dark = dmax;
        int cab = rnd_step(50, 60, 5);
        bool dark_first = chance(0.5);
        place_piece(f, dark_first ? at : at + len - cab, cab, dark, "cabinet");
        place_piece(f, dark_first ? at + cab : at, len - cab, light, "shelf");
        fl.n_pair++;
    } else {
        bool dark = chance(0.5);
        place_piece(f, at, len, rnd_step(10, dmax, 5), dark ? (chance(0.5) ? "cabinet" : "blackshelf") : "shelf");
        if (dark) fl.n_cabinet++;
        else fl.n_shelf++;
    }
}

/* One piece of furniture somewhere along a face where nothing else is
 * (30 cm clear each side), up to 20 tries.  Drawn at once: furniture is
 * the last thing placed on a face before its walls. */
static void furnish_one(Face *f)
{
    int dmax = furniture_depth_max(f);
    for (int tries = 0; tries < 20; tries++) {
        PieceKind kind = pick_piece(dmax);
        if (kind != P_RECESS && dmax < 10) continue;
        int len = kind == P_RECESS ? rnd_step(100, 180, 10) : kind == P_PAIR ? rnd_step(150, 180, 10)
                                                                              : rnd_step(50, 160, 10);
        if (f->len < len + 60) return;
        int at = rnd_step(30, f->len - 30 - len, 5);
        if (!is_free(f, at - 30, at + len + 30)) continue;
        if (kind == P_RECESS && !recess_fits(f, at, len)) continue;
        busy(f, at - 30, at + len + 30);
        draw_piece(f, kind, at, len, dmax);
        return;
    }
}

/* DENSITY pieces for every 2.5 m of face, on average. */
static void furnish_face(Face *f, double density)
{
    double want = density * f->len / 250.0;
    int n = (int)want;
    if (chance(want - n)) n++;
    for (int i = 0; i < n; i++) furnish_one(f);
}

/* ---- cubicle blocks ---------------------------------------------------------------------- */

/* A row of cubicles along a face, as in maps/cubicles.map: each unit's
 * divider, its black cabinet flush with the face left of the entrance and
 * its bookshelf 15 cm back right of it, an L of desk and a chair. */
static void cubicle_row(Block *b, Face *f, int depth, char face_name)
{
    int n = f->len / 260, uw = (f->len - 5) / n;
    for (int i = 0; i < n; i++) {
        int s = i * uw;
        face_rect(f, s, 0, s + 5, depth / 2 - 1, "partition");
        face_rect(f, s, depth / 2 + 1, s + 5, depth, "partition");
        face_rect(f, s + 7, 0, s + 62, 45, "cabinet");
        face_rect(f, s + 152, 15, s + uw - 3, 45, "shelf");
        face_rect(f, s + 10, depth - 85, s + uw - 10, depth - 5, "desk");
        face_rect(f, s + uw - 60, depth - 180, s + uw - 10, depth - 85, "desk");
        face_rect(f, s + 95, 140, s + 140, 185, "chair");
        if (fl.nopen == MAX_OPEN) continue;
        Opening *op = &fl.open[fl.nopen++];
        face_pt(f, s + 107, 0, &op->x, &op->y);
        snprintf(op->block, sizeof op->block, "%s", b->label);
        op->face = face_name;
    }
    face_rect(f, n * uw, 0, n * uw + 5, depth, "partition");
}

static void draw_cubicles(Block *b)
{
    int depth = (b->y1 - b->y0 - 5) / 2;
    fprintf(out, "# block %s: two rows of cubicles back to back\n", b->label);
    cubicle_row(b, &b->face[SOUTH], depth, 's');
    cubicle_row(b, &b->face[NORTH], depth, 'n');
    face_rect(&b->face[SOUTH], 0, depth, b->x1 - b->x0, depth + 5, "partition");
}

/* ---- drawing an office block's walls --------------------------------------------------------- */

static void draw_leaf(const Face *f, const Feat *d)
{
    if (d->leaf < 0) return;
    double len = d->s1 - d->s0 - 5, th = 4;
    double hs = d->hinge_end ? d->s1 : d->s0, dir = d->hinge_end ? -1 : 1;
    double t0 = WALL + d->depth;
    if (d->leaf == 0) { /* shut: the leaf fills the doorway */
        face_rect(f, d->s0, t0 - 8, d->s1, t0 - 4, "door");
        return;
    }
    double a = d->leaf * PI / 180.0, cs = cos(a) * dir, sn = sin(a);
    /* the leaf's corners in (s, t): from the hinge along (cs, sn), th thick
     * towards the doorway's middle so that it stays off the jamb */
    double ps[4] = { hs, hs + len * cs, hs + len * cs + th * sn * dir, hs + th * sn * dir };
    double pt[4] = { t0, t0 + len * sn, t0 + len * sn - th * cs * dir, t0 - th * cs * dir };
    double p[8];
    for (int i = 0; i < 4; i++) face_pt(f, ps[i], pt[i], &p[2 * i], &p[2 * i + 1]);
    poly(p, 4, "door");
}

static void draw_door(Block *b, Face *f, const Feat *d, char face_name)
{
    if (d->jamb == J_FRAMED) { /* jambs standing 10 cm out of the wall, 10 cm wide */
        face_rect(f, d->s0 - 10, -10, d->s0, 0, "frame");
        face_rect(f, d->s1, -10, d->s1 + 10, 0, "frame");
    } else if (d->jamb == J_RECESSED) { /* the door set back in a recess 20 cm wider each side */
        int a0 = d->s0 - 20, a1 = d->s1 + 20, t = d->depth;
        face_rect(f, a0 - WALL, 0, a0, t + WALL, "drywall");
        face_rect(f, a1, 0, a1 + WALL, t + WALL, "drywall");
        face_rect(f, a0, t, d->s0, t + WALL, "drywall");
        face_rect(f, d->s1, t, a1, t + WALL, "drywall");
    }
    draw_leaf(f, d);
    fl.n_doors[d->jamb]++;
    if (d->leaf == 0) {
        fl.n_shut++;
        return;
    }
    if (d->leaf > 0) fl.n_leaves++;
    if (fl.nopen == MAX_OPEN) return;
    Opening *op = &fl.open[fl.nopen++];
    face_pt(f, (d->s0 + d->s1) / 2.0, 0, &op->x, &op->y);
    /* (b->label and op->block both live in fl, which snprintf's restrict
     * check cannot tell apart) */
    size_t len = strlen(b->label);
    if (len >= sizeof op->block) len = sizeof op->block - 1;
    memcpy(op->block, b->label, len);
    op->block[len] = '\0';
    op->face = face_name;
}

static void draw_recess(const Face *f, const Feat *e)
{
    face_rect(f, e->s0 - WALL, 0, e->s0, e->depth + WALL, "drywall");
    face_rect(f, e->s1, 0, e->s1 + WALL, e->depth + WALL, "drywall");
    face_rect(f, e->s0, e->depth, e->s1, e->depth + WALL, "drywall");
}

/* A bay: an arc bulging out of the face, and a second one WALL inside it. */
static void draw_bay(const Face *f, const Feat *e)
{
    double chord = e->s1 - e->s0, r = e->radius, sag = r - sqrt(r * r - chord * chord / 4);
    double cx, cy;
    face_pt(f, (e->s0 + e->s1) / 2.0, r - sag, &cx, &cy);
    double out_a = atan2(-f->vy, -f->vx) * 180 / PI, half = asin(chord / 2 / r) * 180 / PI;
    char b1[24], b2[24], b3[24], b4[24], b5[24];
    for (int k = 0; k < 2; k++)
        fprintf(out, "arc %s %s %s %s %s segments=8 surface=drywall\n", num(cx, b1), num(cy, b2),
                num(r - k * WALL, b3), num(out_a - half, b4), num(out_a + half, b5));
}

/* The walls along one face: drywall between the features, each feature
 * drawn as itself. */
static void draw_face_walls(Block *b, Face *f, char face_name)
{
    qsort(f->feat, (size_t)f->nfeat, sizeof f->feat[0], feat_cmp);
    int cur = f->cut0;
    for (int i = 0; i < f->nfeat; i++) {
        Feat *e = &f->feat[i];
        int a = e->kind == F_DOOR && e->jamb == J_RECESSED ? e->s0 - 20 : e->s0;
        int z = e->kind == F_DOOR && e->jamb == J_RECESSED ? e->s1 + 20 : e->s1;
        if (a > cur) face_rect(f, cur, 0, a, WALL, "drywall");
        if (e->kind == F_DOOR) draw_door(b, f, e, face_name);
        else if (e->kind == F_RECESS) draw_recess(f, e);
        else draw_bay(f, e);
        cur = z;
    }
    if (f->len - f->cut1 > cur) face_rect(f, cur, 0, f->len - f->cut1, WALL, "drywall");
}

/* A cut corner: a wall WALL thick from where the face before it ends to
 * where the face after it begins. */
static void draw_cut(const Block *b, int k)
{
    const Face *fa = &b->face[(k + 3) % 4], *fb = &b->face[k];
    double x1, y1, x2, y2;
    face_pt(fa, fa->len - fa->cut1, 0, &x1, &y1);
    face_pt(fb, fb->cut0, 0, &x2, &y2);
    double dx = x2 - x1, dy = y2 - y1, l = hypot(dx, dy), nx = -dy / l * WALL, ny = dx / l * WALL;
    double p[8] = { x1, y1, x2, y2, x2 + nx, y2 + ny, x1 + nx, y1 + ny };
    poly(p, 4, "drywall");
}

/* A rounded corner: two arcs, the face's surface and WALL inside it. */
static void draw_round(const Block *b, int k)
{
    const Face *fa = &b->face[(k + 3) % 4], *fb = &b->face[k];
    int r = b->corner[k].a;
    double cx, cy;
    face_pt(fb, r, r, &cx, &cy); /* r along the face after it, r into the block: the centre */
    /* from the outward normal of the face before it, a quarter turn on
     * (faces run counter-clockwise, so the normal turns that way too) */
    double a0 = atan2(-fa->vy, -fa->vx) * 180 / PI;
    if (a0 < 0) a0 += 360;
    char b1[24], b2[24];
    for (int i = 0; i < 2; i++)
        fprintf(out, "arc %s %s %d %d %d surface=drywall\n", num(cx, b1), num(cy, b2), r - i * WALL, (int)lround(a0),
                (int)lround(a0) + 90);
}

/* Inside an office block: the wall between the two rows, the walls
 * between rooms, and each room's desk, chair and cabinet. */
static void draw_rooms(const Block *b)
{
    int depth = b->y1 - b->y0, mid = depth / 2;
    const Face *s = &b->face[SOUTH];
    face_rect(s, WALL, mid - WALL / 2, b->x1 - b->x0 - WALL, mid + WALL / 2, "drywall");
    for (int side = 0; side < 2; side++) {
        const Face *f = &b->face[side == 0 ? SOUTH : NORTH];
        const int *r = b->rooms[side];
        for (int i = 0; i < b->nrooms[side]; i++) {
            if (i > 0) face_rect(f, r[i] - WALL / 2, WALL, r[i] + WALL / 2, mid - WALL / 2, "drywall");
            int w = r[i + 1] - r[i], dw = w - 120 < 160 ? w - 120 : 160;
            face_rect(f, r[i] + 60, mid - WALL / 2 - 75, r[i] + 60 + dw, mid - WALL / 2, "desk");
            face_rect(f, r[i] + 60 + dw / 2 - 22, mid - 150, r[i] + 60 + dw / 2 + 23, mid - 105, "chair");
            face_rect(f, r[i + 1] - WALL / 2 - 50, mid - 200, r[i + 1] - WALL / 2, mid - 150, "cabinet");
        }
    }
}

static void draw_offices(Block *b)
{
    fprintf(out, "# block %s: two rows of offices back to back, x %d..%d, y %d..%d\n", b->label, b->x0, b->x1, b->y0,
            b->y1);
    static const char names[4] = { 's', 'e', 'n', 'w' };
    for (int f = 0; f < 4; f++) draw_face_walls(b, &b->face[f], names[f]);
    for (int k = 0; k < 4; k++) {
        if (b->corner[k].kind == C_ROUND) draw_round(b, k);
        else if (b->corner[k].kind != C_SQUARE) draw_cut(b, k);
    }
    draw_rooms(b);
}

/* ---- pillars ------------------------------------------------------------------------------ */

static void draw_pillar(double cx, double cy, int size, bool round)
{
    char b1[24], b2[24];
    if (round) {
        fprintf(out, "arc %s %s %d 0 0 segments=12 surface=concrete\n", num(cx, b1), num(cy, b2), size / 2);
    } else {
        fprintf(out, "rect %s %s %d %d surface=concrete\n", num(cx - size / 2.0, b1), num(cy - size / 2.0, b2), size,
                size);
    }
}

/* The face across the hallway from face f of block b (NULL: the outer
 * wall).  Its s runs the other way over the same stretch. */
static Face *opposite(const Block *b, int f)
{
    int c = b->col, r = b->row;
    switch (f) {
    case SOUTH: return r > 0 ? &fl.block[(r - 1) * fl.cols + c].face[NORTH] : NULL;
    case NORTH: return r + 1 < fl.rows ? &fl.block[(r + 1) * fl.cols + c].face[SOUTH] : NULL;
    case EAST: return c + 1 < fl.cols ? &fl.block[r * fl.cols + c + 1].face[WEST] : NULL;
    default: return c > 0 ? &fl.block[r * fl.cols + c - 1].face[EAST] : NULL;
    }
}

static double pillar_at[MAX_PILLARS][2];
static int npillars;

/* A hallway's two sides are both free from s0 to s1 (of face f). */
static bool hall_free(const Face *f, const Face *o, int s0, int s1)
{
    return is_free(f, s0, s1) && (o == NULL || is_free(o, o->len - s1, o->len - s0));
}

/* One pillar on the stretch of hallway in front of a random face: in the
 * middle of a hallway 200 cm or wider (the robot passes it on either
 * side), or 15-25 cm off the face where the hallway leaves 110 cm beside
 * it (the robot must leave its lane to pass).  Nothing may stand within
 * 30 cm of it along the hallway, on either side, and no other pillar
 * within 2 m. */
static bool try_pillar(void)
{
    Block *b = &fl.block[rnd(0, fl.nblocks - 1)];
    int fi = rnd(0, 3);
    Face *f = &b->face[fi], *o = opposite(b, fi);
    int size = rnd_step(30, 60, 10), gap = rnd_step(15, 25, 5);
    bool round = chance(0.4), mid = chance(0.5);
    if (mid && f->hall < 200) return false;
    if (!mid && f->hall - gap - size < 110) return false;
    int lo = f->cut0 + 150, hi = f->len - f->cut1 - 150 - size;
    if (hi < lo) return false;
    int s = rnd_step(lo, hi, 5);
    if (!hall_free(f, o, s - 30, s + size + 30)) return false;
    double t = mid ? -f->hall / 2.0 : -(gap + size / 2.0), cx, cy;
    face_pt(f, s + size / 2.0, t, &cx, &cy);
    for (int i = 0; i < npillars; i++)
        if (hypot(pillar_at[i][0] - cx, pillar_at[i][1] - cy) < 200) return false;
    busy(f, s - 30, s + size + 30);
    if (o) busy(o, o->len - s - size - 30, o->len - s + 30);
    pillar_at[npillars][0] = cx;
    pillar_at[npillars][1] = cy;
    npillars++;
    draw_pillar(cx, cy, size, round);
    if (mid) fl.n_free_pillars++;
    else fl.n_wall_pillars++;
    return true;
}

static void place_pillars(int n)
{
    for (int i = 0; i < n; i++)
        for (int tries = 0; tries < 500 && !try_pillar(); tries++)
            ;
}

/* ---- truth ------------------------------------------------------------------------------ */

static double hall_h(int hall) { return hall / 2.0 < 60 ? hall / 2.0 : 60; }

/* Where the junction of block corner k stands: at min(half the hallway,
 * 60 cm) from each wall of a square corner, or that far in front of the
 * middle of a cut or a rounding. */
static void corner_junction(const Block *b, int k, double *jx, double *jy)
{
    const Face *fa = &b->face[(k + 3) % 4], *fb = &b->face[k];
    double ha = hall_h(fa->hall), hb = hall_h(fb->hall), h = ha < hb ? ha : hb;
    double cx, cy;
    face_pt(fb, 0, 0, &cx, &cy);
    double nax = -fa->vx, nay = -fa->vy, nbx = -fb->vx, nby = -fb->vy; /* outward normals */
    const Corner *c = &b->corner[k];
    if (c->kind == C_SQUARE) {
        *jx = cx + ha * nax + hb * nbx;
        *jy = cy + ha * nay + hb * nby;
    } else if (c->kind == C_ROUND) {
        double ox, oy, r = c->a;
        face_pt(fb, r, r, &ox, &oy);
        double dx = (nax + nbx) / sqrt(2.0), dy = (nay + nby) / sqrt(2.0);
        *jx = ox + (r + h) * dx;
        *jy = oy + (r + h) * dy;
    } else {
        double x1, y1, x2, y2;
        face_pt(fa, fa->len - fa->cut1, 0, &x1, &y1);
        face_pt(fb, fb->cut0, 0, &x2, &y2);
        double dx = x2 - x1, dy = y2 - y1, l = hypot(dx, dy);
        *jx = (x1 + x2) / 2 + h * dy / l; /* the cut's outward normal is (dy, -dx) */
        *jy = (y1 + y2) / 2 - h * dx / l;
    }
}

/* Junctions nearer than 50 cm are one place (the middle of a narrow
 * crossing, where four corners meet): keep their mean. */
static void add_junction(double x, double y, const char *name)
{
    for (int i = 0; i < fl.njunc; i++) {
        Junction *j = &fl.junc[i];
        if (hypot(j->x - x, j->y - y) < 50) {
            j->x = (j->x * j->n + x) / (j->n + 1);
            j->y = (j->y * j->n + y) / (j->n + 1);
            j->n++;
            return;
        }
    }
    Junction *j = &fl.junc[fl.njunc++];
    j->x = x;
    j->y = y;
    j->n = 1;
    snprintf(j->name, sizeof j->name, "%s", name);
}

static void collect_junctions(void)
{
    static const char *const cn[4] = { "sw", "se", "ne", "nw" };
    for (int i = 0; i < fl.nblocks; i++) {
        for (int k = 0; k < 4; k++) {
            double x, y;
            char name[24];
            corner_junction(&fl.block[i], k, &x, &y);
            snprintf(name, sizeof name, "%s.%s", fl.block[i].label, cn[k]);
            add_junction(x, y, name);
        }
    }
}

/* ---- the start ---------------------------------------------------------------------------- */

/* On the first block's north face, heading east with the block on the
 * right, 45 cm out, beside a plain stretch of wall: nothing from 60 cm
 * behind it, and as long a run as the face has ahead (ideally 150 cm),
 * so that the robot settles on the wall before anything happens (the
 * north face's s runs west, so ahead is smaller s).  That stretch is then
 * kept free of furniture and pillars. */
static bool feats_clear(const Face *f, int s0, int s1)
{
    for (int i = 0; i < f->nfeat; i++)
        if (s0 < f->feat[i].s1 + 40 && f->feat[i].s0 - 40 < s1) return false;
    return true;
}

static int run_ahead(const Face *f, int s)
{
    int t = s;
    while (t > f->cut0 + 60 && feats_clear(f, t - 10, t)) t -= 10;
    return s - t;
}

static void choose_start(void)
{
    Block *b = &fl.block[0];
    Face *n = &b->face[NORTH];
    int best = n->len - n->cut1 - 80, best_run = -1;
    for (int s = n->len - n->cut1 - 80; s > n->cut0 + 200; s -= 10) {
        if (!feats_clear(n, s - 30, s + 60)) continue;
        int run = run_ahead(n, s);
        if (run > best_run) best = s, best_run = run;
        if (run >= 150) break;
    }
    busy(n, best - 150, best + 100);
    fl.sx = b->x1 - best;
    fl.sy = b->y1 + 45;
}

/* ---- the whole floor ------------------------------------------------------------------------ */

static void plan_blocks(const Opts *o)
{
    for (int i = 0; i < fl.nblocks; i++) {
        Block *b = &fl.block[i];
        b->cubicles = (o->style == STYLE_RECT || o->style == STYLE_MIXED) && i > 0 && chance(0.25);
        if (b->cubicles) fl.n_cubicle_blocks++;
        block_corners(b, o->style);
    }
    for (int i = 0; i < fl.nblocks; i++) {
        Block *b = &fl.block[i];
        if (b->cubicles) {
            for (int f = 0; f < 4; f++) busy(&b->face[f], 0, b->face[f].len); /* no furniture on their faces */
            continue;
        }
        office_faces(b, o);
        if (o->style == STYLE_CURVED || o->style == STYLE_MIXED) {
            maybe_bay(&b->face[EAST], 0.35);
            maybe_bay(&b->face[WEST], 0.35);
        }
    }
    choose_start();
}

static void write_surfaces(void)
{
    fputs("surface drywall    ir=0.9  sonar=0.9  color=#5a5a5a height=260\n"
          "surface partition  ir=0.7  sonar=0.45 color=#9c8f74 height=160\n"
          "surface cabinet    ir=0.1  sonar=0.95 color=#151515 height=70\n"
          "surface blackshelf ir=0.12 sonar=0.8  color=#262626 height=180\n"
          "surface shelf      ir=0.85 sonar=0.8  color=#8b5a2b height=110\n"
          "surface desk       ir=0.8  sonar=0.8  color=#b08850 height=75\n"
          "surface chair      ir=0.5  sonar=0.5  color=#3050a0 height=90\n"
          "surface door       ir=0.6  sonar=0.8  color=#a06a3a height=205\n"
          "surface frame      ir=0.75 sonar=0.85 color=#d0c8b8 height=215\n"
          "surface concrete   ir=0.8  sonar=0.95 color=#8c8c8c height=260\n\n",
          out);
}

static void draw_floor(const Opts *o)
{
    write_surfaces();
    fprintf(out, "group outer { rect %d %d %d %d surface=drywall }\ndepth outer 15 out\n\n", ORIGIN, ORIGIN, fl.width,
            fl.height);
    /* furniture first (it draws as it is placed), then every block's walls */
    fputs("# furniture against the block faces, in the hallways\n", out);
    for (int i = 0; i < fl.nblocks; i++) {
        Block *b = &fl.block[i];
        if (b->cubicles) continue;
        for (int f = 0; f < 4; f++) furnish_face(&b->face[f], o->furniture);
    }
    fputs("\n# pillars\n", out);
    place_pillars(o->pillars);
    fputs("\n", out);
    for (int i = 0; i < fl.nblocks; i++) {
        if (fl.block[i].cubicles) draw_cubicles(&fl.block[i]);
        else draw_offices(&fl.block[i]);
        fputs("\n", out);
    }
    fprintf(out, "# on block %s's north face, heading east with the block on the right\nrobot %d %d 0\n",
            fl.block[0].label, fl.sx, fl.sy);
}

/* ---- headers, truth and script ------------------------------------------------------------------ */

static void write_command(FILE *f, int argc, char **argv)
{
    fputs("build/bin/floorgen", f);
    for (int i = 1; i < argc; i++) fprintf(f, " %s", argv[i]);
    fputc('\n', f);
}

static void hall_range(int *lo, int *hi)
{
    *lo = 100000;
    *hi = 0;
    for (int i = 0; i <= fl.cols; i++) *lo = fl.hv[i] < *lo ? fl.hv[i] : *lo, *hi = fl.hv[i] > *hi ? fl.hv[i] : *hi;
    for (int i = 0; i <= fl.rows; i++) *lo = fl.hh[i] < *lo ? fl.hh[i] : *lo, *hi = fl.hh[i] > *hi ? fl.hh[i] : *hi;
}

static const char *base_name(const char *p)
{
    const char *s = strrchr(p, '/');
    return s ? s + 1 : p;
}

/* The map's opening comment: what the floor is and what it holds. */
static void write_header(FILE *f, const Opts *o, int argc, char **argv)
{
    int lo, hi;
    hall_range(&lo, &hi);
    fprintf(f, "# %s - a generated office floor (src/tools/floorgen.c, docs/floors.md).\n# Made by: ",
            base_name(o->map));
    write_command(f, argc, argv);
    fprintf(f, "#\n# %d x %d blocks (%d loops), %d of them cubicles, the others drywall offices;\n", fl.cols, fl.rows,
            fl.nblocks, fl.n_cubicle_blocks);
    fprintf(f, "# %.1f x %.1f m inside the outer wall; hallways %d to %d cm wide.\n", fl.width / 100.0,
            fl.height / 100.0, lo, hi);
    fprintf(f, "# Corners: %d square, %d cut at 45 degrees, %d cut at 30/60 degrees, %d rounded;", fl.n_corner[0],
            fl.n_corner[1], fl.n_corner[2], fl.n_corner[3]);
    if (fl.max_radius > 0)
        fprintf(f, " %d curved bays;\n#   arcs of radius %d to %d cm.\n", fl.n_bays, fl.min_radius, fl.max_radius);
    else
        fprintf(f, " %d curved bays;\n#   no arcs.\n", fl.n_bays);
    fprintf(f, "# Doors: %d with plain jambs, %d framed by 10 cm jambs, %d recessed; %d shut, %d leaves open.\n",
            fl.n_doors[0], fl.n_doors[1], fl.n_doors[2], fl.n_shut, fl.n_leaves);
    fprintf(f, "# In the hallways: %d light shelves, %d black cabinets/shelves, %d black-beside-light pairs,\n",
            fl.n_shelf, fl.n_cabinet, fl.n_pair);
    fprintf(f, "#   %d set-back stretches; pillars: %d free-standing, %d near a face.\n", fl.n_recess,
            fl.n_free_pillars, fl.n_wall_pillars);
    fprintf(f, "# Class: %s.  Blocks are named by column letter and row number, A1 south-west.\n\n",
            fl.angled ? "angled" : "rectilinear");
}

static void write_truth(FILE *f, const Opts *o, int argc, char **argv)
{
    fprintf(f, "# %s - ground truth of %s (world frame, cm; docs/floors.md).\n# Made by: ", base_name(o->truth),
            base_name(o->map));
    write_command(f, argc, argv);
    fprintf(f, "class %s\n\n", fl.angled ? "angled" : "rectilinear");
    for (int i = 0; i < fl.njunc; i++)
        fprintf(f, "junction %s %.0f %.0f\n", fl.junc[i].name, fl.junc[i].x + 0.0, fl.junc[i].y + 0.0);
    fputc('\n', f);
    for (int i = 0; i < fl.nopen; i++)
        fprintf(f, "opening %s %c %.0f %.0f\n", fl.open[i].block, fl.open[i].face, fl.open[i].x + 0.0,
                fl.open[i].y + 0.0);
    fputc('\n', f);
    for (int i = 0; i < fl.nblocks; i++) fprintf(f, "loop %s right\n", fl.block[i].label);
    fprintf(f, "\nstart %d %d 0\n", fl.sx, fl.sy);
}

/* Where the robot will have made the decision node of block b's north-east
 * corner (going east along the north face) or north-west one (going north
 * along the west face): a cut or rounding makes it lose the wall earlier. */
static void corner_node(const Block *b, bool ne, int *x, int *y)
{
    if (ne) {
        *x = b->x1 + 45 - b->corner[2].a / 2;
        *y = b->y1 + LANE;
    } else {
        *x = b->x0 - LANE;
        *y = b->y1 + 45 - b->corner[3].b / 2;
    }
}

/* Row by row from the south, each row west to east: the first block of a
 * row from the north-west corner of the block below it, heading north,
 * every other one from the north-east corner of its western neighbour,
 * heading east.  Done in that order, no block that could hold a decision
 * node near the one named is mapped yet. */
static void write_commands(FILE *f, const Opts *o, int argc, char **argv)
{
    fprintf(f, "# %s - the operator's script for %s (botsim --commands): every block's loop.\n# Made by: ",
            base_name(o->cmds), base_name(o->map));
    write_command(f, argc, argv);
    fprintf(f, "# Points are in the robot's frame: a world point (X, Y) is (X - %d, Y - %d).\n", fl.sx, fl.sy);
    fprintf(f, "#\n# Block %s: the first loop, from the start, right wall.\nmap right\n", fl.block[0].label);
    for (int i = 1; i < fl.nblocks; i++) {
        const Block *b = &fl.block[i];
        bool first_in_row = b->col == 0;
        const Block *from = first_in_row ? &fl.block[i - fl.cols] : &fl.block[i - 1];
        int x, y;
        corner_node(from, !first_in_row, &x, &y);
        fprintf(f, "# Block %s: from %s's %s corner, %s.\nexplore near %d %d %s right\n", b->label, from->label,
                first_in_row ? "north-west" : "north-east", first_in_row ? "north along its west face" : "east along its north face",
                x - fl.sx, y - fl.sy, first_in_row ? "north" : "east");
    }
}

/* ---- options --------------------------------------------------------------------------------- */

static void usage_exit(const char *what)
{
    fprintf(stderr, "floorgen: %s (see floorgen --help)\n", what);
    exit(2);
}

static void help(void)
{
    puts("usage: floorgen --seed N [--blocks COLSxROWS] [--hall MIN:MAX] [--style rect|angled|curved|mixed]\n"
         "                [--furniture DENSITY] [--pillars N] [--doors P] -o FLOOR.map\n"
         "                [--truth FLOOR.truth] [--commands FLOOR.commands]\n"
         "  --seed N          the random seed, 0 to 10^15 (required)\n"
         "  --blocks CxR      blocks across and up, 1 to 8 each (default 2x2)\n"
         "  --hall MIN:MAX    hallway widths in cm, 80 <= MIN <= MAX <= 400 (default 100:250)\n"
         "  --style S         corners: rect (square), angled (45 and 30/60 cuts), curved (rounded, bays),\n"
         "                    mixed (all of them, and cubicle blocks); default rect\n"
         "  --furniture D     pieces of hallway furniture per 2.5 m of block face, 0 to 1 (default 0.3)\n"
         "  --pillars N       pillars in the hallways, 0 to 100 (default 0)\n"
         "  --doors P         chance, 0 to 1, that an office has a hallway door (default 0.85)\n"
         "  -o FILE           the map; --truth and --commands its ground truth and operator script");
    exit(0);
}

static bool parse_int(const char *s, long lo, long hi, long *v)
{
    char *end;
    errno = 0;
    long x = strtol(s, &end, 10);
    if (errno || end == s || *end || x < lo || x > hi) return false;
    *v = x;
    return true;
}

static bool parse_unit(const char *s, double *v)
{
    char *end;
    errno = 0;
    double x = strtod(s, &end);
    if (errno || end == s || *end || !(x >= 0 && x <= 1)) return false;
    *v = x;
    return true;
}

static bool parse_pair(const char *s, char sep, long lo, long hi, long *a, long *b)
{
    const char *p = strchr(s, sep);
    char left[32];
    if (p == NULL || (size_t)(p - s) >= sizeof left) return false;
    memcpy(left, s, (size_t)(p - s));
    left[p - s] = '\0';
    return parse_int(left, lo, hi, a) && parse_int(p + 1, lo, hi, b);
}

static void bad(const char *opt, const char *want, const char *got)
{
    char msg[256];
    snprintf(msg, sizeof msg, "%s wants %s, not '%.80s'", opt, want, got);
    usage_exit(msg);
}

static void parse_one(Opts *o, const char *opt, const char *v, bool *have_seed)
{
    long a, b;
    if (strcmp(opt, "--seed") == 0) {
        if (!parse_int(v, 0, 1000000000000000L, &a)) bad(opt, "a whole number from 0 to 10^15", v);
        o->seed = (uint64_t)a;
        *have_seed = true;
    } else if (strcmp(opt, "--blocks") == 0) {
        if (!parse_pair(v, 'x', 1, MAX_GRID, &a, &b)) bad(opt, "COLSxROWS, each 1 to 8", v);
        o->cols = (int)a;
        o->rows = (int)b;
    } else if (strcmp(opt, "--hall") == 0) {
        if (!parse_pair(v, ':', 80, 400, &a, &b) || a > b) bad(opt, "MIN:MAX cm with 80 <= MIN <= MAX <= 400", v);
        o->hall_min = (int)a;
        o->hall_max = (int)b;
    } else if (strcmp(opt, "--style") == 0) {
        int k = 0;
        while (k < 4 && strcmp(v, style_names[k]) != 0) k++;
        if (k == 4) bad(opt, "rect, angled, curved or mixed", v);
        o->style = (Style)k;
    } else if (strcmp(opt, "--furniture") == 0) {
        if (!parse_unit(v, &o->furniture)) bad(opt, "a density from 0 to 1", v);
    } else if (strcmp(opt, "--doors") == 0) {
        if (!parse_unit(v, &o->doors)) bad(opt, "a chance from 0 to 1", v);
    } else if (strcmp(opt, "--pillars") == 0) {
        if (!parse_int(v, 0, MAX_PILLARS, &a)) bad(opt, "a count from 0 to 100", v);
        o->pillars = (int)a;
    } else if (strcmp(opt, "-o") == 0) {
        o->map = v;
    } else if (strcmp(opt, "--truth") == 0) {
        o->truth = v;
    } else if (strcmp(opt, "--commands") == 0) {
        o->cmds = v;
    } else {
        char msg[128];
        snprintf(msg, sizeof msg, "unknown option '%.60s'", opt);
        usage_exit(msg);
    }
}

static void parse_args(int argc, char **argv, Opts *o)
{
    *o = (Opts){ .cols = 2, .rows = 2, .hall_min = 100, .hall_max = 250, .style = STYLE_RECT, .furniture = 0.3,
                 .doors = 0.85 };
    bool have_seed = false;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) help();
        if (i + 1 >= argc) {
            char msg[128];
            snprintf(msg, sizeof msg, "%.60s needs a value", argv[i]);
            usage_exit(msg);
        }
        parse_one(o, argv[i], argv[i + 1], &have_seed);
        i++;
    }
    if (!have_seed) usage_exit("--seed is required");
    if (o->map == NULL) usage_exit("-o FLOOR.map is required");
}

/* ---- main ----------------------------------------------------------------------------------- */

static FILE *open_out(const char *path)
{
    FILE *f = fopen(path, "w");
    if (f == NULL) {
        fprintf(stderr, "floorgen: %s: cannot create: %s\n", path, strerror(errno));
        exit(1);
    }
    return f;
}

static void close_out(FILE *f, const char *path)
{
    if (ferror(f) | fclose(f)) {
        fprintf(stderr, "floorgen: %s: write error\n", path);
        exit(1);
    }
}

int main(int argc, char **argv)
{
    Opts o;
    parse_args(argc, argv, &o);
    rng_state = o.seed;
    layout_grid(&o);
    if (ORIGIN + fl.width + 15 >= WORLD || ORIGIN + fl.height + 15 >= WORLD)
        usage_exit("--blocks: the floor would not fit in the world [0, 12800)");
    place_blocks();
    plan_blocks(&o);
    /* the map is drawn into memory first: its header counts what was drawn */
    char *body = NULL;
    size_t body_len = 0;
    out = open_memstream(&body, &body_len);
    if (out == NULL) {
        fputs("floorgen: out of memory\n", stderr);
        return 1;
    }
    draw_floor(&o);
    fclose(out);
    collect_junctions();
    FILE *f = open_out(o.map);
    write_header(f, &o, argc, argv);
    fwrite(body, 1, body_len, f);
    close_out(f, o.map);
    free(body);
    if (o.truth) {
        f = open_out(o.truth);
        write_truth(f, &o, argc, argv);
        close_out(f, o.truth);
    }
    if (o.cmds) {
        f = open_out(o.cmds);
        write_commands(f, &o, argc, argv);
        close_out(f, o.cmds);
    }
    return 0;
}
