/*
 * video_plugin.h - video.h's functions as the table the video plugin
 * (video.so) exports, so that FFmpeg's libraries (about 40 ms of CPU to
 * load and relocate) are loaded only by a run that writes a video.  As
 * draw_plugin.h: the loader checks the ABI number and the table's size.
 */
#ifndef VIDEO_PLUGIN_H
#define VIDEO_PLUGIN_H

#include "sim/video/video.h"

#define VIDEO_PLUGIN_ABI 1u

typedef struct VideoPlugin {
    uint32_t abi;  /* VIDEO_PLUGIN_ABI */
    uint32_t size; /* sizeof (VideoPlugin) */
    const char *(*codec_for)(const char *path);
    Video *(*open)(const char *path, int width, int height, int fps, char *err, size_t errlen);
    int (*frame)(Video *v, const uint8_t *pixels, int stride, char *err, size_t errlen);
    int (*finish)(Video *v, char *err, size_t errlen);
    OutFile *(*output)(Video *v);
    uint32_t (*frames)(const Video *v);
    void (*free)(Video *v);
} VideoPlugin;

extern const VideoPlugin video_plugin;

#endif
