// One-port compensation of a 1 Hz motion at 100 ms delay with the installed headers.
#include <phaselead/phaselead.hpp>  // the umbrella header must compile on its own

#include <cmath>
#include <cstdio>

int main() {
  phaselead::CompensatorParams p;  // the tuned defaults: 0.1..1.5 Hz grid, L = 15
  phaselead::OnePortCompensator<double, 1, 15> comp(p);
  Eigen::Matrix<double, 1, 1> y, out;
  double err = 0.0, lag = 0.0;
  for (int n = 100; n < 20000; ++n) {
    const double ts = (n - 100) * 1e-3, t = n * 1e-3;
    y[0] = 0.1 * std::sin(2 * M_PI * 1.0 * ts);
    comp.receive(y, ts, n - 100, t);
    comp.output(t, out);
    if (n > 15000) {
      err = std::max(err, std::abs(out[0] - 0.1 * std::sin(2 * M_PI * t)));
      lag = std::max(lag, std::abs(y[0] - 0.1 * std::sin(2 * M_PI * t)));
    }
  }
  std::printf("phaselead %s: max error %.3g m (uncompensated %.3g m)\n", PHASELEAD_VERSION_STRING, err, lag);
  return err < 0.5 * lag ? 0 : 1;  // the default α < 1 leaves a small leakage bias (paper §III-C)
}
