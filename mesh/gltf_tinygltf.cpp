// gltf_tinygltf.cpp - glTF 2.0 reading and writing through tinygltf (Debian's compiled
// libtinygltf.so, so TINYGLTF_IMPLEMENTATION is NOT defined here). The rules are documented
// in gltf_tinygltf.h. Nothing C++ escapes: every entry point catches and returns a result.
#include "mesh/gltf_tinygltf.h"

#include <tiny_gltf.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <new>
#include <string>
#include <unordered_map>
#include <vector>

namespace {

// ------------------------------------------------------------------ shared helpers

// tinygltf's messages are multi-line; the error contract is one line.
std::string one_line(const std::string &s)
{
    std::string r;
    r.reserve(s.size());
    bool space = false;
    for (char c : s) {
        if (c == '\n' || c == '\r' || c == '\t' || c == ' ') {
            space = !r.empty();
            continue;
        }
        if (space)
            r += ' ';
        space = false;
        r += c;
    }
    return r;
}

bool ends_with_nocase(const char *s, const char *suffix)
{
    size_t n = std::strlen(s), m = std::strlen(suffix);
    if (m > n)
        return false;
    for (size_t i = 0; i < m; ++i) {
        char a = s[n - m + i], b = suffix[i];
        if (a >= 'A' && a <= 'Z')
            a = char(a - 'A' + 'a');
        if (a != b)
            return false;
    }
    return true;
}

// Image pixels are never needed to build a mesh, and a missing texture must not fail a mesh
// load: accept every image without decoding it.
bool skip_image(tinygltf::Image *, const int, std::string *, std::string *, int, int,
                const unsigned char *, int, void *)
{
    return true;
}

// Images are written by OIIO, never by tinygltf: returning false keeps image.uri as given.
bool keep_image_uri(const std::string *, const std::string *, const tinygltf::Image *, bool,
                    std::string *, void *)
{
    return false;
}

// ------------------------------------------------------------------ accessor decoding

struct Reader {
    const tinygltf::Model &model;
    std::string why; // reason of the last failure, without the file name
};

int component_count(int type)
{
    switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    default: return 0; // matrices are never mesh attributes we read
    }
}

int component_size(int ctype)
{
    switch (ctype) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0; // DOUBLE and INT are not glTF 2.0 component types
    }
}

// One component as a double; integer types map to [0,1] / [-1,1] when normalized, as the
// specification's conversion table says (signed: max(c / (2^(n-1) - 1), -1)).
double decode_component(const unsigned char *p, int ctype, bool normalized)
{
    switch (ctype) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
        int8_t x;
        std::memcpy(&x, p, 1);
        return normalized ? std::max(x / 127.0, -1.0) : x;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
        int16_t x;
        std::memcpy(&x, p, 2);
        return normalized ? std::max(x / 32767.0, -1.0) : x;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t x;
        std::memcpy(&x, p, 2);
        return normalized ? x / 65535.0 : x;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        uint32_t x;
        std::memcpy(&x, p, 4);
        return normalized ? x / 4294967295.0 : x;
    }
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        float x;
        std::memcpy(&x, p, 4);
        return x;
    }
    }
    return 0;
}

// Checks that [offset, offset + (count-1)*stride + elem) lies inside a buffer view, and that
// the view lies inside its buffer; returns a pointer to the view's first byte or NULL.
const unsigned char *view_range(Reader &r, int view_index, size_t offset, size_t count,
                                size_t stride, size_t elem)
{
    const tinygltf::Model &m = r.model;
    if (view_index < 0 || size_t(view_index) >= m.bufferViews.size()) {
        r.why = "bufferView " + std::to_string(view_index) + " does not exist";
        return nullptr;
    }
    const tinygltf::BufferView &v = m.bufferViews[size_t(view_index)];
    if (v.buffer < 0 || size_t(v.buffer) >= m.buffers.size()) {
        r.why = "bufferView " + std::to_string(view_index) + " names buffer " +
                std::to_string(v.buffer) + ", which does not exist";
        return nullptr;
    }
    const std::vector<unsigned char> &data = m.buffers[size_t(v.buffer)].data;
    if (v.byteOffset > data.size() || v.byteLength > data.size() - v.byteOffset) {
        r.why = "bufferView " + std::to_string(view_index) + " (offset " + std::to_string(v.byteOffset) +
                ", length " + std::to_string(v.byteLength) + ") exceeds buffer " + std::to_string(v.buffer) +
                " (" + std::to_string(data.size()) + " bytes)";
        return nullptr;
    }
    if (count > 0) {
        size_t len = v.byteLength;
        bool ok = offset <= len && elem <= len - offset &&
                  (count - 1) <= (len - offset - elem) / (stride ? stride : 1);
        if (!ok) {
            r.why = std::to_string(count) + " elements of " + std::to_string(elem) + " bytes, stride " +
                    std::to_string(stride) + ", from offset " + std::to_string(offset) +
                    " exceed bufferView " + std::to_string(view_index) + " (" + std::to_string(len) + " bytes)";
            return nullptr;
        }
    }
    return data.data() + v.byteOffset;
}

// An accessor without a bufferView is all zeros plus its sparse values, so its count is not
// bounded by any data in the file: cap it (16M elements) rather than trust it.
constexpr size_t MAX_DATALESS_ELEMENTS = size_t(1) << 24;

