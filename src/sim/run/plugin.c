/*
 * plugin.c - finding and loading the plugins (plugin.h).
 *
 * One slot a plugin: its file name, the name of its table, the ABI number
 * and table size this program was built with, and, once loaded, the
 * table.  dlopen with RTLD_NOW, so a name the plugin needs and cannot
 * find fails here, at load, rather than at its first call in the middle
 * of a run; RTLD_LOCAL, so nothing of its libraries leaks into the
 * program's names.  A plugin is never closed: cairo, fontconfig and Mesa
 * keep state in their libraries that a dlclose would tear away from
 * under anything still holding it, and a process loads each at most once.
 * A failed load is not remembered: the next call tries again (and says
 * why again), which is what a test pointing NAVBOT_PLUGIN_DIR elsewhere
 * wants.
 */
#include "sim/run/plugin.h"

#include <dlfcn.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct Slot {
    const char *file, *table, *what;
    uint32_t abi, size;
    const void *loaded;
} Slot;

static Slot draw_slot = { "draw.so", "draw_plugin", "2D frames and pictures", DRAW_PLUGIN_ABI, sizeof(DrawPlugin), NULL };
static Slot r3d_slot = { "render3d.so", "render3d_plugin", "3D frames", RENDER3D_PLUGIN_ABI, sizeof(Render3dPlugin), NULL };
static Slot video_slot = { "video.so", "video_plugin", "--video", VIDEO_PLUGIN_ABI, sizeof(VideoPlugin), NULL };
static Slot view_slot = { "view.so", "view_plugin", "--serve", VIEW_PLUGIN_ABI, sizeof(ViewPlugin), NULL };

int plugin_dir(char *out, size_t n)
{
    const char *env = getenv(PLUGIN_ENV);
    if (env && *env) return snprintf(out, n, "%s", env) < (int)n ? 0 : -1;
    char exe[4096];
    ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (len <= 0) return -1;
    exe[len] = '\0';
    char *slash = strrchr(exe, '/');
    if (slash == NULL) return -1;
    *slash = '\0';
    return snprintf(out, n, "%s/../lib/navbot", exe) < (int)n ? 0 : -1;
}

/* The table's first two words: the ABI number and the table's size. */
static int check_table(const Slot *s, const char *path, const uint32_t *t, char *err, size_t errlen)
{
    if (t == NULL) {
        snprintf(err, errlen, "%s (%s): %s: no %s table in it", s->file, s->what, path, s->table);
        return -1;
    }
    if (t[0] != s->abi || t[1] != s->size) {
        snprintf(err, errlen, "%s (%s): %s: of another build (plugin ABI %u, table of %u bytes; this program: %u, %u): rebuild it",
                 s->file, s->what, path, t[0], t[1], s->abi, s->size);
        return -1;
    }
    return 0;
}

static const void *load(Slot *s, char *err, size_t errlen)
{
    if (s->loaded) return s->loaded;
    char dir[4096], path[4200];
    if (plugin_dir(dir, sizeof dir) != 0) {
        snprintf(err, errlen, "%s (%s): cannot tell where the plugins are (set %s)", s->file, s->what, PLUGIN_ENV);
        return NULL;
    }
    snprintf(path, sizeof path, "%s/%s", dir, s->file);
    void *dl = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (dl == NULL) {
        const char *why = dlerror();
        snprintf(err, errlen, "%s (%s): cannot load: %s", s->file, s->what, why ? why : path);
        return NULL;
    }
    const uint32_t *t = dlsym(dl, s->table);
    if (check_table(s, path, t, err, errlen) != 0) return NULL; /* left loaded: see the top */
    s->loaded = t;
    return t;
}

const DrawPlugin *plugin_draw(char *err, size_t errlen) { return load(&draw_slot, err, errlen); }
const Render3dPlugin *plugin_render3d(char *err, size_t errlen) { return load(&r3d_slot, err, errlen); }
const VideoPlugin *plugin_video(char *err, size_t errlen) { return load(&video_slot, err, errlen); }
const ViewPlugin *plugin_view(char *err, size_t errlen) { return load(&view_slot, err, errlen); }
