// gltf_tinygltf.cpp - glTF 2.0 reading through tinygltf (Debian's compiled
// libtinygltf.so, so TINYGLTF_IMPLEMENTATION is NOT defined here). The rules are documented
// in gltf_tinygltf.h. Nothing C++ escapes: every entry point catches and returns a result.
#include "mesh/gltf_tinygltf.h"
#include "mesh/mesh_format.h"
#include "mesh/references.h"

#include <meshoptimizer.h>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <fstream>
#include <map>
#include <new>
#include <set>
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

// Image pixels are never needed to build a mesh, and a missing texture must not fail a mesh
// load: accept every image without decoding it.
bool skip_image(tinygltf::Image *, const int, std::string *, std::string *, int, int,
                const unsigned char *, int, void *)
{
    return true;
}

// ------------------------------------------------------------------ accessor decoding

// The bytes of every bufferView: a range of its buffer, or the data an EXT_meshopt_compression
// view decoded to (which replaces the view's own range in the fallback buffer).
struct Reader {
    const tinygltf::Model &model;
    const std::vector<std::vector<unsigned char>> &decoded_views; // per view
    const std::vector<char> &view_is_decoded;                     // per view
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
inline double component_value(float x, bool) { return x; }
inline double component_value(int8_t x, bool n) { return n ? std::max(x / 127.0, -1.0) : x; }
inline double component_value(uint8_t x, bool n) { return n ? x / 255.0 : x; }
inline double component_value(int16_t x, bool n) { return n ? std::max(x / 32767.0, -1.0) : x; }
inline double component_value(uint16_t x, bool n) { return n ? x / 65535.0 : x; }
inline double component_value(uint32_t x, bool n) { return n ? x / 4294967295.0 : x; }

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
    const unsigned char *start;
    size_t len = v.byteLength;
    if (r.view_is_decoded[size_t(view_index)]) {
        start = r.decoded_views[size_t(view_index)].data(); // its size is byteLength (checked when decoded)
    } else {
        if (v.buffer < 0 || size_t(v.buffer) >= m.buffers.size()) {
            r.why = "bufferView " + std::to_string(view_index) + " names buffer " + std::to_string(v.buffer) +
                    ", which does not exist";
            return nullptr;
        }
        const std::vector<unsigned char> &data = m.buffers[size_t(v.buffer)].data;
        if (v.byteOffset > data.size() || v.byteLength > data.size() - v.byteOffset) {
            r.why = "bufferView " + std::to_string(view_index) + " (offset " + std::to_string(v.byteOffset) +
                    ", length " + std::to_string(v.byteLength) + ") exceeds buffer " + std::to_string(v.buffer) +
                    " (" + std::to_string(data.size()) + " bytes)";
            return nullptr;
        }
        start = data.data() + v.byteOffset;
    }
    if (count > 0) {
        bool ok = offset <= len && elem <= len - offset &&
                  (count - 1) <= (len - offset - elem) / (stride ? stride : 1);
        if (!ok) {
            r.why = std::to_string(count) + " elements of " + std::to_string(elem) + " bytes, stride " +
                    std::to_string(stride) + ", from offset " + std::to_string(offset) + " exceed bufferView " +
                    std::to_string(view_index) + " (" + std::to_string(len) + " bytes)";
            return nullptr;
        }
    }
    return start;
}

// An accessor without a bufferView is all zeros plus its sparse values, so its count is not
// bounded by any data in the file: cap it (16M elements) rather than trust it.
constexpr size_t MAX_DATALESS_ELEMENTS = size_t(1) << 24;

// Where an accessor's elements are, every range already checked against its data.
struct Layout {
    size_t count = 0;
    int ncomp = 0, ctype = 0;
    bool normalized = false, is_float = false;
    const unsigned char *base = nullptr; // first element, or NULL: all zeros
    size_t stride = 0;
    size_t sparse_count = 0;
    int sparse_index_type = 0;
    const unsigned char *sparse_indices = nullptr, *sparse_values = nullptr;
};

// Validates accessor `index` (type with ncomp_min..ncomp_max components, a glTF component
// type, every byte it names inside its buffer view and buffer, sparse indices and values
// included) and fills its layout. Nothing is allocated, so a hostile count costs nothing.
bool accessor_layout(Reader &r, int index, int ncomp_min, int ncomp_max, Layout &l)
{
    const tinygltf::Model &m = r.model;
    if (index < 0 || size_t(index) >= m.accessors.size()) {
        r.why = "accessor " + std::to_string(index) + " does not exist";
        return false;
    }
    const tinygltf::Accessor &a = m.accessors[size_t(index)];
    const std::string name = "accessor " + std::to_string(index) + ": ";
    const int nc = component_count(a.type), cs = component_size(a.componentType);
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
    l = Layout{};
    l.count = a.count;
    l.ncomp = nc;
    l.ctype = a.componentType;
    l.normalized = a.normalized;
    l.is_float = a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT;
    const size_t elem = size_t(nc) * size_t(cs);
    if (a.bufferView >= 0) {
        if (size_t(a.bufferView) >= m.bufferViews.size()) {
            r.why = name + "bufferView " + std::to_string(a.bufferView) + " does not exist";
            return false;
        }
        int stride = a.ByteStride(m.bufferViews[size_t(a.bufferView)]);
        if (stride <= 0) {
            r.why = name + "invalid byteStride " + std::to_string(m.bufferViews[size_t(a.bufferView)].byteStride) +
                    " for its component type";
            return false;
        }
        const unsigned char *view = view_range(r, a.bufferView, a.byteOffset, a.count, size_t(stride), elem);
        if (!view) {
            r.why = name + r.why;
            return false;
        }
        l.base = view + a.byteOffset;
        l.stride = size_t(stride);
    } else if (a.count > MAX_DATALESS_ELEMENTS) {
        r.why = name + "count " + std::to_string(a.count) + " without a bufferView exceeds the limit of " +
                std::to_string(MAX_DATALESS_ELEMENTS);
        return false;
    }
    if (a.sparse.isSparse && (a.sparse.count < 1 || size_t(a.sparse.count) > a.count)) {
        r.why = name + "sparse count " + std::to_string(a.sparse.count) + " outside 1.." + std::to_string(a.count) +
                " (the accessor's count)";
        return false;
    }
    if (a.sparse.isSparse) {
        const size_t n = size_t(a.sparse.count);
        const int ict = a.sparse.indices.componentType;
        const size_t isz = size_t(component_size(ict));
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
        const unsigned char *ib =
            view_range(r, a.sparse.indices.bufferView, size_t(a.sparse.indices.byteOffset), n, isz, isz);
        const unsigned char *vb =
            ib ? view_range(r, a.sparse.values.bufferView, size_t(a.sparse.values.byteOffset), n, elem, elem) : nullptr;
        if (!ib || !vb) {
            r.why = name + "sparse: " + r.why;
            return false;
        }
        l.sparse_count = n;
        l.sparse_index_type = ict;
        l.sparse_indices = ib + a.sparse.indices.byteOffset;
        l.sparse_values = vb + a.sparse.values.byteOffset;
    }
    return true;
}

// Calls store(i, v) for each of the count elements at base (stride bytes apart) of ncomp
// S-typed components, v holding the element's values as doubles.
template <typename S, typename F>
void visit_run(const unsigned char *base, size_t count, size_t stride, int ncomp, bool normalized, F &store)
{
    double v[4] = {0, 0, 0, 0};
    for (size_t i = 0; i < count; ++i) {
        const unsigned char *p = base + i * stride;
        for (int c = 0; c < ncomp; ++c) {
            S x;
            std::memcpy(&x, p + size_t(c) * sizeof(S), sizeof(S));
            v[c] = component_value(x, normalized);
        }
        store(i, v);
    }
}

template <typename F>
void visit_typed(int ctype, const unsigned char *base, size_t count, size_t stride, int ncomp, bool normalized,
                 F &store)
{
    switch (ctype) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: visit_run<float>(base, count, stride, ncomp, normalized, store); break;
    case TINYGLTF_COMPONENT_TYPE_BYTE: visit_run<int8_t>(base, count, stride, ncomp, normalized, store); break;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        visit_run<uint8_t>(base, count, stride, ncomp, normalized, store);
        break;
    case TINYGLTF_COMPONENT_TYPE_SHORT: visit_run<int16_t>(base, count, stride, ncomp, normalized, store); break;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
        visit_run<uint16_t>(base, count, stride, ncomp, normalized, store);
        break;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        visit_run<uint32_t>(base, count, stride, ncomp, normalized, store);
        break;
    }
}

// Decodes every element of a checked layout in order through store(i, v) (zeros where the
// accessor has no bufferView), then each sparse substitution through store(target, v), so a
// store that writes element i to its place ends with the accessor's values. Returns false,
// with r.why, when a sparse index is out of range (then nothing is substituted).
template <typename F>
bool visit_accessor(Reader &r, const Layout &l, F &&store)
{
    if (l.base) {
        visit_typed(l.ctype, l.base, l.count, l.stride, l.ncomp, l.normalized, store);
    } else {
        const double zero[4] = {0, 0, 0, 0};
        for (size_t i = 0; i < l.count; ++i)
            store(i, zero);
    }
    if (!l.sparse_count)
        return true;
    std::vector<size_t> targets(l.sparse_count);
    bool in_range = true;
    auto target_of = [&](size_t k, const double *v) {
        targets[k] = size_t(v[0]);
        if (v[0] >= double(l.count) && in_range) {
            in_range = false;
            r.why = "sparse index " + std::to_string(size_t(v[0])) + " out of range (count " +
                    std::to_string(l.count) + ")";
        }
    };
    visit_typed(l.sparse_index_type, l.sparse_indices, l.sparse_count, size_t(component_size(l.sparse_index_type)), 1,
                false, target_of);
    if (!in_range)
        return false;
    auto substitute = [&](size_t k, const double *v) { store(targets[k], v); };
    visit_typed(l.ctype, l.sparse_values, l.sparse_count, size_t(l.ncomp) * size_t(component_size(l.ctype)), l.ncomp,
                l.normalized, substitute);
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
    int node;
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
            out.push_back(Instance{n.mesh, f.world, node});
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

// ------------------------------------------------------------------ reading files

// Opens a file for reading and checks, on the open descriptor, that it is a regular file with
// data. O_NONBLOCK keeps open() of a FIFO from waiting for a writer. Returns the descriptor,
// or -1 with why set ("is a directory", "No such file or directory", ...).
int open_regular(const std::string &path, size_t &size, std::string &why, int &errnum)
{
    errnum = 0;
    int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        errnum = errno;
        why = std::strerror(errnum);
        return -1;
    }
    struct stat st;
    const char *problem = fstat(fd, &st) != 0   ? std::strerror(errno)
                          : S_ISDIR(st.st_mode) ? "is a directory"
                                                : mb_file_status_problem(&st);
    if (problem) {
        why = problem;
        close(fd);
        return -1;
    }
    size = size_t(st.st_size);
    return fd;
}

