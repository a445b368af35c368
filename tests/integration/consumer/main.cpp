// Loads a model with fog::scenes and lists the flows of fog::reconstruction, from the install tree.
#include <cstdio>

#include "fog/reconstruction/flows.hpp"
#include "fog/scenes/loaders.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fog_consumer MODEL\n");
    return 2;
  }
  auto model = fog::scenes::load_model(argv[1]);
  if (!model) {
    std::fprintf(stderr, "%s\n", model.error().message.c_str());
    return 1;
  }
  std::printf("points %zu\n", model->point_count());
  for (const auto& flow : fog::reconstruction::flow_names()) std::printf("flow %s\n", flow.c_str());
  return 0;
}