// Decodes accessor `index` into out (count * ncomp values, converted by decode_component and
// cast to T), applying sparse substitution. ncomp must match the accessor type.
template <typename T>
bool read_accessor(Reader &r, int index, int ncomp_min, int ncomp_max, std::vector<T> &out, int *ncomp_out)
{
    const tinygltf::Model &m = r.model;
    if (index < 0 || size_t(index) >= m.accessors.size()) {
        r.why = "accessor " + std::to_string(index) + " does not exist";
        return false;
    }
    const tinygltf::Accessor &a = m.accessors[size_t(index)];
    const std::string name = "accessor " + std::to_string(index) + ": ";
    int nc = component_count(a.type);
    int cs = component_size(a.componentType);
    if (nc < ncomp_min || nc > ncomp_max) {
        r.why = name + "type has " + std::to_string(nc) + " components, expected " + std::to_string(ncomp_min) +
                (ncomp_max != ncomp_min ? ".." + std::to_string(ncomp_max) : "");
        return false;
    }
    if (cs == 0) {
        r.why = name + "unsupported componentType " + std::to_string(a.componentType);
        return false;
    }
    if (a.count > (size_t(1) << 32)) {
        r.why = name + "count " + std::to_string(a.count) + " is too large";
        return false;
    }
    const size_t elem = size_t(nc) * size_t(cs);
    const unsigned char *base = nullptr;
    int stride = 0;
    if (a.bufferView >= 0) {
        if (size_t(a.bufferView) >= m.bufferViews.size()) {
            r.why = name + "bufferView " + std::to_string(a.bufferView) + " does not exist";
            return false;
        }
        stride = a.ByteStride(m.bufferViews[size_t(a.bufferView)]);
        if (stride <= 0) {
            r.why = name + "invalid byteStride " + std::to_string(m.bufferViews[size_t(a.bufferView)].byteStride) +
                    " for its component type";
            return false;
        }
        // Range first, allocation after: a hostile count cannot make us allocate.
        base = view_range(r, a.bufferView, a.byteOffset, a.count, size_t(stride), elem);
        if (!base) {
            r.why = name + r.why;
            return false;
        }
    } else if (a.count > MAX_DATALESS_ELEMENTS) {
        r.why = name + "count " + std::to_string(a.count) + " without a bufferView exceeds the limit of " +
                std::to_string(MAX_DATALESS_ELEMENTS);
        return false;
    }
    out.assign(a.count * size_t(nc), T(0)); // no bufferView: zeros (then sparse), per the spec
    if (base) {
        base += a.byteOffset;
        for (size_t i = 0; i < a.count; ++i)
            for (int c = 0; c < nc; ++c)
                out[i * size_t(nc) + size_t(c)] =
                    T(decode_component(base + i * size_t(stride) + size_t(c) * size_t(cs), a.componentType, a.normalized));
    }
    if (a.sparse.isSparse && a.sparse.count > 0) {
        size_t n = size_t(a.sparse.count);
        int ict = a.sparse.indices.componentType;
        size_t isz = size_t(component_size(ict));
        if (ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
            r.why = name + "sparse indices have componentType " + std::to_string(ict);
            return false;
        }
        if (a.sparse.indices.byteOffset < 0 || a.sparse.values.byteOffset < 0) {
            r.why = name + "negative sparse byteOffset";
            return false;
        }
        // Sparse indices and values are tightly packed, whatever their views' byteStride.
        const unsigned char *ib = view_range(r, a.sparse.indices.bufferView, size_t(a.sparse.indices.byteOffset), n, isz, isz);
        const unsigned char *vb = ib ? view_range(r, a.sparse.values.bufferView, size_t(a.sparse.values.byteOffset), n, elem, elem)
                                     : nullptr;
        if (!ib || !vb) {
            r.why = name + "sparse: " + r.why;
            return false;
        }
        ib += a.sparse.indices.byteOffset;
        vb += a.sparse.values.byteOffset;
        for (size_t k = 0; k < n; ++k) {
            double target = decode_component(ib + k * isz, ict, false);
            if (target >= double(a.count)) {
                r.why = name + "sparse index " + std::to_string(size_t(target)) + " out of range (count " +
                        std::to_string(a.count) + ")";
                return false;
            }
            size_t t = size_t(target);
            for (int c = 0; c < nc; ++c)
                out[t * size_t(nc) + size_t(c)] = T(decode_component(vb + k * elem + size_t(c) * size_t(cs),
                                                                     a.componentType, a.normalized));
        }
    }
    if (ncomp_out)
        *ncomp_out = nc;
    return true;
}

// ------------------------------------------------------------------ node transforms

// Column-major 4x4, as glTF stores node.matrix.
struct Mat4 {
    double m[16];
};

Mat4 mat_identity()
{
    Mat4 r{};
    r.m[0] = r.m[5] = r.m[10] = r.m[15] = 1;
    return r;
}

Mat4 mat_mul(const Mat4 &a, const Mat4 &b)
{
    Mat4 r{};
    for (int c = 0; c < 4; ++c)
        for (int row = 0; row < 4; ++row) {
            double s = 0;
            for (int k = 0; k < 4; ++k)
                s += a.m[k * 4 + row] * b.m[c * 4 + k];
            r.m[c * 4 + row] = s;
        }
    return r;
}

Mat4 node_local(const tinygltf::Node &n)
{
    Mat4 r = mat_identity();
    if (n.matrix.size() == 16) {
        for (int i = 0; i < 16; ++i)
            r.m[i] = n.matrix[size_t(i)];
        return r;
    }
    // M = T * R * S.
    double t[3] = {0, 0, 0}, s[3] = {1, 1, 1}, q[4] = {0, 0, 0, 1};
    if (n.translation.size() == 3)
        for (int i = 0; i < 3; ++i)
            t[i] = n.translation[size_t(i)];
    if (n.scale.size() == 3)
        for (int i = 0; i < 3; ++i)
            s[i] = n.scale[size_t(i)];
    if (n.rotation.size() == 4)
        for (int i = 0; i < 4; ++i)
            q[i] = n.rotation[size_t(i)];
    double ql = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (ql > 0)
        for (double &x : q)
            x /= ql;
    double x = q[0], y = q[1], z = q[2], w = q[3];
    double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
                   2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                   2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)}; // row-major
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col)
            r.m[col * 4 + row] = R[row * 3 + col] * s[col];
    for (int row = 0; row < 3; ++row)
        r.m[12 + row] = t[row];
    return r;
}

struct Instance {
    int mesh;
    Mat4 world;
};

