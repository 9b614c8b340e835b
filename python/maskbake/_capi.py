"""ctypes declarations of libmaskbake's public API (include/maskbake.h, maskbake/job.h and the
output set's and folder sheet's options of maskbake/output.h and maskbake/report.h).

Each Structure mirrors its C struct field for field; tests/python_bindings.sh compiles a C
program against the installed maskbake.h that checks every field's offset and every struct's
size against these, so a change to the header that is not made here too fails the suite.
"""
import ctypes
import ctypes.util
import os
import subprocess
from ctypes import (POINTER, Structure, c_char, c_char_p, c_double, c_float, c_int, c_size_t,
                    c_uint8, c_uint32, c_uint64, c_void_p)

MB_CH_COUNT = 9        # enum mb_channel
MB_MAX_PASSES = 24


def _library_path():
    """Where libmaskbake.so is: $MASKBAKE_LIBRARY, pkg-config's libdir, or the system's path."""
    env = os.environ.get("MASKBAKE_LIBRARY")
    if env:
        return env
    try:
        libdir = subprocess.run(["pkg-config", "--variable=libdir", "maskbake"], capture_output=True,
                                text=True, check=True).stdout.strip()
        candidate = os.path.join(libdir, "libmaskbake.so.0")
        if libdir and os.path.exists(candidate):
            return candidate
    except (OSError, subprocess.CalledProcessError):
        pass
    return ctypes.util.find_library("maskbake") or "libmaskbake.so.0"


lib = ctypes.CDLL(_library_path())

lib.mb_signal_name.restype = c_char_p
lib.mb_signal_name.argtypes = [c_int]


def _count_signals():
    n = 0
    while lib.mb_signal_name(n) != b"unknown":
        n += 1
    return n


MB_SIG_COUNT = _count_signals()  # enum mb_signal: read from the library, not assumed


class mb_error(Structure):
    _fields_ = [("message", c_char * 1024)]


MB_TEXCOORD_SETS = 2


class mb_texture_ref(Structure):
    _fields_ = [("file", c_int), ("channel", c_int), ("texcoord", c_int), ("srgb", c_int),
                ("wrap_s", c_int), ("wrap_t", c_int), ("has_transform", c_int),
                ("transform", c_float * 6), ("unit_vectors", c_int)]


class mb_material(Structure):
    _fields_ = [("name", c_char * 64), ("base_color", c_float * 4), ("metallic", c_float),
                ("roughness", c_float), ("uv_texture", c_int), ("uv_texture_set", c_int),
                ("uv_transform_applied", c_int), ("uv_transform", c_float * 6),
                ("base_color_texture", mb_texture_ref), ("roughness_texture", mb_texture_ref),
                ("metallic_texture", mb_texture_ref), ("normal_texture", mb_texture_ref),
                ("normal_scale", c_float),
                ("occlusion_texture", mb_texture_ref), ("occlusion_strength", c_float)]


class mb_part(Structure):
    _fields_ = [("name", c_char * 128)]


class mb_mesh(Structure):
    _fields_ = [("vertex_count", c_size_t), ("positions", POINTER(c_double)),
                ("normals", POINTER(c_float)), ("face_normals", POINTER(c_float)),
                ("colors", POINTER(c_float)), ("triangle_count", c_size_t),
                ("indices", POINTER(c_uint32)), ("uvs", POINTER(c_float)),
                ("triangle_materials", POINTER(c_uint32)), ("material_count", c_size_t),
                ("materials", POINTER(mb_material)), ("polygons_split", c_size_t),
                ("texture_file_count", c_size_t), ("texture_files", POINTER(c_char_p)),
                ("texture_file_bytes", POINTER(POINTER(c_uint8))), ("texture_file_sizes", POINTER(c_size_t)),
                ("texcoords", POINTER(c_float) * MB_TEXCOORD_SETS),
                ("triangle_parts", POINTER(c_uint32)), ("part_count", c_size_t),
                ("parts", POINTER(mb_part))]


class mb_load_options(Structure):
    _fields_ = [("require_uvs", c_int), ("uv_set", c_int), ("threads", c_int),
                ("flat_shading", c_int), ("skip_uvs", c_int), ("texture_uvs", c_int),
                ("warning", c_void_p), ("warning_user", c_void_p)]


class mb_image(Structure):
    _fields_ = [("width", c_int), ("height", c_int), ("channels", c_int),
                ("pixels", POINTER(c_float))]


class mb_image_write_options(Structure):
    _fields_ = [("format", c_int), ("no_dither", c_int), ("dither_seed", c_uint32),
                ("png_compression", c_int), ("png_unfiltered", c_int)]


class mb_channel_set(Structure):
    _fields_ = [("width", c_int), ("height", c_int), ("planes", POINTER(c_float) * MB_CH_COUNT),
                ("constants", c_float * MB_CH_COUNT)]


class mb_layout_channel(Structure):
    _fields_ = [("source", c_int), ("transform", c_int)]