// Reads n bytes at offset; false on a short read (a file truncated while we read it) or an error.
bool read_at(int fd, size_t offset, void *dst, size_t n)
{
    unsigned char *p = static_cast<unsigned char *>(dst);
    while (n > 0) {
        ssize_t k = pread(fd, p, n, off_t(offset));
        if (k < 0 && errno == EINTR)
            continue;
        if (k == 0)
            errno = 0; // end of file: no system error to report
        if (k <= 0)
            return false;
        p += k, offset += size_t(k), n -= size_t(k);
    }
    return true;
}

// A glTF file split as the loader needs it: the JSON text and, for a GLB, its BIN chunk.
struct FileParts {
    std::string json;
    std::vector<unsigned char> bin;
    bool glb = false, has_bin = false;
};

uint32_t le32(const unsigned char *p)
{
    return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

// Reads a .gltf (the JSON) or a .glb (chosen by content, not by name: a .gltf that is really a
// GLB still loads). The GLB's BIN chunk is read straight into its own vector, which becomes
// buffer 0's data without a copy.
mb_result read_gltf_file(const char *path, FileParts &out, mb_error *err)
{
    size_t size = 0;
    std::string why;
    int errnum;
    int fd = open_regular(path, size, why, errnum);
    if (fd < 0)
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot open: %s", path, why.c_str());
    struct Closer {
        int fd;
        ~Closer() { close(fd); }
    } closer{fd};
    auto short_read = [&]() {
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot read: %s", path,
                            errno ? std::strerror(errno) : "the file shrank while it was read");
    };
    unsigned char head[20] = {0};
    const size_t head_len = std::min(size, sizeof head);
    if (!read_at(fd, 0, head, head_len))
        return short_read();
    out.glb = head_len >= 4 && std::memcmp(head, "glTF", 4) == 0;
    if (!out.glb) {
        out.json.resize(size);
        return read_at(fd, 0, &out.json[0], size) ? MB_OK : short_read();
    }
    auto bad = [&](const std::string &what) {
        return mb_error_set(err, MB_ERR_INPUT, "%s: invalid GLB: %s", path, what.c_str());
    };
    if (head_len < 20)
        return bad("the file ends inside the 20-byte header (" + std::to_string(size) + " bytes)");
    const uint32_t version = le32(head + 4), length = le32(head + 8);
    const uint32_t json_length = le32(head + 12), json_type = le32(head + 16);
    if (version != 2)
        return bad("container version " + std::to_string(version) + " (maskbake reads version 2)");
    if (length < 20)
        return bad("the header says the file has " + std::to_string(length) + " bytes, less than the header");
    if (length > size)
        return bad("the header says " + std::to_string(length) + " bytes but the file has " + std::to_string(size) +
                   " (truncated?)");
    if (json_type != 0x4E4F534Au)
        return bad("the first chunk is not JSON");
    if (json_length == 0 || uint64_t(json_length) > uint64_t(length) - 20)
        return bad("the JSON chunk (" + std::to_string(json_length) + " bytes) does not fit in the file's " +
                   std::to_string(length) + " bytes");
    out.json.resize(json_length);
    if (!read_at(fd, 20, &out.json[0], json_length))
        return short_read();
    // Chunks start 4-byte aligned; the BIN chunk, when present, comes second. Chunks of other
    // types are skipped, as the specification asks of readers.
    const uint64_t at = (20 + uint64_t(json_length) + 3) & ~uint64_t(3);
    if (at + 8 <= length) {
        unsigned char ch[8];
        if (!read_at(fd, size_t(at), ch, 8))
            return short_read();
        const uint32_t bin_length = le32(ch), bin_type = le32(ch + 4);
        if (bin_type == 0x004E4942u) {
            if (uint64_t(bin_length) > length - at - 8)
                return bad("the BIN chunk (" + std::to_string(bin_length) + " bytes) runs past the end of the file (" +
                           std::to_string(length) + " bytes)");
            out.bin.resize(bin_length);
            if (bin_length && !read_at(fd, size_t(at + 8), out.bin.data(), bin_length))
                return short_read();
            out.has_bin = true;
        }
    }
    return MB_OK;
}

// ------------------------------------------------------------------ buffers and URIs

// Decodes %XX escapes of a relative URI into the file name it stands for.
std::string uri_decode(const std::string &s)
{
    auto hex = [](char c) {
        return c >= '0' && c <= '9'   ? c - '0'
               : c >= 'a' && c <= 'f' ? c - 'a' + 10
               : c >= 'A' && c <= 'F' ? c - 'A' + 10
                                      : -1;
    };
    std::string r;
    r.reserve(s.size());
    for (size_t i = 0; i < s.size(); ++i) {
        int h, l;
        if (s[i] == '%' && i + 2 < s.size() && (h = hex(s[i + 1])) >= 0 && (l = hex(s[i + 2])) >= 0) {
            r += char(h * 16 + l);
            i += 2;
        } else {
            r += s[i];
        }
    }
    return r;
}

// Decodes RFC 4648 base64 (with or without '=' padding); false on any other character.
bool base64_decode(const char *s, size_t n, std::vector<unsigned char> &out)
{
    auto value = [](unsigned char c) {
        return c >= 'A' && c <= 'Z'   ? c - 'A'
               : c >= 'a' && c <= 'z' ? c - 'a' + 26
               : c >= '0' && c <= '9' ? c - '0' + 52
               : c == '+'             ? 62
               : c == '/'             ? 63
                                      : -1;
    };
    while (n > 0 && s[n - 1] == '=')
        --n;
    out.clear();
    out.reserve(n / 4 * 3 + 3);
    uint32_t acc = 0;
    int bits = 0;
    for (size_t i = 0; i < n; ++i) {
        int v = value(static_cast<unsigned char>(s[i]));
        if (v < 0)
            return false;
        acc = ((acc << 6) | uint32_t(v)) & 0xFFFFu; // only the bits not yet emitted matter
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out.push_back(static_cast<unsigned char>(acc >> bits));
        }
    }
    return true;
}

// ------------------------------------------------------------------ what the JSON asks for

using json = nlohmann::json;

// A member that is a non-negative integer.
bool json_size(const json &o, const char *key, size_t &out)
{
    auto it = o.find(key);
    if (it == o.end() || !it->is_number_unsigned())
        return false;
    out = it->get<size_t>();
    return true;
}

// o[a][b]... as an object, or NULL.
const json *json_object(const json &o, std::initializer_list<const char *> keys)
{
    const json *at = &o;
    for (const char *k : keys) {
        if (!at->is_object())
            return nullptr;
        auto it = at->find(k);
        if (it == at->end())
            return nullptr;
        at = &*it;
    }
    return at->is_object() ? at : nullptr;
}

bool json_has_string(const json &doc, const char *array, const char *value)
{
    auto it = doc.find(array);
    if (it == doc.end() || !it->is_array())
        return false;
    for (const json &e : *it)
        if (e.is_string() && e.get_ref<const std::string &>() == value)
            return true;
    return false;
}

// Required extensions maskbake honours: those it decodes, and those that only add shading,
// lights, texture formats or metadata, so that geometry and UVs read the same without them.
bool required_extension_supported(const std::string &e)
{
    static const char *const exact[] = {"KHR_mesh_quantization", "EXT_meshopt_compression",
                                        "KHR_lights_punctual",   "KHR_xmp",
                                        "KHR_xmp_json_ld",       "KHR_animation_pointer",
                                        "EXT_lights_image_based"};
    static const char *const prefixes[] = {"KHR_materials_", "KHR_texture_", "EXT_texture_"};
    for (const char *x : exact)
        if (e == x)
            return true;
    for (const char *p : prefixes)
        if (e.compare(0, std::strlen(p), p) == 0)
            return true;
    return false;
}

// Runs before any buffer is read, so an unsupported file is named as such instead of failing
// later on the data that extension changed.
mb_result check_required_extensions(const char *path, const json &doc, mb_error *err)
{
    auto it = doc.find("extensionsRequired");
    if (it == doc.end())
        return MB_OK;
    if (!it->is_array())
        return mb_error_set(err, MB_ERR_INPUT, "%s: extensionsRequired is not an array", path);
    for (const json &e : *it) {
        if (!e.is_string())
            return mb_error_set(err, MB_ERR_INPUT, "%s: extensionsRequired holds a non-string", path);
        const std::string &name = e.get_ref<const std::string &>();
        if (name == "KHR_draco_mesh_compression")
            return mb_error_set(err, MB_ERR_INPUT,
                                "%s: uses KHR_draco_mesh_compression, which maskbake does not decode: re-export the "
                                "file without Draco compression", path);
        if (!required_extension_supported(name))
            return mb_error_set(err, MB_ERR_INPUT,
                                "%s: uses %s, a required glTF extension that maskbake does not support: re-export "
                                "the file without it", path, one_line(name).c_str());
    }
    return MB_OK;
}

// A file may list KHR_draco_mesh_compression in extensionsUsed only, as an optional extension
// whose primitives also carry uncompressed accessors. One whose Draco primitives' accessors
// have no bufferView holds its geometry only in the Draco data: name Draco for it, not the
// accessor that tinygltf would find empty.
mb_result check_draco_fallbacks(const char *path, const json &doc, mb_error *err)
{
    if (!json_has_string(doc, "extensionsUsed", "KHR_draco_mesh_compression"))
        return MB_OK;
    auto meshes = doc.find("meshes"), accessors = doc.find("accessors");
    if (meshes == doc.end() || !meshes->is_array())
        return MB_OK;
    auto has_data = [&](const json &index) {
        if (!index.is_number_unsigned() || accessors == doc.end() || !accessors->is_array() ||
            index.get<size_t>() >= accessors->size())
            return true; // tinygltf names a bad index
        const json &a = (*accessors)[index.get<size_t>()];
        return !a.is_object() || a.contains("bufferView") || a.contains("sparse");
    };
    for (size_t m = 0; m < meshes->size(); ++m) {
        const json &mesh = (*meshes)[m];
        if (!mesh.is_object())
            continue;
        auto pit = mesh.find("primitives");
        if (pit == mesh.end() || !pit->is_array())
            continue;
        for (size_t i = 0; i < pit->size(); ++i) {
            const json &p = (*pit)[i];
            if (!p.is_object() || !json_object(p, {"extensions", "KHR_draco_mesh_compression"}))
                continue;
            bool data = !p.contains("indices") || has_data(p["indices"]);
            auto attrs = p.find("attributes");
            if (attrs != p.end() && attrs->is_object())
                for (auto it = attrs->begin(); it != attrs->end(); ++it)
                    data = data && has_data(it.value());
            if (!data)
                return mb_error_set(err, MB_ERR_INPUT,
                                    "%s: mesh %zu primitive %zu is compressed with KHR_draco_mesh_compression (listed "
                                    "in extensionsUsed) and has no uncompressed data, and maskbake does not decode "
                                    "Draco: re-export the file without Draco compression", path, m, i);
        }
    }
    return MB_OK;
}

// tinygltf parses this 4-byte buffer in place of every real one; the data read here is
// swapped in afterwards, so no buffer is read or copied twice.
const char *const PLACEHOLDER_URI = "data:application/octet-stream;base64,AAAAAA==";

