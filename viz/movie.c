/* viz/movie.c — FFmpeg encoding of RGBA frames; see viz/movie.h. */
#include "viz/movie.h"

#include <stdlib.h>
#include <string.h>

#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>

struct mm_movie {
    AVFormatContext *fmt;
    AVCodecContext *cc;
    AVStream *st;
    AVFrame *frame;
    AVPacket *pkt;
    struct SwsContext *sws;
    unsigned char *pad;   /* the frame padded to even size, RGBA */
    int w, h, ew, eh;     /* given and encoded (even) size */
    int64_t pts;
    int header;           /* the header is written (the file is a movie) */
};

static int av_fail(mm_err *err, const char *path, const char *what, int code)
{
    char buf[AV_ERROR_MAX_STRING_SIZE] = "";
    av_strerror(code, buf, sizeof buf);
    return mm_err_set(err, MM_EIO, "%s: %s: %s", path, what, buf);
}

static const AVCodec *pick_codec(int kind)
{
    const AVCodec *c = avcodec_find_encoder_by_name(kind == MM_MOVIE_MP4 ? "libx264"
                                                                         : "libvpx-vp9");
    if (!c)
        c = avcodec_find_encoder(kind == MM_MOVIE_MP4 ? AV_CODEC_ID_MPEG4 : AV_CODEC_ID_VP8);
    return c;
}

/* One thread and the bit-exact flags: the same frames, the same bytes. */
static void set_codec(mm_movie *m, const AVCodec *c, int kind, double fps)
{
    AVCodecContext *cc = m->cc;
    AVRational rate = av_d2q(fps, 1001000);
    cc->width = m->ew;
    cc->height = m->eh;
    cc->pix_fmt = AV_PIX_FMT_YUV420P;
    cc->framerate = rate;
    cc->time_base = av_inv_q(rate);
    cc->thread_count = 1;
    cc->gop_size = 12;
    cc->flags |= AV_CODEC_FLAG_BITEXACT;
    if (m->fmt->oformat->flags & AVFMT_GLOBALHEADER)
        cc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    if (!strcmp(c->name, "libx264")) {
        av_opt_set(cc->priv_data, "preset", "medium", 0);
        av_opt_set(cc->priv_data, "crf", "18", 0);
    } else if (kind == MM_MOVIE_WEBM) {
        cc->bit_rate = 0;
        av_opt_set(cc->priv_data, "crf", "30", 0);
        av_opt_set(cc->priv_data, "deadline", "good", 0);
        av_opt_set(cc->priv_data, "row-mt", "0", 0);
    } else {
        cc->bit_rate = 4000000;
    }
}

static int start(mm_movie *m, const char *path, int kind, double fps, mm_err *err)
{
    int e = avformat_alloc_output_context2(&m->fmt, NULL, kind == MM_MOVIE_MP4 ? "mp4" : "webm",
                                           path);
    if (e < 0)
        return av_fail(err, path, "no muxer", e);
    m->fmt->flags |= AVFMT_FLAG_BITEXACT;
    const AVCodec *c = pick_codec(kind);
    if (!c)
        return mm_err_set(err, MM_EUNSUP, "%s: FFmpeg has no encoder for this format", path);
    if (!(m->cc = avcodec_alloc_context3(c)) || !(m->st = avformat_new_stream(m->fmt, NULL)))
        return mm_err_set(err, MM_ENOMEM, "%s: out of memory", path);
    set_codec(m, c, kind, fps);
    if ((e = avcodec_open2(m->cc, c, NULL)) < 0)
        return av_fail(err, path, "cannot open the encoder", e);
    m->st->time_base = m->cc->time_base;
    m->st->avg_frame_rate = m->cc->framerate;
    if ((e = avcodec_parameters_from_context(m->st->codecpar, m->cc)) < 0)
        return av_fail(err, path, "codec parameters", e);
    if ((e = avio_open(&m->fmt->pb, path, AVIO_FLAG_WRITE)) < 0)
        return av_fail(err, path, "cannot open", e);
    if ((e = avformat_write_header(m->fmt, NULL)) < 0)
        return av_fail(err, path, "cannot write the header", e);
    m->header = 1;
    return MM_OK;
}

