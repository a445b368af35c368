// Format versions of configuration and data files (installation, scene, calibration, recording,
// acquisition files): one reader and one message for all of them, so an unknown version always
// says which versions this build knows. A free function over JsonObject, kept out of config.hpp so
// that only the readers of versioned files depend on it.
#pragma once

#include <string>

#include "fog/core/config.hpp"

namespace fog {

// Reads `obj[key]` as a format version: an integer in oldest..newest, the versions this build
// reads. Anything else goes to the object's diagnostics with the known versions
// ("version: 2 is not a version this build knows (it reads 1)"). Absent: an error when
// `required`, else `out` keeps its default; false unless a known version was read.
bool get_version(JsonObject& obj, const std::string& key, int& out, int newest, bool required = true, int oldest = 1);

// The message for a version this build does not read, for readers of files that are not JSON:
// "2 is not a version this build knows (it reads 1)", "... (it reads 1 to 3)".
std::string unknown_version_message(const std::string& version, int oldest, int newest);

}  // namespace fog
