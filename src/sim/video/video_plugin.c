/*
 * video_plugin.c - the table of video.so (video_plugin.h), its one
 * exported name.
 */
#include "sim/video/video_plugin.h"

const VideoPlugin video_plugin = {
    .abi = VIDEO_PLUGIN_ABI,
    .size = sizeof(VideoPlugin),
    .codec_for = video_codec_for,
    .open = video_open,
    .frame = video_frame,
    .finish = video_finish,
    .output = video_output,
    .frames = video_frames,
    .free = video_free,
};
