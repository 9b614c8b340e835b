// mesh_openmesh.cpp - the only file that includes OpenMesh: OBJ, PLY, OFF and STL in and out.
//
// Reading goes through OpenMesh's readers with our own importer (a subclass of ImporterT) so that
// the facts the stock importer loses are kept and counted:
// - polygons are fan-triangulated here, one add_face per triangle, so each triangle knows which
//   polygon corners it came from (a TriMesh's own add_face of a polygon returns an invalid handle,
//   which the stock importer mistakes for a non-manifold face and adds a second time);
// - a triangle OpenMesh refuses (non-manifold) is re-added with duplicated vertices and counted;
// - per-corner UVs are recorded per triangle as the reader hands them over, instead of through
//   halfedge texcoords (saves 8 bytes per halfedge and survives the cases above);
// - vertex handles from the file are range-checked before any attribute write (the stock importer
//   writes out of bounds for "f 9 1 2" with normals in a 3-vertex OBJ).
// The triangle list we record is the output index buffer; the TriMesh supplies vertex attributes.
// Every file is first walked by mesh_precheck.c, which refuses what OpenMesh's readers would
// crash on, loop on or misread; what reaches OpenMesh here is known to be well-formed.
#include "mesh/mesh_openmesh.h"
#include "mesh/mesh_format.h"
#include "mesh/mesh_precheck.h"

// OpenMesh's VectorT default constructor leaves its storage uninitialised on purpose, and GCC 12
// reports every property push_back(T()) it inlines here. The importer below never reads an
// attribute it did not write (see Importer::was_set), so the warning is noise for this file.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/ImporterT.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <limits>
#include <mutex>
#include <new>
#include <string>
#include <vector>

namespace {

struct Traits : public OpenMesh::DefaultTraits {
    // No stored prev-halfedge: the mesh only lives through import (and export), where OpenMesh
    // finds it by walking the face; saves 4 bytes per halfedge (48 MB at 4M triangles).
    HalfedgeAttributes(0);
    typedef OpenMesh::Vec3d Point;
    typedef OpenMesh::Vec3f Normal;
    typedef OpenMesh::Vec4f Color;
    typedef OpenMesh::Vec2f TexCoord2D;
};
typedef OpenMesh::TriMesh_ArrayKernelT<Traits> Mesh;
typedef OpenMesh::VertexHandle VH;
typedef OpenMesh::FaceHandle FH;

// A malloc-backed growable array: its storage can be handed to an mb_mesh (freed with free())
// without a copy, which keeps the 4M-triangle index buffer from existing twice.
template <typename T> struct Buffer {
    T *data = nullptr;
    size_t size = 0, capacity = 0;
    Buffer() = default;
    Buffer(const Buffer &) = delete;
    Buffer &operator=(const Buffer &) = delete;
    ~Buffer() { std::free(data); }
    void reserve(size_t n)
    {
        if (n <= capacity)
            return;
        if (n > std::numeric_limits<size_t>::max() / sizeof(T))
            throw std::bad_alloc();
        T *p = static_cast<T *>(std::realloc(data, n * sizeof(T)));
        if (!p)
            throw std::bad_alloc();
        data = p;
        capacity = n;
    }
    void push(T v)
    {
        if (size == capacity)
            reserve(capacity < 16 ? 16 : capacity * 2);
        data[size++] = v;
    }
    void resize(size_t n, T fill)
    {
        reserve(n);
        for (size_t i = size; i < n; ++i)
            data[i] = fill;
        size = n;
    }
    T *release()
    {
        T *p = data;
        data = nullptr;
        size = capacity = 0;
        return p;
    }
};

// OpenMesh's log streams are process-wide; a load must not print "complex edge" noise, and
// concurrent loads must not re-enable each other's output half-way. Some readers also write to
// std::cerr directly (the OFF reader's colour parser), so while any load or save runs the C++
// standard streams point at a buffer that drops everything (C stdio is not affected). The first
// quiet section saves the state and the last one restores it.
class QuietOpenMesh {
public:
    QuietOpenMesh()
    {
        std::lock_guard<std::mutex> lock(state().mutex);
        State &st = state();
        if (st.depth++ == 0) {
            st.enabled[0] = omerr().is_enabled();
            st.enabled[1] = omlog().is_enabled();
            st.enabled[2] = omout().is_enabled();
            omerr().disable();
            omlog().disable();
            omout().disable();
            st.cerr_buf = std::cerr.rdbuf(&st.sink);
            st.cout_buf = std::cout.rdbuf(&st.sink);
        }
    }
    ~QuietOpenMesh()
    {
        std::lock_guard<std::mutex> lock(state().mutex);
        State &st = state();
        if (--st.depth == 0) {
            std::cerr.rdbuf(st.cerr_buf);
            std::cout.rdbuf(st.cout_buf);
            if (st.enabled[0]) omerr().enable();
            if (st.enabled[1]) omlog().enable();
            if (st.enabled[2]) omout().enable();
        }
    }
    QuietOpenMesh(const QuietOpenMesh &) = delete;
    QuietOpenMesh &operator=(const QuietOpenMesh &) = delete;

private:
    struct Sink : public std::streambuf {
        int_type overflow(int_type c) override { return traits_type::not_eof(c); }
        std::streamsize xsputn(const char *, std::streamsize n) override { return n; }
    };
    struct State {
        std::mutex mutex;
        int depth = 0;
        bool enabled[3] = {true, true, true};
        std::streambuf *cerr_buf = nullptr, *cout_buf = nullptr;
        Sink sink;
    };
    static State &state()
    {
        static State s;
        return s;
    }
};

// The importer OpenMesh's readers talk to: see the file comment for what it changes. Counters
// are public because the loader reads them back once the reader returns.
class Importer : public OpenMesh::IO::ImporterT<Mesh> {
    typedef OpenMesh::IO::ImporterT<Mesh> Base;

public:
    using Base::add_face;
    using Base::add_face_texcoords;
    using Base::set_color;
    using Base::set_normal;
    using Base::set_point;
    using Base::set_texcoord;