class mb_layout(Structure):
    _fields_ = [("name", c_char_p), ("channel_count", c_int), ("channels", mb_layout_channel * 4)]


mb_progress_fn = ctypes.CFUNCTYPE(None, c_void_p, c_char_p, c_double, c_double)
mb_cancel_fn = ctypes.CFUNCTYPE(c_int, c_void_p)


class mb_bake_options(Structure):
    _fields_ = [("width", c_int), ("height", c_int), ("samples", c_int), ("ao_distance", c_double),
                ("ray_front", c_double), ("ray_back", c_double), ("cage", POINTER(mb_mesh)),
                ("supersample", c_int), ("footprint_samples", c_int), ("padding", c_int),
                ("seed", c_uint64), ("sampler", c_int),
                ("ao_error", c_double), ("samples_min", c_int), ("samples_max", c_int),
                ("threads", c_int), ("floor", c_int), ("tile_size", c_int), ("backface", c_int),
                ("projection", c_int), ("bvh", c_int), ("uv_wrap", c_int), ("denoise", c_int),
                ("signals", c_uint64), ("signals_given", c_int), ("has_base_smoothness", c_int),
                ("base_smoothness", c_float), ("normal_convention", c_int), ("bent_normal_object", c_int),
                ("thickness_distance", c_double), ("height_range_given", c_int), ("height_min", c_double),
                ("height_max", c_double), ("id_source", c_int), ("shard_index", c_int),
                ("shard_count", c_int), ("progress", mb_progress_fn), ("progress_user", c_void_p),
                ("cancel", mb_cancel_fn), ("cancel_user", c_void_p), ("scene", c_void_p),
                ("textures", c_void_p),
                ("projection_groups", POINTER(c_uint32)), ("projection_group", c_uint32)]


class mb_pass_stats(Structure):
    _fields_ = [("name", c_char_p), ("rays", c_uint64), ("texels", c_uint64), ("seconds", c_double)]


class mb_bake_stats(Structure):
    _fields_ = [("texels", c_uint64), ("covered_texels", c_uint64), ("miss_texels", c_uint64),
                ("overlap_texels", c_uint64), ("ao_zero_texels", c_uint64),
                ("rays_projection", c_uint64), ("rays_ao", c_uint64), ("rays_thickness", c_uint64),
                ("projection_samples", c_uint64), ("projection_hits", c_uint64),
                ("backface_hits", c_uint64), ("inside_out_triangles", c_uint64), ("outside_in_disagreements", c_uint64),
                ("uv_clipped_triangles", c_uint64),
                ("cage_vertices_not_enclosing", c_uint64), ("seconds_scene_build", c_double),
                ("seconds_bake", c_double), ("seconds_padding", c_double),
                ("seconds_denoise", c_double), ("threads", c_int),
                ("seed", c_uint64), ("scene_built", c_int), ("pass_count", c_int),
                ("passes", mb_pass_stats * MB_MAX_PASSES), ("width", c_int), ("height", c_int),
                ("samples", c_int), ("supersample", c_int), ("padding", c_int), ("tile_size", c_int),
                ("footprint_samples", c_int), ("footprint_everywhere", c_int),
                ("sampler", c_int), ("ao_error", c_double), ("samples_min", c_int),
                ("samples_max", c_int), ("ao_distance", c_double), ("ray_front", c_double),
                ("ray_back", c_double), ("backface", c_int), ("projection", c_int), ("bvh", c_int),
                ("uv_wrap", c_int), ("denoise", c_int), ("signals", c_uint64),
                ("thickness_distance", c_double), ("height_min", c_double), ("height_max", c_double),
                ("position_min", c_double * 3), ("position_max", c_double * 3), ("id_source", c_int),
                ("id_count", c_uint32), ("shard_index", c_int),
                ("shard_count", c_int), ("tiles_total", c_int), ("tiles_baked", c_int)]


class mb_bake_result(Structure):
    _fields_ = [("width", c_int), ("height", c_int), ("signals", POINTER(c_float) * MB_SIG_COUNT),
                ("coverage", POINTER(c_uint8)), ("miss", POINTER(c_uint8)),
                ("ao_rays", POINTER(c_float)), ("ao_error", POINTER(c_float)),
                ("valid_count", c_int), ("valid_signals", c_uint64 * MB_MAX_PASSES),
                ("valid", POINTER(c_uint8) * MB_MAX_PASSES), ("stats", mb_bake_stats)]


# maskbake/job.h: a whole bake into a folder (mb_job_run).
mb_job_log_fn = ctypes.CFUNCTYPE(None, c_void_p, c_int, c_char_p)
mb_job_option_name_fn = ctypes.CFUNCTYPE(None, c_void_p, c_char_p, c_void_p, c_size_t)
mb_job_stop_reason_fn = ctypes.CFUNCTYPE(None, c_void_p, c_void_p, c_size_t)


class mb_job_path(Structure):
    _fields_ = [("path", c_char_p), ("origin", c_char_p)]


