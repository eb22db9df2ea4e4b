// What built this library: the project version and the git commit of the source tree, recorded when CMake
// configured the build (doc/outputs.md, "Provenance").
#pragma once

#include <string_view>

namespace clunk {

/// The project version, e.g. "0.1.0" (CMakeLists.txt, project()).
std::string_view version();
/// `git describe --always --dirty --abbrev=40` of the source tree at configure time (the build re-configures
/// when the checkout's HEAD moves), or "unknown (not a git checkout)" when the source is not a git checkout
/// or git is absent. "-dirty": files differed from that commit when CMake last configured.
std::string_view git_commit();

}  // namespace clunk
