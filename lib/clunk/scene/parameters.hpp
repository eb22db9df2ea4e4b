// Scene parameters by path: read and set any numeric value of a scene by a dotted path such as
// `element.k23.clearance` (rad), `inertia.J3.J` (kg m^2), `excitation.0.Tm` (N m) or `time.t_end` (s).
//
// Paths (names are the scene's own; indices i, j are 0-based; doc/scene-format.md, "Parameter paths"):
//   inertia.<name>.J                                   kg m^2
//   element.<name>.{k,c,clearance}                     N m/rad, N m s/rad, rad
//   excitation.<i>.{Tm,dTm,ta,tb}                      ramp channel i: N m, N m, s, s
//   excitation.<i>.t.<j>, excitation.<i>.torque.<j>    table channel i, breakpoint j: s, N m
//   excitation.<i>.{scale,offset}                      trace-file channel i: 1, N m
//   initial.theta.<inertia>, initial.omega.<inertia>   rad, rad/s (only when the initial type is "given")
//   initial.speed                                      rad/s (only when a "steady" initial state gives one)
//   time.{t_begin,t_end}                               s
//   metrics.{tw1,tw2,min_depth}                        s, s, fraction of the clearance
//   metrics.{element,body}                             names: a clearance element, an inertia
//   map.Tm.<j>, map.ratio.<j>                          N m, 1 (only when the scene has a [map])
//
// A changed scene is rebuilt through the scene parser's own checks (scene_from_toml), so it is exactly
// the scene that parsing a file with those values gives, and it is refused exactly where such a file would
// be (a negative clearance, tb < ta, t_end <= t_begin, ...). The static initial state follows the new values.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "clunk/scene/scene.hpp"

namespace clunk {

/// A parameter's value: a number, or a name of the scene where the field is one (is_name_parameter_path).
using ParameterValue = std::variant<double, std::string>;
using ParameterAssignment = std::pair<std::string, ParameterValue>;

/// Every numeric parameter path of the scene, in scene order (inertia, element, excitation, initial, time,
/// metrics, map).
std::vector<std::string> parameter_paths(const Scene& scene);

/// The paths whose value is a name, the same for every scene: metrics.element (a clearance element of the
/// scene) and metrics.body (an inertia). with_parameters checks the name as the scene file's [metrics] is.
bool is_name_parameter_path(std::string_view path);

/// The value at a path. InputError (source: the scene's source + " (--set)", field: the path) for an
/// unknown path; its reason lists the valid paths compactly (see compact_paths).
double get_parameter(const Scene& scene, std::string_view path);

/// A new, validated scene with each (path, value) assigned, all at once (later assignments of the same path
/// win); the original is unchanged. InputError for an unknown path or a value the scene file would refuse:
/// source is the scene's source + " (--set)", field the parameter path the check concerns, and when that is
/// not one of the assigned paths the reason ends with the assignments, e.g. "(with excitation.0.ta=0.1)".
/// A name path takes a name and every other path a number: the other kind is an InputError naming the path.
/// `check` as parse_scene's.
Scene with_parameters(const Scene& scene, const std::vector<ParameterAssignment>& assignments,
                      InitialCheck check = InitialCheck::resolve);

/// Parses "PATH=VALUE" (split at the first '='). For a name path VALUE is the name as given (not empty);
/// otherwise a whole decimal number, optional sign and exponent, finite, nothing else around it.
/// InputError naming `source`: field is the path (the whole text when it has no path).
ParameterAssignment parse_assignment(std::string_view text, const std::string& source);

/// A value as text: a number by number_text (shortest round trip), a name as it is.
std::string parameter_value_text(const ParameterValue& value);

/// Paths joined compactly: runs that differ in one segment share braces, runs of consecutive indices are
/// ranges: "inertia.{J1,J2}.J, element.{k12,k23}.{k,c,clearance}, excitation.0.t.{0..9}".
std::string compact_paths(const std::vector<std::string>& paths);

}  // namespace clunk