class mb_job_parts(Structure):
    _fields_ = [("check", c_void_p), ("merge", c_void_p), ("user", c_void_p),
                ("lo", (c_double * 3) * 2), ("hi", (c_double * 3) * 2)]


class mb_job_part_writer(Structure):
    _fields_ = [("write", c_void_p), ("user", c_void_p)]


class mb_job_options(Structure):
    _fields_ = [("low", mb_job_path), ("high", mb_job_path), ("cage", mb_job_path), ("out", mb_job_path),
                ("bake", mb_bake_options), ("max_miss", c_double), ("max_miss_given", c_int),
                ("uv_set", c_int), ("material", c_char_p), ("per_material", c_int), ("udim", c_int),
                ("udim_name", c_char_p), ("groups", c_int), ("ao_scope", c_int),
                ("low_suffixes", c_char_p), ("high_suffixes", c_char_p), ("group_pairs", c_char_p),
                ("base_smoothness", c_double), ("base_smoothness_given", c_int),
                ("normal_convention", c_int), ("channels", c_void_p), ("channel_origins", c_void_p),
                ("outputs", c_void_p), ("output_count", c_int), ("output_origins", c_void_p),
                ("gltf_output_count", c_int), ("gltf", c_int), ("glb", c_int), ("channels_exr", c_int),
                ("preview", c_int), ("report_html", c_int), ("force", c_int), ("force_hint", c_char_p),
                ("stamp", c_void_p), ("identity_settings", c_char_p), ("start_seconds", c_double),
                ("log", mb_job_log_fn), ("option_name", mb_job_option_name_fn),
                ("stop_reason", mb_job_stop_reason_fn), ("user", c_void_p), ("high_mesh", c_void_p),
                ("high_scene", c_void_p), ("parts", c_void_p), ("part_writer", mb_job_part_writer)]


class mb_job_result(Structure):
    _fields_ = [("stats", mb_bake_stats), ("set_count", c_int), ("seconds", c_double),
                ("files", POINTER(c_char_p)), ("file_count", c_size_t)]


# maskbake/output.h and maskbake/report.h: what a front end sets for an output set and a folder's sheet.
class mb_output_set_options(Structure):
    _fields_ = [("group", c_char_p), ("force", c_int), ("keep_stale", c_int), ("force_hint", c_char_p)]


class mb_preview_folder_options(Structure):
    _fields_ = [("out", c_char_p), ("title_dir", c_char_p), ("tile", c_int), ("low_mesh", c_void_p),
                ("low", c_char_p), ("diffs", c_void_p), ("diff_count", c_int), ("planes", c_void_p),
                ("plane_count", c_int), ("force", c_int), ("stage", c_void_p), ("staged_path", c_void_p),
                ("warning", c_void_p), ("warning_user", c_void_p), ("low_option", c_char_p),
                ("force_hint", c_char_p)]


# Every struct above, by its C name, for the layout check.
STRUCTS = [mb_error, mb_texture_ref, mb_material, mb_part, mb_mesh, mb_load_options, mb_image,
           mb_image_write_options,
           mb_channel_set, mb_layout_channel, mb_layout, mb_bake_options, mb_pass_stats,
           mb_bake_stats, mb_bake_result, mb_job_path, mb_job_parts, mb_job_part_writer, mb_job_options,
           mb_job_result, mb_output_set_options, mb_preview_folder_options]


def _declare(name, restype, *argtypes):
    f = getattr(lib, name)
    f.restype = restype
    f.argtypes = list(argtypes)


_declare("mb_result_string", c_char_p, c_int)
_declare("mb_channel_name", c_char_p, c_int)
_declare("mb_signal_from_name", c_int, c_char_p)
_declare("mb_mesh_load", c_int, c_char_p, POINTER(mb_load_options), POINTER(mb_mesh), POINTER(mb_error))
_declare("mb_mesh_free", None, POINTER(mb_mesh))
_declare("mb_bake", c_int, POINTER(mb_mesh), POINTER(mb_mesh), POINTER(mb_bake_options),
         POINTER(mb_bake_result), POINTER(mb_error))
_declare("mb_bake_result_free", None, POINTER(mb_bake_result))
_declare("mb_job_run", c_int, POINTER(mb_job_options), POINTER(mb_job_result), POINTER(mb_error))
_declare("mb_job_result_free", None, POINTER(mb_job_result))
_declare("mb_channel_set_init", None, POINTER(mb_channel_set), c_int, c_int)
_declare("mb_layout_find", POINTER(mb_layout), c_char_p)
_declare("mb_layout_write", c_int, c_char_p, POINTER(mb_layout), POINTER(mb_channel_set),
         POINTER(mb_image_write_options), POINTER(mb_error))
_declare("mb_image_read", c_int, c_char_p, POINTER(mb_image), POINTER(mb_error))
_declare("mb_image_write", c_int, c_char_p, POINTER(mb_image), POINTER(mb_image_write_options),
         POINTER(mb_error))
_declare("mb_image_free", None, POINTER(mb_image))