bool uri_has_scheme(const std::string &uri)
{
    size_t colon = uri.find(':');
    if (colon == std::string::npos || colon == 0)
        return false;
    for (size_t i = 0; i < colon; ++i) {
        char c = uri[i];
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '+' || c == '-' || c == '.'))
            return false;
    }
    return true;
}

// Fills data[i] with buffer i's bytes (its GLB BIN chunk, data URI or file, exactly
// byteLength of them) and replaces its JSON by the placeholder. Buffers that only back
// EXT_meshopt_compression views (fallbacks) stay empty: they are never read.
mb_result load_buffers(const char *path, FileParts &parts, json &doc, std::vector<std::vector<unsigned char>> &data,
                       mb_error *err)
{
    auto list = doc.find("buffers");
    if (list == doc.end() || !list->is_array())
        return MB_OK; // tinygltf judges whether the file may lack buffers
    const std::string full(path);
    const size_t slash = full.rfind('/');
    const std::string dir = slash == std::string::npos ? "" : full.substr(0, slash + 1);
    const bool meshopt = json_has_string(doc, "extensionsUsed", "EXT_meshopt_compression") ||
                         json_has_string(doc, "extensionsRequired", "EXT_meshopt_compression");
    data.resize(list->size());
    for (size_t i = 0; i < list->size(); ++i) {
        json &b = (*list)[i];
        size_t length;
        if (!b.is_object() || !json_size(b, "byteLength", length))
            continue; // tinygltf names the problem
        auto fail = [&](const std::string &what) {
            return mb_error_set(err, MB_ERR_INPUT, "%s: buffer %zu %s", path, i, what.c_str());
        };
        auto u = b.find("uri");
        const std::string uri = u != b.end() && u->is_string() ? u->get<std::string>() : "";
        const json *ext = json_object(b, {"extensions", "EXT_meshopt_compression"});
        const bool fallback = ext && ext->value("fallback", false);
        std::vector<unsigned char> &d = data[i];
        if (fallback) {
            // never read: each of its views is decoded from its compressed copy
        } else if (uri.empty()) {
            if (parts.glb && i == 0) {
                if (!parts.has_bin)
                    return fail("refers to the GLB's BIN chunk, which the file does not have");
                if (length > parts.bin.size())
                    return fail("has byteLength " + std::to_string(length) + " but the GLB's BIN chunk holds " +
                                std::to_string(parts.bin.size()) + " bytes");
                d.swap(parts.bin);
                d.resize(length);
            } else if (!meshopt) {
                return fail("has no uri (only the first buffer of a GLB may omit it)");
            } // else: EXT_meshopt_compression's placeholder for uncompressed data that is not stored
        } else if (uri.compare(0, 5, "data:") == 0) {
            size_t comma = uri.find(',');
            if (comma == std::string::npos || comma < 7 || uri.compare(comma - 7, 7, ";base64") != 0)
                return fail("has a data URI that is not base64");
            if (!base64_decode(uri.data() + comma + 1, uri.size() - comma - 1, d))
                return fail("has a data URI with invalid base64");
            if (d.size() < length)
                return fail("has a data URI of " + std::to_string(d.size()) + " bytes, fewer than its byteLength " +
                            std::to_string(length));
            d.resize(length);
        } else {
            if (uri_has_scheme(uri))
                return fail("names \"" + one_line(uri) + "\", which is not a relative file URI");
            const std::string name = uri_decode(uri);
            const std::string file = name[0] == '/' ? name : dir + name;
            size_t size = 0;
            std::string why;
            int errnum;
            int fd = open_regular(file, size, why, errnum);
            if (fd < 0)
                return fail(errnum == ENOENT ? "file " + file + " is missing"
                                             : "file " + file + (errnum ? " cannot be opened: " : " ") + why);
            if (size < length) {
                close(fd);
                return fail("file " + file + " has " + std::to_string(size) + " bytes, fewer than its byteLength " +
                            std::to_string(length));
            }
            d.resize(length);
            bool ok = read_at(fd, 0, d.data(), length);
            close(fd);
            if (!ok)
                return fail("file " + file + " cannot be read: " +
                            (errno ? std::strerror(errno) : "the file shrank while it was read"));
        }
        b["uri"] = PLACEHOLDER_URI;
        b["byteLength"] = 4;
    }
    return MB_OK;
}

// Decodes every bufferView that carries EXT_meshopt_compression with Debian's meshoptimizer
// (attribute, triangle and index codecs, then the octahedral, quaternion or exponential filter)
// into decoded[view], after checking the specification's rules for the extension object.
mb_result decode_meshopt_views(const char *path, const json &doc,
                               const std::vector<std::vector<unsigned char>> &buffers,
                               std::vector<std::vector<unsigned char>> &decoded, std::vector<char> &is_decoded,
                               mb_error *err)
{
    auto views = doc.find("bufferViews");
    if (views == doc.end() || !views->is_array())
        return MB_OK;
    decoded.resize(views->size());
    is_decoded.assign(views->size(), 0);
    for (size_t i = 0; i < views->size(); ++i) {
        const json &v = (*views)[i];
        const json *e = json_object(v, {"extensions", "EXT_meshopt_compression"});
        if (!e)
            continue;
        auto fail = [&](const std::string &what) {
            return mb_error_set(err, MB_ERR_INPUT, "%s: bufferView %zu: EXT_meshopt_compression %s", path, i,
                                what.c_str());
        };
        size_t buffer, offset = 0, length, stride, count, view_length, view_stride;
        if (!json_size(*e, "buffer", buffer) || !json_size(*e, "byteLength", length) ||
            !json_size(*e, "byteStride", stride) || !json_size(*e, "count", count))
            return fail("needs non-negative integers buffer, byteLength, byteStride and count");
        if (e->contains("byteOffset") && !json_size(*e, "byteOffset", offset))
            return fail("byteOffset is not a non-negative integer");
        if (!json_size(v, "byteLength", view_length))
            return fail("sits on a bufferView without a valid byteLength");
        const std::string mode = e->value("mode", std::string()), filter = e->value("filter", std::string("NONE"));
        const bool attributes = mode == "ATTRIBUTES", triangles = mode == "TRIANGLES", indices = mode == "INDICES";
        if (!attributes && !triangles && !indices)
            return fail("mode \"" + one_line(mode) + "\" is not ATTRIBUTES, TRIANGLES or INDICES");
        if (filter != "NONE" && filter != "OCTAHEDRAL" && filter != "QUATERNION" && filter != "EXPONENTIAL")
            return fail("filter \"" + one_line(filter) + "\" is unknown");
        bool stride_ok = attributes ? stride > 0 && stride % 4 == 0 && stride <= 256 : stride == 2 || stride == 4;
        if (filter == "OCTAHEDRAL")
            stride_ok = stride_ok && (stride == 4 || stride == 8);
        if (filter == "QUATERNION")
            stride_ok = stride_ok && stride == 8;
        if (!stride_ok || (!attributes && filter != "NONE") || (triangles && count % 3 != 0))
            return fail("byteStride " + std::to_string(stride) + ", count " + std::to_string(count) + ", mode " + mode +
                        " and filter " + filter + " do not fit together");
        if (json_size(v, "byteStride", view_stride) && view_stride != stride)
            return fail("byteStride " + std::to_string(stride) + " differs from the bufferView's " +
                        std::to_string(view_stride));
        if (count > view_length / stride || count * stride != view_length)
            return fail("count " + std::to_string(count) + " x byteStride " + std::to_string(stride) +
                        " differs from the bufferView's byteLength " + std::to_string(view_length));
        if (buffer >= buffers.size() || offset > buffers[buffer].size() || length > buffers[buffer].size() - offset)
            return fail("data (offset " + std::to_string(offset) + ", " + std::to_string(length) +
                        " bytes) is not inside buffer " + std::to_string(buffer) +
                        (buffer < buffers.size() ? " (" + std::to_string(buffers[buffer].size()) + " bytes)" : ""));
        // The codecs expand at most 64x (an attribute block of 256 elements costs at least 4
        // header bytes per byte of stride); a larger claim is corrupt and must not allocate.
        if (view_length / 64 > length + 64)
            return fail("claims " + std::to_string(view_length) + " bytes from " + std::to_string(length) +
                        ", more than the codecs can expand");
        std::vector<unsigned char> &out = decoded[i];
        out.resize(view_length);
        const unsigned char *src = buffers[buffer].data() + offset;
        int rc = attributes  ? meshopt_decodeVertexBuffer(out.data(), count, stride, src, length)
                 : triangles ? meshopt_decodeIndexBuffer(out.data(), count, stride, src, length)
                             : meshopt_decodeIndexSequence(out.data(), count, stride, src, length);
        if (rc != 0)
            return fail("data is corrupt (meshoptimizer's " + mode + " decoder returned " + std::to_string(rc) + ")");
        if (filter == "OCTAHEDRAL")
            meshopt_decodeFilterOct(out.data(), count, stride);
        else if (filter == "QUATERNION")
            meshopt_decodeFilterQuat(out.data(), count, stride);
        else if (filter == "EXPONENTIAL")
            meshopt_decodeFilterExp(out.data(), count, stride);
        is_decoded[i] = 1;
    }
    return MB_OK;
}

// Which texture's UV mapping a material's triangles follow, and its KHR_texture_transform.
struct MaterialUv {
    mb_texture_slot slot = MB_TEXTURE_NONE;
    int texcoord = 0;                  // the UV set that texture samples
    bool transformed = false;          // it carries KHR_texture_transform
    double t[6] = {1, 0, 0, 0, 1, 0};  // u' = t0 u + t1 v + t2, v' = t3 u + t4 v + t5
};

// Reads a textureInfo's texCoord and KHR_texture_transform (offset, rotation, scale, texCoord
// override) into mu as the affine map T * R * S. Rotation turns counter-clockwise as seen in
// the image (v down), which is how the specification's example maps the unit square onto the
// image's lower-left quadrant. Returns what is wrong, or an empty string.
std::string texture_mapping(const json &info, MaterialUv &mu)
{
    auto texcoord = [&](const json &o, int &set) {
        size_t n = 0;
        if (!o.contains("texCoord"))
            return true;
        if (!json_size(o, "texCoord", n) || n > 255)
            return false;
        set = int(n);
        return true;
    };
    if (!texcoord(info, mu.texcoord))
        return "texCoord is not a UV set number";
    const json *x = json_object(info, {"extensions", "KHR_texture_transform"});
    if (!x)
        return "";
    double offset[2] = {0, 0}, scale[2] = {1, 1}, rotation = 0;
    auto pair = [&](const char *key, double *dst) {
        auto it = x->find(key);
        if (it == x->end())
            return true;
        if (!it->is_array() || it->size() != 2 || !(*it)[0].is_number() || !(*it)[1].is_number())
            return false;
        dst[0] = (*it)[0].get<double>(), dst[1] = (*it)[1].get<double>();
        return std::isfinite(dst[0]) && std::isfinite(dst[1]);
    };
    if (!pair("offset", offset) || !pair("scale", scale))
        return "KHR_texture_transform offset and scale must be two finite numbers";
    if (x->contains("rotation")) {
        const json &r = (*x)["rotation"];
        if (!r.is_number() || !std::isfinite(r.get<double>()))
            return "KHR_texture_transform rotation must be a finite number";
        rotation = r.get<double>();
    }
    if (!texcoord(*x, mu.texcoord))
        return "KHR_texture_transform texCoord is not a UV set number";
    const double c = std::cos(rotation), s = std::sin(rotation);
    const double t[6] = {c * scale[0], s * scale[1], offset[0], -s * scale[0], c * scale[1], offset[1]};
    std::memcpy(mu.t, t, sizeof t);
    mu.transformed = true;
    return "";
}

