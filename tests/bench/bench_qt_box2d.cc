/*
 * bench_qt_box2d.cc - bench_qt's peer: the same segments and rays through
 * Box2D (Debian's libbox2d-dev, Box2D 2.4.1), so that the quad tree's ray
 * rate is compared with a well-known engine built on the same machine and
 * timed in the same run, not with a figure from notes.
 *
 * The world is used as a game would: every segment a two-sided b2EdgeShape
 * fixture of one static body, found through the world's broad phase (its
 * dynamic AABB tree) by b2World::RayCast.  The callback keeps the nearest
 * fraction and returns it, which clips the ray so that the tree walk
 * prunes everything farther: the closest-hit query Box2D documents.
 * Box2D works in float and in metres (its tolerances assume objects of
 * 0.1 to 10 m), so the centimetres are divided by 100 on the way in and
 * the distances multiplied back; bench_qt allows for the float rounding
 * when it checks that both give the same answers.  The segment's index
 * rides in the fixture's user data.
 */
#include "bench_qt_box2d.h"

#include <box2d/box2d.h>

#include <new>

namespace {

const double kCmPerM = 100.0;

/* The closest hit: Box2D reports fixtures in no particular order. */
class Closest : public b2RayCastCallback {
public:
    float fraction = 2.0f;
    uint32_t seg = 0;

    float ReportFixture(b2Fixture *fixture, const b2Vec2 &, const b2Vec2 &, float f) override
    {
        if (f < fraction) {
            fraction = f;
            seg = (uint32_t)fixture->GetUserData().pointer;
        }
        return f;
    }
};

} // namespace

struct BenchQtBox2d {
    b2World world{ b2Vec2(0.0f, 0.0f) };
};

extern "C" BenchQtBox2d *bench_qt_box2d_build(const double *xy, size_t nseg)
{
    BenchQtBox2d *p = new (std::nothrow) BenchQtBox2d;
    if (p == nullptr) return nullptr;
    b2BodyDef def; /* static by default */
    b2Body *body = p->world.CreateBody(&def);
    for (size_t i = 0; i < nseg; i++) {
        const double *s = xy + 4 * i;
        b2Vec2 a((float)(s[0] / kCmPerM), (float)(s[1] / kCmPerM)), b((float)(s[2] / kCmPerM), (float)(s[3] / kCmPerM));
        if (a == b) continue; /* a point: no ray hits it (nor the tree's) */
        b2EdgeShape edge;
        edge.SetTwoSided(a, b);
        b2FixtureDef fd;
        fd.shape = &edge;
        fd.userData.pointer = (uintptr_t)i;
        body->CreateFixture(&fd);
    }
    return p;
}

extern "C" bool bench_qt_box2d_ray(BenchQtBox2d *p, double x, double y, double dx, double dy, double len, double *t,
                                   uint32_t *seg)
{
    Closest c;
    b2Vec2 a((float)(x / kCmPerM), (float)(y / kCmPerM));
    b2Vec2 b((float)((x + dx * len) / kCmPerM), (float)((y + dy * len) / kCmPerM));
    p->world.RayCast(&c, a, b);
    if (c.fraction > 1.0f) return false;
    *t = (double)c.fraction * len;
    *seg = c.seg;
    return true;
}

extern "C" void bench_qt_box2d_free(BenchQtBox2d *p) { delete p; }
