// Impacts of one clearance element and their classification (paper Sections 3.3, 4.1; Table 3).
//
// From the events of element e: a gap entry (+-1 -> 0) starts a visit, a gap exit (0 -> +-1) ends it and
// is an impact. The impact is
//  - primary      when the visit was entered from the other side (the whole clearance crossed);
//  - secondary    when it returns to the side it left *and* the separation was a rebound: the gap re-opened
//                 less than `rebound_fraction` (1/4) of the lowest contact-mode period after the previous
//                 impact. After an impact on the boundary the slow (lowest-mode) motion moves into contact
//                 and needs about half its period to come back to the boundary; a re-opening within a quarter
//                 period is driven by the faster modes, i.e. the ringing of that impact;
//  - single-sided when it returns to the side it left after a later separation, driven by the lowest-mode
//                 motion itself (psi brought into the clearance but not through it), or with no impact
//                 before it: a new single-sided impact in the sense of Table 3.
// In the paper's map the two populations are far apart (rebounds re-open 0.4-3 ms after their impact,
// lowest-mode visits 39 ms or more; a quarter period of the 10 Hz mode is 25 ms).
// Q1 (Table 3) counts the primary impacts n_p and the single-sided ones n_s: D = floor(n_p / 2)
// double-sided impacts (d and g together are one), S = (n_p mod 2) + n_s single-sided ones; then
// 0 (none), S(1), S(m), D(1) (D = 1, S = 0) and D(m) (D >= 2, or D >= 1 with S >= 1: "a double-sided impact
// followed by a single-sided one is classified as D(m)").
//
// Labels (paper points): c first gap entry; d first primary impact; e the first secondary after d (before
// the next gap entry of a visit that crosses); f the gap entry of the next primary impact g; h the first
// secondary after g. A secondary is labelled e or h only if its visit reached `min_depth_fraction` of the
// clearance into the gap (significance option; 0 labels every rebound); every impact is listed regardless.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "clunk/solution/solution.hpp"

namespace clunk {

enum class ImpactKind { primary, secondary, single_sided };
std::string to_string(ImpactKind k);

struct Impact {
  double t_s = 0.0;           ///< gap exit (the impact)
  double t_entry_s = 0.0;     ///< gap entry of the visit it ends
  std::int8_t side = 0;       ///< contact side entered: +1 or -1
  std::int8_t entered_from = 0;  ///< state before the visit (+1, -1; 0 if the run started in the gap)
  ImpactKind kind = ImpactKind::primary;
  double depth_fraction = 0.0;  ///< deepest excursion into the gap from the boundary left, / delta (1 = crossed)
  bool slow_driven = false;     ///< the separation that began the visit was driven by the slow motion
  std::string label;            ///< "d", "e", "g", "h" or empty
};

struct ImpactOptions {
  int element = 1;                  ///< clearance element (index)
  double rebound_fraction = 0.25;   ///< of the lowest contact-mode period (see above)
  double min_depth_fraction = 0.0;  ///< significance for labelling e and h
};

struct ImpactAnalysis {
  std::vector<Impact> impacts;
  std::optional<double> t_c_s, t_f_s;  ///< labelled gap entries
  std::optional<std::size_t> d, e, g, h;  ///< indices into impacts
  int primaries = 0, secondaries = 0, single_sided = 0;
  std::string Q1;
  const Impact* at(const std::string& label) const;
};

/// Classifies the impacts of options.element in `sol`. Throws InputError if the element has no clearance.
ImpactAnalysis analyse_impacts(const Solution& sol, const ImpactOptions& options);

/// The Q1 rule above from the counts.
std::string q1_class(int primaries, int single_sided);

}  // namespace clunk
