/*
 * video.c - botsim's video output through FFmpeg's libraries (video.h).
 *
 * The one subtle part is the output: libavformat writes through an
 * AVIOContext of our own whose write and seek go to the FILE of the output
 * writer's temporary, so the file is created, replaced and removed by the
 * project's rules like every other output.  When the output is not a
 * regular file (a FIFO, standard output) nothing can seek, and MP4 is
 * written fragmented instead, which needs no going back.
 */
#include "sim/video/video.h"

#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>

#define IO_BUF 65536

struct Video {
    OutFile *out;
    FILE *f;
    AVIOContext *io;
    AVFormatContext *fmt;
    AVCodecContext *enc;
    AVStream *st;
    AVFrame *frame;
    AVPacket *pkt;
    struct SwsContext *sws;
    int width, height;
    uint32_t n;
    bool finished, header;
};

static bool ends_with(const char *s, const char *suffix)
{
    size_t a = strlen(s), b = strlen(suffix);
    return a >= b && strcmp(s + a - b, suffix) == 0;
}

static const AVCodec *encoder_for(const char *path)
{
    static const char *const mp4[] = { "libx264", "mpeg4", NULL }, *const webm[] = { "libvpx-vp9", "libvpx", NULL };
    const char *const *names = ends_with(path, ".mp4") ? mp4 : ends_with(path, ".webm") ? webm : NULL;
    for (size_t i = 0; names && names[i]; i++) {
        const AVCodec *c = avcodec_find_encoder_by_name(names[i]);
        if (c) return c;
    }
    return NULL;
}

const char *video_codec_for(const char *path)
{
    const AVCodec *c = encoder_for(path);
    return c ? c->name : NULL;
}

static void av_msg(char *err, size_t errlen, const char *path, const char *what, int rc)
{
    char why[AV_ERROR_MAX_STRING_SIZE] = "";
    av_strerror(rc, why, sizeof why);
    snprintf(err, errlen, "%s: %s: %s", path, what, why);
}

/* ---- the custom output ---------------------------------------------------------- */

static int io_write(void *opaque, uint8_t *buf, int n) /* libavformat 59: not const */
{
    Video *v = opaque;
    return fwrite(buf, 1, (size_t)n, v->f) == (size_t)n ? n : AVERROR(EIO);
}

static int64_t io_seek(void *opaque, int64_t off, int whence)
{
    Video *v = opaque;
    if (whence & AVSEEK_SIZE) {
        off_t here = ftello(v->f);
        if (here < 0 || fseeko(v->f, 0, SEEK_END) != 0) return -1;
        off_t size = ftello(v->f);
        return fseeko(v->f, here, SEEK_SET) == 0 ? size : -1;
    }
    return fseeko(v->f, (off_t)off, whence & ~AVSEEK_FORCE) == 0 ? ftello(v->f) : -1;
}

/* ---- setting up --------------------------------------------------------------------- */

static int setup_encoder(Video *v, const AVCodec *codec, int fps, const char *path, char *err, size_t errlen)
{
    v->enc = avcodec_alloc_context3(codec);
    if (v->enc == NULL) goto oom;
    v->enc->width = v->width;
    v->enc->height = v->height;
    v->enc->time_base = (AVRational){ 1, fps };
    v->enc->framerate = (AVRational){ fps, 1 };
    v->enc->pix_fmt = AV_PIX_FMT_YUV420P;
    v->enc->gop_size = 2 * fps;
    v->enc->bit_rate = 2000000;
    if (strcmp(codec->name, "libx264") == 0) {
        av_opt_set(v->enc->priv_data, "preset", "veryfast", 0);
        av_opt_set(v->enc->priv_data, "crf", "23", 0);
    } else if (strncmp(codec->name, "libvpx", 6) == 0) {
        av_opt_set(v->enc->priv_data, "deadline", "realtime", 0);
        av_opt_set(v->enc->priv_data, "cpu-used", "8", 0);
    }
    if (v->fmt->oformat->flags & AVFMT_GLOBALHEADER) v->enc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    int rc = avcodec_open2(v->enc, codec, NULL);
    if (rc < 0) {
        av_msg(err, errlen, path, codec->name, rc);
        return -1;
    }
    v->st = avformat_new_stream(v->fmt, NULL);
    if (v->st == NULL) goto oom;
    v->st->time_base = v->enc->time_base;
    if (avcodec_parameters_from_context(v->st->codecpar, v->enc) < 0) goto oom;
    v->frame = av_frame_alloc();
    v->pkt = av_packet_alloc();
    if (v->frame == NULL || v->pkt == NULL) goto oom;
    v->frame->format = AV_PIX_FMT_YUV420P;
    v->frame->width = v->width;
    v->frame->height = v->height;
    if (av_frame_get_buffer(v->frame, 0) < 0) goto oom;
    v->sws = sws_getContext(v->width, v->height, AV_PIX_FMT_BGRA, v->width, v->height, AV_PIX_FMT_YUV420P, SWS_BILINEAR,
                            NULL, NULL, NULL);
    if (v->sws == NULL) goto oom;
    return 0;
oom:
    snprintf(err, errlen, "%s: out of memory", path);
    return -1;
}

