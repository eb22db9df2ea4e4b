// Internal to the clunk library (needs toml++, a private dependency): the scene parser at the level of a
// parsed TOML table, so that code which edits a scene's table (scene/parameters.cpp) validates it through
// exactly the code path that reads a scene file.
#pragma once

#include <string>
#include <toml++/toml.h>

#include "clunk/scene/scene.hpp"

namespace clunk {

/// parse_scene after the TOML syntax step: every field check, the model, the excitation, the initial state.
Scene scene_from_toml(const toml::table& root, const std::string& source, InitialCheck check = InitialCheck::resolve);

}  // namespace clunk