// Picks per material the base-colour texture, else the first of metallicRoughness, normal,
// occlusion, emissive, and reads its texCoord and KHR_texture_transform (texture_mapping).
mb_result material_uv_choices(const char *path, const json &doc, std::vector<MaterialUv> &out, mb_error *err)
{
    auto mats = doc.find("materials");
    if (mats == doc.end() || !mats->is_array())
        return MB_OK;
    out.assign(mats->size(), MaterialUv{});
    for (size_t i = 0; i < mats->size(); ++i) {
        const json &m = (*mats)[i];
        const struct {
            mb_texture_slot slot;
            const json *info;
        } slots[] = {
            {MB_TEXTURE_BASE_COLOR, json_object(m, {"pbrMetallicRoughness", "baseColorTexture"})},
            {MB_TEXTURE_METALLIC_ROUGHNESS, json_object(m, {"pbrMetallicRoughness", "metallicRoughnessTexture"})},
            {MB_TEXTURE_NORMAL, json_object(m, {"normalTexture"})},
            {MB_TEXTURE_OCCLUSION, json_object(m, {"occlusionTexture"})},
            {MB_TEXTURE_EMISSIVE, json_object(m, {"emissiveTexture"})},
        };
        MaterialUv &mu = out[i];
        for (const auto &s : slots)
            if (s.info) {
                mu.slot = s.slot;
                const std::string why = texture_mapping(*s.info, mu);
                if (!why.empty())
                    return mb_error_set(err, MB_ERR_INPUT, "%s: material %zu: %s %s", path, i,
                                        mb_texture_slot_name(mu.slot), why.c_str());
                break;
            }
    }
    return MB_OK;
}

// The textures a material's factors are multiplied by (baseColorTexture, and
// metallicRoughnessTexture for roughness and metallic) and its normalTexture, with the image
// file each reads.
struct TextureUse {
    bool present = false;
    MaterialUv mapping;
    double scale = 1;      // normalTexture's scale, occlusionTexture's strength
    mb_texture_wrap wrap_s = MB_WRAP_REPEAT, wrap_t = MB_WRAP_REPEAT;
    std::string file;      // resolved path of the image (FILE#imageN.ext when embedded)
    std::string embedded;  // why the image has no file to read (a URI with another scheme), or empty
    size_t image = 0;
    int view = -1;         // the bufferView holding the image's encoded bytes, or -1
    std::vector<unsigned char> data; // the bytes a base64 data: URI holds, else empty
    std::string ext;       // the extension its mimeType means (".png", ".jpg"), with a view or data
};

// The extension of an image mimeType glTF allows (".png", ".jpg"), or NULL.
const char *image_extension(const std::string &mime)
{
    return mime == "image/png" ? ".png" : mime == "image/jpeg" ? ".jpg" : nullptr;
}
struct MaterialTextures {
    TextureUse base_color, metallic_roughness, normal, occlusion;
};

// The textures of t with the glTF names of their slots, in slot order.
struct NamedUse {
    const char *slot;
    const TextureUse *use;
};
std::array<NamedUse, 4> named_uses(const MaterialTextures &t)
{
    return {{{"baseColorTexture", &t.base_color},
             {"metallicRoughnessTexture", &t.metallic_roughness},
             {"normalTexture", &t.normal},
             {"occlusionTexture", &t.occlusion}}};
}

// glTF's sampler wrap code as a texture wrap; false for a code glTF does not define.
bool wrap_mode(const json &sampler, const char *key, mb_texture_wrap &out)
{
    size_t code = 10497;
    if (sampler.contains(key) && !json_size(sampler, key, code))
        return false;
    out = code == 33071 ? MB_WRAP_CLAMP : code == 33648 ? MB_WRAP_MIRROR : MB_WRAP_REPEAT;
    return code == 33071 || code == 33648 || code == 10497;
}

// Reads every material's baseColorTexture, metallicRoughnessTexture, normalTexture (with its
// scale) and occlusionTexture (with its strength, in [0, 1]): the texture, its image
// (a URI resolved as the reference listing resolves it, mesh/references.h; a bufferView's or a
// base64 data: URI's bytes), its sampler's wrap modes, texCoord and KHR_texture_transform. A texture, image or sampler index that does not
// exist is MB_ERR_INPUT naming the material.
mb_result material_textures(const char *path, const json &doc, std::vector<MaterialTextures> &out, mb_error *err)
{
    auto mats = doc.find("materials");
    if (mats == doc.end() || !mats->is_array())
        return MB_OK;
    out.assign(mats->size(), MaterialTextures{});
    auto array = [&](const char *key) -> const json * {
        auto it = doc.find(key);
        return it != doc.end() && it->is_array() ? &*it : nullptr;
    };
    const json *textures = array("textures"), *images = array("images"), *samplers = array("samplers");
    for (size_t i = 0; i < mats->size(); ++i) {
        const struct {
            const char *name;
            TextureUse *use;
            const json *info;
        } slots[] = {
            {"baseColorTexture", &out[i].base_color, json_object((*mats)[i], {"pbrMetallicRoughness", "baseColorTexture"})},
            {"metallicRoughnessTexture", &out[i].metallic_roughness,
             json_object((*mats)[i], {"pbrMetallicRoughness", "metallicRoughnessTexture"})},
            {"normalTexture", &out[i].normal, json_object((*mats)[i], {"normalTexture"})},
            {"occlusionTexture", &out[i].occlusion, json_object((*mats)[i], {"occlusionTexture"})},
        };
        for (const auto &slot : slots) {
            const json *info = slot.info;
            if (!info)
                continue;
            auto fail = [&](const std::string &what) {
                return mb_error_set(err, MB_ERR_INPUT, "%s: material %zu: %s %s", path, i, slot.name, what.c_str());
            };
            TextureUse &u = *slot.use;
            std::string why = texture_mapping(*info, u.mapping);
            if (!why.empty())
                return fail(why);
            const bool occlusion = slot.use == &out[i].occlusion;
            const char *scale_key = occlusion ? "strength" : "scale";
            if (info->contains(scale_key)) {
                const json &sc = (*info)[scale_key];
                if (!sc.is_number() || !std::isfinite(sc.get<double>()))
                    return fail(std::string(scale_key) + " must be a finite number");
                u.scale = sc.get<double>();
                if (occlusion && !(u.scale >= 0 && u.scale <= 1)) {
                    char text[64];
                    std::snprintf(text, sizeof text, "strength %g is outside [0, 1]", u.scale);
                    return fail(text);
                }
            }
            size_t ti = 0, ii = 0, si = 0;
            if (!json_size(*info, "index", ti) || !textures || ti >= textures->size() || !(*textures)[ti].is_object())
                return fail("names texture " + std::to_string(ti) + ", which does not exist");
            const json &tex = (*textures)[ti];
            if (!json_size(tex, "source", ii) || !images || ii >= images->size() || !(*images)[ii].is_object())
                return fail("(texture " + std::to_string(ti) + ") has no image the file holds");
            if (tex.contains("sampler")) {
                if (!json_size(tex, "sampler", si) || !samplers || si >= samplers->size() ||
                    !(*samplers)[si].is_object())
                    return fail("(texture " + std::to_string(ti) + ") names a sampler that does not exist");
                if (!wrap_mode((*samplers)[si], "wrapS", u.wrap_s) || !wrap_mode((*samplers)[si], "wrapT", u.wrap_t))
                    return fail("(sampler " + std::to_string(si) + ") has a wrap mode glTF does not define");
            }
            const json &image = (*images)[ii];
            auto uri = image.find("uri");
            char resolved[PATH_MAX];
            u.image = ii;
            size_t view = 0;
            const std::string name = uri != image.end() && uri->is_string() ? uri->get<std::string>() : "";
            const std::string in_image = "(image " + std::to_string(ii) + ") ";
            if (!name.empty() && mb_reference_gltf_uri(path, name.c_str(), resolved)) {
                u.file = resolved;
            } else if (uri == image.end() && json_size(image, "bufferView", view) && view <= INT_MAX) {
                auto mime = image.find("mimeType");
                const std::string type = mime != image.end() && mime->is_string() ? mime->get<std::string>() : "";
                if (!image_extension(type))
                    return fail(in_image + "in a bufferView has mimeType '" + type +
                                "' (image/png or image/jpeg expected)");
                u.view = int(view);
                u.ext = image_extension(type);
                u.file = std::string(path) + "#image" + std::to_string(ii) + u.ext;
            } else if (!name.compare(0, 5, "data:")) {
                // data:<mimeType>;base64,<payload>, decoded as a buffer's data URI is
                const size_t comma = name.find(',');
                if (comma == std::string::npos || comma < 12 || name.compare(comma - 7, 7, ";base64") != 0)
                    return fail(in_image + "has a data URI that is not base64");
                const std::string type = name.substr(5, comma - 12);
                if (!image_extension(type))
                    return fail(in_image + "has a data URI of type '" + one_line(type) +
                                "' (image/png or image/jpeg expected)");
                if (!base64_decode(name.data() + comma + 1, name.size() - comma - 1, u.data) || u.data.empty())
                    return fail(in_image + "has a data URI with invalid base64");
                u.ext = image_extension(type);
                u.file = std::string(path) + "#image" + std::to_string(ii) + u.ext;
            } else {
                u.embedded = "named by a URI that is no file beside the glTF";
            }
            u.present = true;
        }
    }
    return MB_OK;
}

// The model plus what the loader learned outside tinygltf: decoded meshopt views and the UV
// mapping of each material.
struct Loaded {
    tinygltf::Model model;
    std::vector<std::vector<unsigned char>> decoded_views;
    std::vector<char> view_is_decoded;
    std::vector<MaterialUv> material_uvs;
    std::vector<MaterialTextures> material_textures;
    std::vector<std::pair<std::string, std::string>> json_type_faults; // (where, what): json_type_rules
};

bool no_file_exists(const std::string &, void *) { return false; }
std::string same_path(const std::string &p, void *) { return p; }
bool no_file_read(std::vector<unsigned char> *, std::string *why, const std::string &, void *)
{
    if (why)
        *why = "maskbake reads buffers itself";
    return false;
}
bool no_file_write(std::string *, const std::string &, const std::vector<unsigned char> &, void *) { return false; }

