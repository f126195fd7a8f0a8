#include "relray/spectral/spectrum.h"

#include "relray/spectral/blackbody.h"

#include <cmath>
#include <sstream>

namespace relray::spectral {

namespace {
std::string num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}
} // namespace

std::string ConstantSpectrum::describe() const { return "constant " + num(v_); }

double PlanckSpectrum::value(double lambda_m) const { return scale_ * planck_radiance(lambda_m, t_); }
double PlanckSpectrum::log_value(double lambda_m) const {
  return std::log(scale_) + log_planck_radiance(lambda_m, t_);
}
std::string PlanckSpectrum::describe() const { return "planck T=" + num(t_) + " K, scale " + num(scale_); }

double RayleighJeansSpectrum::value(double lambda_m) const {
  return scale_ * rayleigh_jeans_radiance(lambda_m, t_);
}
double RayleighJeansSpectrum::log_value(double lambda_m) const {
  return std::log(scale_) + log_rayleigh_jeans_radiance(lambda_m, t_);
}
std::string RayleighJeansSpectrum::describe() const {
  return "rayleigh-jeans T=" + num(t_) + " K, scale " + num(scale_);
}

std::string ProductSpectrum::describe() const {
  return num(scale_) + " * (" + a_->describe() + ") * (" + b_->describe() + ")";
}

} // namespace relray::spectral
