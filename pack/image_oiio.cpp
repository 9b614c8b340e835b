// image_oiio.cpp - every image file maskbake reads or writes goes through here: the one C++
// file that includes OpenImageIO (2.4). The rules it enforces are listed in image_oiio.h.
// It is built as its own module, libmaskbake-oiio.so, which the library loads on the first image
// call (pack/image_module.c): OpenImageIO's start-up costs 0.6 s and 130 MB, which commands that
// touch no image should not pay. The output-format rules are pure C (pack/image_format.c).
//
// Two OIIO traps shape this file (see NOTES.md): the PNG writer divides RGB by A on 4-channel
// data and the PNG reader multiplies RGB by A, unless "oiio:UnassociatedAlpha" is set. A mask
// map's A is smoothness, so both are set on every write and every read.
#include "maskbake.h"
#include "pack/image_format.h"
#include "pack/image_module.h"
#include "pack/image_oiio.h"
#include "core/files.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/imagecache.h>
#include <OpenImageIO/texture.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <sys/stat.h>

using namespace OIIO;

namespace {

// Rows handed to OIIO per write_scanlines call: whole 16-row blocks of zip-compressed EXR, as
// many as fit in about 4 MiB of floats (16 to 256 rows), so OpenEXR compresses the blocks of a
// call on its threads (a 2048² ao.exr: write 0.11 s -> 0.06-0.08 s on 2 cores) while the extra
// memory stays bounded for any width.
int rows_per_chunk(int width, int channels)
{
    const size_t row_bytes = (size_t)width * (size_t)channels * sizeof(float);
    const size_t rows = ((size_t)4 << 20) / (row_bytes ? row_bytes : 1);
    return rows >= 256 ? 256 : rows <= 16 ? 16 : (int)(rows / 16 * 16);
}

// OIIO keeps messages per thread with embedded newlines; the contract is one line.
std::string one_line(std::string s)
{
    for (char &c : s)
        if (c == '\n' || c == '\r' || c == '\t')
            c = ' ';
    while (!s.empty() && s.back() == ' ')
        s.pop_back();
    return s.empty() ? std::string("unknown OpenImageIO error") : s;
}

// OpenImageIO's type for a stored pixel type of pack/image_format.h.
TypeDesc stored_typedesc(mb_stored_type t)
{
    switch (t) {
    case MB_STORED_U8: return TypeDesc::UINT8;
    case MB_STORED_U16: return TypeDesc::UINT16;
    case MB_STORED_HALF: return TypeDesc::HALF;
    case MB_STORED_FLOAT: return TypeDesc::FLOAT;
    }
    return TypeDesc::UNKNOWN;
}

// A 32-bit integer hash (a murmur3-style finaliser), so the dither is a pure function of its key.
uint32_t mix32(uint32_t h)
{
    h ^= h >> 16;
    h *= 0x85ebca6bu;
    h ^= h >> 13;
    h *= 0xc2b2ae35u;
    h ^= h >> 16;
    return h;
}

// 8-bit quantisation. Dithered: code = floor(v * 255 + u) with u uniform in (0, 1) from a hash
// of (x, y, channel, seed), i.e. rounding after a uniform +-1/2-step offset, so the expected
// code is exactly v * 255 and a value never moves by more than one step. A value within
// 1/1000 of a step of a code is that code (dither or not), so 8-bit sources and the exact ends
// 0 and 1 pass through unchanged. We dither here rather than through OIIO's "oiio:dither":
// OIIO skips the alpha channel, and its PNG writer always makes the fourth channel alpha, so
// a mask map's smoothness would band in PNG only.
void quantize_u8_row(const float *in, uint8_t *out, int width, int channels, int y, bool dither,
                     uint32_t seed)
{
    const uint32_t row_key = mix32(mix32(seed ^ 0x6d61736bu) + (uint32_t)y);
    for (int x = 0; x < width; ++x) {
        const uint32_t px_key = mix32(row_key ^ mix32((uint32_t)x + 0x9e3779b9u));
        for (int c = 0; c < channels; ++c) {
            const size_t i = (size_t)x * (size_t)channels + (size_t)c;
            double v = in[i];
            v = v > 0.0 ? (v < 1.0 ? v : 1.0) : 0.0;  // NaN -> 0
            const double scaled = v * 255.0;
            const double nearest = std::floor(scaled + 0.5);
            double code;
            if (!dither || std::fabs(scaled - nearest) < 1e-3) {
                code = nearest;
            } else {
                const uint32_t h = mix32(px_key + (uint32_t)c * 0x85ebca77u);
                const double u = ((double)(h >> 8) + 0.5) * (1.0 / 16777216.0);
                code = std::floor(scaled + u);
            }
            out[i] = (uint8_t)(code < 0.0 ? 0.0 : (code > 255.0 ? 255.0 : code));
        }
    }
}

// The file behind an ImageOutput, opened by us so that a short write (disk full, quota, file
// size limit) is seen: some OIIO writers (PNG in 2.4) ignore fwrite's result and report success.
class checked_file final : public Filesystem::IOFile {
public:
    explicit checked_file(FILE *f) : IOFile(f, IOProxy::Write) {}
    size_t write(const void *buf, size_t size) override
    {
        size_t n = IOFile::write(buf, size);
        note(n, size);
        return n;
    }
    size_t pwrite(const void *buf, size_t size, int64_t offset) override
    {
        size_t n = IOFile::pwrite(buf, size, offset);
        note(n, size);
        return n;
    }
    bool failed = false;
    int error_number = 0;  // errno of the first short write

private:
    void note(size_t written, size_t wanted)
    {
        if (written != wanted && !failed) {
            failed = true;
            error_number = errno ? errno : EIO;
        }
    }
};

struct remove_on_exit {
    const char *path;
    bool armed = true;
    ~remove_on_exit()
    {
        if (armed)
            std::remove(path);
    }
};

// The text a preview sheet carries in its ImageDescription (PNG: a "Description" tEXt chunk),
// so that a later run knows the file is its own to replace.
const char kPreviewSheetDescription[] = "maskbake preview sheet";

// mb_image_write_rows; with names, any channel count under those channel names, and an
// ImageDescription attribute when description is not NULL.
mb_result write_rows(const char *path, int width, int height, int channels, const char *const *names,
                     mb_row_fn rows, void *user, const mb_image_write_options *opts,
                     const char *description, mb_error *err)
{
    static const mb_image_write_options defaults = {};
    if (!opts)
        opts = &defaults;
    if (!path || !*path)
        return mb_error_set(err, MB_ERR_USAGE, "image write: empty output path");
    if (width <= 0 || height <= 0 || channels < 1 || (channels > 4 && !names) || channels > 1024 || !rows)
        return mb_error_set(err, MB_ERR_USAGE, "%s: invalid image (%d x %d, %d channels)", path,
                            width, height, channels);
    mb_file_format ff;
    mb_result r = mb_image_resolve_format(path, opts->format, &ff, err);
    if (r != MB_OK)
        return r;
    const TypeDesc stored = stored_typedesc(ff.type);
    struct stat st;
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode))
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: is a directory", path);

    char tmp[4096];
    const bool u8 = stored == TypeDesc::UINT8;
    const bool clamp = u8 || stored == TypeDesc::UINT16;
    const size_t row_values = (size_t)width * (size_t)channels;
    const int rows_per_call = rows_per_chunk(width, channels);
    const int chunk_rows = std::min(rows_per_call, height);
    std::vector<float> chunk;
    std::vector<uint8_t> chunk8;
    try {
        chunk.resize(row_values * (size_t)chunk_rows);
        if (u8)
            chunk8.resize(row_values * (size_t)chunk_rows);
    } catch (const std::bad_alloc &) {
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for a %d-pixel row chunk", path,
                            width);
    }

    // Created exclusively under a random name: a link planted beside the output is never followed.
    FILE *fp = mb_temp_fopen(path, tmp, sizeof tmp, err);
    if (!fp)
        return MB_ERR_OUTPUT;
    remove_on_exit guard{tmp};
    std::string failure;
    bool io_failed = false;
    int io_errno = 0;
    {
        checked_file proxy(fp);
        std::unique_ptr<ImageOutput> out = ImageOutput::create(ff.plugin);
        if (!out) {
            std::fclose(fp);
            return mb_error_set(err, MB_ERR_FAILED, "%s: no OpenImageIO writer for %s: %s", path,
                                ff.plugin, one_line(OIIO::geterror()).c_str());
        }
        ImageSpec spec(width, height, channels, stored);
        // Unassociated: RGB are stored as given, never divided by A (A is data, e.g.
        // smoothness). No colour-space attribute, so PNG gets no sRGB/gAMA/iCCP chunk.
        spec.attribute("oiio:UnassociatedAlpha", 1);
        if (description)
            spec.attribute("ImageDescription", description);
        if (names) {
            for (int c = 0; c < channels; ++c)
                spec.channelnames[c] = names[c];
            spec.alpha_channel = -1; // data channels, none of them alpha
        }
        if (!std::strcmp(ff.plugin, "openexr") || !std::strcmp(ff.plugin, "tiff")) {
            spec.attribute("compression", "zip");
            // These writers stamp the wall-clock time into a file they are not given a date
            // for, so two bakes of the same inputs would differ in bytes; given an empty date
            // they write none.
            spec.attribute("DateTime", "");
        }
        if (!std::strcmp(ff.plugin, "png")) { // zlib's level: time against size, same pixels
            spec.attribute("png:compressionLevel",
                           opts->png_compression >= 1 && opts->png_compression <= 9 ? opts->png_compression : 6);
            if (opts->png_unfiltered)
                spec.attribute("png:filter", 0x08); // libpng's PNG_FILTER_NONE
        }
        if (!out->set_ioproxy(&proxy) || !out->open(tmp, spec)) {
            failure = "cannot create: " + one_line(out->geterror());
        } else {
            for (int y0 = 0; y0 < height && failure.empty() && !proxy.failed; y0 += rows_per_call) {
                const int y1 = std::min(height, y0 + rows_per_call);
                for (int y = y0; y < y1; ++y)
                    rows(user, y, chunk.data() + (size_t)(y - y0) * row_values);
                bool ok;
                if (u8) {
                    for (int y = y0; y < y1; ++y)
                        quantize_u8_row(chunk.data() + (size_t)(y - y0) * row_values,
                                        chunk8.data() + (size_t)(y - y0) * row_values, width,
                                        channels, y, !opts->no_dither, opts->dither_seed);
                    ok = out->write_scanlines(y0, y1, 0, TypeDesc::UINT8, chunk8.data());
                } else {
                    if (clamp)
                        for (size_t i = 0, n = (size_t)(y1 - y0) * row_values; i < n; ++i) {
                            const float v = chunk[i];
                            chunk[i] = v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f;  // NaN -> 0
                        }
                    ok = out->write_scanlines(y0, y1, 0, TypeDesc::FLOAT, chunk.data());
                }
                if (!ok)
                    failure = "write failed: " + one_line(out->geterror());
            }
            if (!out->close() && failure.empty())
                failure = "write failed: " + one_line(out->geterror());
        }
        out.reset();
        io_failed = proxy.failed;
        io_errno = proxy.error_number;
    }
    errno = 0;
    if (std::fflush(fp) != 0 || std::ferror(fp)) {
        io_errno = io_errno ? io_errno : (errno ? errno : EIO);
        io_failed = true;
    }
    if (std::fclose(fp) != 0) {
        io_errno = io_errno ? io_errno : (errno ? errno : EIO);
        io_failed = true;
    }
    if (io_failed && failure.empty())
        failure = std::string("write failed: ") + std::strerror(io_errno ? io_errno : EIO);
    if (!failure.empty())
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: %s", path, failure.c_str());
    guard.armed = false;  // mb_commit_file removes the temporary itself on failure
    return mb_commit_file(tmp, path, err);
}

}  // namespace