// The deepest nesting of arrays and objects a glTF's JSON may have: jansson's own limit
// (JSON_PARSER_MAX_DEPTH), so every JSON maskbake reads stops at the same depth. nlohmann's
// dump and destruction and tinygltf's walk recurse once a level: a file nesting 70,000 deep
// overflowed the stack before this check.
constexpr size_t kMaxJsonDepth = 2048;

// True when text nests arrays and objects deeper than limit (brackets inside strings, escaped
// quotes included, are not counted). One pass, no recursion, before any parser sees the text.
bool json_nests_deeper(const std::string &text, size_t limit)
{
    size_t depth = 0;
    bool in_string = false;
    for (size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (in_string) {
            if (c == '\\')
                ++i;
            else if (c == '"')
                in_string = false;
        } else if (c == '"') {
            in_string = true;
        } else if (c == '[' || c == '{') {
            if (++depth > limit)
                return true;
        } else if ((c == ']' || c == '}') && depth) {
            --depth;
        }
    }
    return false;
}

// The optional properties whose value tinygltf replaces by its default when the JSON type is
// wrong ("byteOffset": "12" reads as 0), checked against the schema's types: each one that breaks
// it goes to out as (where, what), in document order.
void json_type_rules(const json &doc, std::vector<std::pair<std::string, std::string>> &out)
{
    enum Kind { INTEGER, BOOLEAN, ARRAY, STRING };
    struct Rule {
        const char *collection, *where, *property;
        Kind kind;
        const char *reads_as;
    };
    static const Rule rules[] = {
        {"accessors", "accessor", "bufferView", INTEGER, "none (all zeros)"},
        {"accessors", "accessor", "byteOffset", INTEGER, "0"},
        {"accessors", "accessor", "normalized", BOOLEAN, "false"},
        {"accessors", "accessor", "min", ARRAY, "absent"},
        {"accessors", "accessor", "max", ARRAY, "absent"},
        {"bufferViews", "bufferView", "byteOffset", INTEGER, "0"},
        {"bufferViews", "bufferView", "byteStride", INTEGER, "0 (tightly packed)"},
        {"nodes", "node", "mesh", INTEGER, "none"},
        {"nodes", "node", "children", ARRAY, "none"},
        {"nodes", "node", "matrix", ARRAY, "the identity"},
        {"nodes", "node", "translation", ARRAY, "0 0 0"},
        {"nodes", "node", "rotation", ARRAY, "no rotation"},
        {"nodes", "node", "scale", ARRAY, "1 1 1"},
        {"nodes", "node", "name", STRING, "no name (no part)"},
        {"meshes", "mesh", "name", STRING, "no name (no part)"},
    };
    static const char *const kind_name[] = {"an integer", "a boolean", "an array", "a string"};
    auto type_of = [](const json &v) -> std::string {
        return v.is_string() ? "a string" : v.is_boolean() ? "a boolean" : v.is_number_float() ? "a fractional number"
             : v.is_number() ? "an integer" : v.is_array() ? "an array" : v.is_object() ? "an object" : "null";
    };
    auto fits = [](const json &v, Kind k) {
        return k == INTEGER ? v.is_number_integer() // tinygltf reads 4.0 as absent too
             : k == BOOLEAN ? v.is_boolean() : k == ARRAY ? v.is_array() : v.is_string();
    };
    for (const Rule &rule : rules) {
        const auto c = doc.find(rule.collection);
        if (c == doc.end() || !c->is_array())
            continue;
        for (size_t i = 0; i < c->size(); ++i) {
            const json &item = (*c)[i];
            const auto v = item.is_object() ? item.find(rule.property) : item.end();
            if (!item.is_object() || v == item.end() || fits(*v, rule.kind))
                continue;
            out.emplace_back(std::string(rule.where) + " " + std::to_string(i),
                             std::string(rule.property) + " is " + type_of(*v) + ", but glTF requires " +
                                 kind_name[rule.kind] + ": it reads as " + rule.reads_as);
        }
    }
    const auto meshes = doc.find("meshes");
    for (size_t i = 0; meshes != doc.end() && meshes->is_array() && i < meshes->size(); ++i) {
        const json &mesh = (*meshes)[i];
        const auto prims = mesh.is_object() ? mesh.find("primitives") : mesh.end();
        if (!mesh.is_object() || prims == mesh.end() || !prims->is_array())
            continue;
        for (size_t j = 0; j < prims->size(); ++j)
            for (const char *property : {"indices", "material", "mode"}) {
                const json &prim = (*prims)[j];
                const auto v = prim.is_object() ? prim.find(property) : prim.end();
                if (prim.is_object() && v != prim.end() && !fits(*v, INTEGER))
                    out.emplace_back("mesh " + std::to_string(i) + " primitive " + std::to_string(j),
                                     std::string(property) + " is " + type_of(*v) +
                                         ", but glTF requires an integer: it reads as absent");
            }
    }
}

mb_result load_model(const char *path, Loaded &L, mb_error *err)
{
    FileParts parts;
    mb_result r = read_gltf_file(path, parts, err);
    if (r != MB_OK)
        return r;
    const char *kind = parts.glb ? "GLB" : "glTF";
    if (json_nests_deeper(parts.json, kMaxJsonDepth))
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot parse %s: its JSON nests arrays and objects deeper than %zu "
                            "levels", path, kind, kMaxJsonDepth);
    json doc;
    try {
        doc = json::parse(parts.json);
    } catch (const json::exception &e) {
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot parse %s: %s", path, kind, one_line(e.what()).c_str());
    }
    std::string().swap(parts.json);
    if (!doc.is_object())
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot parse %s: the JSON is not an object", path, kind);
    std::vector<std::vector<unsigned char>> buffers;
    if ((r = check_required_extensions(path, doc, err)) != MB_OK || (r = check_draco_fallbacks(path, doc, err)) != MB_OK ||
        (r = load_buffers(path, parts, doc, buffers, err)) != MB_OK ||
        (r = decode_meshopt_views(path, doc, buffers, L.decoded_views, L.view_is_decoded, err)) != MB_OK ||
        (r = material_uv_choices(path, doc, L.material_uvs, err)) != MB_OK ||
        (r = material_textures(path, doc, L.material_textures, err)) != MB_OK)
        return r;
    json_type_rules(doc, L.json_type_faults);
    // maskbake needs no pixels: without images tinygltf opens no image file and decodes no
    // embedded one.
    doc.erase("images");
    const std::string text = doc.dump();
    doc = json();
    if (text.size() > UINT32_MAX)
        return mb_error_set(err, MB_ERR_INPUT, "%s: the JSON is larger than 4 GiB", path);

    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(skip_image, nullptr);
    loader.SetFsCallbacks(tinygltf::FsCallbacks{no_file_exists, same_path, no_file_read, no_file_write, nullptr});
    std::string terr, twarn;
    if (!loader.LoadASCIIFromString(&L.model, &terr, &twarn, text.data(), unsigned(text.size()), "")) {
        std::string msg = one_line(terr);
        std::string w = one_line(twarn);
        if (!w.empty())
            msg += (msg.empty() ? "" : " ") + std::string("(") + w + ")";
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot parse %s: %s", path, kind,
                            msg.empty() ? "unknown error" : msg.c_str());
    }
    if (L.model.buffers.size() != buffers.size())
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot parse %s: %zu buffers, but %zu were read", path, kind,
                            L.model.buffers.size(), buffers.size());
    for (size_t i = 0; i < buffers.size(); ++i)
        L.model.buffers[i].data.swap(buffers[i]);
    L.decoded_views.resize(L.model.bufferViews.size());
    L.view_is_decoded.resize(L.model.bufferViews.size(), 0);
    return MB_OK;
}

// ------------------------------------------------------------------ building the mesh

// Triangles of a strip or fan as corner indices into its own vertex range.
void strip_or_fan_triangles(int mode, const std::vector<uint32_t> &idx, std::vector<uint32_t> &tris)
{
    const size_t n = idx.size();
    tris.clear();
    for (size_t i = 0; i + 2 < n; ++i) {
        uint32_t a, b, c;
        if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) // p_i = {v_i, v_{i+(1+i%2)}, v_{i+(2-i%2)}} keeps the winding
            a = idx[i], b = idx[i + 1 + (i % 2)], c = idx[i + 2 - (i % 2)];
        else // fan: p_i = {v_{i+1}, v_{i+2}, v_0}
            a = idx[i + 1], b = idx[i + 2], c = idx[0];
        if (a == b || b == c || a == c)
            continue; // a stitch between strips, not a surface
        tris.push_back(a), tris.push_back(b), tris.push_back(c);
    }
}

// One triangle primitive of one node instance, as the planning pass found it.
struct PrimPlan {
    size_t instance, prim;
    int mode;
    int apos, anrm, auv, acol;
    Layout pos, nrm, uv, col, idx; // idx.count == 0 and no indices accessor: non-indexed
    bool indexed;
    uint32_t base;       // first vertex of its vertex block
    bool new_vertices;   // false: reuses the block of an earlier primitive with the same attributes
    uint32_t material;
    int atex[MB_TEXCOORD_SETS]; // TEXCOORD_s accessors of the sets the textures sample, or -1
    Layout tex[MB_TEXCOORD_SETS];
};

// The UV sets the materials' textures sample (needed[s]), when the textures are read; a set
// beyond MB_TEXCOORD_SETS or an image without a file is MB_ERR_INPUT naming the material.
mb_result texture_sets(const char *path, const Loaded &L, bool needed[MB_TEXCOORD_SETS], mb_error *err)
{
    for (size_t m = 0; m < L.material_textures.size(); ++m)
        for (const NamedUse &named : named_uses(L.material_textures[m])) {
            const TextureUse *u = named.use;
            const char *slot = named.slot;
            if (!u->present)
                continue;
            if (u->mapping.texcoord >= MB_TEXCOORD_SETS)
                return mb_error_set(err, MB_ERR_INPUT, "%s: material %zu: %s samples TEXCOORD_%d; textures are read "
                                    "from TEXCOORD_0 to TEXCOORD_%d", path, m, slot, u->mapping.texcoord,
                                    MB_TEXCOORD_SETS - 1);
            if (!u->embedded.empty())
                return mb_error_set(err, MB_ERR_INPUT, "%s: material %zu: %s: image %zu is %s, which textures are "
                                    "not read from: export the glTF with image files, data URIs or a GLB", path, m,
                                    slot, u->image, u->embedded.c_str());
            needed[u->mapping.texcoord] = true;
        }
    return MB_OK;
}

// Whether material m has a texture sampling UV set s.
bool material_samples_set(const Loaded &L, uint32_t m, int s)
{
    if (m >= L.material_textures.size())
        return false;
    for (const NamedUse &named : named_uses(L.material_textures[m]))
        if (named.use->present && named.use->mapping.texcoord == s)
            return true;
    return false;
}

// Normals transform by the inverse-transpose of the upper 3x3: its cofactor matrix, signed
// by the determinant (the scale is irrelevant, normals are renormalised).
struct InstanceFrame {
    const double *M;
    double C[9];
    bool mirror;
};