    Importer(Mesh &mesh, size_t reserve_limit) : Base(mesh), mesh_(mesh), reserve_limit_(reserve_limit) {}

    Buffer<uint32_t> tris;     // 3 per triangle, in the file's corner order
    Buffer<float> corner_uv;   // 6 per triangle once any polygon brought UVs (NaN = none)
    size_t faces_in = 0;       // add_face calls (file polygons, valid or not)
    size_t corners_in = 0;     // corners of those polygons
    size_t polygons_split = 0;
    size_t nonmanifold_faces = 0;
    size_t duplicated_vertices = 0;
    size_t short_faces = 0;    // polygons with fewer than 3 corners
    size_t vertex_uvs_set = 0;
    size_t polygons_with_uv = 0;
    bool bad_index = false;
    size_t bad_index_face = 0;
    bool bad_uv = false;
    size_t bad_uv_face = 0;
    long long bad_index_value = 0;

    FH add_face(const VHandles &corners) override
    {
        ++faces_in;
        corners_in += corners.size();
        last_corners_ = corners.size();
        last_tri_count_ = 0;
        if (corners.size() < 3) {
            ++short_faces;
            return FH();
        }
        for (const VH &vh : corners)
            if (!valid(vh)) {
                if (!bad_index) {
                    bad_index = true;
                    bad_index_face = faces_in - 1;
                    bad_index_value = vh.idx();
                }
                return FH();
            }
        if (corners.size() > 3)
            ++polygons_split;
        last_first_tri_ = tris.size / 3;
        FH first;
        for (size_t k = 0; k + 2 < corners.size(); ++k) {
            VH c[3] = {corners[0], corners[k + 1], corners[k + 2]};
            if (c[0] != c[1] && c[1] != c[2] && c[0] != c[2]) {
                FH fh = mesh_.add_face(c[0], c[1], c[2]);
                if (!fh.is_valid()) {
                    // The same fix-up as OpenMesh's importer, but counted and with the
                    // duplicated vertices keeping their attributes.
                    for (VH &v : c)
                        v = duplicate_vertex(v);
                    fh = mesh_.add_face(c[0], c[1], c[2]);
                    ++nonmanifold_faces;
                }
                if (!first.is_valid())
                    first = fh;
            }
            // A triangle with a repeated corner cannot enter the halfedge structure, but it is
            // still in the file: keep it (zero area) so triangle counts and UV layouts match.
            for (const VH &v : c)
                tris.push(static_cast<uint32_t>(v.idx()));
            ++last_tri_count_;
        }
        return first;
    }

