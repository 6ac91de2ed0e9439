// viz/image.cpp — the OpenImageIO adapter behind viz/image.h.
#include "core/guard.hpp"
#include "viz/image.h"

#include "core/alloc.h"
#include "viz/gif.h"
#include "viz/movie.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <string>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

using OIIO::ImageBuf;
using OIIO::ImageInput;
using OIIO::ImageOutput;
using OIIO::ImageSpec;
using OIIO::TypeDesc;

namespace {

using mm_core::guarded;

std::string one_line(std::string s)
{
    for (char &c : s)
        if (c == '\n' || c == '\r')
            c = ' ';
    while (!s.empty() && s.back() == ' ')
        s.pop_back();
    return s;
}

std::string lower_ext(const std::string &path)
{
    size_t slash = path.rfind('/');
    size_t dot = path.rfind('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
        return "";
    std::string e = path.substr(dot);
    for (char &c : e)
        c = (char)std::tolower((unsigned char)c);
    return e;
}

// An OpenImageIO proxy writing to an mm_outfile's descriptor: every write
// is checked here (some writers, PNG's among them, ignore short writes), and
// the first error stays in o->werr for mm_outfile_commit to report.  A
// device or FIFO is written in order only.
class FdProxy : public OIIO::Filesystem::IOProxy {
public:
    FdProxy(mm_outfile *o, bool seekable)
        : IOProxy(mm_outfile_path(o), Write), o_(o), seekable_(seekable) {}
    const char *proxytype() const override { return "mm_outfile"; }
    size_t write(const void *buf, size_t size) override
    {
        size_t n = pwrite(buf, size, m_pos);
        m_pos += (int64_t)n;
        return n;
    }
    size_t pwrite(const void *buf, size_t size, int64_t offset) override
    {
        if (o_->werr)
            return 0;
        if (!seekable_) {
            mm_err e;
            if (offset != end_)
                o_->werr = ESPIPE;
            else if (mm_outfile_write(o_, buf, size, &e) == MM_OK)
                end_ += (int64_t)size;
            return o_->werr ? 0 : size;
        }
        const char *p = (const char *)buf;
        for (size_t done = 0; done < size;) {
            ssize_t k = ::pwrite(o_->fd, p + done, size - done, (off_t)(offset + (int64_t)done));
            if (k < 0 && errno == EINTR)
                continue;
            if (k <= 0) {
                o_->werr = k < 0 ? errno : EIO;
                return done;
            }
            done += (size_t)k;
        }
        end_ = std::max(end_, offset + (int64_t)size);
        return size;
    }
    size_t pread(void *buf, size_t size, int64_t offset) override
    {
        ssize_t k = seekable_ ? ::pread(o_->fd, buf, size, (off_t)offset) : -1;
        return k > 0 ? (size_t)k : 0;
    }
    size_t read(void *buf, size_t size) override
    {
        size_t n = pread(buf, size, m_pos);
        m_pos += (int64_t)n;
        return n;
    }
    size_t size() const override { return (size_t)end_; }

private:
    mm_outfile *o_;
    bool seekable_;
    int64_t end_ = 0;
};

bool is_regular(int fd)
{
    struct stat st;
    return fstat(fd, &st) == 0 && S_ISREG(st.st_mode);
}

// "PATH: reason" for a failed write: the descriptor's own error when there
// was one, else what the writer said.
int write_failed(mm_outfile *o, const std::string &path, const std::string &msg, mm_err *err)
{
    int rc = o->werr ? mm_err_set(err, MM_EIO, "%s: write error: %s", path.c_str(),
                                  strerror(o->werr))
                     : mm_err_set(err, MM_EIO, "%s: %s", path.c_str(), msg.c_str());
    mm_outfile_discard(o);
    return rc;
}

// The channels actually stored: GIF and JPEG hold no alpha.
int stored_channels(const std::string &path, int channels)
{
    std::string e = lower_ext(path);
    if (channels == 4 && (e == ".gif" || e == ".jpg" || e == ".jpeg"))
        return 3;
    return channels;
}

ImageSpec make_spec(const std::string &path, int w, int h, int channels)
{
    bool exr = lower_ext(path) == ".exr";
    ImageSpec spec(w, h, channels, exr ? TypeDesc::HALF : TypeDesc::UINT8);
    // The TIFF and EXR writers stamp the current time unless DateTime is set;
    // an empty one writes none, so equal pixels give equal files.
    spec.attribute("DateTime", "");
    if (channels == 4) {
        // Our pixels are straight (not premultiplied) colour; say so, or the
        // PNG writer would un-premultiply them on the way out.
        spec.alpha_channel = 3;
        spec.attribute("oiio:UnassociatedAlpha", 1);
    }
    return spec;
}

// Writes subimage data with `stored` channels out of pixels holding
// `channels` per pixel (strides skip a dropped alpha).
bool write_pixels(ImageOutput *out, int w, int channels, const unsigned char *px)
{
    OIIO::stride_t xs = channels, ys = (OIIO::stride_t)w * channels;
    return out->write_image(TypeDesc::UINT8, px, xs, ys);
}

int check_size(const char *path, int w, int h, int channels, const void *px,
               mm_err *err)
{
    if (!path || !*path)
        return mm_err_set(err, MM_EINVAL, "image: no file name");
    if (w < 1 || h < 1 || w > 65535 || h > 65535)
        return mm_err_set(err, MM_EINVAL, "%s: image size %dx%d out of range",
                          path, w, h);
    if (channels != 1 && channels != 3 && channels != 4)
        return mm_err_set(err, MM_EINVAL, "%s: %d channels (want 1, 3 or 4)",
                          path, channels);
    if (!px)
        return mm_err_set(err, MM_EINVAL, "%s: no pixels", path);
    return MM_OK;
}

int write_single(const std::string &path, int w, int h, int channels,
                 const unsigned char *px, const mm_outfile_hooks *hooks, mm_err *err)
{
    auto out = ImageOutput::create(path);
    if (!out)
        return mm_err_set(err, MM_EUNSUP, "%s: no image writer for this "
                          "extension: %s", path.c_str(),
                          one_line(OIIO::geterror()).c_str());
    mm_outfile of;
    int rc = mm_outfile_open(path.c_str(), 1, hooks, &of, err);
    if (rc != MM_OK)
        return rc;
    // Through our proxy where the writer takes one; otherwise the writer
    // opens the file by name and checks its own writes.
    FdProxy proxy(&of, is_regular(of.fd));
    if (out->supports("ioproxy"))
        out->set_ioproxy(&proxy);
    ImageSpec spec = make_spec(path, w, h, stored_channels(path, channels));
    bool ok = out->open(mm_outfile_path(&of), spec) && write_pixels(out.get(), w, channels, px);
    ok = out->close() && ok;
    if (!ok || of.werr)
        return write_failed(&of, path, one_line(out->geterror()), err);
    return mm_outfile_commit(&of, err);
}

} // namespace

struct mm_anim {
    std::string path;
    mm_outfile of;          // the file being written (formats/outfile.h)
    bool open = false;
    mm_gif *gif = nullptr;  // GIFs: our encoder (viz/gif.h); others: OpenImageIO
    mm_movie *movie = nullptr;  // .mp4 and .webm: FFmpeg (viz/movie.h)
    std::unique_ptr<ImageOutput> out;
    ImageSpec spec;
    int width = 0, height = 0;
    size_t frames = 0;
};

extern "C" {

void mm_image_free(mm_image *im)
{
    if (!im)
        return;
    free(im->px);
    free(im);
}

int mm_image_write_h(const char *path, const mm_outfile_hooks *hooks, int width, int height,
                     int channels, const unsigned char *px, mm_err *err)
{
    return guarded(err, "image: write", [&]() -> int {
        int rc = check_size(path, width, height, channels, px, err);
        if (rc != MM_OK)
            return rc;
        return write_single(path, width, height, channels, px, hooks, err);
    });
}

int mm_image_write(const char *path, int width, int height, int channels,
                   const unsigned char *px, mm_err *err)
{
    return mm_image_write_h(path, NULL, width, height, channels, px, err);
}

static int read_first(const char *path, mm_image *im, mm_err *err)
{
    // Keep stored values as they are: no premultiplying by alpha on read.
    ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = ImageInput::open(path, &config);
    if (!in)
        return mm_err_set(err, MM_EIO, "%s: %s", path,
                          one_line(OIIO::geterror()).c_str());
    const ImageSpec &spec = in->spec();
    if (spec.width < 1 || spec.height < 1 || spec.nchannels < 1 ||
        spec.depth > 1)
        return mm_err_set(err, MM_EUNSUP, "%s: unsupported image layout", path);
    size_t size = mm_size_mul(mm_size_mul((size_t)spec.width, (size_t)spec.height), (size_t)spec.nchannels);
    unsigned char *px = (unsigned char *)mm_alloc_array(size, 1);
    if (!px)
        return mm_err_set(err, MM_ENOMEM, "%s: out of memory", path);
    if (!in->read_image(0, 0, 0, spec.nchannels, TypeDesc::UINT8, px)) {
        free(px);
        return mm_err_set(err, MM_EIO, "%s: %s", path,
                          one_line(in->geterror()).c_str());
    }
    im->width = spec.width;
    im->height = spec.height;
    im->channels = spec.nchannels;
    im->px = px;
    return MM_OK;
}

int mm_image_read(const char *path, mm_image **out, mm_err *err)
{
    return guarded(err, "image: read", [&]() -> int {
        if (!path || !out)
            return mm_err_set(err, MM_EINVAL, "image: read: no file name");
        mm_image *im = (mm_image *)calloc(1, sizeof *im);
        if (!im)
            return mm_err_set(err, MM_ENOMEM, "%s: out of memory", path);
        int rc = read_first(path, im, err);
        if (rc != MM_OK) {
            free(im);
            return rc;
        }
        *out = im;
        return MM_OK;
    });
}

int mm_image_count_subimages(const char *path, int *n, mm_err *err)
{
    return guarded(err, "image: subimages", [&]() -> int {
        if (!path || !n)
            return mm_err_set(err, MM_EINVAL, "image: subimages: no file name");
        auto in = ImageInput::open(path);
        if (!in)
            return mm_err_set(err, MM_EIO, "%s: %s", path,
                              one_line(OIIO::geterror()).c_str());
        int count = 1;
        while (in->seek_subimage(count, 0))
            count++;
        *n = count;
        return MM_OK;
    });
}

} // extern "C"

// ---------------------------------------------------------------- animation

namespace {

// fps as the rational GIF writers want (three decimals are plenty).
void set_fps(ImageSpec &spec, double fps)
{
    long num = std::lround(fps * 1000.0), den = 1000;
    long a = num, b = den;
    while (b) {
        long t = a % b;
        a = b;
        b = t;
    }
    int rational[2] = {(int)(num / a), (int)(den / a)};
    spec.attribute("FramesPerSecond", TypeDesc::TypeRational, rational);
    spec.attribute("oiio:Movie", 1);
    spec.attribute("oiio:LoopCount", 0);
}

// The GIF encoder and OpenImageIO's multi-page writers open the file by name
// (the temporary, or the device itself) and check their own writes.
int anim_start(mm_anim *a, double fps, const mm_outfile_hooks *hooks, mm_err *err)
{
    int rc = mm_outfile_open(a->path.c_str(), 1, hooks, &a->of, err);
    if (rc != MM_OK)
        return rc;
    a->open = true;
    if (lower_ext(a->path) == ".gif")
        return mm_gif_open(mm_outfile_path(&a->of), a->width, a->height, fps, &a->gif, err);
    if (lower_ext(a->path) == ".mp4" || lower_ext(a->path) == ".webm")
        return mm_movie_open(mm_outfile_path(&a->of),
                             lower_ext(a->path) == ".mp4" ? MM_MOVIE_MP4 : MM_MOVIE_WEBM,
                             a->width, a->height, fps, &a->movie, err);
    a->out = ImageOutput::create(a->path);
    if (!a->out)
        return mm_err_set(err, MM_EUNSUP, "%s: no image writer for this "
                          "extension: %s", a->path.c_str(),
                          one_line(OIIO::geterror()).c_str());
    if (!a->out->supports("multiimage") || !a->out->supports("appendsubimage"))
        return mm_err_set(err, MM_EUNSUP, "%s: the %s writer cannot hold "
                          "several frames (use .gif or .tif)", a->path.c_str(),
                          a->out->format_name());
    a->spec = make_spec(a->path, a->width, a->height,
                        stored_channels(a->path, 4));
    set_fps(a->spec, fps);
    return MM_OK;
}

} // namespace

extern "C" {

void mm_anim_free(mm_anim *a)
{
    if (!a)
        return;
    try {
        mm_gif_free(a->gif);
        mm_movie_free(a->movie);
        if (a->out && a->frames > 0)
            a->out->close();
        if (a->open)
            mm_outfile_discard(&a->of);
        delete a;
    } catch (...) {
        // Discarding: nothing to report.
    }
}

int mm_anim_open(const char *path, int width, int height, double fps,
                 mm_anim **out, mm_err *err)
{
    return mm_anim_open_h(path, NULL, width, height, fps, out, err);
}

int mm_anim_open_h(const char *path, const mm_outfile_hooks *hooks, int width, int height,
                   double fps, mm_anim **out, mm_err *err)
{
    return guarded(err, "image: animation", [&]() -> int {
        unsigned char probe = 0;
        int rc = check_size(path, width, height, 4, &probe, err);
        if (rc != MM_OK)
            return rc;
        if (!out)
            return mm_err_set(err, MM_EINVAL, "%s: no output pointer", path);
        if (!(fps > 0.0 && fps <= 1000.0))
            return mm_err_set(err, MM_EINVAL, "%s: frame rate %g out of "
                              "(0, 1000]", path, fps);
        std::unique_ptr<mm_anim> a(new mm_anim);
        a->path = path;
        a->width = width;
        a->height = height;
        rc = anim_start(a.get(), fps, hooks, err);
        if (rc != MM_OK) {
            mm_anim_free(a.release());
            return rc;
        }
        *out = a.release();
        return MM_OK;
    });
}

int mm_anim_add(mm_anim *a, const unsigned char *rgba, mm_err *err)
{
    return guarded(err, "image: animation", [&]() -> int {
        if (!a || !rgba)
            return mm_err_set(err, MM_EINVAL, "animation: no writer or frame");
        if (a->gif) {
            mm_err gerr;
            if (mm_gif_add(a->gif, rgba, &gerr) != MM_OK)
                return mm_err_set(err, gerr.code, "%s: %s", a->path.c_str(), gerr.msg);
            a->frames++;
            return MM_OK;
        }
        if (a->movie) {
            mm_err merr;
            if (mm_movie_add(a->movie, rgba, &merr) != MM_OK)
                return mm_err_set(err, merr.code, "%s", merr.msg);
            a->frames++;
            return MM_OK;
        }
        ImageOutput::OpenMode mode =
            a->frames == 0 ? ImageOutput::Create : ImageOutput::AppendSubimage;
        bool ok = a->out->open(mm_outfile_path(&a->of), a->spec, mode) &&
                  write_pixels(a->out.get(), a->width, 4, rgba);
        if (!ok)
            return mm_err_set(err, MM_EIO, "%s: frame %zu: %s", a->path.c_str(),
                              a->frames, one_line(a->out->geterror()).c_str());
        a->frames++;
        return MM_OK;
    });
}

int mm_anim_close(mm_anim *a, mm_err *err)
{
    int rc = guarded(err, "image: animation", [&]() -> int {
        if (!a)
            return mm_err_set(err, MM_EINVAL, "animation: no writer");
        if (a->frames == 0)
            return mm_err_set(err, MM_EEMPTY, "%s: animation has no frames",
                              a->path.c_str());
        mm_err gerr;
        bool ok = a->gif     ? mm_gif_close(a->gif, &gerr) == MM_OK
                  : a->movie ? mm_movie_close(a->movie, &gerr) == MM_OK
                             : a->out->close();
        a->gif = nullptr;
        a->movie = nullptr;
        a->frames = 0;
        if (!ok && !a->out)
            return mm_err_set(err, MM_EIO, "%s: %s", a->path.c_str(), gerr.msg);
        if (!ok)
            return mm_err_set(err, MM_EIO, "%s: %s", a->path.c_str(),
                              one_line(a->out->geterror()).c_str());
        a->open = false;
        return mm_outfile_commit(&a->of, err);
    });
    mm_anim_free(a);
    return rc;
}

int mm_image_write_gif(const char *path, int width, int height, size_t n,
                       const unsigned char *const *frames, double fps,
                       mm_err *err)
{
    mm_anim *a = nullptr;
    if (n == 0 || !frames)
        return mm_err_set(err, MM_EEMPTY, "%s: no frames",
                          path ? path : "animation");
    int rc = mm_anim_open(path, width, height, fps, &a, err);
    for (size_t i = 0; rc == MM_OK && i < n; i++)
        rc = mm_anim_add(a, frames[i], err);
    if (rc != MM_OK) {
        mm_anim_free(a);
        return rc;
    }
    return mm_anim_close(a, err);
}

} // extern "C"

// ---------------------------------------------------------------- mosaics

extern "C" {

int mm_image_mosaic(int width, int height, size_t n,
                    const unsigned char *const *frames, int columns,
                    mm_image **out, mm_err *err)
{
    return guarded(err, "image: mosaic", [&]() -> int {
        if (n == 0 || !frames || !out)
            return mm_err_set(err, MM_EEMPTY, "image: mosaic: no frames");
        if (width < 1 || height < 1 || columns < 0)
            return mm_err_set(err, MM_EINVAL, "image: mosaic: bad size %dx%d "
                              "or columns %d", width, height, columns);
        size_t cols = columns == 0 || (size_t)columns > n ? n : (size_t)columns;
        size_t rows = (n + cols - 1) / cols;
        size_t W = cols * (size_t)width, H = rows * (size_t)height;
        if (W > 65535 || H > 65535)
            return mm_err_set(err, MM_EINVAL, "image: mosaic of %zux%zu pixels "
                              "is too large", W, H);
        mm_image *im = (mm_image *)calloc(1, sizeof *im);
        unsigned char *px = (unsigned char *)mm_alloc_array(mm_size_mul(W, H), 4);
        if (!im || !px) {
            free(im);
            free(px);
            return mm_err_set(err, MM_ENOMEM, "image: mosaic: out of memory");
        }
        memset(px, 255, W * H * 4);
        size_t row_bytes = (size_t)width * 4;
        for (size_t f = 0; f < n; f++) {
            size_t cx = f % cols, cy = f / cols;
            for (int y = 0; y < height; y++)
                memcpy(px + ((cy * (size_t)height + (size_t)y) * W + cx * (size_t)width) * 4,
                       frames[f] + (size_t)y * row_bytes, row_bytes);
        }
        im->width = (int)W;
        im->height = (int)H;
        im->channels = 4;
        im->px = px;
        *out = im;
        return MM_OK;
    });
}

int mm_image_write_strip(const char *path, int width, int height, size_t n,
                         const unsigned char *const *frames, int columns,
                         mm_err *err)
{
    return mm_image_write_strip_h(path, NULL, width, height, n, frames, columns, err);
}

int mm_image_write_strip_h(const char *path, const mm_outfile_hooks *hooks, int width,
                           int height, size_t n, const unsigned char *const *frames,
                           int columns, mm_err *err)
{
    mm_image *im = nullptr;
    int rc = mm_image_mosaic(width, height, n, frames, columns, &im, err);
    if (rc != MM_OK)
        return rc;
    rc = mm_image_write_h(path, hooks, im->width, im->height, 4, im->px, err);
    mm_image_free(im);
    return rc;
}

int mm_image_compare(const mm_image *a, const mm_image *b, double tol,
                     mm_image_diff *out, mm_err *err)
{
    return guarded(err, "image: compare", [&]() -> int {
        if (!a || !b || !out || !a->px || !b->px)
            return mm_err_set(err, MM_EINVAL, "image: compare: missing image");
        if (a->width != b->width || a->height != b->height ||
            a->channels != b->channels)
            return mm_err_set(err, MM_EINVAL, "image: compare: %dx%dx%d vs "
                              "%dx%dx%d", a->width, a->height, a->channels,
                              b->width, b->height, b->channels);
        if (!(tol >= 0.0))
            return mm_err_set(err, MM_EINVAL, "image: compare: tolerance %g",
                              tol);
        ImageSpec spec(a->width, a->height, a->channels, TypeDesc::UINT8);
        ImageBuf A(spec, a->px), B(spec, b->px);
        // Values compare as [0,1] floats; one thread keeps the sums in a
        // fixed order, so the same inputs give the same numbers.
        float thr = (float)(tol / 255.0) + 1e-6f;
        OIIO::ImageBufAlgo::CompareResults r =
            OIIO::ImageBufAlgo::compare(A, B, thr, thr, OIIO::ROI(), 1);
        // r.error only says that some value exceeded the threshold; a real
        // failure shows as an error on the buffers.
        if (A.has_error() || B.has_error())
            return mm_err_set(err, MM_EINTERNAL, "image: compare failed: %s",
                              one_line(A.geterror() + B.geterror()).c_str());
        out->mean_abs = r.meanerror * 255.0;
        out->max_abs = r.maxerror * 255.0;
        out->n_differ = (size_t)r.nfail;
        out->fraction = (double)r.nfail / ((double)a->width * (double)a->height);
        return MM_OK;
    });
}

} // extern "C"