InstanceFrame instance_frame(const Instance &in)
{
    InstanceFrame f;
    f.M = in.world.m;
    auto A = [&](int row, int col) { return f.M[col * 4 + row]; };
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
            f.C[i * 3 + j] = A(i1, j1) * A(i2, j2) - A(i1, j2) * A(i2, j1);
        }
    const double det = A(0, 0) * f.C[0] + A(0, 1) * f.C[1] + A(0, 2) * f.C[2];
    f.mirror = det < 0;
    for (double &c : f.C)
        c = f.mirror ? -c : c;
    return f;
}

// Fills the materials' texture references and the mesh's texture file list (each file once).
mb_result texture_refs(const char *path, const Loaded &L, mb_mesh *out, mb_error *err)
{
    std::vector<std::string> files;
    std::vector<const TextureUse *> first_use; // per file: the use that named it first
    auto ref = [&](const TextureUse &u, int channel, int srgb, mb_texture_ref &d) {
        if (!u.present || u.file.empty())
            return;
        auto it = std::find(files.begin(), files.end(), u.file);
        d.file = int(it - files.begin()) + 1;
        if (it == files.end())
            files.push_back(u.file), first_use.push_back(&u);
        d.channel = channel, d.srgb = srgb, d.texcoord = u.mapping.texcoord;
        d.wrap_s = u.wrap_s, d.wrap_t = u.wrap_t;
        d.has_transform = u.mapping.transformed;
        for (int k = 0; k < 6; ++k)
            d.transform[k] = float(u.mapping.t[k]);
    };
    for (size_t i = 0; i < out->material_count && i < L.material_textures.size(); ++i) {
        const MaterialTextures &t = L.material_textures[i];
        ref(t.base_color, 0, 1, out->materials[i].base_color_texture);
        ref(t.metallic_roughness, 1, 0, out->materials[i].roughness_texture);
        ref(t.metallic_roughness, 2, 0, out->materials[i].metallic_texture);
        ref(t.normal, 0, 0, out->materials[i].normal_texture);
        out->materials[i].normal_texture.unit_vectors = t.normal.present && !t.normal.file.empty();
        out->materials[i].normal_scale = float(t.normal.scale);
        ref(t.occlusion, 0, 0, out->materials[i].occlusion_texture);
        out->materials[i].occlusion_strength = float(t.occlusion.scale);
    }
    if (files.empty())
        return MB_OK;
    out->texture_files = static_cast<char **>(std::calloc(files.size(), sizeof(char *)));
    if (!out->texture_files)
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for texture names", path);
    for (const std::string &f : files)
        if (!(out->texture_files[out->texture_file_count++] = strdup(f.c_str())))
            return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for texture names", path);
    // Images in bufferViews and data: URIs: their encoded bytes, copied out of the buffers the
    // mesh drops (or the decoded URI).
    Reader r{L.model, L.decoded_views, L.view_is_decoded, {}};
    for (size_t i = 0; i < files.size(); ++i) {
        const TextureUse &u = *first_use[i];
        if (u.view < 0 && u.data.empty())
            continue;
        if (!out->texture_file_bytes) {
            out->texture_file_bytes = static_cast<unsigned char **>(std::calloc(files.size(), sizeof(unsigned char *)));
            out->texture_file_sizes = static_cast<size_t *>(std::calloc(files.size(), sizeof(size_t)));
            if (!out->texture_file_bytes || !out->texture_file_sizes)
                return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for texture images", path);
        }
        const size_t n = !u.data.empty()                                ? u.data.size()
                         : size_t(u.view) < L.model.bufferViews.size() ? L.model.bufferViews[size_t(u.view)].byteLength
                                                                       : 0;
        const unsigned char *bytes = !u.data.empty() ? u.data.data() : n ? view_range(r, u.view, 0, 1, 0, n) : nullptr;
        if (!bytes)
            return mb_error_set(err, MB_ERR_INPUT, "%s: image %zu: bufferView %d %s", path, u.image, u.view,
                                n ? r.why.c_str() : "is empty or does not exist");
        if (!(out->texture_file_bytes[i] = static_cast<unsigned char *>(std::malloc(n))))
            return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for texture images", path);
        std::memcpy(out->texture_file_bytes[i], bytes, n);
        out->texture_file_sizes[i] = n;
    }
    return MB_OK;
}

// glTF's names of its component types, for messages.
const char *component_type_name(int ctype)
{
    switch (ctype) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return "byte";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return "unsigned byte";
    case TINYGLTF_COMPONENT_TYPE_SHORT: return "short";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return "unsigned short";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return "unsigned int";
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return "float";
    default: return "unknown";
    }
}

// The schema rules a file breaks while its data still reads as it says (the loader's warnings,
// not errors): each rule once, at its first place, with how many more places break it.
struct SchemaWarnings {
    struct Rule {
        std::string where, what;
        size_t more = 0;
    };
    std::vector<Rule> rules;
    std::set<std::string> seen; // where + what: a mesh drawn by several nodes is one place

    void add(const std::string &where, const std::string &what)
    {
        if (!seen.insert(where + '\n' + what).second)
            return;
        for (Rule &r : rules)
            if (r.what == what) {
                ++r.more;
                return;
            }
        rules.push_back(Rule{where, what, 0});
    }

    void say(const char *path, const mb_load_options *opts) const
    {
        for (const Rule &r : rules)
            mb_load_warn(opts, "%s: %s: %s%s", path, r.where.c_str(), r.what.c_str(),
                         r.more ? (" (and at " + std::to_string(r.more) + (r.more == 1 ? " more place)" : " more places)")).c_str()
                                 : "");
    }
};

// Checks the component type an attribute accessor may have (glTF 2.0's attribute table, and
// KHR_mesh_quantization's when the file uses it) and its view's byteStride against its element
// size; what breaks a rule goes to w. name is the attribute ("TEXCOORD_0").
void check_attribute_schema(const tinygltf::Model &m, int accessor, const std::string &name, bool quantized,
                            const std::string &where, SchemaWarnings &w)
{
    if (accessor < 0 || size_t(accessor) >= m.accessors.size())
        return;
    const tinygltf::Accessor &a = m.accessors[size_t(accessor)];
    const int ct = a.componentType;
    const bool f = ct == TINYGLTF_COMPONENT_TYPE_FLOAT, n = a.normalized;
    const bool ub = ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, us = ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
    const bool sb = ct == TINYGLTF_COMPONENT_TYPE_BYTE, ss = ct == TINYGLTF_COMPONENT_TYPE_SHORT;
    bool ok = true;
    const char *allowed = "";
    if (name == "POSITION") {
        ok = f || (quantized && (ub || us || sb || ss));
        allowed = quantized ? "float, byte or short (KHR_mesh_quantization)" : "float";
    } else if (name == "NORMAL") {
        ok = f || (quantized && n && (sb || ss));
        allowed = quantized ? "float, or normalized signed byte or short (KHR_mesh_quantization)" : "float";
    } else if (name.compare(0, 9, "TEXCOORD_") == 0) {
        ok = f || (n && (ub || us)) || (quantized && (ub || us || sb || ss));
        allowed = quantized ? "float, byte or short (KHR_mesh_quantization)"
                            : "float, or normalized unsigned byte or short";
    } else if (name.compare(0, 6, "COLOR_") == 0) {
        ok = f || (n && (ub || us));
        allowed = "float, or normalized unsigned byte or short";
    }
    const std::string acc = name + " (accessor " + std::to_string(accessor) + ")";
    if (!ok)
        w.add(where, acc + " has componentType " + std::to_string(ct) + " (" + (n ? "normalized " : "") +
                         component_type_name(ct) + "), but glTF allows " + allowed + " for " + name +
                         "; its values are read as they are");
    if (name == "POSITION" && (a.minValues.size() != 3 || a.maxValues.size() != 3))
        w.add(where, acc + " has no min and max, which glTF requires on POSITION");
    if (a.bufferView >= 0 && size_t(a.bufferView) < m.bufferViews.size()) {
        const size_t stride = m.bufferViews[size_t(a.bufferView)].byteStride;
        const size_t elem = size_t(component_count(a.type)) * size_t(component_size(ct));
        if (stride && stride < elem)
            w.add(where, acc + ": its bufferView " + std::to_string(a.bufferView) + " has byteStride " +
                             std::to_string(stride) + ", smaller than its element (" + std::to_string(elem) +
                             " bytes), so its elements overlap; glTF requires a stride of at least the element");
    }
}

// Checks that a float POSITION accessor's min and max (when it has both) are its data's bounds,
// within a float's rounding of the written decimals; a mismatch goes to w. False, with r.why,
// only when the data cannot be read (a sparse index out of range).
bool check_position_bounds(Reader &r, const tinygltf::Accessor &a, const Layout &l, int accessor,
                           const std::string &where, SchemaWarnings &w)
{
    if (!l.is_float || a.minValues.size() != 3 || a.maxValues.size() != 3 || !l.count)
        return true;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    if (!visit_accessor(r, l, [&](size_t, const double *v) {
            for (int c = 0; c < 3; ++c)
                lo[c] = std::min(lo[c], v[c]), hi[c] = std::max(hi[c], v[c]);
        }))
        return false;
    bool match = true;
    for (int c = 0; c < 3; ++c) {
        const double tol = 1e-6 * std::max({1.0, std::fabs(lo[c]), std::fabs(hi[c])});
        match = match && std::fabs(a.minValues[size_t(c)] - lo[c]) <= tol && std::fabs(a.maxValues[size_t(c)] - hi[c]) <= tol;
    }
    if (!match) {
        char text[400];
        snprintf(text, sizeof text, "POSITION (accessor %d) declares min (%g, %g, %g) and max (%g, %g, %g), but its "
                 "data spans (%g, %g, %g) to (%g, %g, %g): glTF requires min and max to be the data's bounds "
                 "(the file's data or its bounds are wrong)", accessor, a.minValues[0], a.minValues[1],
                 a.minValues[2], a.maxValues[0], a.maxValues[1], a.maxValues[2], lo[0], lo[1], lo[2], hi[0], hi[1],
                 hi[2]);
        w.add(where, text);
    }
    return true;
}