// Collects (mesh, world matrix) for root and its descendants in depth-first order, marking
// nodes in visited. Iterative, so a hostile million-deep hierarchy cannot overflow the stack.
bool collect_instances(const tinygltf::Model &m, int root, std::vector<char> &visited,
                       std::vector<Instance> &out, std::string &why)
{
    struct Frame {
        int node;
        Mat4 world;
        size_t next_child;
    };
    std::vector<Frame> stack;
    auto enter = [&](int node, const Mat4 &parent) {
        if (node < 0 || size_t(node) >= m.nodes.size()) {
            why = "node " + std::to_string(node) + " does not exist";
            return false;
        }
        // glTF gives a node at most one parent: a node reached twice is a cycle or a shared
        // child, and shared children could multiply instances exponentially.
        if (visited[size_t(node)]) {
            why = "node " + std::to_string(node) + " is reached twice (a cycle, or a node with two parents)";
            return false;
        }
        visited[size_t(node)] = 1;
        const tinygltf::Node &n = m.nodes[size_t(node)];
        Frame f{node, mat_mul(parent, node_local(n)), 0};
        if (n.mesh >= 0)
            out.push_back(Instance{n.mesh, f.world});
        stack.push_back(f);
        return true;
    };
    if (!enter(root, mat_identity()))
        return false;
    while (!stack.empty()) {
        Frame &f = stack.back();
        const std::vector<int> &children = m.nodes[size_t(f.node)].children;
        if (f.next_child < children.size()) {
            int child = children[f.next_child++];
            Mat4 world = f.world; // enter() may reallocate the stack
            if (!enter(child, world))
                return false;
        } else {
            stack.pop_back();
        }
    }
    return true;
}

// ------------------------------------------------------------------ loading

// Mesh under construction (plain vectors, moved into an mb_mesh at the end).
struct Builder {
    std::vector<double> positions;
    std::vector<float> normals, colors, vertex_uvs; // per vertex
    std::vector<uint32_t> indices;
    std::vector<uint32_t> triangle_materials;
    bool all_have_normals = true, any_uvs = false, any_colors = false;
};

// Extensions that only add material or scene information: geometry reads the same without them.
bool extension_is_harmless(const std::string &e)
{
    static const char *prefixes[] = {"KHR_materials_", "KHR_texture_", "EXT_texture_", "KHR_lights_punctual",
                                     "KHR_mesh_quantization", "KHR_xmp", "KHR_animation_pointer"};
    for (const char *p : prefixes)
        if (e.compare(0, std::strlen(p), p) == 0)
            return true;
    return false;
}

// Triangles of one primitive as corner indices into its own vertex range.
bool primitive_triangles(int mode, const std::vector<uint32_t> &idx, std::vector<uint32_t> &tris)
{
    size_t n = idx.size();
    tris.clear();
    if (mode == TINYGLTF_MODE_TRIANGLES) {
        tris.assign(idx.begin(), idx.begin() + long(n - n % 3));
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        // p_i = {v_i, v_{i+(1+i%2)}, v_{i+(2-i%2)}} keeps every triangle's winding.
        for (size_t i = 0; i + 2 < n; ++i) {
            uint32_t a = idx[i], b = idx[i + 1 + (i % 2)], c = idx[i + 2 - (i % 2)];
            if (a == b || b == c || a == c)
                continue; // a stitch between strips, not a surface
            tris.push_back(a), tris.push_back(b), tris.push_back(c);
        }
    } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
        // p_i = {v_{i+1}, v_{i+2}, v_0}.
        for (size_t i = 0; i + 2 < n; ++i) {
            uint32_t a = idx[i + 1], b = idx[i + 2], c = idx[0];
            if (a == b || b == c || a == c)
                continue;
            tris.push_back(a), tris.push_back(b), tris.push_back(c);
        }
    } else {
        return false;
    }
    return true;
}

// Appends a primitive's triangles (corner indices relative to base); a mirroring transform
// swaps two corners so the front side stays counter-clockwise.
void append_triangles(Builder &b, const std::vector<uint32_t> &tris, uint32_t base, bool mirror, uint32_t mat)
{
    for (size_t t = 0; t + 2 < tris.size(); t += 3) {
        uint32_t c0 = tris[t], c1 = tris[t + 1], c2 = tris[t + 2];
        if (mirror)
            std::swap(c1, c2);
        b.indices.push_back(base + c0);
        b.indices.push_back(base + c1);
        b.indices.push_back(base + c2);
        b.triangle_materials.push_back(mat);
    }
}

mb_result load_model(const char *path, tinygltf::Model &model, mb_error *err)
{
    // Pick the parser by content, not by name: a .gltf that is really a GLB still loads.
    char magic[4] = {0, 0, 0, 0};
    FILE *f = std::fopen(path, "rb");
    if (!f)
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot open: %s", path, std::strerror(errno));
    size_t got = std::fread(magic, 1, 4, f);
    std::fclose(f);
    bool glb = got == 4 && std::memcmp(magic, "glTF", 4) == 0;

    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(skip_image, nullptr);
    std::string terr, twarn;
    bool ok = glb ? loader.LoadBinaryFromFile(&model, &terr, &twarn, path)
                  : loader.LoadASCIIFromFile(&model, &terr, &twarn, path);
    if (!ok) {
        std::string msg = one_line(terr);
        std::string w = one_line(twarn);
        if (!w.empty())
            msg += (msg.empty() ? "" : " ") + std::string("(") + w + ")";
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot parse %s: %s", path, glb ? "GLB" : "glTF",
                            msg.empty() ? "unknown error" : msg.c_str());
    }
    for (const std::string &e : model.extensionsRequired)
        if (!extension_is_harmless(e))
            return mb_error_set(err, MB_ERR_INPUT, "%s: requires unsupported glTF extension %s", path, e.c_str());
    return MB_OK;
}