static int alloc_frames(mm_movie *m, const char *path, mm_err *err)
{
    m->frame = av_frame_alloc();
    m->pkt = av_packet_alloc();
    m->pad = malloc((size_t)m->ew * m->eh * 4);
    m->sws = sws_getContext(m->ew, m->eh, AV_PIX_FMT_RGBA, m->ew, m->eh, AV_PIX_FMT_YUV420P,
                            SWS_BICUBIC | SWS_ACCURATE_RND | SWS_BITEXACT, NULL, NULL, NULL);
    if (!m->frame || !m->pkt || !m->pad || !m->sws)
        return mm_err_set(err, MM_ENOMEM, "%s: out of memory", path);
    m->frame->format = AV_PIX_FMT_YUV420P;
    m->frame->width = m->ew;
    m->frame->height = m->eh;
    int e = av_frame_get_buffer(m->frame, 0);
    return e < 0 ? av_fail(err, path, "frame buffer", e) : MM_OK;
}

int mm_movie_open(const char *path, int kind, int width, int height, double fps,
                  mm_movie **out, mm_err *err)
{
    if ((kind != MM_MOVIE_MP4 && kind != MM_MOVIE_WEBM) || width < 2 || height < 2 ||
        width > 16384 || height > 16384 || !(fps > 0))
        return mm_err_set(err, MM_EINVAL, "%s: bad movie size %dx%d or rate %g", path, width,
                          height, fps);
    mm_movie *m = calloc(1, sizeof *m);
    if (!m)
        return mm_err_set(err, MM_ENOMEM, "%s: out of memory", path);
    av_log_set_level(AV_LOG_ERROR);
    m->w = width;
    m->h = height;
    m->ew = (width + 1) & ~1;
    m->eh = (height + 1) & ~1;
    int rc = start(m, path, kind, fps, err);
    if (!rc)
        rc = alloc_frames(m, path, err);
    if (rc) {
        mm_movie_free(m);
        return rc;
    }
    *out = m;
    return MM_OK;
}

/* Hands every packet the encoder has ready to the muxer. */
static int drain(mm_movie *m, mm_err *err)
{
    for (;;) {
        int e = avcodec_receive_packet(m->cc, m->pkt);
        if (e == AVERROR(EAGAIN) || e == AVERROR_EOF)
            return MM_OK;
        if (e < 0)
            return av_fail(err, m->fmt->url, "encoding", e);
        av_packet_rescale_ts(m->pkt, m->cc->time_base, m->st->time_base);
        m->pkt->stream_index = m->st->index;
        e = av_interleaved_write_frame(m->fmt, m->pkt);
        if (e < 0)
            return av_fail(err, m->fmt->url, "write error", e);
    }
}

int mm_movie_add(mm_movie *m, const unsigned char *rgba, mm_err *err)
{
    if (!m || !rgba)
        return mm_err_set(err, MM_EINVAL, "movie: no encoder or frame");
    for (int y = 0; y < m->eh; y++) {
        const unsigned char *row = rgba + (size_t)(y < m->h ? y : m->h - 1) * m->w * 4;
        unsigned char *dst = m->pad + (size_t)y * m->ew * 4;
        memcpy(dst, row, (size_t)m->w * 4);
        if (m->ew > m->w)
            memcpy(dst + (size_t)m->w * 4, row + (size_t)(m->w - 1) * 4, 4);
    }
    int e = av_frame_make_writable(m->frame);
    if (e < 0)
        return av_fail(err, m->fmt->url, "frame", e);
    const uint8_t *src[1] = {m->pad};
    const int stride[1] = {m->ew * 4};
    sws_scale(m->sws, src, stride, 0, m->eh, m->frame->data, m->frame->linesize);
    m->frame->pts = m->pts++;
    if ((e = avcodec_send_frame(m->cc, m->frame)) < 0)
        return av_fail(err, m->fmt->url, "encoding", e);
    return drain(m, err);
}

int mm_movie_close(mm_movie *m, mm_err *err)
{
    if (!m)
        return mm_err_set(err, MM_EINVAL, "movie: no encoder");
    int e = avcodec_send_frame(m->cc, NULL);
    int rc = e < 0 ? av_fail(err, m->fmt->url, "encoding", e) : drain(m, err);
    if (!rc && (e = av_write_trailer(m->fmt)) < 0)
        rc = av_fail(err, m->fmt->url, "write error", e);
    m->header = 0;
    if (!rc && m->fmt->pb && (e = avio_closep(&m->fmt->pb)) < 0)
        rc = av_fail(err, m->fmt->url, "write error", e);
    mm_movie_free(m);
    return rc;
}

void mm_movie_free(mm_movie *m)
{
    if (!m)
        return;
    if (m->fmt && m->fmt->pb)
        avio_closep(&m->fmt->pb);
    avformat_free_context(m->fmt);
    avcodec_free_context(&m->cc);
    av_frame_free(&m->frame);
    av_packet_free(&m->pkt);
    sws_freeContext(m->sws);
    free(m->pad);
    free(m);
}