extern "C" {

static void image_row(void *user, int y, float *row)
{
    const mb_image *im = (const mb_image *)user;
    size_t n = (size_t)im->width * (size_t)im->channels;
    std::memcpy(row, im->pixels + (size_t)y * n, n * sizeof(float));
}

mb_result mb_image_write_rows(const char *path, int width, int height, int channels,
                              mb_row_fn rows, void *user, const mb_image_write_options *opts,
                              mb_error *err)
{
    return write_rows(path, width, height, channels, nullptr, rows, user, opts, nullptr, err);
}

mb_result mb_image_write_named_rows(const char *path, int width, int height, int channels,
                                    const char *const *names, mb_row_fn rows, void *user,
                                    const mb_image_write_options *opts, mb_error *err)
{
    return write_rows(path, width, height, channels, names, rows, user, opts, nullptr, err);
}

mb_result mb_image_write(const char *path, const mb_image *image,
                         const mb_image_write_options *opts, mb_error *err)
{
    if (!image || !image->pixels)
        return mb_error_set(err, MB_ERR_USAGE, "%s: no pixels to write", path ? path : "image");
    return mb_image_write_rows(path, image->width, image->height, image->channels, image_row,
                               (void *)image, opts, err);
}

// Opens path with the unassociated-alpha config and checks it is a flat 2D image.
static mb_result open_input(const char *path, std::unique_ptr<ImageInput> *in, mb_error *err)
{
    if (!path || !*path)
        return mb_error_set(err, MB_ERR_INPUT, "image read: empty path");
    struct stat st;
    if (stat(path, &st) != 0)
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot read image: %s", path,
                            std::strerror(errno));
    if (S_ISDIR(st.st_mode))
        return mb_error_set(err, MB_ERR_INPUT, "%s: is a directory, not an image", path);
    ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    *in = ImageInput::open(path, &config);
    if (!*in)
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot read image: %s", path,
                            one_line(OIIO::geterror()).c_str());
    const ImageSpec &s = (*in)->spec();
    if (s.deep || s.depth > 1)
        return mb_error_set(err, MB_ERR_INPUT, "%s: deep or volume images are not supported", path);
    if (s.width <= 0 || s.height <= 0 || s.nchannels <= 0)
        return mb_error_set(err, MB_ERR_INPUT, "%s: empty image (%d x %d, %d channels)", path,
                            s.width, s.height, s.nchannels);
    return MB_OK;
}

