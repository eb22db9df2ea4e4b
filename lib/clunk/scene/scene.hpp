// Scenes: one described case (model, excitation, initial state, time span), read from TOML.
//
// The format is documented in doc/scene-format.md; doc/scenes/paper.toml is the paper's scene and is
// embedded verbatim as the default (paper_scene()). Every error is an InputError naming the file, the field
// path and the reason; unknown keys are errors too (a misspelt key must not be silently ignored).
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "clunk/model/excitation.hpp"
#include "clunk/model/initial_state.hpp"
#include "clunk/model/model.hpp"

namespace clunk {

/// Parameters of the paper's ramp (eq 4), kept when the scene's excitation is a ramp so that a command
/// can vary Tm and dTm (the map M of eq 8).
struct RampParameters {
  int inertia = 0;
  double Tm_N_m = 0.0, dTm_N_m = 0.0, ta_s = 0.0, tb_s = 0.0;
};

/// An excitation channel read from a measured torque trace (type "file"): what the scene says, and the
/// SHA-256 of the bytes read, so that the scene writes back as the same entry and a changed trace is a
/// different scene. T(t) = scale * column(t) + offset_N_m.
struct TorqueFileParameters {
  int inertia = 0;
  std::string file;  ///< as written; a relative path is taken from the directory of the scene's source
  std::string time_column, torque_column;
  double scale = 1.0, offset_N_m = 0.0;
  bool previous = false;  ///< interpolation "previous" (each row's value holds until the next row), else "linear"
  std::string sha256;     ///< of the file's bytes, 64 lowercase hexadecimal digits
};

/// What the metrics look at (scene table [metrics]); indices into the model.
struct MetricSettings {
  std::optional<int> element;  ///< clearance element; default: the first one
  std::optional<int> body;     ///< body of interest; default: the element's `to` inertia (J3 for k23)
  double tw1_s = 0.002, tw2_s = 0.002;
  double min_depth_fraction = 0.0;  ///< significance for labelling secondary impacts e and h
};

/// The vehicle (scene table [vehicle]): the body whose angular acceleration times the wheel radius is the
/// vehicle's longitudinal acceleration (its inertia carries the vehicle mass reflected to the wheel).
struct VehicleSettings {
  int body = 0;                  ///< inertia index
  double wheel_radius_m = 0.0;  ///< finite, > 0
};

struct Scene {
  std::string source;  ///< file path, or "<paper scene>"
  std::string name;
  std::string reference;
  std::shared_ptr<const Model> model;
  Excitation excitation;
  std::optional<RampParameters> ramp;  ///< set when the excitation is a single ramp
  /// Per excitation channel, in order: the ramp (eq 4) it was given as, or nullopt for a table. A scene built
  /// in code may leave this empty; then only `ramp` (a single ramp) marks a channel as a ramp.
  std::vector<std::optional<RampParameters>> excitation_ramps;
  /// Per excitation channel, in order: the trace file it was read from, or nullopt. Empty (or of another
  /// length than the channels): no channel is a file.
  std::vector<std::optional<TorqueFileParameters>> excitation_files;
  bool static_initial = true;           ///< eq 9-10; else the steady state, or theta0/omega0
  bool steady_initial = false;          ///< the steady state (static_initial is then false)
  std::optional<RigidSpeed> initial_speed;  ///< the steady state's rigid speed; none: at rest
  Eigen::VectorXd theta0_rad, omega0_rad_s;
  double t_begin_s = 0.0;
  double t_end_s = 0.5;
  MetricSettings metrics;
  std::optional<VehicleSettings> vehicle;  ///< none: the scene names no vehicle
  /// Excitation map grid (scene table [map]); empty: the paper's eq 8.
  std::vector<double> map_Tm_N_m, map_ratios;

  /// The initial state this scene asks for (static twist or steady state at t_begin, or the given one).
  InitialState initial_state() const;
  /// A copy with the ramp's Tm and dTm replaced (InputError if the excitation is not a ramp).
  Scene with_ramp(double Tm_N_m, double dTm_N_m) const;
};

/// Whether parsing resolves the initial state (and refuses a scene whose initial state cannot be found or
/// reaches angles beyond Model::max_resolvable_angle_rad), or leaves that to Scene::initial_state(), which
/// throws the same InputError: for analyses that need no initial state (the modes of a free model whose
/// scene asks for a static start).
enum class InitialCheck { resolve, defer };

Scene parse_scene(std::string_view toml_text, const std::string& source, InitialCheck check = InitialCheck::resolve);
Scene load_scene(const std::string& path, InitialCheck check = InitialCheck::resolve);
/// The embedded default: doc/scenes/paper.toml.
Scene paper_scene();
/// The TOML text of the embedded default.
std::string_view paper_scene_text();
/// Section 5.3's scene, embedded likewise: doc/scenes/two-clearances.toml (source "<two clearances>").
Scene two_clearances_scene();
std::string_view two_clearances_scene_text();

}  // namespace clunk
