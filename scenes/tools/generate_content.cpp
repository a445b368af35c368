// Build-time generator of the bundled default content (see fog/scenes/default_content.hpp).
#include <cstdio>
#include <cstring>
#include <string>

#include "fog/scenes/default_content.hpp"

int main(int argc, char** argv) {
  std::string out, templates;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--out") == 0) out = argv[i + 1];
    if (std::strcmp(argv[i], "--templates") == 0) templates = argv[i + 1];
  }
  if (out.empty() || templates.empty()) {
    std::fprintf(stderr, "usage: fog_generate_content --out DIR --templates DIR\n");
    return 2;
  }
  auto s = fog::scenes::generate_default_content(out, templates);
  if (!s) {
    std::fprintf(stderr, "fog_generate_content: %s\n", s.error().message.c_str());
    return 1;
  }
  return 0;
}