mb_result mb_image_info(const char *path, int *width, int *height, int *channels, int *bits,
                        mb_error *err)
{
    std::unique_ptr<ImageInput> in;
    mb_result r = open_input(path, &in, err);
    if (r != MB_OK)
        return r;
    const ImageSpec &s = in->spec();
    *width = s.width;
    *height = s.height;
    *channels = s.nchannels;
    if (bits)
        *bits = s.format.is_floating_point() ? 0 : (int)s.format.size() * 8;
    in->close();
    return MB_OK;
}

mb_result mb_image_channel_names(const char *path, char (*names)[64], int max, int *count, mb_error *err)
{
    std::unique_ptr<ImageInput> in;
    mb_result r = open_input(path, &in, err);
    if (r != MB_OK)
        return r;
    const ImageSpec &s = in->spec();
    *count = s.nchannels < max ? s.nchannels : max;
    for (int c = 0; c < *count; ++c)
        std::snprintf(names[c], 64, "%s", s.channelnames[c].c_str());
    in->close();
    return MB_OK;
}

mb_result mb_image_read_channels(const char *path, int chbegin, int chend, mb_image *out,
                                 mb_error *err)
{
    *out = mb_image{};
    std::unique_ptr<ImageInput> in;
    mb_result r = open_input(path, &in, err);
    if (r != MB_OK)
        return r;
    const ImageSpec &s = in->spec();
    if (chend < 0)
        chend = s.nchannels;
    if (chbegin < 0 || chbegin >= chend || chend > s.nchannels)
        return mb_error_set(err, MB_ERR_INPUT, "%s: has %d channels, channels %d..%d requested",
                            path, s.nchannels, chbegin, chend - 1);
    const size_t nch = (size_t)(chend - chbegin);
    const size_t count = (size_t)s.width * (size_t)s.height;
    if (count > SIZE_MAX / sizeof(float) / nch)
        return mb_error_set(err, MB_ERR_INPUT, "%s: image too large (%d x %d)", path, s.width,
                            s.height);
    float *pixels = (float *)std::malloc(count * nch * sizeof(float));
    if (!pixels)
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for %d x %d x %zu floats", path,
                            s.width, s.height, nch);
    if (!in->read_image(0, 0, chbegin, chend, TypeDesc::FLOAT, pixels)) {
        std::free(pixels);
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot read pixels: %s", path,
                            one_line(in->geterror()).c_str());
    }
    in->close();
    out->width = s.width;
    out->height = s.height;
    out->channels = (int)nch;
    out->pixels = pixels;
    return MB_OK;
}

mb_result mb_image_read(const char *path, mb_image *out, mb_error *err)
{
    return mb_image_read_channels(path, 0, -1, out, err);
}

mb_result mb_image_compare(const mb_image *a, const mb_image *b, mb_image_channel_diff *diff,
                           mb_image *absdiff, mb_error *err)
{
    if (absdiff)
        *absdiff = mb_image{};
    if (!a || !b || !a->pixels || !b->pixels || !diff)
        return mb_error_set(err, MB_ERR_USAGE, "compare: no pixels");
    if (a->width != b->width || a->height != b->height)
        return mb_error_set(err, MB_ERR_INPUT, "sizes differ: %d x %d and %d x %d", a->width,
                            a->height, b->width, b->height);
    if (a->channels != b->channels)
        return mb_error_set(err, MB_ERR_INPUT, "channel counts differ: %d and %d", a->channels,
                            b->channels);
    ImageSpec spec(a->width, a->height, a->channels, TypeDesc::FLOAT);
    spec.alpha_channel = -1;  // every channel is data (the mask map's A is smoothness)
    const ImageBuf A(spec, (void *)a->pixels), B(spec, (void *)b->pixels);  // wrapped, no copy
    const ImageBufAlgo::PixelStats sa = ImageBufAlgo::computePixelStats(A, {}, 1);
    const ImageBufAlgo::PixelStats sb = ImageBufAlgo::computePixelStats(B, {}, 1);
    if ((int)sa.sum.size() != a->channels || (int)sb.sum.size() != a->channels)
        return mb_error_set(err, MB_ERR_FAILED, "compare: %s",
                            one_line(A.geterror() + B.geterror()).c_str());
    for (int c = 0; c < a->channels; ++c) {
        const ROI roi(0, a->width, 0, a->height, 0, 1, c, c + 1);
        // The thresholds only count failures, which we do not use; OIIO sets cr.error when any
        // value exceeds failthresh, so errors are read from the buffers instead.
        const ImageBufAlgo::CompareResults cr =
            ImageBufAlgo::compare(A, B, INFINITY, INFINITY, roi, 1);
        if (A.has_error() || B.has_error())
            return mb_error_set(err, MB_ERR_FAILED, "compare: %s",
                                one_line(A.geterror() + B.geterror()).c_str());
        mb_image_channel_diff &d = diff[c];
        d.rmse = cr.rms_error;
        d.max_abs = cr.maxerror;
        d.mean_abs = cr.meanerror;
        d.max_x = cr.maxx;
        d.max_y = cr.maxy;
        if (!std::isfinite(d.max_abs)) {
            // OIIO counts a one-sided NaN or Inf in max_abs only; it is an infinite error.
            d.rmse = d.mean_abs = INFINITY;
        }
        d.psnr = d.rmse > 0 ? 20.0 * std::log10(1.0 / d.rmse) : INFINITY;
        // Means over the finite values (PixelStats skips NaN and Inf).
        const double na = (double)sa.finitecount[c], nb = (double)sb.finitecount[c];
        d.bias = (na > 0 ? sa.sum[c] / na : 0.0) - (nb > 0 ? sb.sum[c] / nb : 0.0);
    }
    if (!absdiff)
        return MB_OK;
    const size_t count = (size_t)a->width * (size_t)a->height * (size_t)a->channels;
    float *pixels = (float *)std::malloc(count * sizeof(float));
    if (!pixels)
        return mb_error_set(err, MB_ERR_NOMEM, "compare: out of memory for a %d x %d difference",
                            a->width, a->height);
    ImageBuf D(spec, pixels);
    if (!ImageBufAlgo::absdiff(D, A, B, {}, 1)) {
        std::free(pixels);
        return mb_error_set(err, MB_ERR_FAILED, "compare: %s", one_line(D.geterror()).c_str());
    }
    // absdiff gives NaN for Inf - Inf and NaN - NaN; apply compare's rule instead.
    for (size_t i = 0; i < count; ++i)
        if (!std::isfinite(pixels[i])) {
            const float va = a->pixels[i], vb = b->pixels[i];
            const bool same = std::isnan(va) == std::isnan(vb) && std::isinf(va) == std::isinf(vb);
            pixels[i] = same ? 0.0f : INFINITY;
        }
    *absdiff = mb_image{a->width, a->height, a->channels, pixels};
    return MB_OK;
}

