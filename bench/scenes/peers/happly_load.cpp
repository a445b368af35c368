// happly adapter: positions, colours when present, face index lists.
#include "common.hpp"
#include "happly.h"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  return run_timed([&](size_t& points, size_t& triangles) {
    try {
      happly::PLYData ply(argv[1]);
      auto pos = ply.getVertexPositions();
      points = pos.size();
      if (ply.getElement("vertex").hasProperty("red")) (void)ply.getVertexColors();
      if (ply.hasElement("face")) triangles = ply.getFaceIndices<size_t>().size();
    } catch (...) {
      return false;
    }
    return true;
  });
}