static int setup_output(Video *v, const char *path, char *err, size_t errlen)
{
    int rc = avformat_alloc_output_context2(&v->fmt, NULL, NULL, path);
    if (rc < 0 || v->fmt == NULL) {
        av_msg(err, errlen, path, "no muxer", rc);
        return -1;
    }
    uint8_t *buf = av_malloc(IO_BUF);
    bool seekable = !outfile_direct(v->out);
    v->io = buf ? avio_alloc_context(buf, IO_BUF, 1, v, NULL, io_write, seekable ? io_seek : NULL) : NULL;
    if (v->io == NULL) {
        av_free(buf);
        snprintf(err, errlen, "%s: out of memory", path);
        return -1;
    }
    v->fmt->pb = v->io;
    v->fmt->flags |= AVFMT_FLAG_CUSTOM_IO;
    return 0;
}

Video *video_open(const char *path, int width, int height, int fps, char *err, size_t errlen)
{
    /* the libraries' chatter off standard error: a failure comes back
     * as this module's message (libav's log level is its own state) */
    av_log_set_level(AV_LOG_QUIET);
    const AVCodec *codec = encoder_for(path);
    if (codec == NULL) {
        snprintf(err, errlen, "%s: a video is .mp4 or .webm (and this libavcodec must have an encoder for it)", path);
        return NULL;
    }
    if (width < 16 || height < 16 || width % 2 || height % 2 || width > 8192 || height > 8192 || fps < 1 || fps > 120) {
        snprintf(err, errlen, "%s: a video of %d x %d at %d fps (even sides 16..8192, 1..120 fps)", path, width, height, fps);
        return NULL;
    }
    Video *v = calloc(1, sizeof *v);
    if (v == NULL) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    v->width = width;
    v->height = height;
    v->out = outfile_open(path, err, errlen);
    if (v->out == NULL) goto fail;
    v->f = outfile_stream(v->out);
    if (setup_output(v, path, err, errlen) != 0 || setup_encoder(v, codec, fps, path, err, errlen) != 0) goto fail;
    AVDictionary *opts = NULL;
    if (outfile_direct(v->out) && ends_with(path, ".mp4")) av_dict_set(&opts, "movflags", "frag_keyframe+empty_moov", 0);
    int rc = avformat_write_header(v->fmt, &opts);
    av_dict_free(&opts);
    if (rc < 0) {
        av_msg(err, errlen, path, "cannot start the file", rc);
        goto fail;
    }
    v->header = true;
    return v;
fail:
    video_free(v);
    return NULL;
}

/* ---- frames --------------------------------------------------------------------- */

/* Hand the encoder a frame (NULL: the end) and write what comes out. */
static int drain(Video *v, AVFrame *frame, char *err, size_t errlen)
{
    int rc = avcodec_send_frame(v->enc, frame);
    while (rc >= 0) {
        rc = avcodec_receive_packet(v->enc, v->pkt);
        if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return 0;
        if (rc < 0) break;
        av_packet_rescale_ts(v->pkt, v->enc->time_base, v->st->time_base);
        v->pkt->stream_index = v->st->index;
        rc = av_interleaved_write_frame(v->fmt, v->pkt);
    }
    av_msg(err, errlen, outfile_name(v->out), "cannot encode", rc);
    return -1;
}

int video_frame(Video *v, const uint8_t *pixels, int stride, char *err, size_t errlen)
{
    if (av_frame_make_writable(v->frame) < 0) {
        snprintf(err, errlen, "%s: out of memory", outfile_name(v->out));
        return -1;
    }
    const uint8_t *src[1] = { pixels };
    const int srcstride[1] = { stride };
    sws_scale(v->sws, src, srcstride, 0, v->height, v->frame->data, v->frame->linesize);
    v->frame->pts = v->n++;
    return drain(v, v->frame, err, errlen);
}

int video_finish(Video *v, char *err, size_t errlen)
{
    if (drain(v, NULL, err, errlen) != 0) return -1;
    int rc = av_write_trailer(v->fmt);
    if (rc < 0) {
        av_msg(err, errlen, outfile_name(v->out), "cannot finish the file", rc);
        return -1;
    }
    avio_flush(v->io);
    if (ferror(v->f)) {
        snprintf(err, errlen, "%s: cannot write", outfile_name(v->out));
        return -1;
    }
    v->finished = true;
    return 0;
}

OutFile *video_output(Video *v) { return v->out; }
uint32_t video_frames(const Video *v) { return v->n; }

void video_free(Video *v)
{
    if (v == NULL) return;
    if (v->io) {
        av_freep(&v->io->buffer);
        avio_context_free(&v->io);
    }
    if (v->fmt) avformat_free_context(v->fmt);
    avcodec_free_context(&v->enc);
    av_frame_free(&v->frame);
    av_packet_free(&v->pkt);
    sws_freeContext(v->sws);
    if (!v->finished) outfile_discard(v->out);
    free(v);
}
