/*
 * view_plugin.h - view.h's functions as the table the live view's plugin
 * (view.so) exports, so that libmicrohttpd (with GnuTLS and the ten
 * libraries behind it: about 2 ms of CPU at every start, as much as all
 * the rest of a short botsim start) is loaded only by a run served with
 * --serve.  botmon and mapedit, which serve whenever they view, link
 * libview directly.  As draw_plugin.h: the loader checks the ABI number
 * and the table's size.
 */
#ifndef VIEW_PLUGIN_H
#define VIEW_PLUGIN_H

#include "tools/view/view.h"

#define VIEW_PLUGIN_ABI 1u

typedef struct ViewPlugin {
    uint32_t abi;  /* VIEW_PLUGIN_ABI */
    uint32_t size; /* sizeof (ViewPlugin) */
    int (*parse_listen)(const char *s, uint32_t *addr_be, uint16_t *port, char *err, size_t errlen);
    View *(*start)(const ViewConfig *cfg, char *err, size_t errlen);
    void (*stop)(View *v);
    const char *(*url)(const View *v);
    uint16_t (*port)(const View *v);
    const char *(*token)(const View *v);
    void (*set_world)(View *v, const char *json, size_t len);
    void (*event)(View *v, const char *key, const char *json, size_t len);
    void (*forget)(View *v, const char *key);
    bool (*watched)(const View *v);
    bool (*pending)(const View *v);
    bool (*take)(View *v, ViewRequest *out);
    void (*reply)(View *v, uint32_t id, bool ok, const char *msg);
    bool (*wait)(View *v, int timeout_ms);
} ViewPlugin;

extern const ViewPlugin view_plugin;

#endif
