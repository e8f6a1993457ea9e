// load_scene on arbitrary bytes as a .glb file (mesh_file.hpp): the strict check, then assimp.
#include "mesh_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return raycode::fuzz::load_mesh_file(data, size, "glb");
}