mb_result mb_image_resize(const mb_image *src, int width, int height, mb_image *dst, mb_error *err)
{
    return mb_image_resample(src, width, height, MB_RESAMPLE_DEFAULT, dst, err);
}

}  // extern "C"

namespace {

// Resamples in (every channel data, no alpha weighting) into a new float dst.
mb_result resample_buf(const ImageBuf &in, int width, int height, mb_resample filter,
                       mb_image *dst, mb_error *err)
{
    *dst = mb_image{};
    const int channels = in.spec().nchannels;
    if (width <= 0 || height <= 0)
        return mb_error_set(err, MB_ERR_USAGE, "resize: invalid size %d x %d", width, height);
    const size_t count = (size_t)width * (size_t)height * (size_t)channels;
    float *pixels = (float *)std::malloc(count * sizeof(float));
    if (!pixels)
        return mb_error_set(err, MB_ERR_NOMEM, "resize: out of memory for %d x %d", width, height);
    ImageSpec dspec(width, height, channels, TypeDesc::FLOAT);
    dspec.alpha_channel = -1;
    ImageBuf outbuf(dspec, pixels);
    const int sw = in.spec().width, sh = in.spec().height;
    const bool shrinking = width < sw || height < sh;
    const char *name = filter == MB_RESAMPLE_BOX     ? "box"
                       : filter == MB_RESAMPLE_SHARP ? (shrinking ? "lanczos3" : "box")
                                                     : "";
    // OIIO 2.4 evaluates the filter in 2D: lanczos3 at 16:1 takes 96 x 96 taps per pixel (4 s
    // for one 4096^2 channel). A box step to twice the size first keeps it to 12 x 12 taps;
    // the result is within 0.001 RMSE of the direct filter on a baked AO map.
    ImageBuf halfway;
    const ImageBuf *from = &in;
    if (filter == MB_RESAMPLE_SHARP && sw > 4 * width && sh > 4 * height) {
        ImageSpec hspec(2 * width, 2 * height, channels, TypeDesc::FLOAT);
        hspec.alpha_channel = -1;
        halfway.reset(hspec);
        if (!ImageBufAlgo::resize(halfway, in, "box")) {
            std::free(pixels);
            return mb_error_set(err, MB_ERR_FAILED, "resize to %d x %d failed: %s", 2 * width,
                                2 * height, one_line(halfway.geterror()).c_str());
        }
        from = &halfway;
    }
    if (!ImageBufAlgo::resize(outbuf, *from, name)) {
        std::free(pixels);
        return mb_error_set(err, MB_ERR_FAILED, "resize to %d x %d failed: %s", width, height,
                            one_line(outbuf.geterror()).c_str());
    }
    *dst = mb_image{width, height, channels, pixels};
    return MB_OK;
}

// Wraps an mb_image (no copy); every channel is data, except a canvas's A.
ImageBuf wrap_image(const mb_image *im, bool canvas = false)
{
    ImageSpec spec(im->width, im->height, im->channels, TypeDesc::FLOAT);
    spec.alpha_channel = canvas ? 3 : -1;
    return ImageBuf(spec, (void *)im->pixels);
}

bool valid_canvas(const mb_image *canvas)
{
    return canvas && canvas->pixels && canvas->channels == 4 && canvas->width > 0 &&
           canvas->height > 0;
}

bool valid_picture(const mb_image *im)
{
    return im && im->pixels && im->channels > 0 && im->width > 0 && im->height > 0;
}

// Pastes an RGBA picture at (x, y) of the canvas (clipped by paste itself).
mb_result paste_rgba(mb_image *canvas, int x, int y, const ImageBuf &rgba, mb_error *err)
{
    ImageBuf dst = wrap_image(canvas, true);
    if (!ImageBufAlgo::paste(dst, x, y, 0, 0, rgba))
        return mb_error_set(err, MB_ERR_FAILED, "preview: paste failed: %s",
                            one_line(dst.geterror() + rgba.geterror()).c_str());
    return MB_OK;
}

// The name render_text searches for under /usr/share/fonts (Debian: fonts-dejavu-core).
const char kFont[] = "DejaVuSans";

void canvas_row(void *user, int y, float *row)
{
    const mb_image *c = (const mb_image *)user;
    const float *src = c->pixels + (size_t)y * (size_t)c->width * 4;
    for (int x = 0; x < c->width; ++x)
        for (int k = 0; k < 3; ++k)
            row[(size_t)x * 3 + k] = src[(size_t)x * 4 + k];
}

// Column (or row) of a UV coordinate on a side of n pixels: u = 1 is the last one. Far-off
// values are limited so the integer conversion stays defined (the line is clipped anyway).
int uv_pixel(float u, int n)
{
    double p = std::floor((double)u * n);
    if (p == n)
        p = n - 1;
    if (!(p > -4.0 * n - 4))
        p = -4.0 * n - 4;  // also NaN
    if (p > 5.0 * n + 4)
        p = 5.0 * n + 4;
    return (int)p;
}

}  // namespace

