// miniply adapter: positions (float), colours (uchar) when present, triangles (int), as a renderer needs.
#include <cstdint>
#include <vector>

#include "common.hpp"
#include "miniply.h"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  return run_timed([&](size_t& points, size_t& triangles) {
    miniply::PLYReader reader(argv[1]);
    if (!reader.valid()) return false;
    std::vector<float> pos;
    std::vector<uint8_t> col;
    std::vector<int32_t> tris;
    uint32_t idx[3];
    while (reader.has_element()) {
      if (reader.element_is(miniply::kPLYVertexElement) && reader.load_element() && reader.find_pos(idx)) {
        points = reader.num_rows();
        pos.resize(points * 3);
        reader.extract_properties(idx, 3, miniply::PLYPropertyType::Float, pos.data());
        if (reader.find_color(idx)) {
          col.resize(points * 3);
          reader.extract_properties(idx, 3, miniply::PLYPropertyType::UChar, col.data());
        }
      } else if (reader.element_is(miniply::kPLYFaceElement) && reader.load_element() && reader.find_indices(idx)) {
        if (reader.requires_triangulation(idx[0])) {
          triangles = reader.num_triangles(idx[0]);
          tris.resize(triangles * 3);
          reader.extract_triangles(idx[0], pos.data(), static_cast<uint32_t>(points), miniply::PLYPropertyType::Int,
                                   tris.data());
        } else {
          triangles = reader.num_rows();
          tris.resize(triangles * 3);
          reader.extract_list_property(idx[0], miniply::PLYPropertyType::Int, tris.data());
        }
      }
      reader.next_element();
    }
    return true;
  });
}