mb_result build_mesh(const char *path, const tinygltf::Model &model, mb_mesh *out, mb_gltf_load_info *info,
                     mb_error *err)
{
    // Which nodes are drawn.
    std::vector<int> roots;
    if (!model.scenes.empty()) {
        int s = model.defaultScene >= 0 ? model.defaultScene : 0;
        if (size_t(s) >= model.scenes.size())
            return mb_error_set(err, MB_ERR_INPUT, "%s: default scene %d does not exist", path, s);
        roots = model.scenes[size_t(s)].nodes;
    } else {
        std::vector<char> is_child(model.nodes.size(), 0);
        for (const tinygltf::Node &n : model.nodes)
            for (int c : n.children)
                if (c >= 0 && size_t(c) < model.nodes.size())
                    is_child[size_t(c)] = 1;
        for (size_t i = 0; i < model.nodes.size(); ++i)
            if (!is_child[i])
                roots.push_back(int(i));
    }
    std::vector<Instance> instances;
    std::vector<char> visited(model.nodes.size(), 0);
    std::string why;
    for (int r : roots)
        if (!collect_instances(model, r, visited, instances, why))
            return mb_error_set(err, MB_ERR_INPUT, "%s: %s", path, why.c_str());

    // Materials: the file's, plus "default" for primitives without one.
    bool need_default = false;
    for (const Instance &in : instances) {
        if (in.mesh < 0 || size_t(in.mesh) >= model.meshes.size())
            return mb_error_set(err, MB_ERR_INPUT, "%s: mesh %d does not exist", path, in.mesh);
        for (const tinygltf::Primitive &p : model.meshes[size_t(in.mesh)].primitives) {
            if (p.material >= 0 && size_t(p.material) >= model.materials.size())
                return mb_error_set(err, MB_ERR_INPUT, "%s: mesh %d uses material %d, which does not exist", path,
                                    in.mesh, p.material);
            if (p.material < 0)
                need_default = true;
        }
    }
    const bool with_materials = !model.materials.empty();
    const uint32_t default_material = uint32_t(model.materials.size());

    Builder b;
    Reader r{model, {}};
    mb_gltf_load_info li{};
    li.mesh_instances = instances.size();
    std::vector<double> pos;
    std::vector<float> nrm, uv, col;
    std::vector<uint32_t> idx, tris;
    std::map<std::array<int, 5>, uint32_t> shared; // (instance, attribute accessors) -> first vertex
    for (size_t ii = 0; ii < instances.size(); ++ii) {
        const Instance &in = instances[ii];
        const tinygltf::Mesh &mesh = model.meshes[size_t(in.mesh)];
        const double *M = in.world.m;
        // Normals transform by the inverse-transpose of the upper 3x3: its cofactor matrix,
        // signed by the determinant (the scale is irrelevant, normals are renormalised).
        double C[9]; // row-major cofactor of A (A[row][col] = M[col*4+row])
        auto A = [&](int row, int col) { return M[col * 4 + row]; };
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) {
                int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
                C[i * 3 + j] = A(i1, j1) * A(i2, j2) - A(i1, j2) * A(i2, j1);
            }
        double det = A(0, 0) * C[0] + A(0, 1) * C[1] + A(0, 2) * C[2];
        const bool mirror = det < 0;
        for (double &c : C)
            c = mirror ? -c : c;

        for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
            const tinygltf::Primitive &p = mesh.primitives[pi];
            auto fail = [&](const std::string &what) {
                return mb_error_set(err, MB_ERR_INPUT, "%s: mesh %d primitive %zu: %s", path, in.mesh, pi, what.c_str());
            };
            int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
            if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
                mode != TINYGLTF_MODE_TRIANGLE_FAN) {
                if (mode < 0 || mode > TINYGLTF_MODE_TRIANGLE_FAN)
                    return fail("unknown mode " + std::to_string(mode));
                ++li.primitives_skipped;
                continue;
            }
            auto attr = [&](const char *name) {
                auto it = p.attributes.find(name);
                return it == p.attributes.end() ? -1 : it->second;
            };
            int apos = attr("POSITION"), anrm = attr("NORMAL"), auv = attr("TEXCOORD_0"), acol = attr("COLOR_0");
            if (apos < 0)
                return fail("no POSITION attribute");
            if (!read_accessor(r, apos, 3, 3, pos, nullptr))
                return fail("POSITION " + r.why);
            const size_t nv = pos.size() / 3;
            auto same_count = [&](const char *name, size_t values, int nc) -> bool {
                if (values / size_t(nc) != nv) {
                    r.why = std::string(name) + " has " + std::to_string(values / size_t(nc)) +
                            " elements, POSITION has " + std::to_string(nv);
                    return false;
                }
                return true;
            };
            int ncol = 0;
            nrm.clear(), uv.clear(), col.clear();
            if (anrm >= 0 && (!read_accessor(r, anrm, 3, 3, nrm, nullptr) || !same_count("NORMAL", nrm.size(), 3)))
                return fail(r.why);
            if (auv >= 0 && (!read_accessor(r, auv, 2, 2, uv, nullptr) || !same_count("TEXCOORD_0", uv.size(), 2)))
                return fail(r.why);
            if (acol >= 0 && (!read_accessor(r, acol, 3, 4, col, &ncol) || !same_count("COLOR_0", col.size(), ncol)))
                return fail(r.why);
            if (p.indices >= 0) {
                const tinygltf::Accessor *ia =
                    size_t(p.indices) < model.accessors.size() ? &model.accessors[size_t(p.indices)] : nullptr;
                if (ia && ia->componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                    ia->componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                    ia->componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
                    return fail("indices have componentType " + std::to_string(ia->componentType) +
                                " (u8, u16 or u32 expected)");
                if (!read_accessor(r, p.indices, 1, 1, idx, nullptr))
                    return fail("indices " + r.why);
                for (size_t k = 0; k < idx.size(); ++k)
                    if (idx[k] >= nv)
                        return fail("index " + std::to_string(idx[k]) + " (element " + std::to_string(k) +
                                    ") out of range: " + std::to_string(nv) + " vertices");
            } else {
                idx.resize(nv);
                for (size_t k = 0; k < nv; ++k)
                    idx[k] = uint32_t(k);
            }
            primitive_triangles(mode, idx, tris);
            ++li.primitives_loaded;
            uint32_t mat = p.material >= 0 ? uint32_t(p.material) : default_material;
            // Primitives that differ only in indices (typically one per material) share their
            // vertices: append them once per instance, so the topology stays connected.
            const std::array<int, 5> key = {int(ii), apos, anrm, auv, acol};
            auto seen = shared.find(key);
            if (seen != shared.end()) {
                append_triangles(b, tris, seen->second, mirror, mat);
                continue;
            }
            const size_t base = b.positions.size() / 3;
            if (base + nv > UINT32_MAX)
                return fail("more than 2^32 vertices in total");
            shared[key] = uint32_t(base);

            for (size_t v = 0; v < nv; ++v) {
                const double *q = &pos[3 * v];
                for (int row = 0; row < 3; ++row)
                    b.positions.push_back(A(row, 0) * q[0] + A(row, 1) * q[1] + A(row, 2) * q[2] + M[12 + row]);
            }
            if (anrm >= 0) {
                for (size_t v = 0; v < nv; ++v) {
                    const float *q = &nrm[3 * v];
                    double t[3];
                    for (int row = 0; row < 3; ++row)
                        t[row] = C[row * 3 + 0] * q[0] + C[row * 3 + 1] * q[1] + C[row * 3 + 2] * q[2];
                    double len = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
                    for (int row = 0; row < 3; ++row)
                        b.normals.push_back(len > 0 ? float(t[row] / len) : 0.0f);
                }
            } else {
                b.all_have_normals = false;
            }
            if (auv >= 0) {
                if (!b.any_uvs)
                    b.vertex_uvs.assign(2 * base, 0.0f); // earlier primitives had none
                b.any_uvs = true;
                b.vertex_uvs.insert(b.vertex_uvs.end(), uv.begin(), uv.end());
            } else if (b.any_uvs) {
                b.vertex_uvs.insert(b.vertex_uvs.end(), 2 * nv, 0.0f);
            }
            if (acol >= 0) {
                if (!b.any_colors)
                    b.colors.assign(4 * base, 1.0f);
                b.any_colors = true;
                for (size_t v = 0; v < nv; ++v)
                    for (int c = 0; c < 4; ++c)
                        b.colors.push_back(c < ncol ? col[v * size_t(ncol) + size_t(c)] : 1.0f);
            } else if (b.any_colors) {
                b.colors.insert(b.colors.end(), 4 * nv, 1.0f);
            }
            append_triangles(b, tris, uint32_t(base), mirror, mat);
        }
    }
    if (info)
        *info = li;
    const size_t nv = b.positions.size() / 3, nt = b.indices.size() / 3;
    if (nt == 0)
        return mb_error_set(err, MB_ERR_INPUT, "%s: no triangles in the default scene (%zu mesh instances, %zu "
                            "point/line primitives skipped)", path, li.mesh_instances, li.primitives_skipped);

    const bool with_normals = b.all_have_normals && !b.normals.empty();
    mb_result res = mb_mesh_alloc(out, nv, nt, with_normals, b.any_colors, b.any_uvs, err);
    if (res != MB_OK)
        return res;
    std::memcpy(out->positions, b.positions.data(), b.positions.size() * sizeof(double));
    std::memcpy(out->indices, b.indices.data(), b.indices.size() * sizeof(uint32_t));
    if (with_normals)
        std::memcpy(out->normals, b.normals.data(), b.normals.size() * sizeof(float));
    if (b.any_colors)
        std::memcpy(out->colors, b.colors.data(), b.colors.size() * sizeof(float));
    if (b.any_uvs)
        for (size_t i = 0; i < 3 * nt; ++i) {
            out->uvs[2 * i] = b.vertex_uvs[2 * size_t(b.indices[i])];
            out->uvs[2 * i + 1] = b.vertex_uvs[2 * size_t(b.indices[i]) + 1];
        }
    if (with_materials) {
        size_t nm = model.materials.size() + (need_default ? 1 : 0);
        out->materials = static_cast<mb_material *>(std::calloc(nm, sizeof(mb_material)));
        out->triangle_materials = static_cast<uint32_t *>(std::calloc(nt, sizeof(uint32_t)));
        if (!out->materials || !out->triangle_materials) {
            mb_mesh_free(out);
            return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for materials", path);
        }
        out->material_count = nm;
        for (size_t i = 0; i < nm; ++i) {
            mb_material &d = out->materials[i];
            const tinygltf::Material *s = i < model.materials.size() ? &model.materials[i] : nullptr;
            std::snprintf(d.name, sizeof d.name, "%s", s ? s->name.c_str() : "default");
            for (int c = 0; c < 4; ++c)
                d.base_color[c] = s && s->pbrMetallicRoughness.baseColorFactor.size() == 4
                                      ? float(s->pbrMetallicRoughness.baseColorFactor[size_t(c)]) : 1.0f;
            d.metallic = s ? float(s->pbrMetallicRoughness.metallicFactor) : 1.0f;
            d.roughness = s ? float(s->pbrMetallicRoughness.roughnessFactor) : 1.0f;
        }
        std::memcpy(out->triangle_materials, b.triangle_materials.data(), nt * sizeof(uint32_t));
    }
    return MB_OK;
}

