// A scene as TOML text: the full effective scene (after --set, --tm and the like), in the format of
// doc/scene-format.md, such that parse_scene(scene_to_toml(s)) is the same scene, value for value (every
// number is written with the digits that read back as the same double). This text and its SHA-256 are the
// scene part of every output's provenance (doc/outputs.md).
#pragma once

#include <string>

#include "clunk/scene/scene.hpp"

namespace clunk {

/// The scene as TOML. Excitation channels are written as trace files where the scene read them from one
/// (Scene::excitation_files: the file as named, its columns, scale, offset, interpolation and the SHA-256 of
/// its bytes), as ramps where the scene knows them as ramps (Scene::excitation_ramps, or Scene::ramp for a
/// single channel), else as tables of their breakpoints;
/// [metrics] is always written (defaults included), [map] when the scene has one.
std::string scene_to_toml(const Scene& scene);

}  // namespace clunk