    // The OBJ reader hands over a polygon's corner UVs right after add_face of that polygon.
    void add_face_texcoords(FH, VH, const std::vector<OpenMesh::Vec2f> &uv) override
    {
        // Fewer UVs than corners: the reader dropped a "vt" index it could not resolve (out of
        // range), or the face names UVs for only some corners. More: it removed a repeated corner.
        if (!uv.empty() && uv.size() < last_corners_ && !bad_uv) {
            bad_uv = true;
            bad_uv_face = faces_in - 1;
        }
        if (uv.size() != last_corners_ || last_tri_count_ == 0)
            return;
        const float nan = std::numeric_limits<float>::quiet_NaN();
        if (corner_uv.size < 2 * tris.size)
            corner_uv.resize(2 * tris.size, nan);
        for (size_t k = 0; k < last_tri_count_; ++k) {
            float *t = corner_uv.data + 6 * (last_first_tri_ + k);
            const OpenMesh::Vec2f *c[3] = {&uv[0], &uv[k + 1], &uv[k + 2]};
            for (int j = 0; j < 3; ++j) {
                t[2 * j] = (*c[j])[0];
                t[2 * j + 1] = (*c[j])[1];
            }
        }
        ++polygons_with_uv;
    }
    void add_face_texcoords(FH, VH, const std::vector<OpenMesh::Vec3f> &) override {}

    void set_point(VH vh, const OpenMesh::Vec3f &p) override { if (valid(vh)) Base::set_point(vh, p); }
    void set_normal(VH vh, const OpenMesh::Vec3f &n) override { if (mark(vh, SET_NORMAL)) Base::set_normal(vh, n); }
    void set_normal(VH vh, const OpenMesh::Vec3d &n) override { if (mark(vh, SET_NORMAL)) Base::set_normal(vh, n); }
    void set_color(VH vh, const OpenMesh::Vec4uc &c) override { if (mark(vh, SET_COLOR)) Base::set_color(vh, c); }
    void set_color(VH vh, const OpenMesh::Vec3uc &c) override { if (mark(vh, SET_COLOR)) Base::set_color(vh, c); }
    void set_color(VH vh, const OpenMesh::Vec4f &c) override { if (mark(vh, SET_COLOR)) Base::set_color(vh, c); }
    void set_color(VH vh, const OpenMesh::Vec3f &c) override { if (mark(vh, SET_COLOR)) Base::set_color(vh, c); }
    void set_texcoord(VH vh, const OpenMesh::Vec2f &t) override
    {
        if (mark(vh, SET_UV)) {
            Base::set_texcoord(vh, t);
            ++vertex_uvs_set;
        }
    }
    void set_texcoord(VH vh, const OpenMesh::Vec3f &t) override { if (valid(vh)) Base::set_texcoord(vh, t); }

    // Whether the reader gave vertex v that attribute: OpenMesh leaves unwritten ones
    // uninitialised, so only marked values may be read.
    enum { SET_NORMAL = 1, SET_COLOR = 2, SET_UV = 4 };
    bool was_set(size_t v, unsigned bit) const { return v < set_.size() && (set_[v] & bit); }

