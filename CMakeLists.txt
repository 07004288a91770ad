cmake_minimum_required(VERSION 3.25)
project(envlight VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(ENVLIGHT_VULKAN "Build the Vulkan parts (GPU SAT, renderer, CLI)" ON)
option(ENVLIGHT_WERROR "Treat warnings as errors" OFF)
set(ENVLIGHT_SANITIZE "" CACHE STRING "Sanitizers, e.g. address,undefined (CPU tests)")
option(ENVLIGHT_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(ENVLIGHT_TESTS "Build the gtest binary (envlight_tests)" ON)
# The Python package (python/, `pip install .`): pyproject.toml turns this on and Vulkan and the
# tests off, so a wheel build compiles envlight_core and the extension module only.
option(ENVLIGHT_PYTHON "Build the Python extension module (python/)" OFF)

set(ENVLIGHT_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wno-missing-field-initializers)
if(ENVLIGHT_WERROR)
  list(APPEND ENVLIGHT_WARNINGS -Werror)
endif()
if(ENVLIGHT_SANITIZE)
  add_compile_options(-fsanitize=${ENVLIGHT_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${ENVLIGHT_SANITIZE})
endif()
if(ENVLIGHT_FUZZ)
  # The fuzzer needs coverage of envlight_core too, and the same sanitizers everywhere.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(OpenEXR REQUIRED CONFIG)
find_package(glm REQUIRED CONFIG)
find_package(nlohmann_json REQUIRED CONFIG)
find_package(CLI11 CONFIG QUIET)
if(ENVLIGHT_TESTS)
  find_package(GTest REQUIRED)
endif()
find_path(STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)
# Ray casting for the Monte Carlo reference renderer (src/core/reference/ray_scene.cpp); Debian libembree-dev.
find_package(embree 3 REQUIRED CONFIG)
# Scene loaders (src/core/scene/scene_io.cpp): Debian ships both as shared libraries.
find_package(tinyobjloader CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)  # dense linear algebra of the intensity refit (core/lights/refit)

# ---------------------------------------------------------------------------------------------
# Core: maps, SATs, cuts, lights, exports. No Vulkan here.
if(ENVLIGHT_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # envlight_core goes into a shared extension module
endif()
file(GLOB_RECURSE ENVLIGHT_CORE_SOURCES CONFIGURE_DEPENDS src/core/*.cpp)
list(FILTER ENVLIGHT_CORE_SOURCES EXCLUDE REGEX "_test\\.cpp$")
add_library(envlight_core STATIC ${ENVLIGHT_CORE_SOURCES})
target_include_directories(envlight_core PUBLIC src ${STB_INCLUDE_DIR})
target_compile_options(envlight_core PRIVATE ${ENVLIGHT_WARNINGS})
target_compile_definitions(envlight_core PUBLIC GLM_FORCE_XYZW_ONLY)
target_link_libraries(envlight_core PUBLIC OpenEXR::OpenEXR glm::glm nlohmann_json::nlohmann_json Threads::Threads)
target_link_libraries(envlight_core PRIVATE embree)
if(ENVLIGHT_FUZZ)
  # Debian's libtinyobjloader.so / libtinygltf.so are not instrumented: the fuzz build compiles
  # both libraries from their (Debian) headers into envlight_core instead, with the same
  # sanitizers and coverage as our code.
  # Images are never decoded (scene_io sets its own image callback): no stb_image in tinygltf.
  target_sources(envlight_core PRIVATE tools/fuzz/scene_libraries.cpp)
  target_compile_definitions(envlight_core PRIVATE TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE)
else()
  target_link_libraries(envlight_core PRIVATE tinyobjloader::tinyobjloader TinyGLTF::TinyGLTF)
endif()
target_link_libraries(envlight_core PUBLIC Eigen3::Eigen)

file(GLOB_RECURSE ENVLIGHT_TEST_SOURCES CONFIGURE_DEPENDS src/core/*_test.cpp)

# ---------------------------------------------------------------------------------------------
if(ENVLIGHT_VULKAN)
  find_package(Vulkan REQUIRED)  # headers only: the loader is opened at run time (src/gpu/loader)
  find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

  # GLSL -> SPIR-V -> a C array, at build time; the depfile tracks #includes. The table of them
  # all is cmake/embedded_shaders.cpp.in, declared in src/gpu/vk/embedded_shaders.h.
  file(GLOB ENVLIGHT_SHADERS CONFIGURE_DEPENDS shaders/*.comp shaders/*.vert shaders/*.frag)
  set(SPV_DIR ${CMAKE_BINARY_DIR}/spv)
  file(MAKE_DIRECTORY ${SPV_DIR})
  set(SPV_HEADERS "")
  set(SPV_TABLE "")
  set(SPV_INCLUDES "")
  foreach(src ${ENVLIGHT_SHADERS})
    get_filename_component(fname ${src} NAME)
    string(MAKE_C_IDENTIFIER ${fname} ident)
    set(out ${SPV_DIR}/${fname}.h)
    add_custom_command(
      OUTPUT ${out}
      COMMAND ${GLSLANG_VALIDATOR} --quiet --target-env vulkan1.2 -I${CMAKE_SOURCE_DIR}/src/shared
              -I${CMAKE_SOURCE_DIR}/shaders --vn spv_${ident} --depfile ${out}.d -o ${out} ${src}
      DEPENDS ${src}
      DEPFILE ${out}.d
      COMMENT "glslang ${fname}"
      VERBATIM)
    list(APPEND SPV_HEADERS ${out})
    string(APPEND SPV_INCLUDES "#include \"${fname}.h\"\n")
    string(APPEND SPV_TABLE "    {\"${fname}\", spv_${ident}, sizeof(spv_${ident})},\n")
  endforeach()
  configure_file(cmake/embedded_shaders.cpp.in ${SPV_DIR}/embedded_shaders.cpp @ONLY)

  file(GLOB_RECURSE ENVLIGHT_GPU_SOURCES CONFIGURE_DEPENDS src/gpu/*.cpp)
  list(FILTER ENVLIGHT_GPU_SOURCES EXCLUDE REGEX "_test\\.cpp$")
  add_library(envlight_gpu STATIC ${ENVLIGHT_GPU_SOURCES} ${SPV_DIR}/embedded_shaders.cpp ${SPV_HEADERS})
  target_include_directories(envlight_gpu PUBLIC src PRIVATE ${SPV_DIR})
  target_compile_options(envlight_gpu PRIVATE ${ENVLIGHT_WARNINGS})
  target_compile_definitions(envlight_gpu PUBLIC VK_NO_PROTOTYPES)
  target_link_libraries(envlight_gpu PUBLIC envlight_core Vulkan::Headers ${CMAKE_DL_LIBS})

  file(GLOB ENVLIGHT_APP_SOURCES CONFIGURE_DEPENDS src/app/*.cpp)
  list(FILTER ENVLIGHT_APP_SOURCES EXCLUDE REGEX "_test\\.cpp$")
  # The bench scene (assets/bench_scene.obj and .mtl) embedded in the binary, so that
  # `envlight bench render` finds it (builtin:bench) from any folder.
  set(ENVLIGHT_GEN_DIR ${CMAKE_BINARY_DIR}/generated)
  set(ENVLIGHT_EMBED "")
  foreach(f bench_scene.obj bench_scene.mtl)
    set(src ${CMAKE_SOURCE_DIR}/assets/${f})
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${src})
    file(READ ${src} hex HEX)
    string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," hex "${hex}")
    string(MAKE_C_IDENTIFIER ${f} ident)
    string(APPEND ENVLIGHT_EMBED "extern const unsigned char k_${ident}[] = {${hex}};\n")
    string(APPEND ENVLIGHT_EMBED "extern const size_t k_${ident}_size = sizeof(k_${ident});\n")
  endforeach()
  file(CONFIGURE OUTPUT ${ENVLIGHT_GEN_DIR}/bench_scene_data.cpp CONTENT
"// Generated by CMakeLists.txt from assets/bench_scene.obj and .mtl.
#include <cstddef>
namespace envlight::app {
${ENVLIGHT_EMBED}}
")
  add_executable(envlight ${ENVLIGHT_APP_SOURCES} ${ENVLIGHT_GEN_DIR}/bench_scene_data.cpp)
  target_compile_options(envlight PRIVATE ${ENVLIGHT_WARNINGS})
  target_link_libraries(envlight PRIVATE envlight_gpu)
  if(CLI11_FOUND)
    target_link_libraries(envlight PRIVATE CLI11::CLI11)
  endif()

  # Interactive viewer (src/app/view, `envlight view`): GLFW window, Vulkan swapchain, Dear ImGui
  # 1.86 panel. Debian's libimgui-dev ships the ImGui core as libimgui.a but the GLFW and Vulkan
  # backends we need (VK_NO_PROTOTYPES: our run-time loader) only as example sources under
  # /usr/share/doc; they are compiled from there (decompressed first if gzipped), warnings off.
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
  find_package(glfw3 3.3 REQUIRED CONFIG)
  set(IMGUI_BACKENDS_DIR /usr/share/doc/libimgui-dev/examples/backends CACHE PATH "Dear ImGui backend sources")
  set(ENVLIGHT_IMGUI_BACKENDS "")
  foreach(b imgui_impl_glfw imgui_impl_vulkan)
    if(EXISTS ${IMGUI_BACKENDS_DIR}/${b}.cpp)
      list(APPEND ENVLIGHT_IMGUI_BACKENDS ${IMGUI_BACKENDS_DIR}/${b}.cpp)
    elseif(EXISTS ${IMGUI_BACKENDS_DIR}/${b}.cpp.gz)
      set(out ${CMAKE_BINARY_DIR}/imgui_backends/${b}.cpp)
      add_custom_command(OUTPUT ${out}
        COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/imgui_backends
        COMMAND sh -c "gzip -dc \"$0\" > \"$1\"" ${IMGUI_BACKENDS_DIR}/${b}.cpp.gz ${out}
        DEPENDS ${IMGUI_BACKENDS_DIR}/${b}.cpp.gz VERBATIM)
      list(APPEND ENVLIGHT_IMGUI_BACKENDS ${out})
    else()
      message(FATAL_ERROR "${b}.cpp(.gz) not found in ${IMGUI_BACKENDS_DIR}: install libimgui-dev")
    endif()
  endforeach()
  add_library(envlight_imgui_backends OBJECT ${ENVLIGHT_IMGUI_BACKENDS})
  target_include_directories(envlight_imgui_backends PRIVATE ${IMGUI_INCLUDEDIR}/backends)
  target_compile_definitions(envlight_imgui_backends PRIVATE IMGUI_IMPL_VULKAN_NO_PROTOTYPES VK_NO_PROTOTYPES)
  target_compile_options(envlight_imgui_backends PRIVATE -w)  # third-party code: no warnings, so no -Werror
  target_link_libraries(envlight_imgui_backends PRIVATE PkgConfig::IMGUI glfw Vulkan::Headers)

  file(GLOB ENVLIGHT_VIEW_SOURCES CONFIGURE_DEPENDS src/app/view/*.cpp)
  list(FILTER ENVLIGHT_VIEW_SOURCES EXCLUDE REGEX "_test\\.cpp$")
  # The backend objects go into this archive, ahead of libimgui.a (whose own prebuilt backends
  # call Vulkan prototypes and must not be linked).
  add_library(envlight_view STATIC ${ENVLIGHT_VIEW_SOURCES} $<TARGET_OBJECTS:envlight_imgui_backends>)
  target_compile_options(envlight_view PRIVATE ${ENVLIGHT_WARNINGS})
  target_compile_definitions(envlight_view PUBLIC IMGUI_IMPL_VULKAN_NO_PROTOTYPES)
  target_include_directories(envlight_view SYSTEM PUBLIC ${IMGUI_INCLUDEDIR}/backends)
  target_link_libraries(envlight_view PUBLIC envlight_gpu PkgConfig::IMGUI glfw)
  if(CLI11_FOUND)
    target_link_libraries(envlight_view PRIVATE CLI11::CLI11)
  endif()
  target_link_libraries(envlight PRIVATE envlight_view)
  # `cmake --install build [--prefix DIR]` puts the CLI in DIR/bin (shaders and data are embedded).
  install(TARGETS envlight RUNTIME DESTINATION bin)

  file(GLOB_RECURSE ENVLIGHT_GPU_TESTS CONFIGURE_DEPENDS src/gpu/*_test.cpp)
  file(GLOB ENVLIGHT_APP_TESTS CONFIGURE_DEPENDS src/app/*_test.cpp src/app/view/*_test.cpp)
  list(APPEND ENVLIGHT_TEST_SOURCES ${ENVLIGHT_GPU_TESTS} ${ENVLIGHT_APP_TESTS})
  # The CLI's sources go into the envlight binary only; the bench render report's plain
  # functions are unit-tested (src/app/bench_render_report_test.cpp), so the tests compile them too.
  list(APPEND ENVLIGHT_TEST_SOURCES src/app/bench_render_report.cpp)
endif()

# ---------------------------------------------------------------------------------------------
# One gtest binary; tests live next to the code they test.
if(ENVLIGHT_TESTS)
enable_testing()
add_executable(envlight_tests tests/test_main.cpp ${ENVLIGHT_TEST_SOURCES})
target_compile_options(envlight_tests PRIVATE ${ENVLIGHT_WARNINGS})
target_compile_definitions(envlight_tests PRIVATE
  ENVLIGHT_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/data"
  ENVLIGHT_USD_PYTHON="${CMAKE_SOURCE_DIR}/build/usd-venv/bin/python3"
  ENVLIGHT_CHECK_USD="${CMAKE_SOURCE_DIR}/tools/check_usd.py"
  ENVLIGHT_BINARY="$<$<BOOL:${ENVLIGHT_VULKAN}>:$<TARGET_FILE:envlight>>")
if(ENVLIGHT_VULKAN)
  target_link_libraries(envlight_tests PRIVATE envlight_gpu envlight_view GTest::gtest)
  add_dependencies(envlight_tests envlight)
else()
  target_link_libraries(envlight_tests PRIVATE envlight_core GTest::gtest)
endif()
include(GoogleTest)
gtest_discover_tests(envlight_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "ENVLIGHT_VALIDATION=1")
if(ENVLIGHT_VULKAN)
  # The docs against the repository and the CLI: links, docs/cli.md against every --help.
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME docs_check COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tools/check_docs.py
           --envlight $<TARGET_FILE:envlight>)
endif()
endif()

if(ENVLIGHT_PYTHON)
  add_subdirectory(python)
endif()

# ---------------------------------------------------------------------------------------------
if(ENVLIGHT_FUZZ)
  # The map loaders, the scene loaders, and PFM files through the layouts (tools/fuzz/fuzz_*.cpp).
  foreach(target fuzz_loader fuzz_scene fuzz_pfm)
    add_executable(${target} tools/fuzz/${target}.cpp)
    target_compile_options(${target} PRIVATE ${ENVLIGHT_WARNINGS} -fsanitize=fuzzer,address,undefined)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${target} PRIVATE envlight_core)
  endforeach()
  # Writes the seed corpus (tools/fuzz/corpus, committed): fuzz_make_corpus tools/fuzz/corpus
  add_executable(fuzz_make_corpus tools/fuzz/make_corpus.cpp)
  target_compile_options(fuzz_make_corpus PRIVATE ${ENVLIGHT_WARNINGS})
  target_link_libraries(fuzz_make_corpus PRIVATE envlight_core)
endif()
