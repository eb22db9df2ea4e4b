#include "clunk/analysis.hpp"

#include "clunk/errors.hpp"

namespace clunk {

int metric_element(const Scene& sc) {
  const Model& m = *sc.model;
  if (m.clearance_elements().empty()) throw InputError(sc.source, "element", "the scene has no clearance element");
  return sc.metrics.element.value_or(m.clearance_elements().front());
}

int metric_body(const Scene& sc, int element) {
  const Element& el = sc.model->element(element);
  return sc.metrics.body.value_or(el.b == kGround ? el.a : el.b);
}

AnalysisOptions analysis_options(const Scene& sc, const AnalysisOverrides& o) {
  AnalysisOptions a;
  a.impacts.element = o.element ? *o.element : metric_element(sc);
  a.impacts.min_depth_fraction = o.min_depth_fraction.value_or(sc.metrics.min_depth_fraction);
  a.metrics.element = a.impacts.element;
  a.metrics.body = o.body ? *o.body : metric_body(sc, a.impacts.element);
  a.metrics.window = {o.tw1_s.value_or(sc.metrics.tw1_s), o.tw2_s.value_or(sc.metrics.tw2_s)};
  return a;
}

}  // namespace clunk
