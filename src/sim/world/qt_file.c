/*
 * qt_file.c - the binary .qt file: a world and its quad tree.
 *
 * The layout (docs/qt-format.md) is written and read byte by byte in little
 * endian, never by dumping structs, so it does not depend on the compiler's
 * padding or the machine's byte order.  The reader trusts nothing: the file
 * length must equal what the header's counts imply (checked in 64-bit
 * arithmetic before anything is allocated), the CRC-32 must match, every
 * number must be finite and in range, every index must point inside its
 * table, the tree must be a tree, and finally the stored tree must be the
 * very tree the segments build - so a file whose links lie about where its
 * segments are is refused too, rather than giving wrong ray casts.
 */
#include "sim/world/qt.h"
#include "sim/world/qt_internal.h"

#include "api/host/outfile.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/stat.h>

#define QT_VERSION 1
#define HEADER_SIZE 72
#define SURF_SIZE 96
#define SEG_SIZE 48
#define TRI_SIZE 64
#define GROUP_SIZE MAP_NAME_MAX
#define NODE_SIZE 12
#define FLAG_ROBOT 1u

/* ---- CRC-32 (IEEE 802.3, reflected, as zlib and PNG use) ---------------- */

static uint32_t crc32_update(uint32_t crc, const uint8_t *p, size_t n)
{
    static uint32_t table[256];
    static int ready;
    if (!ready) {
        for (uint32_t i = 0; i < 256; i++) {
            uint32_t c = i;
            for (int k = 0; k < 8; k++) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
            table[i] = c;
        }
        ready = 1;
    }
    crc = ~crc;
    while (n--) crc = table[(crc ^ *p++) & 0xFF] ^ (crc >> 8);
    return ~crc;
}

/* ---- little-endian encoding ----------------------------------------------- */

typedef struct Out {
    uint8_t *buf;
    size_t n, cap;
    bool oom;
} Out;

static void put(Out *o, const void *p, size_t n)
{
    if (o->oom) return;
    if (o->n + n > o->cap) {
        size_t ncap = o->cap ? o->cap : 4096;
        while (ncap < o->n + n) ncap *= 2;
        uint8_t *nb = realloc(o->buf, ncap);
        if (nb == NULL) {
            o->oom = true;
            return;
        }
        o->buf = nb;
        o->cap = ncap;
    }
    memcpy(o->buf + o->n, p, n);
    o->n += n;
}

static void put_u16(Out *o, uint16_t v)
{
    uint8_t b[2] = { (uint8_t)v, (uint8_t)(v >> 8) };
    put(o, b, 2);
}

static void put_u32(Out *o, uint32_t v)
{
    uint8_t b[4] = { (uint8_t)v, (uint8_t)(v >> 8), (uint8_t)(v >> 16), (uint8_t)(v >> 24) };
    put(o, b, 4);
}

static void put_f64(Out *o, double d)
{
    uint64_t v;
    memcpy(&v, &d, 8);
    put_u32(o, (uint32_t)v);
    put_u32(o, (uint32_t)(v >> 32));
}

static void put_name(Out *o, const char *s)
{
    char b[MAP_NAME_MAX] = { 0 };
    snprintf(b, sizeof b, "%s", s);
    put(o, b, sizeof b);
}

static uint16_t get_u16(const uint8_t *p) { return (uint16_t)(p[0] | p[1] << 8); }

static uint32_t get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static double get_f64(const uint8_t *p)
{
    uint64_t v = (uint64_t)get_u32(p) | (uint64_t)get_u32(p + 4) << 32;
    double d;
    memcpy(&d, &v, 8);
    return d;
}

/* ---- writing ---------------------------------------------------------------- */