// ------------------------------------------------------------------ writing

// One glTF vertex: a corner's source vertex plus the per-corner attributes that can split it.
struct CornerKey {
    uint32_t vertex;
    float normal[3];
    float uv[2];
    float tangent[4];
    bool operator==(const CornerKey &o) const { return std::memcmp(this, &o, sizeof *this) == 0; }
};

struct CornerKeyHash {
    size_t operator()(const CornerKey &k) const
    {
        // FNV-1a over the bytes: keys are memcmp-compared, so hashing the bytes is consistent.
        const unsigned char *p = reinterpret_cast<const unsigned char *>(&k);
        uint64_t h = 1469598103934665603ull;
        for (size_t i = 0; i < sizeof k; ++i)
            h = (h ^ p[i]) * 1099511628211ull;
        return size_t(h);
    }
};

// Unit length, or (0, 0, 1) when there is no direction (the validator rejects non-unit normals).
void normalize3(float *v)
{
    double l = std::sqrt(double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2]);
    if (!(l > 1e-20) || !std::isfinite(l)) {
        v[0] = 0, v[1] = 0, v[2] = 1;
        return;
    }
    for (int i = 0; i < 3; ++i)
        v[i] = float(v[i] / l);
}

// Percent-encodes the characters a relative URI path cannot hold literally.
std::string uri_encode(const std::string &s)
{
    static const char *hex = "0123456789ABCDEF";
    std::string r;
    for (unsigned char c : s) {
        if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || std::strchr("-._~", c)) {
            r += char(c);
        } else {
            r += '%';
            r += hex[c >> 4];
            r += hex[c & 15];
        }
    }
    return r;
}