extern "C" {

mb_result mb_image_resample(const mb_image *src, int width, int height, mb_resample filter,
                            mb_image *dst, mb_error *err)
{
    *dst = mb_image{};
    if (!valid_picture(src))
        return mb_error_set(err, MB_ERR_USAGE, "resize: invalid image");
    return resample_buf(wrap_image(src), width, height, filter, dst, err);
}

mb_result mb_image_read_fit(const char *path, int width, int height, mb_resample filter,
                            mb_image *out, mb_error *err)
{
    *out = mb_image{};
    std::unique_ptr<ImageInput> in;
    mb_result r = open_input(path, &in, err);
    if (r != MB_OK)
        return r;
    const ImageSpec &s = in->spec();
    // One stored type for every channel (EXR may mix half and float: take the widest).
    TypeDesc type = s.format;
    for (const TypeDesc &t : s.channelformats)
        if (t.size() > type.size())
            type = t;
    ImageSpec native(s.width, s.height, s.nchannels, type);
    native.alpha_channel = -1;
    ImageBuf full;
    try {
        full.reset(native, InitializePixels::No);
    } catch (const std::bad_alloc &) {
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for %d x %d pixels", path,
                            s.width, s.height);
    }
    if (!full.localpixels())
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for %d x %d pixels", path,
                            s.width, s.height);
    if (!in->read_image(0, 0, 0, s.nchannels, type, full.localpixels()))
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot read pixels: %s", path,
                            one_line(in->geterror()).c_str());
    in->close();
    mb_error resize_err = {};
    r = resample_buf(full, width, height, filter, out, &resize_err);
    if (r != MB_OK)
        return mb_error_set(err, r, "%s: %s", path, resize_err.message);
    return MB_OK;
}

mb_result mb_canvas_create(mb_image *canvas, int width, int height, const float rgb[3],
                           mb_error *err)
{
    *canvas = mb_image{};
    if (width <= 0 || height <= 0)
        return mb_error_set(err, MB_ERR_USAGE, "preview: invalid sheet size %d x %d", width, height);
    const size_t count = (size_t)width * (size_t)height * 4;
    float *pixels = (float *)std::malloc(count * sizeof(float));
    if (!pixels)
        return mb_error_set(err, MB_ERR_NOMEM, "preview: out of memory for a %d x %d sheet", width,
                            height);
    *canvas = mb_image{width, height, 4, pixels};
    ImageBuf buf = wrap_image(canvas, true);
    const float fill[4] = {rgb[0], rgb[1], rgb[2], 1.0f};
    if (!ImageBufAlgo::fill(buf, fill)) {
        mb_image_free(canvas);
        return mb_error_set(err, MB_ERR_FAILED, "preview: %s", one_line(buf.geterror()).c_str());
    }
    return MB_OK;
}