int qt_file_write(FILE *f, const MapWorld *w, const Qt *qt, char *err, size_t errlen)
{
    const QtNode *nodes;
    const uint32_t *index;
    uint32_t nnode, nindex;
    qt_arrays(qt, &nodes, &nnode, &index, &nindex);
    Out o = { 0 };
    put(&o, QT_MAGIC, 4);
    put_u16(&o, QT_VERSION);
    put_u16(&o, HEADER_SIZE);
    put_f64(&o, qt_extent(qt));
    put_u16(&o, (uint16_t)qt_depth(qt));
    put_u16(&o, w->has_robot ? FLAG_ROBOT : 0);
    put_u32(&o, (uint32_t)w->nsurf);
    put_u32(&o, (uint32_t)w->nseg);
    put_u32(&o, (uint32_t)w->ntri);
    put_u32(&o, (uint32_t)w->ngroup);
    put_u32(&o, nnode);
    put_u32(&o, nindex);
    put_f64(&o, w->robot_x);
    put_f64(&o, w->robot_y);
    put_f64(&o, w->robot_heading);
    put_u32(&o, 0); /* reserved */
    for (size_t i = 0; i < w->nsurf; i++) {
        const MapSurface *s = &w->surfaces[i];
        put_name(&o, s->name);
        put_f64(&o, s->ir);
        put_f64(&o, s->sonar);
        put_f64(&o, s->height);
        put_u32(&o, s->color);
        put_u32(&o, 0);
    }
    for (size_t i = 0; i < w->nseg; i++) {
        const MapSeg *s = &w->segs[i];
        put_f64(&o, s->x1);
        put_f64(&o, s->y1);
        put_f64(&o, s->x2);
        put_f64(&o, s->y2);
        put_f64(&o, s->height);
        put_u16(&o, s->surface);
        put_u16(&o, s->group);
        put_u32(&o, s->line);
    }
    for (size_t i = 0; i < w->ntri; i++) {
        const MapTri *t = &w->tris[i];
        for (int k = 0; k < 3; k++) {
            put_f64(&o, t->x[k]);
            put_f64(&o, t->y[k]);
        }
        put_f64(&o, t->height);
        put_u16(&o, t->surface);
        put_u16(&o, 0);
        put_u32(&o, 0);
    }
    for (size_t i = 0; i < w->ngroup; i++) put_name(&o, w->groups[i]);
    for (uint32_t i = 0; i < nnode; i++) {
        put_u32(&o, nodes[i].child);
        put_u32(&o, nodes[i].off);
        put_u32(&o, nodes[i].cnt);
    }
    for (uint32_t i = 0; i < nindex; i++) put_u32(&o, index[i]);
    if (o.oom) {
        free(o.buf);
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    put_u32(&o, crc32_update(0, o.buf, o.n));
    int rc = 0;
    if (o.oom || fwrite(o.buf, 1, o.n, f) != o.n || fflush(f) != 0) {
        snprintf(err, errlen, "write failed: %s", strerror(errno));
        rc = -1;
    }
    free(o.buf);
    return rc;
}

int qt_file_save(const char *path, const MapWorld *w, const Qt *qt, char *err, size_t errlen)
{
    OutFile *out = outfile_open(path, err, errlen);
    if (out == NULL) return -1;
    char msg[MAP_ERR_MAX];
    if (qt_file_write(outfile_stream(out), w, qt, msg, sizeof msg) != 0) {
        snprintf(err, errlen, "%s: %s", path, msg);
        outfile_discard(out);
        return -1;
    }
    return outfile_close(out, err, errlen);
}

/* ---- reading ------------------------------------------------------------------ */

typedef struct Header {
    uint16_t version, hsize, depth, flags;
    double extent, rx, ry, rh;
    uint32_t nsurf, nseg, ntri, ngroup, nnode, nindex;
} Header;

static bool name_ok(const uint8_t *p)
{
    return memchr(p, '\0', MAP_NAME_MAX) != NULL;
}

static int read_header(const uint8_t *b, size_t len, Header *h, char *err, size_t errlen)
{
    if (len < HEADER_SIZE + 4) {
        snprintf(err, errlen, "too short to be a .qt file (%zu bytes)", len);
        return -1;
    }
    if (memcmp(b, QT_MAGIC, 4) != 0) {
        snprintf(err, errlen, "not a .qt file (bad magic)");
        return -1;
    }
    h->version = get_u16(b + 4);
    h->hsize = get_u16(b + 6);
    if (h->version != QT_VERSION || h->hsize != HEADER_SIZE) {
        snprintf(err, errlen, "unsupported .qt version %u (this program reads version %u)", h->version, QT_VERSION);
        return -1;
    }
    h->extent = get_f64(b + 8);
    h->depth = get_u16(b + 16);
    h->flags = get_u16(b + 18);
    h->nsurf = get_u32(b + 20);
    h->nseg = get_u32(b + 24);
    h->ntri = get_u32(b + 28);
    h->ngroup = get_u32(b + 32);
    h->nnode = get_u32(b + 36);
    h->nindex = get_u32(b + 40);
    h->rx = get_f64(b + 44);
    h->ry = get_f64(b + 52);
    h->rh = get_f64(b + 60);
    uint64_t want = (uint64_t)HEADER_SIZE + (uint64_t)h->nsurf * SURF_SIZE + (uint64_t)h->nseg * SEG_SIZE +
                    (uint64_t)h->ntri * TRI_SIZE + (uint64_t)h->ngroup * GROUP_SIZE +
                    (uint64_t)h->nnode * NODE_SIZE + (uint64_t)h->nindex * 4 + 4;
    if (want != len) {
        snprintf(err, errlen, "length %zu does not match the header's counts (%llu expected): truncated or corrupt",
                 len, (unsigned long long)want);
        return -1;
    }
    uint32_t crc = get_u32(b + len - 4);
    if (crc32_update(0, b, len - 4) != crc) {
        snprintf(err, errlen, "CRC-32 mismatch: the file is corrupt");
        return -1;
    }
    if (!(h->extent > 0) || !isfinite(h->extent) || h->depth > QT_MAX_DEPTH || (h->flags & ~FLAG_ROBOT) ||
        h->nsurf == 0 || h->nsurf > UINT16_MAX || h->ngroup == 0 || h->ngroup > UINT16_MAX ||
        !isfinite(h->rx) || !isfinite(h->ry) || !isfinite(h->rh)) {
        snprintf(err, errlen, "header values out of range");
        return -1;
    }
    /* the robot's placement obeys the map's own rule (mapformat.md) */
    if ((h->flags & FLAG_ROBOT) && !(h->rx >= 0 && h->rx < MAP_WORLD_CM && h->ry >= 0 && h->ry < MAP_WORLD_CM)) {
        snprintf(err, errlen, "robot %g %g lies outside the world [0, %g)", h->rx, h->ry, MAP_WORLD_CM);
        return -1;
    }
    return 0;
}

static int read_tables(const uint8_t *b, const Header *h, MapWorld *w, char *err, size_t errlen)
{
    const uint8_t *p = b + HEADER_SIZE;
    w->surfaces = calloc(h->nsurf, sizeof *w->surfaces);
    w->segs = calloc((size_t)h->nseg + 1, sizeof *w->segs);
    w->tris = calloc((size_t)h->ntri + 1, sizeof *w->tris);
    w->groups = calloc(h->ngroup, sizeof *w->groups);
    if (!w->surfaces || !w->segs || !w->tris || !w->groups) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    for (uint32_t i = 0; i < h->nsurf; i++, p += SURF_SIZE) {
        MapSurface *s = &w->surfaces[i];
        if (!name_ok(p) || p[0] == '\0') {
            snprintf(err, errlen, "surface %u has a bad name", i);
            return -1;
        }
        memcpy(s->name, p, MAP_NAME_MAX);
        s->ir = get_f64(p + 64);
        s->sonar = get_f64(p + 72);
        s->height = get_f64(p + 80);
        s->color = get_u32(p + 88);
        if (!(s->ir >= 0 && s->ir <= 10) || !(s->sonar >= 0 && s->sonar <= 1) || !(s->height > 0) ||
            !isfinite(s->height) || s->color > 0xFFFFFF) {
            snprintf(err, errlen, "surface '%s' has values out of range", s->name);
            return -1;
        }
        for (uint32_t j = 0; j < i; j++) {
            if (strcmp(w->surfaces[j].name, s->name) == 0) {
                snprintf(err, errlen, "surface '%s' appears twice", s->name);
                return -1;
            }
        }
        w->nsurf++;
    }
    for (uint32_t i = 0; i < h->nseg; i++, p += SEG_SIZE) {
        MapSeg *s = &w->segs[i];
        s->x1 = get_f64(p);
        s->y1 = get_f64(p + 8);
        s->x2 = get_f64(p + 16);
        s->y2 = get_f64(p + 24);
        s->height = get_f64(p + 32);
        s->surface = get_u16(p + 40);
        s->group = get_u16(p + 42);
        s->line = get_u32(p + 44);
        if (s->surface >= h->nsurf || s->group >= h->ngroup || !(s->height > 0) || !isfinite(s->height)) {
            snprintf(err, errlen, "segment %u has a bad surface, group or height", i);
            return -1;
        }
        w->nseg++;
    }
    for (uint32_t i = 0; i < h->ntri; i++, p += TRI_SIZE) {
        MapTri *t = &w->tris[i];
        for (int k = 0; k < 3; k++) {
            t->x[k] = get_f64(p + 16 * k);
            t->y[k] = get_f64(p + 16 * k + 8);
            if (!isfinite(t->x[k]) || !isfinite(t->y[k])) {
                snprintf(err, errlen, "roof triangle %u has a bad point", i);
                return -1;
            }
        }
        t->height = get_f64(p + 48);
        t->surface = get_u16(p + 56);
        if (t->surface >= h->nsurf || !(t->height > 0) || !isfinite(t->height)) {
            snprintf(err, errlen, "roof triangle %u has a bad surface or height", i);
            return -1;
        }
        w->ntri++;
    }
    for (uint32_t i = 0; i < h->ngroup; i++, p += GROUP_SIZE) {
        if (!name_ok(p) || (i == 0) != (p[0] == '\0')) {
            snprintf(err, errlen, "group %u has a bad name", i);
            return -1;
        }
        memcpy(w->groups[i], p, MAP_NAME_MAX);
        w->ngroup++;
    }
    return 0;
}

static int read_tree(const uint8_t *b, const Header *h, const MapWorld *w, Qt **tree, char *err, size_t errlen)
{
    const uint8_t *p = b + HEADER_SIZE + (size_t)h->nsurf * SURF_SIZE + (size_t)h->nseg * SEG_SIZE +
                       (size_t)h->ntri * TRI_SIZE + (size_t)h->ngroup * GROUP_SIZE;
    Qt *stored = qt_new_empty(w, h->extent, h->depth);
    QtNode *nodes = malloc(((size_t)h->nnode + 1) * sizeof *nodes);
    uint32_t *index = malloc(((size_t)h->nindex + 1) * sizeof *index);
    if (stored == NULL || nodes == NULL || index == NULL) {
        qt_free(stored);
        free(nodes);
        free(index);
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    for (uint32_t i = 0; i < h->nnode; i++, p += NODE_SIZE) {
        nodes[i] = (QtNode){ get_u32(p), get_u32(p + 4), get_u32(p + 8), 0 };
    }
    for (uint32_t i = 0; i < h->nindex; i++, p += 4) index[i] = get_u32(p);
    char msg[MAP_ERR_MAX];
    if (qt_from_arrays(stored, nodes, h->nnode, index, h->nindex, msg, sizeof msg) != 0) {
        qt_free(stored);
        snprintf(err, errlen, "bad quad tree: %s", msg);
        return -1;
    }
    Qt *fresh = qt_build(w, h->extent, h->depth, msg, sizeof msg);
    if (fresh == NULL) {
        qt_free(stored);
        snprintf(err, errlen, "%s", msg);
        return -1;
    }
    const QtNode *fn;
    const uint32_t *fi;
    uint32_t fnn, fni;
    qt_arrays(fresh, &fn, &fnn, &fi, &fni);
    bool same = fnn == h->nnode && fni == h->nindex && memcmp(fi, index, (size_t)fni * sizeof *fi) == 0;
    for (uint32_t i = 0; same && i < fnn; i++) {
        same = fn[i].child == nodes[i].child && fn[i].off == nodes[i].off && fn[i].cnt == nodes[i].cnt;
    }
    qt_free(fresh);
    if (!same) {
        qt_free(stored);
        snprintf(err, errlen, "bad quad tree: its links do not match its segments");
        return -1;
    }
    if (tree) {
        *tree = stored;
    } else {
        qt_free(stored);
    }
    return 0;
}

int qt_file_parse(const uint8_t *buf, size_t len, const char *name, MapWorld *w, Qt **tree,
                  char *err, size_t errlen)
{
    memset(w, 0, sizeof *w);
    if (tree) *tree = NULL;
    Header h;
    char msg[MAP_ERR_MAX];
    int rc = read_header(buf, len, &h, msg, sizeof msg);
    if (rc == 0) rc = read_tables(buf, &h, w, msg, sizeof msg);
    if (rc == 0) {
        w->has_robot = (h.flags & FLAG_ROBOT) != 0;
        w->robot_x = h.rx;
        w->robot_y = h.ry;
        w->robot_heading = h.rh;
        snprintf(w->source, sizeof w->source, "%s", name);
        /* the world's segments must lie inside the tree (qt_build checks) */
        rc = read_tree(buf, &h, w, tree, msg, sizeof msg);
    }
    if (rc != 0) {
        map_world_free(w);
        snprintf(err, errlen, "%s: %s", name, msg);
    }
    return rc;
}