// A URI the exporter may write: relative (no scheme, no leading slash), non-empty.
bool uri_is_relative(const char *u)
{
    if (!u || !*u || u[0] == '/' || u[0] == '\\')
        return false;
    for (const char *p = u; *p && *p != '/'; ++p)
        if (*p == ':')
            return false;
    return true;
}

// Appends bytes to the buffer at a 4-aligned offset and adds a bufferView for them.
int add_view(tinygltf::Model &m, const void *data, size_t bytes, int target)
{
    std::vector<unsigned char> &buf = m.buffers[0].data;
    while (buf.size() % 4)
        buf.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = buf.size();
    v.byteLength = bytes;
    v.target = target;
    const unsigned char *p = static_cast<const unsigned char *>(data);
    buf.insert(buf.end(), p, p + bytes);
    m.bufferViews.push_back(v);
    return int(m.bufferViews.size() - 1);
}

int add_float_accessor(tinygltf::Model &m, const std::vector<float> &values, int ncomp, int type, bool minmax)
{
    tinygltf::Accessor a;
    a.bufferView = add_view(m, values.data(), values.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.count = values.size() / size_t(ncomp);
    a.type = type;
    if (minmax) {
        a.minValues.assign(size_t(ncomp), INFINITY);
        a.maxValues.assign(size_t(ncomp), -INFINITY);
        for (size_t i = 0; i < values.size(); ++i) {
            size_t c = i % size_t(ncomp);
            a.minValues[c] = std::min(a.minValues[c], double(values[i]));
            a.maxValues[c] = std::max(a.maxValues[c], double(values[i]));
        }
    }
    m.accessors.push_back(a);
    return int(m.accessors.size() - 1);
}

bool file_size_is(const std::string &path, size_t size)
{
    struct stat st;
    return stat(path.c_str(), &st) == 0 && size_t(st.st_size) == size;
}

mb_result write_model(const char *path, tinygltf::Model &model, bool binary, mb_error *err)
{
    tinygltf::TinyGLTF writer;
    writer.SetImageWriter(keep_image_uri, nullptr);
    char tmp[4096];
    if (!mb_temp_path(path, tmp, sizeof tmp))
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: path too long", path);
    if (binary) {
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        bool ok = f.is_open() && writer.WriteGltfSceneToStream(&model, f, false, true);
        f.close();
        if (!ok || f.fail()) {
            std::remove(tmp);
            return mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot write: %s", path, std::strerror(errno));
        }
        return mb_commit_file(tmp, path, err);
    }
    // tinygltf writes the .bin at <gltf's directory>/<buffer uri>: write both files into a
    // private temporary directory, then move the .bin and then the .gltf into place, so the
    // .gltf never names a .bin that is not complete.
    std::string final_path(path);
    size_t slash = final_path.rfind('/');
    std::string dir = slash == std::string::npos ? "" : final_path.substr(0, slash + 1);
    std::string name = slash == std::string::npos ? final_path : final_path.substr(slash + 1);
    std::string stem = name.substr(0, name.rfind('.'));
    std::string bin_name = stem + ".bin";
    std::string bin_uri = uri_encode(bin_name);
    std::string tdir(tmp);
    if (mkdir(tdir.c_str(), 0777) != 0)
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot create %s: %s", path, tdir.c_str(), std::strerror(errno));
    std::string tmp_gltf = tdir + "/" + uri_encode(name), tmp_bin = tdir + "/" + bin_uri;
    model.buffers[0].uri = bin_uri;
    bool ok = writer.WriteGltfSceneToFile(&model, tmp_gltf, false, false, true, false);
    // tinygltf does not check its streams: a short .bin (full disk) shows in its size.
    ok = ok && file_size_is(tmp_bin, model.buffers[0].data.size());
    struct stat st;
    ok = ok && stat(tmp_gltf.c_str(), &st) == 0 && st.st_size > 0;
    mb_result res = MB_OK;
    if (!ok)
        res = mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot write (temporary files in %s)", path, tdir.c_str());
    if (res == MB_OK)
        res = mb_commit_file(tmp_bin.c_str(), (dir + bin_name).c_str(), err);
    if (res == MB_OK)
        res = mb_commit_file(tmp_gltf.c_str(), path, err);
    std::remove(tmp_bin.c_str());
    std::remove(tmp_gltf.c_str());
    rmdir(tdir.c_str());
    return res;
}

mb_result write_mesh(const char *path, const mb_mesh *mesh, const mb_gltf_write_options *o, mb_error *err)
{
    if (!mesh || !mesh->positions || !mesh->indices || mesh->triangle_count == 0)
        return mb_error_set(err, MB_ERR_USAGE, "%s: nothing to write (no triangles)", path);
    const bool glb_ext = ends_with_nocase(path, ".glb");
    if (o->binary && ends_with_nocase(path, ".gltf"))
        return mb_error_set(err, MB_ERR_USAGE, "%s: a binary glTF needs the .glb extension", path);
    const bool binary = o->binary || glb_ext;
    if (o->orm_uri && !uri_is_relative(o->orm_uri))
        return mb_error_set(err, MB_ERR_USAGE, "%s: image URI \"%s\" is not a relative URI", path, o->orm_uri);
    if (o->orm_uri && o->mask_uri && !uri_is_relative(o->mask_uri))
        return mb_error_set(err, MB_ERR_USAGE, "%s: image URI \"%s\" is not a relative URI", path, o->mask_uri);
    if (o->normal_uri && !uri_is_relative(o->normal_uri))
        return mb_error_set(err, MB_ERR_USAGE, "%s: image URI \"%s\" is not a relative URI", path, o->normal_uri);
    if (o->corner_tangents && !o->corner_normals && !mesh->normals)
        return mb_error_set(err, MB_ERR_USAGE, "%s: tangents need normals", path);
    for (size_t i = 0; i < 3 * mesh->triangle_count; ++i)
        if (mesh->indices[i] >= mesh->vertex_count)
            return mb_error_set(err, MB_ERR_USAGE, "%s: triangle %zu uses vertex %u of %zu", path, i / 3,
                                unsigned(mesh->indices[i]), mesh->vertex_count);

    const size_t nt = mesh->triangle_count;
    const bool has_normals = o->corner_normals || mesh->normals;
    const bool has_uvs = mesh->uvs != nullptr;
    const bool has_tangents = o->corner_tangents != nullptr;
    const bool has_colors = o->write_colors && mesh->colors;

    // Weld corners into glTF vertices.
    std::unordered_map<CornerKey, uint32_t, CornerKeyHash> ids;
    ids.reserve(3 * nt);
    std::vector<uint32_t> corner_vertex(3 * nt);
    std::vector<uint32_t> source; // glTF vertex -> mesh vertex
    std::vector<float> pos, nrm, uvs, tan, col;
    for (size_t c = 0; c < 3 * nt; ++c) {
        CornerKey k;
        std::memset(&k, 0, sizeof k); // padding bytes take part in hashing and comparison
        k.vertex = mesh->indices[c];
        if (has_normals) {
            const float *n = o->corner_normals ? o->corner_normals + 3 * c : mesh->normals + 3 * size_t(k.vertex);
            std::memcpy(k.normal, n, sizeof k.normal);
            normalize3(k.normal);
        }
        if (has_uvs)
            std::memcpy(k.uv, mesh->uvs + 2 * c, sizeof k.uv);
        if (has_tangents) {
            std::memcpy(k.tangent, o->corner_tangents + 4 * c, sizeof k.tangent);
            normalize3(k.tangent);
            k.tangent[3] = k.tangent[3] < 0 ? -1.0f : 1.0f;
        }
        for (float *x : {k.normal, k.normal + 1, k.normal + 2, k.uv, k.uv + 1, k.tangent, k.tangent + 1, k.tangent + 2})
            *x = *x == 0 ? 0.0f : *x; // -0 and +0 are one vertex
        auto it = ids.emplace(k, uint32_t(source.size()));
        if (it.second) {
            source.push_back(k.vertex);
            const double *p = mesh->positions + 3 * size_t(k.vertex);
            pos.insert(pos.end(), {float(p[0]), float(p[1]), float(p[2])});
            if (has_normals)
                nrm.insert(nrm.end(), k.normal, k.normal + 3);
            if (has_uvs)
                uvs.insert(uvs.end(), k.uv, k.uv + 2);
            if (has_tangents)
                tan.insert(tan.end(), k.tangent, k.tangent + 4);
            if (has_colors)
                for (int i = 0; i < 4; ++i) {
                    float x = mesh->colors[4 * size_t(k.vertex) + size_t(i)];
                    col.push_back(x > 0 ? (x < 1 ? x : 1.0f) : 0.0f); // also maps NaN to 0
                }
        }
        corner_vertex[c] = it.first->second;
    }
    const size_t nv = source.size();
    for (float x : pos)
        if (!std::isfinite(x))
            return mb_error_set(err, MB_ERR_USAGE, "%s: a position is not finite in single precision", path);

    tinygltf::Model m;
    m.asset.version = "2.0";
    m.asset.generator = "maskbake " MB_VERSION_STRING;
    m.buffers.resize(1);

    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.attributes["POSITION"] = add_float_accessor(m, pos, 3, TINYGLTF_TYPE_VEC3, true);
    if (has_normals)
        prim.attributes["NORMAL"] = add_float_accessor(m, nrm, 3, TINYGLTF_TYPE_VEC3, false);
    if (has_tangents)
        prim.attributes["TANGENT"] = add_float_accessor(m, tan, 4, TINYGLTF_TYPE_VEC4, false);
    if (has_uvs)
        prim.attributes["TEXCOORD_0"] = add_float_accessor(m, uvs, 2, TINYGLTF_TYPE_VEC2, false);
    if (has_colors)
        prim.attributes["COLOR_0"] = add_float_accessor(m, col, 4, TINYGLTF_TYPE_VEC4, false);

    // Primitives: one per used material, triangles in mesh order within each.
    std::vector<mb_material> mats;
    std::vector<uint32_t> tri_group(nt, 0);
    size_t groups = 1;
    const bool baked_material = o->orm_uri || o->normal_uri || o->has_factors;
    if (baked_material) {
        mb_material mm{};
        std::snprintf(mm.name, sizeof mm.name, "%s", o->material_name ? o->material_name : "maskbake");
        for (float &c : mm.base_color)
            c = 1;
        // With the ORM texture the texture drives metallic and roughness: the factors are 1.
        mm.metallic = o->orm_uri || !o->has_factors ? 1.0f : o->metallic_factor;
        mm.roughness = o->orm_uri || !o->has_factors ? 1.0f : o->roughness_factor;
        mats.push_back(mm);
    } else if (mesh->materials && mesh->triangle_materials && mesh->material_count) {
        std::vector<int> group_of(mesh->material_count, -1);
        groups = 0;
        for (size_t t = 0; t < nt; ++t) {
            uint32_t mi = mesh->triangle_materials[t];
            if (mi >= mesh->material_count)
                return mb_error_set(err, MB_ERR_USAGE, "%s: triangle %zu uses material %u of %zu", path, t,
                                    unsigned(mi), mesh->material_count);
            if (group_of[mi] < 0) {
                group_of[mi] = int(groups++);
                mats.push_back(mesh->materials[mi]);
            }
            tri_group[t] = uint32_t(group_of[mi]);
        }
    }
    // Index data: u16 when it fits below the primitive-restart value 65535, else u32.
    const bool small = nv < 65535;
    std::vector<unsigned char> index_bytes;
    std::vector<size_t> group_offset(groups), group_count(groups, 0);
    for (size_t t = 0; t < nt; ++t)
        group_count[tri_group[t]] += 3;
    const size_t isz = small ? 2 : 4;
    size_t off = 0;
    for (size_t g = 0; g < groups; ++g) {
        group_offset[g] = off;
        off += group_count[g] * isz;
        off = (off + 3) & ~size_t(3);
    }
    index_bytes.assign(off, 0);
    std::vector<size_t> fill(group_offset);
    for (size_t t = 0; t < nt; ++t)
        for (int k = 0; k < 3; ++k) {
            uint32_t v = corner_vertex[3 * t + size_t(k)];
            size_t &at = fill[tri_group[t]];
            if (small) {
                uint16_t s = uint16_t(v);
                std::memcpy(&index_bytes[at], &s, 2);
            } else {
                std::memcpy(&index_bytes[at], &v, 4);
            }
            at += isz;
        }
    int iview = add_view(m, index_bytes.data(), index_bytes.size(), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    while (m.buffers[0].data.size() % 4)
        m.buffers[0].data.push_back(0);

    tinygltf::Mesh gm;
    gm.name = "low";
    for (size_t g = 0; g < groups; ++g) {
        tinygltf::Accessor a;
        a.bufferView = iview;
        a.byteOffset = group_offset[g];
        a.componentType = small ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
        a.count = group_count[g];
        a.type = TINYGLTF_TYPE_SCALAR;
        m.accessors.push_back(a);
        tinygltf::Primitive p = prim;
        p.indices = int(m.accessors.size() - 1);
        p.material = g < mats.size() ? int(g) : -1;
        gm.primitives.push_back(p);
    }
    m.meshes.push_back(gm);

    for (const mb_material &mm : mats) {
        tinygltf::Material gmat;
        gmat.name = mm.name;
        gmat.pbrMetallicRoughness.baseColorFactor.assign(mm.base_color, mm.base_color + 4);
        gmat.pbrMetallicRoughness.metallicFactor = mm.metallic;
        gmat.pbrMetallicRoughness.roughnessFactor = mm.roughness;
        if (baked_material) {
            // One image, sampler and texture per baked map; the maps share the sampler.
            auto add_texture = [&m](const char *uri, const char *name) {
                if (m.samplers.empty()) {
                    tinygltf::Sampler s;
                    s.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
                    s.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
                    s.wrapS = s.wrapT = TINYGLTF_TEXTURE_WRAP_REPEAT;
                    m.samplers.push_back(s);
                }
                tinygltf::Image img;
                img.uri = uri;
                img.mimeType = "image/png";
                img.name = name;
                m.images.push_back(img);
                tinygltf::Texture tex;
                tex.source = int(m.images.size() - 1);
                tex.sampler = 0;
                m.textures.push_back(tex);
                return int(m.textures.size() - 1);
            };
            if (o->orm_uri) {
                int t = add_texture(o->orm_uri, "orm");
                gmat.occlusionTexture.index = t;
                gmat.pbrMetallicRoughness.metallicRoughnessTexture.index = t;
            }
            if (o->normal_uri)
                gmat.normalTexture.index = add_texture(o->normal_uri, "normal");
            tinygltf::Value::Object extras;
            if (o->mask_uri || o->orm_uri)
                extras["hdrp_mask_map"] = tinygltf::Value(std::string(o->mask_uri ? o->mask_uri : "mask.png"));
            extras["generator"] = tinygltf::Value(std::string("maskbake"));
            gmat.extras = tinygltf::Value(extras);
        }
        m.materials.push_back(gmat);
    }

    tinygltf::Node node;
    node.mesh = 0;
    node.name = "low";
    m.nodes.push_back(node);
    tinygltf::Scene scene;
    scene.nodes.push_back(0);
    m.scenes.push_back(scene);
    m.defaultScene = 0;
    return write_model(path, m, binary, err);
}

} // namespace

extern "C" mb_result mb_gltf_load_mesh_info(const char *path, mb_mesh *out, mb_gltf_load_info *info, mb_error *err)
{
    if (out)
        std::memset(out, 0, sizeof *out);
    if (info)
        std::memset(info, 0, sizeof *info);
    if (!path || !out)
        return mb_error_set(err, MB_ERR_USAGE, "mb_gltf_load_mesh: path and out are required");
    try {
        tinygltf::Model model;
        mb_result r = load_model(path, model, err);
        if (r == MB_OK)
            r = build_mesh(path, model, out, info, err);
        if (r != MB_OK)
            mb_mesh_free(out);
        return r;
    } catch (const std::bad_alloc &) {
        mb_mesh_free(out);
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", path);
    } catch (const std::exception &e) {
        mb_mesh_free(out);
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot load glTF: %s", path, e.what());
    }
}

extern "C" mb_result mb_gltf_load_mesh(const char *path, mb_mesh *out, mb_error *err)
{
    return mb_gltf_load_mesh_info(path, out, nullptr, err);
}

extern "C" mb_result mb_gltf_write(const char *path, const mb_mesh *mesh, const mb_gltf_write_options *opts,
                                   mb_error *err)
{
    mb_gltf_write_options defaults{};
    if (!path)
        return mb_error_set(err, MB_ERR_USAGE, "mb_gltf_write: no path");
    try {
        return write_mesh(path, mesh, opts ? opts : &defaults, err);
    } catch (const std::bad_alloc &) {
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", path);
    } catch (const std::exception &e) {
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot write glTF: %s", path, e.what());
    }
}

extern "C" mb_result mb_gltf_save_mesh(const char *path, const mb_mesh *mesh, mb_error *err)
{
    mb_gltf_write_options o{};
    o.write_colors = 1;
    return mb_gltf_write(path, mesh, &o, err);
}