mb_result build_mesh(const char *path, const Loaded &L, int uv_set, bool texture_uvs, mb_mesh *out,
                     mb_gltf_load_info *info, const mb_load_options *opts, mb_error *err)
{
    const tinygltf::Model &model = L.model;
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

    // Parts: each instance's node name, else its mesh's; one part per distinct name, in order of
    // first use. A file without any such name has no parts.
    std::vector<uint32_t> instance_part(instances.size(), 0);
    std::vector<std::string> part_names;
    std::unordered_map<std::string, uint32_t> part_of_name;
    for (size_t ii = 0; ii < instances.size(); ++ii) {
        const Instance &in = instances[ii];
        std::string name = model.nodes[size_t(in.node)].name;
        if (name.empty() && in.mesh >= 0 && size_t(in.mesh) < model.meshes.size())
            name = model.meshes[size_t(in.mesh)].name;
        auto found = part_of_name.emplace(name, uint32_t(part_names.size()));
        if (found.second)
            part_names.push_back(name);
        instance_part[ii] = found.first->second;
    }
    const bool with_parts = part_names.size() > 1 || (part_names.size() == 1 && !part_names[0].empty());

    const bool with_materials = !model.materials.empty();
    const uint32_t default_material = uint32_t(model.materials.size());
    const std::string uv_name = "TEXCOORD_" + std::to_string(uv_set);

    // Pass 1: check every primitive and accessor, and count, so the mesh is allocated once
    // at its final size and no hostile count allocates anything.
    Reader r{model, L.decoded_views, L.view_is_decoded, {}};
    mb_gltf_load_info li{};
    li.mesh_instances = instances.size();
    std::vector<PrimPlan> plans;
    bool tex_needed[MB_TEXCOORD_SETS] = {};
    if (texture_uvs) {
        mb_result tr = texture_sets(path, L, tex_needed, err);
        if (tr != MB_OK)
            return tr;
    }
    SchemaWarnings schema;
    for (const auto &fault : L.json_type_faults)
        schema.add(fault.first, fault.second);
    const bool quantized = std::find(model.extensionsUsed.begin(), model.extensionsUsed.end(),
                                     "KHR_mesh_quantization") != model.extensionsUsed.end();
    std::map<std::array<int, 5 + MB_TEXCOORD_SETS>, uint32_t> shared; // (instance, attribute accessors) -> first vertex
    size_t total_vertices = 0, triangle_bound = 0;
    bool need_default = false, all_have_normals = true, any_uvs = false, any_colors = false;
    // A mesh's schema is checked at its first instance: its warnings name the mesh, not the
    // instance, and a bounds scan of every POSITION again per instance would find nothing new.
    std::vector<char> schema_checked(model.meshes.size(), 0);
    for (size_t ii = 0; ii < instances.size(); ++ii) {
        const Instance &in = instances[ii];
        if (in.mesh < 0 || size_t(in.mesh) >= model.meshes.size())
            return mb_error_set(err, MB_ERR_INPUT, "%s: mesh %d does not exist", path, in.mesh);
        for (double x : in.world.m)
            if (!std::isfinite(x))
                return mb_error_set(err, MB_ERR_INPUT, "%s: the transform of an instance of mesh %d is not finite",
                                    path, in.mesh);
        const tinygltf::Mesh &mesh = model.meshes[size_t(in.mesh)];
        const bool check_schema = !schema_checked[size_t(in.mesh)];
        schema_checked[size_t(in.mesh)] = 1;
        for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
            const tinygltf::Primitive &p = mesh.primitives[pi];
            auto fail = [&](const std::string &what) {
                return mb_error_set(err, MB_ERR_INPUT, "%s: mesh %d primitive %zu: %s", path, in.mesh, pi,
                                    what.c_str());
            };
            if (p.material >= 0 && size_t(p.material) >= model.materials.size())
                return fail("material " + std::to_string(p.material) + " does not exist");
            const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
            if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
                mode != TINYGLTF_MODE_TRIANGLE_FAN) {
                if (mode < 0 || mode > TINYGLTF_MODE_TRIANGLE_FAN)
                    return fail("unknown mode " + std::to_string(mode));
                ++li.primitives_skipped;
                continue;
            }
            auto attr = [&](const std::string &name) {
                auto it = p.attributes.find(name);
                return it == p.attributes.end() ? -1 : it->second;
            };
            PrimPlan pl{};
            pl.instance = ii, pl.prim = pi, pl.mode = mode;
            pl.apos = attr("POSITION"), pl.anrm = attr("NORMAL"), pl.auv = attr(uv_name), pl.acol = attr("COLOR_0");
            if (pl.apos < 0)
                return fail("no POSITION attribute");
            if (!accessor_layout(r, pl.apos, 3, 3, pl.pos))
                return fail("POSITION " + r.why);
            /* glTF allows float positions, and KHR_mesh_quantization 8- and 16-bit integers. */
            if (pl.pos.ctype == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
                return fail("POSITION has componentType 5125 (unsigned int), which glTF does not allow");
            const size_t nv = pl.pos.count;
            auto check = [&](int a, const char *name, int nmin, int nmax, Layout &l) -> bool {
                if (a < 0)
                    return true;
                if (!accessor_layout(r, a, nmin, nmax, l)) {
                    r.why = std::string(name) + " " + r.why;
                    return false;
                }
                if (l.count != nv) {
                    r.why = std::string(name) + " has " + std::to_string(l.count) + " elements, POSITION has " +
                            std::to_string(nv);
                    return false;
                }
                return true;
            };
            if (!check(pl.anrm, "NORMAL", 3, 3, pl.nrm) || !check(pl.auv, uv_name.c_str(), 2, 2, pl.uv) ||
                !check(pl.acol, "COLOR_0", 3, 4, pl.col))
                return fail(r.why);
            const std::string where = "mesh " + std::to_string(in.mesh) + " primitive " + std::to_string(pi);
            if (check_schema) {
                check_attribute_schema(model, pl.apos, "POSITION", quantized, where, schema);
                if (!check_position_bounds(r, model.accessors[size_t(pl.apos)], pl.pos, pl.apos, where, schema))
                    return fail("POSITION " + r.why);
                check_attribute_schema(model, pl.anrm, "NORMAL", quantized, where, schema);
                check_attribute_schema(model, pl.auv, uv_name, quantized, where, schema);
                check_attribute_schema(model, pl.acol, "COLOR_0", quantized, where, schema);
            }
            const uint32_t prim_material = p.material >= 0 ? uint32_t(p.material) : default_material;
            for (int ts = 0; ts < MB_TEXCOORD_SETS; ++ts) {
                const std::string name = "TEXCOORD_" + std::to_string(ts);
                pl.atex[ts] = tex_needed[ts] ? attr(name) : -1;
                if (pl.atex[ts] < 0 && tex_needed[ts] && material_samples_set(L, prim_material, ts))
                    return fail("its material " + std::to_string(prim_material) + " has a texture on " + name +
                                ", which the primitive lacks");
                if (!check(pl.atex[ts], name.c_str(), 2, 2, pl.tex[ts]))
                    return fail(r.why);
                if (check_schema && pl.atex[ts] != pl.auv)
                    check_attribute_schema(model, pl.atex[ts], name, quantized, where, schema);
            }
            size_t corners = nv;
            pl.indexed = p.indices >= 0;
            if (pl.indexed) {
                const tinygltf::Accessor *ia =
                    size_t(p.indices) < model.accessors.size() ? &model.accessors[size_t(p.indices)] : nullptr;
                if (ia && ia->componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                    ia->componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                    ia->componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
                    return fail("indices have componentType " + std::to_string(ia->componentType) +
                                " (u8, u16 or u32 expected)");
                if (!accessor_layout(r, p.indices, 1, 1, pl.idx))
                    return fail("indices " + r.why);
                corners = pl.idx.count;
                if (check_schema && ia->bufferView >= 0 && model.bufferViews[size_t(ia->bufferView)].byteStride)
                    schema.add(where, "indices (accessor " + std::to_string(p.indices) + "): its bufferView " +
                                          std::to_string(ia->bufferView) + " has byteStride " +
                                          std::to_string(model.bufferViews[size_t(ia->bufferView)].byteStride) +
                                          ", which glTF forbids on an index view; the indices are read with that stride");
            }
            if (mode == TINYGLTF_MODE_TRIANGLES && corners % 3)
                return fail(std::string("a TRIANGLES primitive of ") + std::to_string(corners) + (pl.indexed ? " indices" : " vertices") +
                            ", not a multiple of 3 (glTF requires whole triangles): the file is cut or malformed");
            triangle_bound += mode == TINYGLTF_MODE_TRIANGLES ? corners / 3 : corners >= 3 ? corners - 2 : 0;
            ++li.primitives_loaded;
            pl.material = p.material >= 0 ? uint32_t(p.material) : default_material;
            need_default = need_default || p.material < 0;
            // Primitives that differ only in indices (typically one per material) share their
            // vertices: one block per instance, so the topology stays connected.
            std::array<int, 5 + MB_TEXCOORD_SETS> key = {int(ii), pl.apos, pl.anrm, pl.auv, pl.acol};
            for (int ts = 0; ts < MB_TEXCOORD_SETS; ++ts)
                key[size_t(5 + ts)] = pl.atex[ts];
            auto seen = shared.find(key);
            pl.new_vertices = seen == shared.end();
            if (pl.new_vertices) {
                if (total_vertices + nv > UINT32_MAX)
                    return fail("more than 2^32 vertices in total");
                pl.base = uint32_t(total_vertices);
                shared[key] = pl.base;
                total_vertices += nv;
                all_have_normals = all_have_normals && pl.anrm >= 0;
                any_uvs = any_uvs || pl.auv >= 0;
                any_colors = any_colors || pl.acol >= 0;
            } else {
                pl.base = seen->second;
            }
            plans.push_back(pl);
        }
    }
    if (info)
        *info = li;
    schema.say(path, opts);
    auto no_triangles = [&]() {
        return mb_error_set(err, MB_ERR_INPUT, "%s: no triangles in the default scene (%zu mesh instances, %zu "
                            "point/line primitives skipped)", path, li.mesh_instances, li.primitives_skipped);
    };
    if (triangle_bound == 0)
        return no_triangles();
    if (uv_set > 0 && !any_uvs)
        return mb_error_set(err, MB_ERR_INPUT, "%s: has no UV set %d: no triangle primitive has a %s attribute", path,
                            uv_set, uv_name.c_str());

    // Per material: the UV map applied to its corners (NULL: none), when its texture samples
    // the set being loaded.
    std::vector<const double *> uv_map(model.materials.size() + 1, nullptr);
    for (size_t m = 0; m < model.materials.size() && m < L.material_uvs.size(); ++m)
        if (L.material_uvs[m].transformed && L.material_uvs[m].texcoord == uv_set)
            uv_map[m] = L.material_uvs[m].t;

    const bool with_normals = all_have_normals;
    mb_error alloc_err = {{0}};
    mb_result res = mb_mesh_alloc(out, total_vertices, triangle_bound, with_normals, any_colors, any_uvs, &alloc_err);
    if (res != MB_OK)
        return mb_error_set(err, res, "%s: %s", path, alloc_err.message);
    if (with_materials) {
        const size_t nm = model.materials.size() + (need_default ? 1 : 0);
        out->materials = static_cast<mb_material *>(std::calloc(nm, sizeof(mb_material)));
        out->triangle_materials = static_cast<uint32_t *>(std::calloc(triangle_bound, sizeof(uint32_t)));
        if (!out->materials || !out->triangle_materials)
            return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for materials", path);
        out->material_count = nm;
    }
    if (with_parts) {
        out->parts = static_cast<mb_part *>(std::calloc(part_names.size(), sizeof(mb_part)));
        out->triangle_parts = static_cast<uint32_t *>(std::calloc(triangle_bound, sizeof(uint32_t)));
        if (!out->parts || !out->triangle_parts)
            return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for parts", path);
        out->part_count = part_names.size();
        for (size_t k = 0; k < part_names.size(); ++k)
            std::snprintf(out->parts[k].name, sizeof out->parts[k].name, "%s", part_names[k].c_str());
    }
    std::vector<float> vertex_uvs(any_uvs ? 2 * total_vertices : 0, 0.0f); // corners get theirs at the end
    std::vector<float> vertex_tex[MB_TEXCOORD_SETS];
    for (int ts = 0; ts < MB_TEXCOORD_SETS; ++ts)
        if (tex_needed[ts]) {
            vertex_tex[ts].assign(2 * total_vertices, 0.0f);
            out->texcoords[ts] = static_cast<float *>(std::calloc(triangle_bound ? 6 * triangle_bound : 1, sizeof(float)));
            if (!out->texcoords[ts])
                return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for texture UVs", path);
        }

    // Pass 2: decode straight into the mesh.
    std::vector<uint32_t> idx, strip;
    size_t nt = 0;
    for (const PrimPlan &pl : plans) {
        const Instance &in = instances[pl.instance];
        const InstanceFrame f = instance_frame(in);
        auto fail = [&](const std::string &what) {
            return mb_error_set(err, MB_ERR_INPUT, "%s: mesh %d primitive %zu: %s", path, in.mesh, pl.prim,
                                what.c_str());
        };
        const size_t nv = pl.pos.count, base = pl.base;
        size_t bad = SIZE_MAX; // first element with a non-finite value
        auto finite = [&](size_t i, const double *v, int n) {
            for (int c = 0; c < n; ++c)
                if (!std::isfinite(v[c]) && bad == SIZE_MAX)
                    bad = i;
        };
        auto not_finite = [&](const char *name) {
            return fail(std::string(name) + " element " + std::to_string(bad) + " is not finite");
        };
        if (pl.new_vertices) {
            double *P = out->positions + 3 * base;
            const double *M = f.M;
            if (!visit_accessor(r, pl.pos, [&](size_t i, const double *v) {
                    finite(i, v, 3);
                    for (int row = 0; row < 3; ++row)
                        P[3 * i + size_t(row)] = M[row] * v[0] + M[4 + row] * v[1] + M[8 + row] * v[2] + M[12 + row];
                }))
                return fail("POSITION " + r.why);
            if (bad != SIZE_MAX)
                return not_finite("POSITION");
            if (with_normals) {
                float *N = out->normals + 3 * base;
                const double *C = f.C;
                if (!visit_accessor(r, pl.nrm, [&](size_t i, const double *v) {
                        finite(i, v, 3);
                        double t[3];
                        for (int row = 0; row < 3; ++row)
                            t[row] = C[row * 3 + 0] * v[0] + C[row * 3 + 1] * v[1] + C[row * 3 + 2] * v[2];
                        const double len = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
                        for (int row = 0; row < 3; ++row)
                            N[3 * i + size_t(row)] = len > 0 ? float(t[row] / len) : 0.0f;
                    }))
                    return fail("NORMAL " + r.why);
                if (bad != SIZE_MAX)
                    return not_finite("NORMAL");
            }
            if (pl.auv >= 0) {
                float *U = vertex_uvs.data() + 2 * base;
                if (!visit_accessor(r, pl.uv, [&](size_t i, const double *v) {
                        finite(i, v, 2);
                        U[2 * i] = float(v[0]), U[2 * i + 1] = float(v[1]);
                    }))
                    return fail(uv_name + " " + r.why);
                if (bad != SIZE_MAX)
                    return not_finite(uv_name.c_str());
            }
            for (int ts = 0; ts < MB_TEXCOORD_SETS; ++ts) {
                if (pl.atex[ts] < 0)
                    continue;
                float *U = vertex_tex[ts].data() + 2 * base;
                const std::string name = "TEXCOORD_" + std::to_string(ts);
                if (!visit_accessor(r, pl.tex[ts], [&](size_t i, const double *v) {
                        finite(i, v, 2);
                        U[2 * i] = float(v[0]), U[2 * i + 1] = float(v[1]);
                    }))
                    return fail(name + " " + r.why);
                if (bad != SIZE_MAX)
                    return not_finite(name.c_str());
            }
            if (any_colors) {
                float *K = out->colors + 4 * base;
                if (pl.acol < 0) {
                    std::fill(K, K + 4 * nv, 1.0f); // glTF's default: white
                } else {
                    const int nc = pl.col.ncomp;
                    if (!visit_accessor(r, pl.col, [&](size_t i, const double *v) {
                            finite(i, v, nc);
                            for (int c = 0; c < 4; ++c)
                                K[4 * i + size_t(c)] = c < nc ? float(v[c]) : 1.0f;
                        }))
                        return fail("COLOR_0 " + r.why);
                    if (bad != SIZE_MAX)
                        return not_finite("COLOR_0");
                }
            }
        }
        // Corner indices, relative to the block, decoded straight into the mesh's index array
        // (a list's trailing partial triangle is dropped); strips and fans go through idx.
        uint32_t *O = out->indices + 3 * nt;
        size_t n = 0; // triangles of this primitive
        if (pl.mode == TINYGLTF_MODE_TRIANGLES) {
            n = (pl.indexed ? pl.idx.count : nv) / 3;
            const size_t used = 3 * n;
            if (!pl.indexed) {
                for (size_t c = 0; c < used; ++c)
                    O[c] = uint32_t(c);
            } else if (!visit_accessor(r, pl.idx, [&](size_t i, const double *v) {
                           if (i < used)
                               O[i] = uint32_t(v[0]);
                       })) {
                return fail("indices " + r.why);
            }
        } else {
            idx.resize(pl.indexed ? pl.idx.count : nv);
            uint32_t *I = idx.data();
            if (!pl.indexed) {
                for (size_t k = 0; k < nv; ++k)
                    I[k] = uint32_t(k);
            } else if (!visit_accessor(r, pl.idx, [&](size_t i, const double *v) { I[i] = uint32_t(v[0]); })) {
                return fail("indices " + r.why);
            }
            for (size_t k = 0; k < idx.size(); ++k)
                if (idx[k] >= nv)
                    return fail("index " + std::to_string(idx[k]) + " (element " + std::to_string(k) +
                                ") out of range: " + std::to_string(nv) + " vertices");
            strip_or_fan_triangles(pl.mode, idx, strip);
            n = strip.size() / 3;
            std::copy(strip.begin(), strip.end(), O);
        }
        // Into the mesh's vertex numbering; a mirroring transform swaps two corners so the
        // front side stays counter-clockwise.
        const uint32_t b32 = uint32_t(base);
        for (size_t t = 0; t < n; ++t) {
            uint32_t *c = O + 3 * t;
            for (int k = 0; k < 3; ++k)
                if (c[k] >= nv)
                    return fail("index " + std::to_string(c[k]) + " (element " + std::to_string(3 * t + size_t(k)) +
                                ") out of range: " + std::to_string(nv) + " vertices");
            const uint32_t c0 = c[0], c1 = c[1], c2 = c[2];
            c[0] = b32 + c0;
            c[1] = b32 + (f.mirror ? c2 : c1);
            c[2] = b32 + (f.mirror ? c1 : c2);
        }
        if (out->triangle_materials)
            std::fill(out->triangle_materials + nt, out->triangle_materials + nt + n, pl.material);
        if (out->triangle_parts)
            std::fill(out->triangle_parts + nt, out->triangle_parts + nt + n, instance_part[pl.instance]);
        if (any_uvs) {
            const double *t = uv_map[pl.material];
            float *U = out->uvs + 6 * nt;
            for (size_t c = 0; c < 3 * n; ++c) {
                const float *s = vertex_uvs.data() + 2 * size_t(O[c]);
                if (t) {
                    U[2 * c] = float(t[0] * s[0] + t[1] * s[1] + t[2]);
                    U[2 * c + 1] = float(t[3] * s[0] + t[4] * s[1] + t[5]);
                } else {
                    U[2 * c] = s[0], U[2 * c + 1] = s[1];
                }
            }
        }
        for (int ts = 0; ts < MB_TEXCOORD_SETS; ++ts)
            for (size_t c = 0; out->texcoords[ts] && c < 3 * n; ++c) {
                const float *st = vertex_tex[ts].data() + 2 * size_t(O[c]);
                out->texcoords[ts][6 * nt + 2 * c] = st[0], out->texcoords[ts][6 * nt + 2 * c + 1] = st[1];
            }
        nt += n;
    }
    out->triangle_count = nt; // strips and fans may drop stitching triangles below the bound
    if (nt == 0)
        return no_triangles();

    for (size_t i = 0; i < out->material_count; ++i) {
        mb_material &d = out->materials[i];
        const tinygltf::Material *s = i < model.materials.size() ? &model.materials[i] : nullptr;
        std::snprintf(d.name, sizeof d.name, "%s", s ? s->name.c_str() : "default");
        for (int c = 0; c < 4; ++c)
            d.base_color[c] = s && s->pbrMetallicRoughness.baseColorFactor.size() == 4
                                  ? float(s->pbrMetallicRoughness.baseColorFactor[size_t(c)]) : 1.0f;
        d.metallic = s ? float(s->pbrMetallicRoughness.metallicFactor) : 1.0f;
        d.roughness = s ? float(s->pbrMetallicRoughness.roughnessFactor) : 1.0f;
        d.normal_scale = 1.0f;
        d.occlusion_strength = 1.0f;
        const MaterialUv mu = i < L.material_uvs.size() && s ? L.material_uvs[i] : MaterialUv{};
        d.uv_texture = mu.slot;
        d.uv_texture_set = mu.texcoord;
        d.uv_transform_applied = uv_map[i] != nullptr;
        for (int k = 0; k < 6; ++k)
            d.uv_transform[k] = float(mu.t[k]);
    }
    return texture_refs(path, L, out, err);
}

} // namespace