mb_result mb_canvas_paste(mb_image *canvas, int x, int y, const mb_image *src, int channel,
                          float gain, mb_error *err)
{
    if (!valid_canvas(canvas) || !valid_picture(src) || channel >= src->channels)
        return mb_error_set(err, MB_ERR_USAGE, "preview: invalid paste");
    const int last = src->channels - 1;
    const int order[4] = {channel >= 0 ? channel : 0, channel >= 0 ? channel : std::min(1, last),
                          channel >= 0 ? channel : std::min(2, last), -1};
    const float values[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    ImageBuf rgba;
    if (!ImageBufAlgo::channels(rgba, wrap_image(src), 4, order, values) ||
        !ImageBufAlgo::mul(rgba, rgba, {gain, gain, gain, 1.0f}) ||
        !ImageBufAlgo::clamp(rgba, rgba, 0.0f, 1.0f))
        return mb_error_set(err, MB_ERR_FAILED, "preview: %s", one_line(rgba.geterror()).c_str());
    return paste_rgba(canvas, x, y, rgba, err);
}

mb_result mb_canvas_heat(mb_image *canvas, int x, int y, const mb_image *src, float value_max,
                         const char *map, mb_error *err)
{
    if (!valid_canvas(canvas) || !valid_picture(src) || !(value_max > 0.0f) || !map)
        return mb_error_set(err, MB_ERR_USAGE, "preview: invalid heat map");
    ImageBuf scaled, colours, rgba;
    const int order[4] = {0, 1, 2, -1};
    const float values[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    if (!ImageBufAlgo::mul(scaled, wrap_image(src), 1.0f / value_max) ||
        !ImageBufAlgo::clamp(scaled, scaled, 0.0f, 1.0f) ||
        !ImageBufAlgo::color_map(colours, scaled, 0, map) ||
        !ImageBufAlgo::channels(rgba, colours, 4, order, values))
        return mb_error_set(err, MB_ERR_FAILED, "preview: heat map '%s': %s", map,
                            one_line(scaled.geterror() + colours.geterror() + rgba.geterror()).c_str());
    return paste_rgba(canvas, x, y, rgba, err);
}

mb_result mb_canvas_mark(mb_image *canvas, int x, int y, const mb_image *mask, const float rgb[3],
                         mb_error *err)
{
    if (!valid_canvas(canvas) || !valid_picture(mask))
        return mb_error_set(err, MB_ERR_USAGE, "preview: invalid mark");
    // Alpha is 1 where the mask is above 0 (any positive value times 1e30 clamps to 1), else 0;
    // over() takes associated colour, so the overlay is (rgb * alpha, alpha).
    ImageBuf overlay, under, marked;
    const int order[4] = {0, 0, 0, 0};
    const ROI region(x, x + mask->width, y, y + mask->height, 0, 1, 0, 4);
    bool ok = ImageBufAlgo::channels(overlay, wrap_image(mask), 4, order) &&
              ImageBufAlgo::mul(overlay, overlay, 1e30f) && ImageBufAlgo::clamp(overlay, overlay, 0.0f, 1.0f) &&
              ImageBufAlgo::mul(overlay, overlay, {rgb[0], rgb[1], rgb[2], 1.0f});
    if (ok) {
        // Both at the origin (cut moves its result there), so paste_rgba puts it back at (x, y).
        overlay.specmod().alpha_channel = 3;
        ok = ImageBufAlgo::cut(under, wrap_image(canvas, true), region) &&
             ImageBufAlgo::over(marked, overlay, under);
    }
    if (!ok)
        return mb_error_set(err, MB_ERR_FAILED, "preview: %s",
                            one_line(overlay.geterror() + under.geterror() + marked.geterror()).c_str());
    return paste_rgba(canvas, x, y, marked, err);
}

mb_result mb_canvas_lines(mb_image *canvas, int x, int y, int width, int height,
                          const float *segments, size_t segment_count, const float rgba[4],
                          mb_error *err)
{
    if (!valid_canvas(canvas) || width <= 0 || height <= 0 || (segment_count && !segments))
        return mb_error_set(err, MB_ERR_USAGE, "preview: invalid lines");
    ImageBuf dst = wrap_image(canvas, true);
    const ROI clip(x, x + width, y, y + height, 0, 1, 0, 4);
    // render_line composites "over" with associated colour.
    const float colour[4] = {rgba[0] * rgba[3], rgba[1] * rgba[3], rgba[2] * rgba[3], rgba[3]};
    for (size_t i = 0; i < segment_count; ++i) {
        const float *s = segments + 4 * i;
        // One thread: a segment is a few pixels, far less than a thread hand-off costs.
        if (!ImageBufAlgo::render_line(dst, x + uv_pixel(s[0], width), y + uv_pixel(s[1], height),
                                       x + uv_pixel(s[2], width), y + uv_pixel(s[3], height),
                                       colour, false, clip, 1))
            return mb_error_set(err, MB_ERR_FAILED, "preview: %s", one_line(dst.geterror()).c_str());
    }
    return MB_OK;
}

mb_result mb_canvas_text(mb_image *canvas, int x, int baseline, int size, const char *text,
                         const float rgb[3], int clip_x, int clip_y, int clip_w, int clip_h,
                         mb_error *err)
{
    if (!valid_canvas(canvas) || !text || size <= 0)
        return mb_error_set(err, MB_ERR_USAGE, "preview: invalid text");
    if (!*text || clip_w <= 0 || clip_h <= 0)
        return MB_OK;
    // render_text ignores its ROI beyond the channels (OIIO 2.4), so the text is drawn into a
    // copy of the clip rectangle, whose edges cut it, and pasted back.
    const float colour[4] = {rgb[0], rgb[1], rgb[2], 1.0f};
    const ROI clip(clip_x, clip_x + clip_w, clip_y, clip_y + clip_h, 0, 1, 0, 4);
    // Text wider than the clip rectangle is set smaller (down to 8 px) before it is cut.
    // The first guess scales by width; hinting makes widths not quite linear, so step down.
    ROI extent = ImageBufAlgo::text_size(text, size, kFont);
    if (extent.defined() && extent.width() > clip_w - 2 && size > 8) {
        size = std::max(8, (int)std::floor((double)size * (clip_w - 2) / extent.width()));
        while (size > 8 && (extent = ImageBufAlgo::text_size(text, size, kFont)).defined() &&
               extent.xend > clip_w - 2)
            --size;
    }
    ImageBuf band;
    if (!ImageBufAlgo::cut(band, wrap_image(canvas, true), clip))
        return mb_error_set(err, MB_ERR_FAILED, "preview: %s", one_line(band.geterror()).c_str());
    if (!ImageBufAlgo::render_text(band, x - clip_x, baseline - clip_y, text, size, kFont, colour))
        return mb_error_set(err, MB_ERR_FAILED,
                            "preview: cannot draw text with the font %s (Debian package "
                            "fonts-dejavu-core): %s",
                            kFont, one_line(band.geterror()).c_str());
    return paste_rgba(canvas, std::max(clip_x, 0), std::max(clip_y, 0), band, err);
}

mb_result mb_canvas_write(const char *path, const mb_image *canvas, mb_error *err)
{
    if (!valid_canvas(canvas))
        return mb_error_set(err, MB_ERR_USAGE, "%s: no sheet to write", path ? path : "preview");
    const mb_image_write_options wo = {MB_FORMAT_DEFAULT, 1, 0, 0, 0};
    return write_rows(path, canvas->width, canvas->height, 3, nullptr, canvas_row, (void *)canvas, &wo,
                      kPreviewSheetDescription, err);
}

int mb_image_is_preview_sheet(const char *path)
{
    std::unique_ptr<ImageInput> in;
    if (open_input(path, &in, nullptr) != MB_OK)
        return 0;
    const bool ours = in->spec().get_string_attribute("ImageDescription") == kPreviewSheetDescription;
    in->close();
    return ours ? 1 : 0;
}

}  // extern "C"

// ---------------------------------------------------------------- texture lookups
//
// One OIIO::TextureSystem per mb_texture_system, with a private ImageCache (create(false)), so
// nothing is shared with another bake. Untiled images are MIP-mapped in memory ("automip");
// lookups take the texels as squares (InterpClosest: the box filter's reading of an image)
// and filter over the footprint anisotropically between MIP levels. sRGB images, normal maps
// and images embedded in the mesh file go through SourceInput, which decodes sRGB to linear
// float before the cache MIP-maps them, so a colour averages in linear light, as a renderer's
// sRGB texture does, and makes a normal map's texels unit vectors again in float.

namespace {

// Cache names of images SourceInput serves: an sRGB file ("maskbake-srgb:PATH"), a normal map
// ("maskbake-unit:PATH"), and an image embedded in the mesh file
// ("maskbake-mem:ADDRESS:SIZE:DECODE:.EXT", the encoded bytes the mesh holds). The cache keys
// files by name, so one image read both as colour and as data is two entries.
const char kSrgbPrefix[] = "maskbake-srgb:";
const char kUnitPrefix[] = "maskbake-unit:";
const char kMemoryPrefix[] = "maskbake-mem:";

// How SourceInput decodes an image's texels.
enum Decode { kAsStored = 0, kSrgb = 1, kUnitVectors = 2 };

float srgb_to_linear(float c)
{
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

// Where an image's encoded bytes are: a file, or memory (with the extension naming its format).
struct ImageSource {
    std::string path;
    const unsigned char *bytes = nullptr;
    size_t size = 0;
    std::string ext;
    Decode decode = kAsStored;
};

// The cache name of a source (a plain file read as data keeps its own path).
std::string source_name(const ImageSource &src)
{
    if (src.bytes) {
        char name[128];
        std::snprintf(name, sizeof name, "%s%p:%zu:%d:%s", kMemoryPrefix, (const void *)src.bytes, src.size,
                      (int)src.decode, src.ext.c_str());
        return name;
    }
    return src.decode == kSrgb ? kSrgbPrefix + src.path : src.decode == kUnitVectors ? kUnitPrefix + src.path : src.path;
}

// The source a SourceInput cache name stands for; false when name is none of them.
bool parse_source_name(const std::string &name, ImageSource &src)
{
    for (const auto &p : {std::make_pair(kSrgbPrefix, kSrgb), std::make_pair(kUnitPrefix, kUnitVectors)})
        if (!name.compare(0, std::strlen(p.first), p.first)) {
            src.path = name.substr(std::strlen(p.first));
            src.decode = p.second;
            return true;
        }
    void *address = nullptr;
    int decode = 0, used = 0;
    if (std::sscanf(name.c_str(), "maskbake-mem:%p:%zu:%d:%n", &address, &src.size, &decode, &used) != 3 || !used ||
        decode < kAsStored || decode > kUnitVectors)
        return false;
    src.bytes = static_cast<const unsigned char *>(address);
    src.decode = Decode(decode);
    src.ext = name.substr((size_t)used);
    return true;
}

// Opens src for reading with unassociated alpha (mem holds the reader of bytes in memory and
// must outlive the input); NULL with why set on failure.
std::unique_ptr<ImageInput> open_source(const ImageSource &src, Filesystem::IOMemReader *mem, std::string &why)
{
    ImageSpec config, spec;
    config.attribute("oiio:UnassociatedAlpha", 1);
    if (!src.bytes) {
        auto in = ImageInput::open(src.path, &config);
        if (!in)
            why = one_line(OIIO::geterror());
        return in;
    }
    void *proxy = mem;
    config.attribute("oiio:ioproxy", TypeDesc::PTR, &proxy);
    auto in = ImageInput::create("embedded" + src.ext, false, nullptr, mem);
    if (!in || !in->open("embedded" + src.ext, spec, config)) {
        why = one_line(in ? in->geterror() : OIIO::geterror());
        return nullptr;
    }
    return in;
}

// An ImageInput for the cache of an image that OIIO's own readers cannot hand it as it is: an
// sRGB image, decoded to linear float (colour channels; alpha as stored) so that the cache
// MIP-maps linear light; a normal map, each texel's RGB made a unit vector again (v = 2c - 1
// normalised, stored v * 0.5 + 0.5 in float), so that the MIP levels average unit vectors; and
// an image embedded in the mesh file, read from its bytes. It reads the whole image on open and
// serves scanlines of its one level.
class SourceInput final : public ImageInput {
public:
    const char *format_name(void) const override { return "maskbake-source"; }
    bool open(const std::string &name, ImageSpec &newspec) override
    {
        ImageSource src;
        if (!parse_source_name(name, src)) {
            errorfmt("{}: not an image source of maskbake", name);
            return false;
        }
        Filesystem::IOMemReader mem(src.bytes, src.size);
        std::string why;
        auto in = open_source(src, &mem, why);
        if (!in) {
            errorfmt("{}", why);
            return false;
        }
        const ImageSpec &s = in->spec();
        pixels_.resize((size_t)s.width * (size_t)s.height * (size_t)s.nchannels);
        if (!in->read_image(0, 0, 0, s.nchannels, TypeDesc::FLOAT, pixels_.data())) {
            errorfmt("{}", one_line(in->geterror()));
            return false;
        }
        const int colour = s.nchannels >= 4 || s.nchannels == 2 ? s.nchannels - 1 : s.nchannels;
        for (size_t i = 0; src.decode == kSrgb && i < pixels_.size(); ++i)
            if ((int)(i % (size_t)s.nchannels) < colour)
                pixels_[i] = srgb_to_linear(pixels_[i]);
        for (size_t i = 0; src.decode == kUnitVectors && s.nchannels >= 3 && i < pixels_.size(); i += s.nchannels) {
            double v[3], len2 = 0;
            for (int c = 0; c < 3; ++c)
                v[c] = 2.0 * pixels_[i + c] - 1.0, len2 += v[c] * v[c];
            for (int c = 0; c < 3 && len2 > 0; ++c)
                pixels_[i + c] = float(v[c] / std::sqrt(len2) * 0.5 + 0.5);
        }
        m_spec = ImageSpec(s.width, s.height, s.nchannels, TypeDesc::FLOAT);
        m_spec.channelnames = s.channelnames;
        m_spec.alpha_channel = s.alpha_channel;
        newspec = m_spec;
        return true;
    }
    bool read_native_scanline(int subimage, int miplevel, int y, int z, void *data) override
    {
        if (subimage || miplevel || z || y < 0 || y >= m_spec.height)
            return false;
        const size_t row = (size_t)m_spec.width * (size_t)m_spec.nchannels;
        std::memcpy(data, pixels_.data() + (size_t)y * row, row * sizeof(float));
        return true;
    }
    bool close() override
    {
        std::vector<float>().swap(pixels_);
        return true;
    }

private:
    std::vector<float> pixels_;
};

ImageInput *create_source_input() { return new SourceInput; }

TextureOpt::Wrap texture_wrap(mb_texture_wrap w)
{
    return w == MB_WRAP_CLAMP ? TextureOpt::WrapClamp : w == MB_WRAP_MIRROR ? TextureOpt::WrapMirror
                                                                            : TextureOpt::WrapPeriodic;
}

}  // namespace

struct mb_texture_system {
    TextureSystem *ts = nullptr;
    /* The texture system goes with its owner, also when mb_texture_system_create fails after
     * creating it (a texture that cannot be read). Its private image cache is not torn down:
     * with OpenImageIO 2.4 a texture system created after a torn-down private cache fails an
     * assertion in its first lookup (texturesys.cpp:2134, sample_closest), so about 25 KB of
     * the cache stay allocated a bake (scripts/lsan.supp). */
    ~mb_texture_system()
    {
        if (ts)
            TextureSystem::destroy(ts);
    }
    struct File {
        TextureSystem::TextureHandle *linear = nullptr, *srgb = nullptr, *unit = nullptr;
        int channels = 0, width = 0, height = 0; // from the header
    };
    std::vector<File> files;
};

namespace {

// The handle of f that ref reads (as stored, sRGB-decoded, or as unit vectors).
TextureSystem::TextureHandle *&handle(mb_texture_system::File &f, const mb_texture_ref &ref)
{
    return ref.srgb ? f.srgb : ref.unit_vectors ? f.unit : f.linear;
}

}  // namespace

extern "C" {

void mb_texture_system_free(mb_texture_system *ts)
{
    delete ts;
}

mb_result mb_texture_system_create(const mb_mesh *mesh, mb_texture_system **out, mb_error *err)
{
    *out = nullptr;
    std::unique_ptr<mb_texture_system> sys(new (std::nothrow) mb_texture_system);
    if (!sys)
        return mb_error_set(err, MB_ERR_NOMEM, "textures: out of memory");
    try {
        sys->files.resize(mesh->texture_file_count);
        sys->ts = TextureSystem::create(false);
        if (!sys->ts)
            return mb_error_set(err, MB_ERR_FAILED, "textures: cannot create OpenImageIO's texture system");
        sys->ts->attribute("automip", 1);
        sys->ts->attribute("max_memory_MB", float(MB_TEXTURE_CACHE_MB));
        sys->ts->attribute("accept_untiled", 1);
        sys->ts->attribute("unassociatedalpha", 1);
        for (size_t m = 0; m < mesh->material_count; ++m) {
            const mb_material &mat = mesh->materials[m];
            const struct {
                const mb_texture_ref *ref;
                const char *role;
            } uses[] = {{&mat.base_color_texture, "base colour"},
                        {&mat.roughness_texture, "roughness"},
                        {&mat.metallic_texture, "metallic"},
                        {&mat.normal_texture, "normal"},
                        {&mat.occlusion_texture, "occlusion"}};
            for (const auto &u : uses) {
                if (!u.ref->file)
                    continue;
                const char *path = mesh->texture_files[u.ref->file - 1];
                mb_texture_system::File &f = sys->files[(size_t)u.ref->file - 1];
                ImageSource src;
                src.path = path;
                src.decode = u.ref->srgb ? kSrgb : u.ref->unit_vectors ? kUnitVectors : kAsStored;
                if (mesh->texture_file_bytes && mesh->texture_file_bytes[u.ref->file - 1]) {
                    src.bytes = mesh->texture_file_bytes[u.ref->file - 1];
                    src.size = mesh->texture_file_sizes[u.ref->file - 1];
                    const char *dot = std::strrchr(path, '.');
                    src.ext = dot ? dot : "";
                }
                if (!f.channels) {
                    Filesystem::IOMemReader mem(src.bytes, src.size);
                    std::string why;
                    mb_error opened;
                    std::unique_ptr<ImageInput> in;
                    if (src.bytes ? !(in = open_source(src, &mem, why)) : open_input(path, &in, &opened) != MB_OK)
                        return mb_error_set(err, MB_ERR_INPUT, "%s (the %s texture of material '%s')",
                                            src.bytes ? (path + (": cannot read image: " + why)).c_str() : opened.message,
                                            u.role, mat.name);
                    f.channels = in->spec().nchannels;
                    f.width = in->spec().width;
                    f.height = in->spec().height;
                }
                if (u.ref->channel >= f.channels)
                    return mb_error_set(err, MB_ERR_INPUT, "%s (the %s texture of material '%s'): has %d channel%s, "
                                        "channel %d is read", path, u.role, mat.name, f.channels,
                                        f.channels == 1 ? "" : "s", u.ref->channel + 1);
                TextureSystem::TextureHandle *&h = handle(f, *u.ref);
                if (h)
                    continue;
                const std::string name = source_name(src);
                if (src.decode != kAsStored || src.bytes)
                    sys->ts->imagecache()->add_file(ustring(name), create_source_input);
                h = sys->ts->get_texture_handle(ustring(name));
                if (!h)
                    return mb_error_set(err, MB_ERR_INPUT, "%s (the %s texture of material '%s'): cannot open: %s", path,
                                        u.role, mat.name, one_line(sys->ts->geterror()).c_str());
            }
        }
    } catch (const std::bad_alloc &) {
        return mb_error_set(err, MB_ERR_NOMEM, "textures: out of memory");
    }
    *out = sys.release();
    return MB_OK;
}

int mb_texture_system_image_size(const mb_texture_system *ts, int file, int *width, int *height, int *channels)
{
    const bool known = ts && file >= 1 && (size_t)file <= ts->files.size() && ts->files[(size_t)file - 1].channels;
    const mb_texture_system::File none, &f = known ? ts->files[(size_t)file - 1] : none;
    *width = f.width, *height = f.height, *channels = f.channels;
    return known ? 1 : 0;
}

int mb_texture_lookup(const mb_texture_system *ts, const mb_texture_ref *ref, float s, float t, float dsdx,
                      float dtdx, float dsdy, float dtdy, int n, float *out)
{
    const mb_texture_system::File &f = ts->files[(size_t)ref->file - 1];
    TextureOpt opt;
    opt.swrap = texture_wrap(ref->wrap_s);
    opt.twrap = texture_wrap(ref->wrap_t);
    opt.interpmode = TextureOpt::InterpClosest;
    opt.mipmode = TextureOpt::MipModeAniso;
    opt.firstchannel = ref->channel;
    const int read = ref->channel + n > f.channels ? f.channels - ref->channel : n;
    TextureSystem *sys = ts->ts;
    bool ok = false;
    try {
        ok = sys->texture(handle(const_cast<mb_texture_system::File &>(f), *ref), sys->get_perthread_info(), opt, s, t,
                          dsdx, dtdx, dsdy, dtdy, read, out);
    } catch (...) {
        // The first lookup decodes the image: out of memory there (std::bad_alloc from the
        // reader) is a failed lookup the caller reports, not an exception through C frames.
        ok = false;
    }
    if (!ok) {
        (void)sys->geterror(); // cleared: the caller reports the failure
        std::fill(out, out + n, 0.0f);
        return 0;
    }
    for (int c = read; c < n; ++c)
        out[c] = out[read - 1];
    return 1;
}

}  // extern "C"

// The module's one exported symbol (pack/image_module.map keeps every other one local, so the
// names above never meet the library's forwarders of the same names in pack/image_module.c).
extern "C" const mb_oiio_table *mb_oiio_module_table(void)
{
    static const mb_oiio_table table = {
        MB_OIIO_MODULE_ABI,
        (uint32_t)sizeof(mb_oiio_table),
        mb_image_write_rows,
        mb_image_write_named_rows,
        mb_image_write,
        mb_image_read,
        mb_image_read_channels,
        mb_image_info,
        mb_image_channel_names,
        mb_image_resize,
        mb_image_resample,
        mb_image_read_fit,
        mb_image_compare,
        mb_image_is_preview_sheet,
        mb_canvas_create,
        mb_canvas_paste,
        mb_canvas_heat,
        mb_canvas_mark,
        mb_canvas_lines,
        mb_canvas_text,
        mb_canvas_write,
        mb_texture_system_create,
        mb_texture_system_free,
        mb_texture_lookup,
        mb_texture_system_image_size,
    };
    return &table;
}
