/*
 * video.h - a run as a video (botsim --video FILE.mp4|.webm).
 *
 * Frames come in as 32-bit pixels in cairo's native order (B, G, R, A
 * bytes on a little-endian machine: what the 2D renderer draws into), are
 * converted to YUV 4:2:0 by libswscale, encoded by libavcodec and muxed
 * by libavformat (FFmpeg, from Debian), nothing of it by hand.  The codec
 * goes by the name: .mp4 is H.264 through libx264 when this libavcodec has
 * it, else MPEG-4 part 2; .webm is VP9, else VP8.  Frame n has the time
 * n / fps, so a video of N frames lasts N / fps seconds.
 *
 * The file is one of the run's outputs: written into the output writer's
 * temporary (src/api/host/outfile.h) through a custom I/O context (so the
 * MP4 muxer can seek back for its index), finished by video_finish, and
 * committed with the run's other outputs by the caller; video_free
 * discards it, so an interrupted or failed run leaves no video.
 */
#ifndef VIDEO_H
#define VIDEO_H

#include <stddef.h>
#include <stdint.h>

#include "api/host/outfile.h"

typedef struct Video Video;

/* The codec video_open would use for path (NULL: not .mp4 or .webm, or
 * no encoder for it); for messages and the docs. */
const char *video_codec_for(const char *path);

/* Reserve path and set the encoder up for width x height (both even, at
 * least 16) at fps frames a second.  NULL with a message. */
Video *video_open(const char *path, int width, int height, int fps, char *err, size_t errlen);

/* Encode one frame of width x height native 32-bit pixels, `stride`
 * bytes a row.  Returns 0, or -1 with a message. */
int video_frame(Video *v, const uint8_t *pixels, int stride, char *err, size_t errlen);

/* Flush the encoder and write the trailer.  The output is then complete
 * but not committed: the caller commits video_output (and must not free
 * it; video_free does not either once finished).  Returns 0, or -1. */
int video_finish(Video *v, char *err, size_t errlen);
OutFile *video_output(Video *v);

uint32_t video_frames(const Video *v);

/* Free; before video_finish, the output is discarded. */
void video_free(Video *v);

#endif
