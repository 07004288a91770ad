// The implementations of tinyobjloader and tinygltf, compiled into the fuzz build only
// (CMakeLists.txt, ENVLIGHT_FUZZ), so that the fuzzer's coverage and sanitizers reach inside
// them. The regular build links Debian's shared libraries instead, built from these same
// headers. TINYGLTF_NO_STB_IMAGE(_WRITE) come from CMakeLists.txt, for every file of the build.
#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>

#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>