    // Header counts come from the file: never reserve more elements than the file has bytes.
    void reserve(unsigned int nv, unsigned int ne, unsigned int nf) override
    {
        unsigned int lim = static_cast<unsigned int>(std::min<size_t>(reserve_limit_, UINT32_MAX));
        nv = std::min(nv, lim);
        ne = std::min(ne, lim);
        nf = std::min(nf, lim);
        Base::reserve(nv, ne, nf);
        tris.reserve(3 * static_cast<size_t>(nf));
    }

private:
    bool valid(VH vh) const { return vh.idx() >= 0 && static_cast<size_t>(vh.idx()) < mesh_.n_vertices(); }

    bool mark(VH vh, unsigned bit)
    {
        if (!valid(vh))
            return false;
        size_t i = static_cast<size_t>(vh.idx());
        if (set_.size() <= i)
            set_.resize(mesh_.n_vertices(), 0);
        set_[i] = static_cast<uint8_t>(set_[i] | bit);
        return true;
    }

    VH duplicate_vertex(VH vh)
    {
        Mesh::Point p = mesh_.point(vh); // by value: add_vertex may reallocate
        VH d = mesh_.add_vertex(p);
        if (mesh_.has_vertex_normals())
            mesh_.set_normal(d, Mesh::Normal(mesh_.normal(vh)));
        if (mesh_.has_vertex_colors())
            mesh_.set_color(d, Mesh::Color(mesh_.color(vh)));
        if (mesh_.has_vertex_texcoords2D())
            mesh_.set_texcoord2D(d, Mesh::TexCoord2D(mesh_.texcoord2D(vh)));
        size_t from = static_cast<size_t>(vh.idx());
        if (from < set_.size()) {
            uint8_t flags = set_[from];
            set_.resize(mesh_.n_vertices(), 0);
            set_[static_cast<size_t>(d.idx())] = flags;
        }
        ++duplicated_vertices;
        return d;
    }

