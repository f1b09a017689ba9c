/*
 * view_plugin.c - the table of view.so (view_plugin.h), its one exported
 * name.
 */
#include "tools/view/view_plugin.h"

const ViewPlugin view_plugin = {
    .abi = VIEW_PLUGIN_ABI,
    .size = sizeof(ViewPlugin),
    .parse_listen = view_parse_listen,
    .start = view_start,
    .stop = view_stop,
    .url = view_url,
    .port = view_port,
    .token = view_token,
    .set_world = view_set_world,
    .event = view_event,
    .forget = view_forget,
    .watched = view_watched,
    .pending = view_pending,
    .take = view_take,
    .reply = view_reply,
    .wait = view_wait,
};
