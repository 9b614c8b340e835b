// mesh_openmesh.cpp - the only file that includes OpenMesh: writing OBJ, PLY, OFF and STL, and
// the one analysis that needs its halfedge structure (faces that do not fit a manifold mesh).
// Reading those formats is done by maskbake's own readers (mesh/load_*.c).
//
// OpenMesh's add_face logs each face it refuses ("complex edge") to its process-wide omerr
// stream. Rather than silencing or redirecting that stream (global state a host application
// would feel), every face is first tested with face_fits, which asks the connectivity the same
// three questions add_face asks, so a refused face is never offered and nothing is printed.
#include "mesh/mesh_openmesh.h"
#include "mesh/mesh_format.h"
#include "core/files.h"

// OpenMesh's VectorT default constructor leaves its storage uninitialised on purpose, and GCC 12
// reports every property push_back(T()) it inlines here. The importer below never reads an
// attribute it did not set, so the warning is noise for this file.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <unistd.h>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <new>
#include <vector>

namespace {

struct Traits : public OpenMesh::DefaultTraits {
    // No stored prev-halfedge: the mesh only lives through an export or a count, where OpenMesh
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

// Whether m.add_face(c[0], c[1], c[2]) would succeed: the refusals of OpenMesh's
// PolyConnectivity::add_face, asked through the public connectivity API in the same order and
// on the same state (before any of the face's own changes): a corner that is not on a boundary
// (complex vertex), an existing edge that already has a face on this side (complex edge), and
// two existing edges to be joined at a corner whose one-ring has no free gap to move the patch
// between them into (patch re-linking). The corners must be distinct.
bool face_fits(const Mesh &m, const VH c[3])
{
    OpenMesh::HalfedgeHandle he[3];
    for (int i = 0; i < 3; ++i) {
        if (!m.is_boundary(c[i]))
            return false;
        he[i] = m.find_halfedge(c[i], c[(i + 1) % 3]);
        if (he[i].is_valid() && !m.is_boundary(he[i]))
            return false;
    }
    for (int i = 0; i < 3; ++i) {
        OpenMesh::HalfedgeHandle inner_prev = he[i], inner_next = he[(i + 1) % 3];
        if (!inner_prev.is_valid() || !inner_next.is_valid() || m.next_halfedge_handle(inner_prev) == inner_next)
            continue;
        OpenMesh::HalfedgeHandle gap = m.opposite_halfedge_handle(inner_next);
        do
            gap = m.opposite_halfedge_handle(m.next_halfedge_handle(gap));
        while (!m.is_boundary(gap));
        if (gap == inner_prev)
            return false;
    }
    return true;
}

mb_result count_nonmanifold(const mb_mesh *mesh, const uint32_t *canon, size_t *count, mb_error *err)
{
    const size_t nv = mesh->vertex_count, nt = mesh->triangle_count;
    *count = 0;
    for (size_t i = 0; i < 3 * nt; ++i)
        if (mesh->indices[i] >= nv)
            return mb_error_set(err, MB_ERR_INPUT, "triangle %zu uses vertex %u of %zu", i / 3,
                                (unsigned)mesh->indices[i], nv);
    Mesh m;
    m.reserve(nv, 3 * nt / 2 + 16, nt);
    for (size_t v = 0; v < nv; ++v)
        m.add_vertex(Mesh::Point(0, 0, 0)); // connectivity only: positions play no part
    size_t refused = 0;
    for (size_t t = 0; t < nt; ++t) {
        VH c[3];
        for (int j = 0; j < 3; ++j) {
            uint32_t v = mesh->indices[3 * t + j];
            c[j] = VH(static_cast<int>(canon ? canon[v] : v));
        }
        if (c[0] == c[1] || c[1] == c[2] || c[0] == c[2])
            continue; // degenerate after welding: no face of any surface, counted as degenerate
        // A face that fits but is still refused would be an OpenMesh change this test does not
        // know; it is counted all the same (and OpenMesh logs it: the one path that can print).
        if (!face_fits(m, c) || !m.add_face(c[0], c[1], c[2]).is_valid())
            ++refused;
    }
    *count = refused;
    return MB_OK;
}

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

// OpenMesh's writers announce every file on its own log stream ("[OBJWriter] : write file").
// While a write runs, its log and out streams are disabled (omerr stays on: it only speaks on
// failures); the C++ standard streams are never touched. The streams belong to OpenMesh and are shared by the process, so concurrent
// writes count themselves in and the last one out restores the state the first one found.
class QuietWriter {
public:
    QuietWriter()
    {
        std::lock_guard<std::mutex> lock(state().mutex);
        State &st = state();
        if (st.depth++ == 0) {
            st.log_enabled = omlog().is_enabled();
            st.out_enabled = omout().is_enabled();
            omlog().disable();
            omout().disable();
        }
    }
    ~QuietWriter()
    {
        std::lock_guard<std::mutex> lock(state().mutex);
        State &st = state();
        if (--st.depth == 0) {
            if (st.log_enabled) omlog().enable();
            if (st.out_enabled) omout().enable();
        }
    }
    QuietWriter(const QuietWriter &) = delete;
    QuietWriter &operator=(const QuietWriter &) = delete;

private:
    struct State {
        std::mutex mutex;
        int depth = 0;
        bool log_enabled = true, out_enabled = true;
    };
    static State &state()
    {
        static State s;
        return s;
    }
};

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
        if (c[0] != c[1] && c[1] != c[2] && c[0] != c[2] && face_fits(m, c))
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

    // OpenMesh opens the file by path and chooses its writer by extension: it writes under the
    // output's own name inside a private folder (mkdtemp, 0700), where no link can be planted.
    char dir[4096], tmp[4096 + 256];
    const char *slash = std::strrchr(path, '/');
    mb_result r = mb_private_dir_create(path, dir, sizeof dir, err);
    if (r != MB_OK)
        return r;
    if (std::snprintf(tmp, sizeof tmp, "%s/%s", dir, slash ? slash + 1 : path) >= (int)sizeof tmp) {
        rmdir(dir);
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: path too long", path);
    }
    // Failures still reach omerr: they are errors reported here as well.
    bool ok;
    {
        QuietWriter quiet;
        ok = OpenMesh::IO::write_mesh(m, tmp, opt, 9);
    }
    r = ok ? mb_commit_file(tmp, path, err)
           : mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot write the %s file", path, format_name(fmt));
    std::remove(tmp);
    rmdir(dir);
    return r;
}

} // namespace

mb_result mb_openmesh_count_nonmanifold_faces(const mb_mesh *mesh, const uint32_t *canon, size_t *count,
                                              mb_error *err)
{
    try {
        return count_nonmanifold(mesh, canon, count, err);
    } catch (const std::bad_alloc &) {
        *count = 0;
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory counting the non-manifold faces of %zu triangles",
                            mesh->triangle_count);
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