    Mesh &mesh_;
    std::vector<uint8_t> set_; // per vertex: SET_* bits
    size_t reserve_limit_;
    size_t last_corners_ = 0, last_first_tri_ = 0, last_tri_count_ = 0;
};

const char *format_name(mb_mesh_format f)
{
    switch (f) {
    case MB_MESH_FORMAT_OBJ: return "OBJ";
    case MB_MESH_FORMAT_PLY: return "PLY";
    case MB_MESH_FORMAT_OFF: return "OFF";
    case MB_MESH_FORMAT_STL: return "STL";
    default: return "mesh";
    }
}

mb_result convert(const Mesh &m, Importer &imp, const OpenMesh::IO::Options &got, mb_mesh_format fmt,
                  mb_mesh *out, mb_error *err, const char *path)
{
    const size_t nv = m.n_vertices();
    const size_t nt = imp.tris.size / 3;
    const bool has_normals = got.vertex_has_normal() && m.has_vertex_normals();
    const bool has_colors = got.vertex_has_color() && m.has_vertex_colors();
    const bool corner_uvs = imp.polygons_with_uv > 0;
    const bool vertex_uvs = imp.vertex_uvs_set > 0 && m.has_vertex_texcoords2D();
    const bool has_uvs = corner_uvs || vertex_uvs;

    mb_mesh r;
    std::memset(&r, 0, sizeof r);
    r.vertex_count = nv;
    r.triangle_count = nt;
    r.nonmanifold_faces = imp.nonmanifold_faces;
    r.polygons_split = imp.polygons_split;
    r.positions = static_cast<double *>(std::malloc((nv ? nv : 1) * 3 * sizeof(double)));
    if (has_normals)
        r.normals = static_cast<float *>(std::malloc((nv ? nv : 1) * 3 * sizeof(float)));
    if (has_colors)
        r.colors = static_cast<float *>(std::malloc((nv ? nv : 1) * 4 * sizeof(float)));
    if (!r.positions || (has_normals && !r.normals) || (has_colors && !r.colors)) {
        mb_mesh_free(&r);
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory converting %zu vertices", path, nv);
    }
    const Mesh::Point *pts = m.points();
    for (size_t i = 0; i < nv; ++i)
        for (int c = 0; c < 3; ++c)
            r.positions[3 * i + c] = pts[i][c];
    if (has_normals) {
        const Mesh::Normal *ns = m.vertex_normals();
        for (size_t i = 0; i < nv; ++i)
            for (int c = 0; c < 3; ++c) // unset: zero, which mb_mesh_load replaces by a smooth normal
                r.normals[3 * i + c] = imp.was_set(i, Importer::SET_NORMAL) ? ns[i][c] : 0.0f;
    }
    if (has_colors) {
        const Mesh::Color *cs = m.vertex_colors();
        for (size_t i = 0; i < nv; ++i)
            for (int c = 0; c < 4; ++c) {
                float v = imp.was_set(i, Importer::SET_COLOR) ? cs[i][c] : 1.0f;
                r.colors[4 * i + c] = std::isfinite(v) ? std::min(1.0f, std::max(0.0f, v)) : 0.0f;
            }
    }
    if (has_uvs) {
        // Take the per-corner buffer over when there is one; fill corners it lacks from the
        // vertex UVs (PLY and OFF only have those), then move the origin to the top-left.
        float *uv = nullptr;
        if (corner_uvs) {
            imp.corner_uv.resize(6 * nt, std::numeric_limits<float>::quiet_NaN());
            uv = imp.corner_uv.release();
        } else {
            uv = static_cast<float *>(std::malloc((nt ? nt : 1) * 6 * sizeof(float)));
            if (!uv) {
                mb_mesh_free(&r);
                return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory converting UVs", path);
            }
            for (size_t i = 0; i < 6 * nt; ++i)
                uv[i] = std::numeric_limits<float>::quiet_NaN();
        }
        const Mesh::TexCoord2D *vt = vertex_uvs ? m.texcoords2D() : nullptr;
        const bool flip = fmt == MB_MESH_FORMAT_OBJ || fmt == MB_MESH_FORMAT_PLY || fmt == MB_MESH_FORMAT_OFF;
        for (size_t t = 0; t < nt; ++t)
            for (int j = 0; j < 3; ++j) {
                float *c = uv + 6 * t + 2 * j;
                if (std::isnan(c[0]) && std::isnan(c[1])) {
                    uint32_t vi = imp.tris.data[3 * t + j];
                    if (vt && imp.was_set(vi, Importer::SET_UV)) {
                        const Mesh::TexCoord2D &v = vt[vi];
                        c[0] = v[0];
                        c[1] = v[1];
                    } else {
                        c[0] = c[1] = 0.0f;
                    }
                }
                if (flip)
                    c[1] = 1.0f - c[1];
            }
        r.uvs = uv;
    }
    r.indices = imp.tris.release();
    if (!r.indices) // zero triangles: keep the contract of a valid (if empty) array
        r.indices = static_cast<uint32_t *>(std::malloc(sizeof(uint32_t)));
    *out = r;
    return MB_OK;
}

mb_result load(const char *path, mb_mesh *out, mb_error *err)
{
    const mb_mesh_format fmt = mb_mesh_format_from_path(path);
    const char *fname = format_name(fmt);
    if (fmt != MB_MESH_FORMAT_OBJ && fmt != MB_MESH_FORMAT_PLY && fmt != MB_MESH_FORMAT_OFF &&
        fmt != MB_MESH_FORMAT_STL)
        return mb_error_set(err, MB_ERR_INPUT, "%s: not an OBJ, PLY, OFF or STL file", path);
    struct stat st;
    if (stat(path, &st) != 0)
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot open: %s", path, std::strerror(errno));
    if (st.st_size == 0)
        return mb_error_set(err, MB_ERR_INPUT, "%s: empty file", path);
    mb_mesh_file_facts facts;
    mb_result checked = mb_mesh_file_check(path, fmt, &facts, err);
    if (checked != MB_OK)
        return checked;

    // Request the properties before reading, and only with the matching option: the importer
    // writes an attribute only where the mesh has the property, and we read only what it wrote.
    Mesh m;
    OpenMesh::IO::Options opt;
    if (facts.may_have_normals) {
        m.request_vertex_normals();
        opt += OpenMesh::IO::Options::VertexNormal;
    }
    if (facts.may_have_colors) {
        m.request_vertex_colors();
        opt += OpenMesh::IO::Options::VertexColor;
    }
    if (facts.may_have_uvs) {
        m.request_vertex_texcoords2D();
        opt += OpenMesh::IO::Options::VertexTexCoord | OpenMesh::IO::Options::FaceTexCoord;
    }
    Importer imp(m, static_cast<size_t>(st.st_size));
    if (!facts.counts_known && facts.faces) {
        // The OBJ reader reserves nothing: size the mesh from the precheck's counts instead of
        // growing it (a triangle mesh has about 1.5 edges per triangle).
        uint64_t tris = facts.corners - 2 * facts.faces;
        imp.reserve(static_cast<unsigned int>(std::min<uint64_t>(facts.vertices, UINT32_MAX)),
                    static_cast<unsigned int>(std::min<uint64_t>(tris * 3 / 2 + 16, UINT32_MAX)),
                    static_cast<unsigned int>(std::min<uint64_t>(tris, UINT32_MAX)));
    }
    bool ok;
    {
        QuietOpenMesh quiet;
        ok = OpenMesh::IO::IOManager().read(path, imp, opt);
    }
    // The precheck walked the file as the reader reads it; a disagreement means a reader quirk
    // the precheck does not model, and the result cannot be trusted.
    if (facts.counts_known && (imp.faces_in != facts.faces ||
                               m.n_vertices() - imp.duplicated_vertices != facts.vertices)) {
        return mb_error_set(err, MB_ERR_INPUT,
                            "%s: malformed %s: the file declares %llu vertices and %llu faces, the reader found "
                            "%zu and %zu", path, fname, (unsigned long long)facts.vertices,
                            (unsigned long long)facts.faces, m.n_vertices() - imp.duplicated_vertices, imp.faces_in);
    }
    if (imp.bad_index)
        return mb_error_set(err, MB_ERR_INPUT, "%s: face %zu uses vertex index %lld, out of range (%zu vertices)",
                            path, imp.bad_index_face, imp.bad_index_value,
                            m.n_vertices() - imp.duplicated_vertices);
    if (imp.bad_uv)
        return mb_error_set(err, MB_ERR_INPUT,
                            "%s: face %zu has a texture coordinate index out of range, or UVs on only some corners",
                            path, imp.bad_uv_face);
    if (!ok)
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot parse the %s file (malformed or truncated)", path, fname);
    if (imp.short_faces && fmt != MB_MESH_FORMAT_OBJ)
        return mb_error_set(err, MB_ERR_INPUT, "%s: %zu faces have fewer than 3 corners (malformed %s)",
                            path, imp.short_faces, fname);
    return convert(m, imp, opt, fmt, out, err, path);
}

// Builds a TriMesh for writing. Vertices are split where corners of one vertex carry different
// UVs when the format only stores vertex UVs (PLY, OFF), so seams survive a round trip.
mb_result save(const char *path, const mb_mesh *mesh, mb_error *err)
{
    const mb_mesh_format fmt = mb_mesh_format_from_path(path);
    if (fmt != MB_MESH_FORMAT_OBJ && fmt != MB_MESH_FORMAT_PLY && fmt != MB_MESH_FORMAT_OFF &&
        fmt != MB_MESH_FORMAT_STL)
        return mb_error_set(err, MB_ERR_USAGE, "%s: cannot write this format (OBJ, PLY, OFF, STL)", path);
    const size_t nt = mesh->triangle_count, nv = mesh->vertex_count;
    for (size_t i = 0; i < 3 * nt; ++i)
        if (mesh->indices[i] >= nv)
            return mb_error_set(err, MB_ERR_INPUT, "%s: triangle %zu uses vertex %u of %zu", path, i / 3,
                                (unsigned)mesh->indices[i], nv);
    const bool uvs = mesh->uvs && fmt != MB_MESH_FORMAT_STL;
    const bool normals = mesh->normals && fmt != MB_MESH_FORMAT_STL;
    // OpenMesh's OBJ writer refuses vertex colours (they are not standard OBJ either).
    const bool colors = mesh->colors && fmt != MB_MESH_FORMAT_STL && fmt != MB_MESH_FORMAT_OBJ;
    const bool corner_uvs = uvs && fmt == MB_MESH_FORMAT_OBJ;
    const bool split = uvs && !corner_uvs;

    Mesh m;
    if (normals) m.request_vertex_normals();
    if (colors) m.request_vertex_colors();
    if (split) m.request_vertex_texcoords2D();
    if (corner_uvs) m.request_halfedge_texcoords2D();

    // Corner -> output vertex. Without a split it is the identity.
    std::vector<uint32_t> corner_vertex(3 * nt);
    std::vector<uint32_t> source; // output vertex -> input vertex
    if (split) {
        std::vector<uint32_t> order(3 * nt);
        for (size_t i = 0; i < order.size(); ++i)
            order[i] = static_cast<uint32_t>(i);
        auto key_less = [&](uint32_t a, uint32_t b) {
            if (mesh->indices[a] != mesh->indices[b])
                return mesh->indices[a] < mesh->indices[b];
            const float *ua = mesh->uvs + 2 * a, *ub = mesh->uvs + 2 * b;
            if (ua[0] != ub[0])
                return ua[0] < ub[0];
            if (ua[1] != ub[1])
                return ua[1] < ub[1];
            return a < b;
        };
        std::sort(order.begin(), order.end(), key_less);
        for (size_t i = 0; i < order.size(); ++i) {
            uint32_t c = order[i];
            bool same = i > 0 && mesh->indices[order[i - 1]] == mesh->indices[c] &&
                        mesh->uvs[2 * order[i - 1]] == mesh->uvs[2 * c] &&
                        mesh->uvs[2 * order[i - 1] + 1] == mesh->uvs[2 * c + 1];
            if (!same)
                source.push_back(mesh->indices[c]);
            corner_vertex[c] = static_cast<uint32_t>(source.size() - 1);
        }
        // Vertices no triangle uses still belong in the file.
        std::vector<char> used(nv, 0);
        for (size_t i = 0; i < 3 * nt; ++i)
            used[mesh->indices[i]] = 1;
        for (size_t v = 0; v < nv; ++v)
            if (!used[v])
                source.push_back(static_cast<uint32_t>(v));
    } else {
        source.resize(nv);
        for (size_t v = 0; v < nv; ++v)
            source[v] = static_cast<uint32_t>(v);
        for (size_t i = 0; i < 3 * nt; ++i)
            corner_vertex[i] = mesh->indices[i];
    }
    m.reserve(source.size(), 3 * nt, nt);
    auto add_vertex = [&](uint32_t src, const float *uv) {
        const double *p = mesh->positions + 3 * src;
        VH vh = m.add_vertex(Mesh::Point(p[0], p[1], p[2]));
        if (normals)
            m.set_normal(vh, Mesh::Normal(mesh->normals[3 * src], mesh->normals[3 * src + 1], mesh->normals[3 * src + 2]));
        if (colors) {
            const float *c = mesh->colors + 4 * src;
            m.set_color(vh, Mesh::Color(c[0], c[1], c[2], c[3]));
        }
        if (split && uv)
            m.set_texcoord2D(vh, Mesh::TexCoord2D(uv[0], 1.0f - uv[1]));
        return vh;
    };
    {
        std::vector<const float *> first_uv(source.size(), nullptr);
        if (split)
            for (size_t c = 0; c < 3 * nt; ++c)
                if (!first_uv[corner_vertex[c]])
                    first_uv[corner_vertex[c]] = mesh->uvs + 2 * c;
        static const float zero_uv[2] = {0.0f, 1.0f};
        for (size_t v = 0; v < source.size(); ++v)
            add_vertex(source[v], first_uv[v] ? first_uv[v] : zero_uv);
    }
    for (size_t t = 0; t < nt; ++t) {
        VH c[3];
        for (int j = 0; j < 3; ++j)
            c[j] = VH(static_cast<int>(corner_vertex[3 * t + j]));
        FH fh;
        if (c[0] != c[1] && c[1] != c[2] && c[0] != c[2])
            fh = m.add_face(c[0], c[1], c[2]);
        if (!fh.is_valid()) {
            // Non-manifold or repeated corners: the halfedge structure needs distinct vertices.
            for (int j = 0; j < 3; ++j)
                c[j] = add_vertex(source[corner_vertex[3 * t + j]], split ? mesh->uvs + 6 * t + 2 * j : nullptr);
            fh = m.add_face(c[0], c[1], c[2]);
        }
        if (corner_uvs && fh.is_valid())
            for (Mesh::FaceHalfedgeIter h = m.fh_iter(fh); h.is_valid(); ++h)
                for (int j = 0; j < 3; ++j)
                    if (m.to_vertex_handle(*h) == c[j]) {
                        const float *uv = mesh->uvs + 6 * t + 2 * j;
                        m.set_texcoord2D(*h, Mesh::TexCoord2D(uv[0], 1.0f - uv[1]));
                    }
    }

    // Boundary halfedges belong to no
    // face, so nothing above sets their texcoords, yet OpenMesh's OBJ writer lists every
    // halfedge's texcoord: uninitialised values (even "-nan") reached the file, which then
    // failed to load. Give them a defined value.
    if (corner_uvs)
        for (auto h : m.halfedges())
            if (m.is_boundary(h))
                m.set_texcoord2D(h, Mesh::TexCoord2D(0.0f, 0.0f));

    OpenMesh::IO::Options opt;
    if (normals) opt += OpenMesh::IO::Options::VertexNormal;
    if (colors) opt += OpenMesh::IO::Options::VertexColor | OpenMesh::IO::Options::ColorAlpha | OpenMesh::IO::Options::ColorFloat;
    if (split) opt += OpenMesh::IO::Options::VertexTexCoord;
    if (corner_uvs) opt += OpenMesh::IO::Options::FaceTexCoord;
    if (fmt == MB_MESH_FORMAT_PLY || fmt == MB_MESH_FORMAT_STL) opt += OpenMesh::IO::Options::Binary;

    // The writer is chosen by extension, so the temporary name keeps the real one at its end.
    char tmp[4096];
    const char *dot = std::strrchr(path, '.');
    if (!mb_temp_path(path, tmp, sizeof tmp - 16) || !dot)
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: path too long", path);
    std::strncat(tmp, dot, 15);
    bool ok;
    {
        QuietOpenMesh quiet;
        ok = OpenMesh::IO::write_mesh(m, tmp, opt, 9);
    }
    if (!ok) {
        std::remove(tmp);
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot write the %s file", path, format_name(fmt));
    }
    return mb_commit_file(tmp, path, err);
}

} // namespace

mb_result mb_openmesh_load(const char *path, mb_mesh *out, mb_error *err)
{
    std::memset(out, 0, sizeof *out);
    try {
        return load(path, out, err);
    } catch (const std::bad_alloc &) {
        mb_mesh_free(out);
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory while reading", path);
    } catch (const std::exception &e) {
        mb_mesh_free(out);
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot read: %s", path, e.what());
    }
}

mb_result mb_openmesh_save(const char *path, const mb_mesh *mesh, mb_error *err)
{
    try {
        return save(path, mesh, err);
    } catch (const std::bad_alloc &) {
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory while writing", path);
    } catch (const std::exception &e) {
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot write: %s", path, e.what());
    }
}
