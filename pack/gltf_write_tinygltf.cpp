// gltf_write_tinygltf.cpp - glTF 2.0 writing through tinygltf (Debian's compiled libtinygltf.so,
// so TINYGLTF_IMPLEMENTATION is NOT defined here): the baked material, its maps and the mask
// map's extras. The rules are documented in gltf_write_tinygltf.h. Nothing C++ escapes: every
// entry point catches and returns a result.
#include "pack/gltf_write_tinygltf.h"
#include "mesh/mesh_format.h"
#include "core/files.h"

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
#include <string>
#include <unordered_map>
#include <vector>

namespace {

// Images are written by OIIO, never by tinygltf: returning false keeps image.uri as given.
bool keep_image_uri(const std::string *, const std::string *, const tinygltf::Image *, bool,
                    std::string *, void *)
{
    return false;
}

// ------------------------------------------------------------------ writing

// One glTF vertex: a corner's source vertex plus the per-corner attributes that can split it.
struct CornerKey {
    uint32_t vertex;
    float normal[3];
    float uv[2];
    float tangent[4];
    uint32_t lower_uvs; // which distinct tuple of the lower UV sets' values this corner has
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
    // tinygltf opens its files by path (a .gltf's .bin at <gltf's directory>/<buffer uri>):
    // both are written into a private folder (mkdtemp, 0700), where no link can be planted,
    // then the .bin and then the .gltf are moved into place, so the .gltf never names a .bin
    // that is not complete.
    char tmp[4096];
    mb_result res = mb_private_dir_create(path, tmp, sizeof tmp, err);
    if (res != MB_OK)
        return res;
    std::string final_path(path);
    size_t slash = final_path.rfind('/');
    std::string dir = slash == std::string::npos ? "" : final_path.substr(0, slash + 1);
    std::string name = slash == std::string::npos ? final_path : final_path.substr(slash + 1);
    std::string tdir(tmp);
    std::string tmp_gltf = tdir + "/" + uri_encode(name), tmp_bin;
    if (binary) {
        std::ofstream f(tmp_gltf, std::ios::binary | std::ios::trunc);
        bool ok = f.is_open() && writer.WriteGltfSceneToStream(&model, f, false, true);
        f.close();
        if (!ok || f.fail())
            res = mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot write: %s", path, std::strerror(errno));
        if (res == MB_OK)
            res = mb_commit_file(tmp_gltf.c_str(), path, err);
        std::remove(tmp_gltf.c_str());
        rmdir(tdir.c_str());
        return res;
    }
    std::string stem = name.substr(0, name.rfind('.'));
    std::string bin_name = stem + ".bin";
    std::string bin_uri = uri_encode(bin_name);
    tmp_bin = tdir + "/" + bin_uri;
    model.buffers[0].uri = bin_uri;
    bool ok = writer.WriteGltfSceneToFile(&model, tmp_gltf, false, false, true, false);
    // tinygltf does not check its streams: a short .bin (full disk) shows in its size.
    ok = ok && file_size_is(tmp_bin, model.buffers[0].data.size());
    struct stat st;
    ok = ok && stat(tmp_gltf.c_str(), &st) == 0 && st.st_size > 0;
    if (!ok)
        res = mb_error_set(err, MB_ERR_OUTPUT, "%s: write failed: the file came out short or missing (no space left "
                           "on the device, or a file-size limit)", path);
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
    const bool glb_ext = mb_mesh_format_from_path(path) == MB_MESH_FORMAT_GLB;
    if (o->binary && mb_mesh_format_from_path(path) == MB_MESH_FORMAT_GLTF)
        return mb_error_set(err, MB_ERR_USAGE, "%s: a binary glTF needs the .glb extension", path);
    const bool binary = o->binary || glb_ext;
    if (o->orm_uri && !uri_is_relative(o->orm_uri))
        return mb_error_set(err, MB_ERR_USAGE, "%s: image URI \"%s\" is not a relative URI", path, o->orm_uri);
    if (o->orm_uri && o->mask_uri && !uri_is_relative(o->mask_uri))
        return mb_error_set(err, MB_ERR_USAGE, "%s: image URI \"%s\" is not a relative URI", path, o->mask_uri);
    if (o->normal_uri && !uri_is_relative(o->normal_uri))
        return mb_error_set(err, MB_ERR_USAGE, "%s: image URI \"%s\" is not a relative URI", path, o->normal_uri);
    if (o->material_maps && (!mesh->materials || !mesh->triangle_materials || !mesh->material_count))
        return mb_error_set(err, MB_ERR_USAGE, "%s: per-material maps need a mesh with materials", path);
    for (size_t i = 0; o->material_maps && i < mesh->material_count; ++i)
        for (const char *uri : {o->material_maps[i].orm_uri, o->material_maps[i].mask_uri, o->material_maps[i].normal_uri})
            if (uri && !uri_is_relative(uri))
                return mb_error_set(err, MB_ERR_USAGE, "%s: image URI \"%s\" is not a relative URI", path, uri);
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
    const int texcoord = has_uvs && o->texcoord > 0 && o->lower_uvs ? o->texcoord : 0;
    if (texcoord > 255)
        return mb_error_set(err, MB_ERR_USAGE, "%s: UV set %d is past TEXCOORD_255", path, texcoord);

