// The streaming compensators as Python objects (one sample per call, as in a control loop):
// OnePortCompensator (receiver side), TwoPortSource + TwoPortRegenerator (decomposer at the
// source, weights over the network, regenerator at the receiver). Parameters: as compensate().
#include <cmath>
#include <limits>
#include <optional>

#include <fmt/format.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "phaselead/compensation/adaptive_compensator.hpp"

namespace phaselead::python {

namespace {

double finite(double v, const char* name) {
  if (!std::isfinite(v)) value_error(fmt::format("{} must be finite (got {})", name, v));
  return v;
}

double sample_period(double dt) {
  if (!(std::isfinite(dt) && dt > 0)) value_error(fmt::format("dt must be > 0 (got {})", dt));
  return dt;
}

const std::set<std::string> kDelayKeys{"delay_estimate", "configured_delay_ms"};

CompensatorParams one_port_params(double dt, const std::optional<std::string>& file, const py::kwargs& kw) {
  CompensatorParams p = rbmflc_params(kw, sample_period(dt), file.value_or(""), kDelayKeys);
  // The [compensator] keys of the scenario files that the one-port unit reads.
  const std::string est = kw.contains("delay_estimate") ? py::str(kw["delay_estimate"]).cast<std::string>() : "measured";
  const auto named = detail::value_named(kDelayEstimateNames, est);
  if (!named)
    value_error(fmt::format("delay_estimate must be one of {} (got \"{}\")", detail::names_list(kDelayEstimateNames), est));
  p.delay = *named;
  if (p.delay == DelayEstimate::kConfigured) {
    if (!kw.contains("configured_delay_ms")) value_error("delay_estimate = \"configured\" needs configured_delay_ms");
    const double ms = finite(kw["configured_delay_ms"].cast<double>(), "configured_delay_ms");
    if (ms < 0) value_error("configured delay must be >= 0 s");
    p.configured_delay_s = 1e-3 * ms;
  }  // kFiltered: the library's default filter (network/delay_estimator.hpp)
  p.validate();
  return p;
}

template <class Weights>
py::array_t<double> column(const Weights& w) {
  py::array_t<double> a(static_cast<py::ssize_t>(w.rows()));
  for (Eigen::Index k = 0; k < w.rows(); ++k) a.mutable_at(k) = w(k, 0);
  return a;
}

using OnePort = OnePortCompensator<double>;
using Source = TwoPortSource<double>;
using Regenerator = TwoPortRegenerator<double>;
using Adaptive = AdaptiveCompensator<double>;

// The receiver-side compensators (one-port unit, adaptive) share this interface.
template <class C>
std::unique_ptr<C> with_safe_value(std::unique_ptr<C> c, double safe_value) {
  Eigen::Matrix<double, 1, 1> s;
  s[0] = finite(safe_value, "safe_value");
  c->set_safe_value(s);
  return c;
}

template <class C>
py::class_<C>& def_receiver(py::class_<C>& cls) {
  return cls
      .def("receive",
           [](C& c, double y, double t_source, std::int64_t n_source, double t_arrival) {
             Eigen::Matrix<double, 1, 1> v;
             v[0] = finite(y, "y");
             c.receive(v, finite(t_source, "t_source"), n_source, finite(t_arrival, "t_arrival"));
           },
           py::arg("y"), py::arg("t_source"), py::arg("n_source"), py::arg("t_arrival"),
           "A sample y taken at source time t_source (source sample index n_source) arrived at t_arrival.")
      .def("output",
           [](const C& c, double t) {
             Eigen::Matrix<double, 1, 1> out;
             c.output(finite(t, "t"), out);
             return out[0];
           },
           py::arg("t"), "The compensated value at receiver time t.");
}

}  // namespace

void register_streaming(py::module_& m) {
  const char* params_doc = "dt: the source sample period [s] (memory forms, decimation); params: an [rbmflc] "
                           "TOML file; keywords: its [rbmflc] keys (as compensate()).";
  auto one_port = py::class_<OnePort>(m, "OnePortCompensator",
                      "One-port lead unit at the receiver (eq. 8, 17): decomposes the received samples on their "
                      "source times and outputs W^T X(t_s + xi (t - t_s)).")
      .def(py::init([](double dt, const std::optional<std::string>& params, double safe_value, const py::kwargs& kw) {
             return with_safe_value(std::make_unique<OnePort>(one_port_params(dt, params, kw)), safe_value);
           }),
           py::kw_only(), py::arg("dt") = 1e-3, py::arg("params") = py::none(), py::arg("safe_value") = 0.0,
           (std::string(params_doc) + " Also delay_estimate = \"measured\" | \"configured\" | \"filtered\" and "
                                      "configured_delay_ms ([compensator] keys); safe_value: output before the "
                                      "first sample.").c_str());
  def_receiver(one_port)
      .def("kernel_time", &OnePort::kernel_time, py::arg("t"))
      .def("reset", &OnePort::reset)
      .def_property_readonly("received", &OnePort::received)
      .def_property_readonly("weights", [](const OnePort& c) { return column(c.decomposer().weights()); })
      .def_property_readonly("xi", [](const OnePort& c) { return c.params().xi; });

  auto adaptive = py::class_<Adaptive>(m, "AdaptiveCompensator",
                       "The self-adapting default (phaselead-compensate --predictor adaptive): a bank of predictors "
                       "mixed by their realised errors, at the receiver like the one-port unit.")
      .def(py::init([](double dt, double output_min, double output_max, double safe_value) {
             AdaptiveParams a = AdaptiveParams::defaults(sample_period(dt));
             if (std::isnan(output_min) || std::isnan(output_max)) value_error("output limits must not be NaN");
             a.limits.min = output_min;
             a.limits.max = output_max;
             a.validate();
             return with_safe_value(std::make_unique<Adaptive>(a), safe_value);
           }),
           py::kw_only(), py::arg("dt") = 1e-3, py::arg("output_min") = -std::numeric_limits<double>::infinity(),
           py::arg("output_max") = std::numeric_limits<double>::infinity(), py::arg("safe_value") = 0.0,
           "dt: source sample period [s]; output_min/output_max: physical output limits; safe_value: output "
           "before the first sample.");
  def_receiver(adaptive)
      .def("reset", &Adaptive::reset)
      .def_property_readonly("received", &Adaptive::received)
      .def_property_readonly("leader", [](const Adaptive& c) { return c.leader(0); },
                             "index of the bank member carrying the mixture now");

  py::class_<Source>(m, "TwoPortSource",
                     "Two-port, source side (eq. 9): the R-BMFLC decomposer on the undelayed signal; send "
                     "weights with the sample's time.")
      .def(py::init([](double dt, const std::optional<std::string>& params, const py::kwargs& kw) {
             const CompensatorParams p = rbmflc_params(kw, sample_period(dt), params.value_or(""));
             return std::make_unique<Source>(p.rbmflc);
           }),
           py::kw_only(), py::arg("dt") = 1e-3, py::arg("params") = py::none(), params_doc)
      .def("update", [](Source& s, double y, double t) { s.update(finite(y, "y"), finite(t, "t")); }, py::arg("y"),
           py::arg("t"), "One decomposer update with sample y taken at time t (decimation is the caller's).")
      .def("estimate", [](const Source& s, double t) { return s.estimate(finite(t, "t")); }, py::arg("t"))
      .def("reset", &Source::reset)
      .def_property_readonly("weights", [](const Source& s) { return column(s.weights()); })
      .def_property_readonly("kernel_size", &Source::kernel_size);

  py::class_<Regenerator>(m, "TwoPortRegenerator",
                          "Two-port, receiver side (eq. 9): outputs W(t_s)^T X(t_s + xi (t - t_s)) from the "
                          "delayed weights.")
      .def(py::init([](double dt, const std::optional<std::string>& params, double safe_value, const py::kwargs& kw) {
             const CompensatorParams p = rbmflc_params(kw, sample_period(dt), params.value_or(""));
             auto r = std::make_unique<Regenerator>(p.rbmflc.grid, p.xi);
             Eigen::Matrix<double, 1, 1> s;
             s[0] = finite(safe_value, "safe_value");
             r->set_safe_value(s);
             return r;
           }),
           py::kw_only(), py::arg("dt") = 1e-3, py::arg("params") = py::none(), py::arg("safe_value") = 0.0,
           params_doc)
      .def("receive",
           [](Regenerator& r, const py::handle& w, double t_source) {
             const std::vector<double> v = finite_vector(w, "weights");
             if (static_cast<int>(v.size()) != r.basis().size())
               value_error(fmt::format("weights: expected {} entries (the grid's kernel size), got {}", r.basis().size(),
                                       v.size()));
             r.receive(Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())),
                       finite(t_source, "t_source"));
           },
           py::arg("weights"), py::arg("t_source"), "Weights W(t_source) computed at the source.")
      .def("output",
           [](const Regenerator& r, double t) {
             Eigen::Matrix<double, 1, 1> out;
             r.output(finite(t, "t"), out);
             return out[0];
           },
           py::arg("t"), "The regenerated value at receiver time t.")
      .def("reset", &Regenerator::reset)
      .def_property_readonly("received", &Regenerator::received)
      .def_property_readonly("weights", [](const Regenerator& r) { return column(r.weights()); });
}

}  // namespace phaselead::python