extern "C" mb_result mb_gltf_load_mesh_info(const char *path, const mb_load_options *opts, mb_mesh *out,
                                            mb_gltf_load_info *info, mb_error *err)
{
    if (out)
        std::memset(out, 0, sizeof *out);
    if (info)
        std::memset(info, 0, sizeof *info);
    if (!path || !out)
        return mb_error_set(err, MB_ERR_USAGE, "mb_gltf_load_mesh: path and out are required");
    const int uv_set = opts ? opts->uv_set : 0;
    if (uv_set < 0)
        return mb_error_set(err, MB_ERR_USAGE, "%s: UV set %d does not exist (sets count from 0)", path, uv_set);
    try {
        Loaded loaded;
        mb_result r = load_model(path, loaded, err);
        if (r == MB_OK)
            r = build_mesh(path, loaded, uv_set, opts && opts->texture_uvs, out, info, opts, err);
        if (r != MB_OK)
            mb_mesh_free(out);
        return r;
    } catch (const std::bad_alloc &) {
        mb_mesh_free(out);
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", path);
    } catch (const std::exception &e) {
        mb_mesh_free(out);
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot load glTF: %s", path, one_line(e.what()).c_str());
    }
}

extern "C" mb_result mb_gltf_load_mesh(const char *path, mb_mesh *out, mb_error *err)
{
    return mb_gltf_load_mesh_info(path, nullptr, out, nullptr, err);
}
