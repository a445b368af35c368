// tinyply adapter: positions, colours when present, faces (list size hint 3), read from a file stream.
#include <fstream>
#include <memory>

#include "common.hpp"
#include "tinyply.h"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  return run_timed([&](size_t& points, size_t& triangles) {
    std::ifstream in(argv[1], std::ios::binary);
    if (!in) return false;
    tinyply::PlyFile file;
    if (!file.parse_header(in)) return false;
    std::shared_ptr<tinyply::PlyData> pos, col, faces;
    try {
      pos = file.request_properties_from_element("vertex", {"x", "y", "z"});
    } catch (...) {
      return false;
    }
    try {
      col = file.request_properties_from_element("vertex", {"red", "green", "blue"});
    } catch (...) {
    }
    try {
      faces = file.request_properties_from_element("face", {"vertex_indices"}, 3);
    } catch (...) {
    }
    file.read(in);
    points = pos ? pos->count : 0;
    triangles = faces ? faces->count : 0;
    return true;
  });
}