    // Corners that share the baked UV but differ in a lower set are distinct glTF vertices: each
    // corner's lower-set values are numbered, and the number joins the weld key.
    std::vector<uint32_t> lower_id(texcoord ? 3 * nt : 0, 0);
    std::vector<std::vector<float>> lower_tuples;
    if (texcoord) {
        std::map<std::vector<float>, uint32_t> tuple_ids;
        std::vector<float> t(2 * size_t(texcoord));
        for (size_t c = 0; c < 3 * nt; ++c) {
            for (int set = 0; set < texcoord; ++set)
                for (int k = 0; k < 2; ++k) {
                    float x = o->lower_uvs[set][2 * c + size_t(k)];
                    t[2 * size_t(set) + size_t(k)] = x == 0 ? 0.0f : x;
                }
            auto it = tuple_ids.emplace(t, uint32_t(lower_tuples.size()));
            if (it.second)
                lower_tuples.push_back(t);
            lower_id[c] = it.first->second;
        }
    }

    // Weld corners into glTF vertices.
    std::unordered_map<CornerKey, uint32_t, CornerKeyHash> ids;
    ids.reserve(3 * nt);
    std::vector<uint32_t> corner_vertex(3 * nt);
    std::vector<uint32_t> source; // glTF vertex -> mesh vertex
    std::vector<float> pos, nrm, uvs, tan, col;
    std::vector<std::vector<float>> lower{size_t(texcoord)};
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
        if (texcoord)
            k.lower_uvs = lower_id[c];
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
            for (int set = 0; set < texcoord; ++set)
                lower[size_t(set)].insert(lower[size_t(set)].end(), &lower_tuples[k.lower_uvs][2 * size_t(set)],
                                          &lower_tuples[k.lower_uvs][2 * size_t(set)] + 2);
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
    for (int set = 0; set < texcoord; ++set)
        prim.attributes["TEXCOORD_" + std::to_string(set)] =
            add_float_accessor(m, lower[size_t(set)], 2, TINYGLTF_TYPE_VEC2, false);
    if (has_uvs)
        prim.attributes["TEXCOORD_" + std::to_string(texcoord)] = add_float_accessor(m, uvs, 2, TINYGLTF_TYPE_VEC2, false);
    if (has_colors)
        prim.attributes["COLOR_0"] = add_float_accessor(m, col, 4, TINYGLTF_TYPE_VEC4, false);

    // Primitives: one per used material, triangles in mesh order within each.
    std::vector<mb_material> mats;
    std::vector<const mb_gltf_material_maps *> mat_maps; // per entry of mats: its baked maps, or none
    std::vector<uint32_t> tri_group(nt, 0);
    size_t groups = 1;
    const bool baked_material = !o->material_maps && (o->orm_uri || o->normal_uri || o->has_factors);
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
                mat_maps.push_back(o->material_maps ? &o->material_maps[mi] : nullptr);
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

    for (size_t mi = 0; mi < mats.size(); ++mi) {
        const mb_material &mm = mats[mi];
        tinygltf::Material gmat;
        gmat.name = mm.name;
        gmat.pbrMetallicRoughness.baseColorFactor.assign(mm.base_color, mm.base_color + 4);
        gmat.pbrMetallicRoughness.metallicFactor = mm.metallic;
        gmat.pbrMetallicRoughness.roughnessFactor = mm.roughness;
        // The baked maps of this material: the one baked material's, or (per material) its own.
        const mb_gltf_material_maps one = {o->orm_uri, o->mask_uri, o->normal_uri};
        const mb_gltf_material_maps *maps = baked_material ? &one : mi < mat_maps.size() ? mat_maps[mi] : nullptr;
        if (maps && o->material_maps) {
            // With the ORM texture the texture drives metallic and roughness: the factors are 1.
            gmat.pbrMetallicRoughness.metallicFactor = maps->orm_uri || !o->has_factors ? 1.0 : o->metallic_factor;
            gmat.pbrMetallicRoughness.roughnessFactor = maps->orm_uri || !o->has_factors ? 1.0 : o->roughness_factor;
        }
        if (maps) {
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
            if (maps->orm_uri) {
                int t = add_texture(maps->orm_uri, "orm");
                gmat.occlusionTexture.index = t;
                gmat.occlusionTexture.texCoord = texcoord;
                gmat.pbrMetallicRoughness.metallicRoughnessTexture.index = t;
                gmat.pbrMetallicRoughness.metallicRoughnessTexture.texCoord = texcoord;
            }
            if (maps->normal_uri) {
                gmat.normalTexture.index = add_texture(maps->normal_uri, "normal");
                gmat.normalTexture.texCoord = texcoord;
            }
            tinygltf::Value::Object extras;
            if (maps->mask_uri || (maps->orm_uri && !o->material_maps))
                extras["hdrp_mask_map"] = tinygltf::Value(std::string(maps->mask_uri ? maps->mask_uri : "mask.png"));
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
