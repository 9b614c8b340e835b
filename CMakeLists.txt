cmake_minimum_required(VERSION 3.24)
project(maskbake VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(MB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MB_BUILD_TESTS "Build the test suite" ON)
option(MB_BUILD_BENCH "Build the benchmarks" ON)
option(MB_FUZZ "Build the libFuzzer targets of fuzz/ (clang; instruments the whole library)" OFF)

add_compile_options(-Wall -Wextra)
if(MB_SANITIZE)
  # float-cast-overflow is UB that GCC's -fsanitize=undefined leaves out; texel coordinates and
  # 8/16-bit quantisation convert floats to integers, so it is checked too.
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MB_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID STREQUAL "Clang" OR NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MB_FUZZ needs clang and clang++ (libFuzzer): see scripts/fuzz.sh")
  endif()
  # Coverage feedback for libFuzzer in every object; ASan and UBSan make memory errors and
  # undefined behaviour crashes the fuzzer reports (no recovery, so a report is never lost).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(embree 3 REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(OpenImageIO REQUIRED)
# Debian 12's OpenImageIO 2.4.7 CMake config lists
# /usr/include/opencv4 in its interface include dirs although libopencv-dev is not installed,
# which makes CMake's generate step fail. Drop the missing path.
get_target_property(MB_OIIO_INCLUDES OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
if(MB_OIIO_INCLUDES)
  list(FILTER MB_OIIO_INCLUDES EXCLUDE REGEX "opencv4")
  set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${MB_OIIO_INCLUDES}")
endif()
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(meshoptimizer REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS C)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)

# The library: every stage of the pipeline. C11 everywhere except the four library shims
# (mesh/mesh_openmesh.cpp, mesh/gltf_tinygltf.cpp, pack/gltf_write_tinygltf.cpp, pack/image_oiio.cpp).
file(GLOB MB_LIB_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/core/*.c
  ${CMAKE_SOURCE_DIR}/mesh/*.c ${CMAKE_SOURCE_DIR}/mesh/*.cpp
  ${CMAKE_SOURCE_DIR}/bake/*.c
  ${CMAKE_SOURCE_DIR}/pack/*.c ${CMAKE_SOURCE_DIR}/pack/*.cpp
  ${CMAKE_SOURCE_DIR}/output/*.c ${CMAKE_SOURCE_DIR}/report/*.c ${CMAKE_SOURCE_DIR}/job/*.c)

# pack/image_oiio.cpp, the only code that links OpenImageIO, is a module loaded on the first
# image call (pack/image_module.c): OpenImageIO's ~260 libraries cost 0.6 s and 130 MB at
# start-up, which --help, plan and info do not need. The code both sides need (errors, atomic
# files, the output-format rules) is compiled once into mb_image_common and linked into both.
set(MB_IMAGE_COMMON_SOURCES ${CMAKE_SOURCE_DIR}/core/error.c ${CMAKE_SOURCE_DIR}/core/files.c
  ${CMAKE_SOURCE_DIR}/pack/image_format.c)
list(REMOVE_ITEM MB_LIB_SOURCES ${MB_IMAGE_COMMON_SOURCES} ${CMAKE_SOURCE_DIR}/pack/image_oiio.cpp)
add_library(mb_image_common OBJECT ${MB_IMAGE_COMMON_SOURCES})
set_target_properties(mb_image_common PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(mb_image_common PRIVATE ${CMAKE_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR})

include(GNUInstallDirs)
set(MB_OIIO_MODULE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/maskbake)
add_library(maskbake-oiio MODULE ${CMAKE_SOURCE_DIR}/pack/image_oiio.cpp
  $<TARGET_OBJECTS:mb_image_common>)
# Next to the maskbake executable, the first place the loader looks.
set_target_properties(maskbake-oiio PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
  LINK_DEPENDS ${CMAKE_SOURCE_DIR}/pack/image_module.map)
target_include_directories(maskbake-oiio PRIVATE ${CMAKE_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR})
target_link_libraries(maskbake-oiio PRIVATE OpenImageIO::OpenImageIO)
target_link_options(maskbake-oiio PRIVATE
  -Wl,--version-script=${CMAKE_SOURCE_DIR}/pack/image_module.map)
if(NOT MB_SANITIZE AND NOT MB_FUZZ)
  # Every symbol resolved at link time (sanitizer runtimes live in the executable, so not there).
  target_link_options(maskbake-oiio PRIVATE -Wl,-z,defs)
endif()
# Where the loader looks besides $MASKBAKE_OIIO_MODULE and the executable's folder.
file(REAL_PATH ${CMAKE_BINARY_DIR} MB_BUILD_DIR_REAL)
file(RELATIVE_PATH MB_OIIO_FROM_BIN ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR}/maskbake)
file(CONFIGURE OUTPUT ${CMAKE_BINARY_DIR}/generated/image_module_paths.h CONTENT
"/* Generated by CMakeLists.txt: where pack/image_module.c looks for libmaskbake-oiio.so. */
#define MB_OIIO_BUILD_DIR \"${MB_BUILD_DIR_REAL}\"
#define MB_OIIO_INSTALL_DIR \"${CMAKE_INSTALL_FULL_LIBDIR}/maskbake\"
#define MB_OIIO_INSTALL_FROM_BIN \"${MB_OIIO_FROM_BIN}\"
")

find_package(Threads REQUIRED)
add_library(libmaskbake STATIC ${MB_LIB_SOURCES} $<TARGET_OBJECTS:mb_image_common>)
set_target_properties(libmaskbake PROPERTIES OUTPUT_NAME maskbake POSITION_INDEPENDENT_CODE ON)
target_include_directories(libmaskbake PUBLIC ${CMAKE_SOURCE_DIR}/include
  PRIVATE ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_compile_definitions(libmaskbake PRIVATE _USE_MATH_DEFINES)
# The AO pass makes its directions eight at a time with AVX2 and promises mb_ao_direction's
# bits: no multiply-add contraction in either (a -march with FMA would fuse them differently).
set_source_files_properties(${CMAKE_SOURCE_DIR}/bake/ao.c PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
# The denoiser's AVX2 taps promise its portable taps' bits the same way.
set_source_files_properties(${CMAKE_SOURCE_DIR}/bake/denoise.c PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_link_libraries(libmaskbake
  PUBLIC m OpenMP::OpenMP_C PkgConfig::XXHASH
  PRIVATE embree OpenMeshCore OpenMeshTools TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json
          meshoptimizer::meshoptimizer PkgConfig::JANSSON ${CMAKE_DL_LIBS} Threads::Threads)
# Whatever links the library can load the module from the build tree.
add_dependencies(libmaskbake maskbake-oiio)

# The shared library for other programs (plugins, farm agents, the Python module): libmaskbake's
# objects whole, exporting only the functions the public headers declare (maskbake.h and
# include/maskbake/*.h: a version script made from them at configure time; the installed
# package test compares the two), soname libmaskbake.so.<major>. The CLI, tests and benchmarks link the static archive, which also
# carries the internals they use.
# The public headers: maskbake.h and the include/maskbake/ set beside it.
file(GLOB MB_PUBLIC_SUBHEADERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/include/maskbake/*.h)
set(MB_PUBLIC_HEADERS ${CMAKE_SOURCE_DIR}/include/maskbake.h ${MB_PUBLIC_SUBHEADERS})
set(MB_API_SYMBOLS "")
foreach(header IN LISTS MB_PUBLIC_HEADERS)
  file(STRINGS ${header} MB_API_LINES REGEX "^[a-z][^(]*[ *]mb_[a-z0-9_]+\\(")
  foreach(line IN LISTS MB_API_LINES)
    if(NOT line MATCHES "^typedef" AND line MATCHES "[ *](mb_[a-z0-9_]+)\\(")
      string(APPEND MB_API_SYMBOLS "    ${CMAKE_MATCH_1};\n")
    endif()
  endforeach()
endforeach()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${MB_PUBLIC_HEADERS})
file(CONFIGURE OUTPUT ${CMAKE_BINARY_DIR}/generated/libmaskbake.map CONTENT
"/* Generated by CMakeLists.txt from the public headers: the symbols libmaskbake.so exports. */
MASKBAKE_${PROJECT_VERSION_MAJOR} {
  global:
${MB_API_SYMBOLS}  local:
    *;
};
")
file(CONFIGURE OUTPUT ${CMAKE_BINARY_DIR}/generated/libmaskbake_so.c CONTENT
"/* Generated by CMakeLists.txt: libmaskbake.so is libmaskbake.a whole; this unit holds nothing. */
typedef int mb_shared_library_unit;
")
add_library(maskbake_shared SHARED ${CMAKE_BINARY_DIR}/generated/libmaskbake_so.c)
set_target_properties(maskbake_shared PROPERTIES OUTPUT_NAME maskbake EXPORT_NAME maskbake
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  LINK_DEPENDS ${CMAKE_BINARY_DIR}/generated/libmaskbake.map)
target_link_libraries(maskbake_shared PRIVATE $<LINK_LIBRARY:WHOLE_ARCHIVE,libmaskbake>)
target_link_options(maskbake_shared PRIVATE -Wl,--version-script=${CMAKE_BINARY_DIR}/generated/libmaskbake.map)
if(NOT MB_SANITIZE AND NOT MB_FUZZ)
  target_link_options(maskbake_shared PRIVATE -Wl,-z,defs)
endif()
target_include_directories(maskbake_shared INTERFACE $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

# Procedural fixtures: a library the tests link and a generator command.
add_library(mb_fixtures STATIC ${CMAKE_SOURCE_DIR}/fixtures/fixtures.c)
target_include_directories(mb_fixtures PUBLIC ${CMAKE_SOURCE_DIR}/fixtures)
target_link_libraries(mb_fixtures PUBLIC libmaskbake)
add_executable(maskbake-fixtures ${CMAKE_SOURCE_DIR}/fixtures/generate.c)
target_link_libraries(maskbake-fixtures PRIVATE mb_fixtures)

# The command-line front end.
# Its pieces are a static library too, so the job-file fuzz target drives the very parser.
file(GLOB MB_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cli/*.c)
list(FILTER MB_CLI_SOURCES EXCLUDE REGEX "/cli/main\\.c$")

# report.html's 3D view: web/report.js and three.js bundled by esbuild into one IIFE, as a C
# array the binary inlines into every page. web/node_modules comes from `npm ci` in
# scripts/setup.sh (three, esbuild and playwright-core at the versions of web/package-lock.json).
# It is an optional part: AUTO bundles it when node and those packages are there, ON requires
# them, OFF leaves it out. Without it the library and CLI build the same, and report.html says
# it has no 3D view (a farm node that only bakes needs no Node.js).
set(MB_REPORT_3D AUTO CACHE STRING "report.html's bundled three.js view: AUTO, ON or OFF")
set_property(CACHE MB_REPORT_3D PROPERTY STRINGS AUTO ON OFF)
set(MB_WEB_MODULES ${CMAKE_SOURCE_DIR}/web/node_modules)
set(MB_REPORT_3D_BUILT 0)
if(NOT MB_REPORT_3D STREQUAL "OFF")
  find_program(MB_NODE node)
  if(MB_NODE AND EXISTS ${MB_WEB_MODULES}/esbuild/package.json AND
     EXISTS ${MB_WEB_MODULES}/three/package.json)
    set(MB_REPORT_3D_BUILT 1)
  elseif(MB_REPORT_3D STREQUAL "ON")
    message(FATAL_ERROR "MB_REPORT_3D=ON needs node and web/node_modules (three, esbuild): "
                        "run scripts/setup.sh (npm ci --prefix web)")
  else()
    message(WARNING "report.html is built without its 3D view: no node, or no three and esbuild "
                    "in web/node_modules (scripts/setup.sh installs them; -DMB_REPORT_3D=OFF leaves "
                    "the view out on purpose)")
  endif()
endif()
if(MB_REPORT_3D_BUILT)
  set(MB_REPORT_BUNDLE_C ${CMAKE_BINARY_DIR}/generated/report_bundle.c)
  add_custom_command(OUTPUT ${MB_REPORT_BUNDLE_C}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/generated
    COMMAND ${MB_NODE} ${CMAKE_SOURCE_DIR}/web/bundle.mjs ${MB_REPORT_BUNDLE_C}
    DEPENDS ${CMAKE_SOURCE_DIR}/web/report.js ${CMAKE_SOURCE_DIR}/web/bundle.mjs
            ${CMAKE_SOURCE_DIR}/web/package-lock.json
    COMMENT "Bundling web/report.js with three.js for report.html"
    VERBATIM)
  target_sources(libmaskbake PRIVATE ${MB_REPORT_BUNDLE_C})
endif()
set_source_files_properties(${CMAKE_SOURCE_DIR}/report/report_html.c PROPERTIES
  COMPILE_DEFINITIONS MB_REPORT_3D=${MB_REPORT_3D_BUILT})
add_library(mb_cli STATIC ${MB_CLI_SOURCES})
target_include_directories(mb_cli PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(mb_cli PUBLIC libmaskbake PkgConfig::JANSSON PkgConfig::XXHASH Threads::Threads)
add_executable(maskbake ${CMAKE_SOURCE_DIR}/cli/main.c)
target_link_libraries(maskbake PRIVATE mb_cli)

install(TARGETS maskbake RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The module in <libdir>/maskbake: where libmaskbake.so (in <libdir>) and the executable (in
# <bin>, as ../lib/maskbake) look for it (pack/image_module.c).
install(TARGETS maskbake-oiio LIBRARY DESTINATION ${MB_OIIO_MODULE_INSTALL_DIR})

# The library package: libmaskbake.so, maskbake.h and include/maskbake/, a CMake package
# (find_package(maskbake), target maskbake::maskbake) and a pkg-config file (maskbake.pc).
set(MB_CMAKE_PACKAGE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/maskbake)
install(TARGETS maskbake_shared EXPORT maskbakeTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${CMAKE_SOURCE_DIR}/include/maskbake.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${MB_PUBLIC_SUBHEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/maskbake)
install(EXPORT maskbakeTargets NAMESPACE maskbake:: DESTINATION ${MB_CMAKE_PACKAGE_DIR})
include(CMakePackageConfigHelpers)
file(CONFIGURE OUTPUT ${CMAKE_BINARY_DIR}/generated/maskbakeConfig.cmake CONTENT
"# maskbake's CMake package: find_package(maskbake) gives the imported target maskbake::maskbake
# (libmaskbake.so and its headers maskbake.h and maskbake/*.h).
include(\"\${CMAKE_CURRENT_LIST_DIR}/maskbakeTargets.cmake\")
" @ONLY)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/generated/maskbakeConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/generated/maskbakeConfig.cmake
  ${CMAKE_BINARY_DIR}/generated/maskbakeConfigVersion.cmake DESTINATION ${MB_CMAKE_PACKAGE_DIR})
# Relocatable: the prefix is found from the .pc file's own folder (pkg-config's pcfiledir).
file(RELATIVE_PATH MB_PC_TO_PREFIX /p/${CMAKE_INSTALL_LIBDIR}/pkgconfig /p)
file(CONFIGURE OUTPUT ${CMAKE_BINARY_DIR}/generated/maskbake.pc CONTENT
"prefix=\${pcfiledir}/${MB_PC_TO_PREFIX}
libdir=\${prefix}/${CMAKE_INSTALL_LIBDIR}
includedir=\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}

Name: maskbake
Description: Texture-atlas baker: AO and mask maps of a high poly on a low poly's UVs
Version: ${PROJECT_VERSION}
Libs: -L\${libdir} -lmaskbake
Cflags: -I\${includedir}
" @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/generated/maskbake.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

if(MB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MB_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(MB_FUZZ)
  add_subdirectory(fuzz)
endif()
