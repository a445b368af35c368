// Private helpers shared by the model loaders.
#pragma once

#include <string>

#include "fog/scenes/model.hpp"

namespace fog::scenes {

// Decodes PNG/JPEG bytes (stb_image) into RGBA8; false with `error` set when undecodable.
bool decode_image(const unsigned char* data, size_t size, Texture& out, std::string& error);

}  // namespace fog::scenes
