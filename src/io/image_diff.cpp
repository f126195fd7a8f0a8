#include "relray/io/image_diff.h"

#include "file_output.h"
#include "image_plugin.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace relray::io {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Relative rounding of a float32 pixel value, added to every variance so that two
// noise-free renders that agree to float precision are not "different".
constexpr double kFloatEps = 1e-6;

// Continued fraction of the incomplete beta function (modified Lentz), converging for
// x < (a + 1) / (a + b + 2).
double beta_continued_fraction(double a, double b, double x) {
  constexpr double tiny = 1e-300;
  const double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  double c = 1.0, d = 1.0 - qab * x / qap;
  if (std::abs(d) < tiny) d = tiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= 1000; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::abs(d) < tiny) d = tiny;
    c = 1.0 + aa / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1.0 + aa * d;
    if (std::abs(d) < tiny) d = tiny;
    c = 1.0 + aa / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1.0) < 1e-15) break;
  }
  return h;
}

// The regularised incomplete beta function I_x(a, b).
double incomplete_beta(double a, double b, double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  const double front =
      std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1.0) / (a + b + 2.0)) return front * beta_continued_fraction(a, b, x) / a;
  return 1.0 - front * beta_continued_fraction(b, a, 1.0 - x) / b;
}

double normal_two_sided_p(double z) { return std::erfc(std::abs(z) / std::sqrt(2.0)); }

// The exact two-sided sign test: P(a count as far from n/2 as max(up, down) or farther)
// for Binomial(n = up + down, 1/2), from P(X >= k) = I_(1/2)(k, n - k + 1).
double sign_test_p(std::uint64_t up, std::uint64_t down) {
  const std::uint64_t n = up + down, k = std::max(up, down);
  if (n == 0 || 2 * k == n) return 1.0;
  return std::min(1.0, 2.0 * incomplete_beta(double(k), double(n - k + 1), 0.5));
}

double attribute_number(const render::Image& img, const char* name) {
  for (const render::Attribute& a : img.attributes)
    if (a.name == name) {
      if (a.type == render::Attribute::Type::Int) return double(a.i);
      if (a.type == render::Attribute::Type::Double) return a.d;
    }
  return kInf;
}

// The number of independent estimates behind each pixel's stderr: relray's replicas
// (relray:replicas, docs/outputs.md "Error estimate"), or for a file without them (another
// renderer's, or relray's before replicas) its spp, as if its samples were independent.
double independent_estimates(const render::Image& img, bool& from_replicas) {
  const double k = attribute_number(img, "relray:replicas");
  from_replicas = std::isfinite(k) && k >= 1.0;
  return from_replicas ? k : attribute_number(img, "relray:spp");
}

const render::Channel& channel(const render::Image& img, const std::string& name, const std::string& file) {
  if (const render::Channel* c = img.find(name)) return *c;
  throw IoError(file + ": no channel '" + name + "' to compare (it has " +
                std::to_string(img.channels.size()) + " channels; choose with --channels)");
}

// The largest stderr^2 of each pixel's 3x3 neighbourhood (empty without stderr).
std::vector<double> neighbourhood_max_variance(const render::Channel* s, int w, int h) {
  if (!s) return {};
  std::vector<double> out(size_t(w) * size_t(h), 0.0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double m = 0.0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
          const double v = s->data[size_t(yy) * size_t(w) + size_t(xx)];
          m = std::max(m, v * v);
        }
      out[size_t(y) * size_t(w) + size_t(x)] = m;
    }
  return out;
}

std::string format_g(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

} // namespace

double student_t_two_sided_p(double t, double dof) {
  if (std::isnan(t)) return 1.0;
  if (std::isinf(t)) return 0.0;
  if (!(dof < 1e7)) return normal_two_sided_p(t);
  return incomplete_beta(0.5 * dof, 0.5, dof / (dof + t * t));
}

void check_diff_options(const DiffOptions& o) {
  if (!std::isfinite(o.threshold) || !(o.threshold > 0.0))
    throw IoError("diff: the threshold must be a finite number > 0");
  if (!std::isfinite(o.level) || !(o.level > 0.0 && o.level < 1.0))
    throw IoError("diff: the level must be a number in (0, 1)");
  if (!std::isfinite(o.max_fraction) || o.max_fraction < 0.0 || o.max_fraction > 1.0)
    throw IoError("diff: the maximum fraction must be a number in [0, 1]");
}

DiffResult diff_images(const render::Image& a, const render::Image& b, const DiffOptions& o,
                       const std::string& name_a, const std::string& name_b) {
  check_diff_options(o);
  if (a.width != b.width || a.height != b.height)
    throw IoError(name_b + ": " + std::to_string(b.width) + "x" + std::to_string(b.height) +
                  " differs from " + name_a + ": " + std::to_string(a.width) + "x" +
                  std::to_string(a.height));
  DiffResult r;
  r.width = a.width;
  r.height = a.height;
  const size_t n = size_t(a.width) * size_t(a.height);
  r.per_pixel.assign(n, 0.0f);
  bool rep_a = false, rep_b = false;
  r.dof_a = independent_estimates(a, rep_a) - 1.0;
  r.dof_b = independent_estimates(b, rep_b) - 1.0;
  r.replicas = rep_a && rep_b;
  // Two relray renders of the same spp and replicas are draws of one pixel estimator
  // under the hypothesis, whatever their seeds: then b - a is symmetric about 0 in every
  // pixel, and the sign test applies.
  r.exchangeable = r.replicas && r.dof_a == r.dof_b &&
                   attribute_number(a, "relray:spp") == attribute_number(b, "relray:spp") &&
                   std::isfinite(attribute_number(a, "relray:spp"));
  const std::vector<std::string> names =
      o.channels.empty() ? std::vector<std::string>{"R", "G", "B"} : o.channels;

  struct Test {
    double p;
    size_t pixel;
  };
  std::vector<Test> tests;
  std::vector<double> best_t(n, 0.0);
  std::uint64_t above = 0;
  for (const std::string& name : names) {
    const auto& ca = channel(a, name, name_a).data;
    const auto& cb = channel(b, name, name_b).data;
    const render::Channel* sa = a.find("stderr." + name);
    const render::Channel* sb = b.find("stderr." + name);
    // Each pixel's variance is the largest of its 3x3 neighbourhood: at low spp a pixel on
    // an edge may show little or no spread by chance (its few samples all on one side),
    // while its neighbours on the same edge show the spread the edge really has. This
    // makes the test conservative (it loses power only on isolated one-pixel features).
    // The per-pixel test takes sample_stderr where a file has it (relray's per-sample
    // spread, spp - 1 degrees of freedom): with a few replicas of stratified samples, a
    // small feature can give every replica the same count of hits by chance, and the
    // replica spread then reads near 0 where the per-sample spread cannot (docs/diff.md).
    const render::Channel* ua = a.find("sample_stderr." + name);
    const render::Channel* ub = b.find("sample_stderr." + name);
    const render::Channel* pa = ua ? ua : sa;
    const render::Channel* pb = ub ? ub : sb;
    const double pdof_a = ua ? attribute_number(a, "relray:spp") - 1.0 : r.dof_a;
    const double pdof_b = ub ? attribute_number(b, "relray:spp") - 1.0 : r.dof_b;
    if (ua || ub) r.per_sample = true;
    const std::vector<double> nva = neighbourhood_max_variance(pa, a.width, a.height);
    const std::vector<double> nvb = neighbourhood_max_variance(pb, b.width, b.height);
    ChannelDiff d;
    d.name = name;
    d.tested = (sa || sb) && !o.force_tolerance;
    double sum_a = 0, sum_b = 0, sum_d = 0, sum_d2 = 0, sum_var = 0;
    std::uint64_t ch_above = 0, finite = 0;
    for (size_t i = 0; i < n; ++i) {
      const double va = ca[i], vb = cb[i], diff = vb - va;
      if (!std::isfinite(va) || !std::isfinite(vb)) {
        // NaN or infinity: the same in both (NaN and NaN, or +inf and +inf, as depth's
        // misses are) agrees and is left out of the statistics; anything else differs,
        // whatever the noise.
        const bool same = (std::isnan(va) && std::isnan(vb)) || va == vb;
        if (!same) {
          ++d.nonfinite_mismatches;
          best_t[i] = std::isnan(vb) || vb > va ? 1e30 : -1e30;
        }
        continue;
      }
      ++finite;
      sum_a += va;
      sum_b += vb;
      sum_d += diff;
      sum_d2 += diff * diff;
      const double scale = std::max(std::abs(va), std::abs(vb));
      const double rel = scale > 0.0 ? std::abs(diff) / scale : 0.0;
      d.max_relative = std::max(d.max_relative, rel);
      if (rel > o.threshold) ++ch_above;
      if (!d.tested) {
        const double v = o.threshold > 0.0 ? (scale > 0.0 ? diff / scale : 0.0) / o.threshold : 0.0;
        if (std::abs(v) > std::abs(best_t[i])) best_t[i] = v;
        continue;
      }
      const double var_a = nva.empty() ? 0.0 : nva[i];
      const double var_b = nvb.empty() ? 0.0 : nvb[i];
      sum_var +=
          (sa ? double(sa->data[i]) * sa->data[i] : 0.0) + (sb ? double(sb->data[i]) * sb->data[i] : 0.0);
      if (diff == 0.0) continue; // equal values: nothing to test (black in both, say)
      // The sign test counts every difference beyond float rounding.
      if (std::abs(diff) > 4.0 * kFloatEps * scale) ++(diff > 0.0 ? d.sign_up : d.sign_down);
      const double round = (kFloatEps * scale) * (kFloatEps * scale);
      if (var_a + var_b <= round) {
        // No spread among the replicas of either pixel (or its neighbours), yet different
        // values: either a deterministic difference or, rarely, an edge pixel whose few
        // samples all fell on one side of the edge in each file. One pixel cannot tell
        // which; the image-mean and sign tests include it.
        if (std::abs(diff) > 4.0 * std::sqrt(round)) ++r.indeterminate;
        continue;
      }
      double var = var_a + var_b + round, dof = kInf;
      if (pa && pb && std::isfinite(pdof_a) && std::isfinite(pdof_b)) {
        // Both files estimate the same per-replica (or, without replicas, per-sample)
        // variance under the hypothesis that they render the same thing: Student's
        // two-sample t-test with the pooled variance, which stays sound when one pixel's
        // few replicas happen to agree.
        r.pooled = true;
        const double na = pdof_a + 1.0, nb = pdof_b + 1.0;
        const double s2 = (pdof_a * var_a * na + pdof_b * var_b * nb) / (pdof_a + pdof_b);
        var = s2 * (1.0 / na + 1.0 / nb) + round;
        dof = pdof_a + pdof_b;
      } else {
        // One file has no stderr (an analytic reference, say), or the spp is unknown:
        // Welch-Satterthwaite degrees of freedom of the variances given.
        const double den =
            (var_a > 0 ? var_a * var_a / pdof_a : 0.0) + (var_b > 0 ? var_b * var_b / pdof_b : 0.0);
        if (den > 0.0) dof = (var_a + var_b) * (var_a + var_b) / den;
      }
      if (!(dof >= 1.0)) dof = 1.0;
      const double t = diff / std::sqrt(var);
      tests.push_back({student_t_two_sided_p(t, dof), i});
      if (std::abs(t) > std::abs(best_t[i])) best_t[i] = t;
    }
    const double nf = double(std::max<std::uint64_t>(finite, 1));
    d.mean_a = sum_a / nf;
    d.mean_b = sum_b / nf;
    d.mean_difference = sum_d / nf;
    d.rms_difference = std::sqrt(sum_d2 / nf);
    d.fraction_above = double(ch_above + d.nonfinite_mismatches) / double(n);
    d.finite = finite;
    above += ch_above + d.nonfinite_mismatches;
    r.nonfinite_mismatches += d.nonfinite_mismatches;
    if (d.tested && r.exchangeable) d.sign_p = sign_test_p(d.sign_up, d.sign_down);
    if (d.tested && sum_var > 0.0) {
      d.global_z = sum_d / std::sqrt(sum_var);
      d.global_p = normal_two_sided_p(d.global_z);
    } else if (d.tested && sum_d != 0.0) {
      d.global_z = sum_d > 0 ? kInf : -kInf;
      d.global_p = 0.0;
    }
    r.channels.push_back(d);
  }
  for (size_t i = 0; i < n; ++i)
    r.per_pixel[i] = float(std::clamp(best_t[i], -1e30, 1e30));

  r.statistical =
      std::any_of(r.channels.begin(), r.channels.end(), [](const ChannelDiff& c) { return c.tested; });
  const std::string nonfinite =
      r.nonfinite_mismatches == 0
          ? std::string()
          : "; " + std::to_string(r.nonfinite_mismatches) +
                " pixel-channels are NaN or infinite in one file and not the same in the other";
  if (!r.statistical) {
    const double fraction = double(above) / double(n * names.size());
    r.pass = fraction <= o.max_fraction && r.nonfinite_mismatches == 0;
    r.verdict = std::string(r.pass ? "within tolerance" : "DIFFERENT") + ": " + std::to_string(above) +
                " of " + std::to_string(n * names.size()) + " pixel-channels have a relative error above " +
                format_g(o.threshold) + " (allowed fraction " + format_g(o.max_fraction) + ")" +
                (o.force_tolerance ? "; --tolerance-test: no test against noise"
                                   : "; no stderr channels, so no test against noise") +
                nonfinite;
    return r;
  }
  // Bonferroni over three parts (docs/diff.md): Benjamini-Hochberg over every tested
  // pixel-channel at a quarter of the level, the image means at half of it and the sign
  // test of noise-free pixels at a quarter, each divided among the channels.
  std::sort(tests.begin(), tests.end(), [](const Test& x, const Test& y) { return x.p < y.p; });
  r.tested = tests.size();
  const double q = 0.25 * o.level;
  for (size_t k = tests.size(); k >= 1; --k)
    if (tests[k - 1].p <= q * double(k) / double(tests.size())) {
      r.rejected = k;
      break;
    }
  if (!tests.empty()) r.min_p = tests.front().p;
  // The image means: each tested channel at level / (2 channels).
  size_t tested_channels = 0;
  for (const ChannelDiff& c : r.channels)
    tested_channels += c.tested ? 1 : 0;
  std::string global, signs;
  bool global_pass = true, sign_pass = true;
  const double global_level = 0.5 * o.level / double(tested_channels);
  const double sign_level = 0.25 * o.level / double(tested_channels);
  for (const ChannelDiff& c : r.channels) {
    if (!c.tested) continue;
    global_pass = global_pass && c.global_p > global_level;
    global += (global.empty() ? "" : ", ") + c.name + " z = " + format_g(c.global_z);
    if (!r.exchangeable) continue;
    sign_pass = sign_pass && c.sign_p > sign_level;
    signs += (signs.empty() ? "" : ", ") + c.name + " " + std::to_string(c.sign_up) + " up " +
             std::to_string(c.sign_down) + " down, p " + format_g(c.sign_p);
  }
  r.pass = r.rejected == 0 && global_pass && sign_pass && r.nonfinite_mismatches == 0;
  r.verdict =
      std::string(r.pass ? "consistent with noise" : "DIFFERENT") + ": " + std::to_string(r.rejected) +
      " of " + std::to_string(r.tested) + " pixel-channels differ at false-discovery rate " + format_g(q) +
      " (smallest p " + format_g(r.min_p) + ")" + "; image means " + (global_pass ? "agree" : "differ") +
      " (" + global + ", level " + format_g(global_level) + ")" +
      (r.exchangeable ? "; signs " + std::string(sign_pass ? "balance" : "lean one way") + " (" + signs +
                            ", level " + format_g(sign_level) + ")"
                      : "; no sign test (the files differ in spp or replicas, or do not state them)") +
      (r.indeterminate ? "; " + std::to_string(r.indeterminate) + " differ without spread in either file"
                       : "") +
      nonfinite;
  return r;
}

void write_diff_image(const DiffResult& r, double full_scale, const std::filesystem::path& path) {
  std::vector<unsigned char> rgb(size_t(r.width) * size_t(r.height) * 3, 0);
  for (size_t i = 0; i < r.per_pixel.size(); ++i) {
    const double v = std::clamp(double(r.per_pixel[i]) / full_scale, -1.0, 1.0);
    const auto level = (unsigned char)std::lround(255.0 * std::sqrt(std::abs(v)));
    rgb[3 * i + (v > 0 ? 0 : 2)] = level;
  }
  const std::string bytes = encode_image("png", r.width, r.height, rgb.data());
  write_file_atomically(path, [&](util::OutputFile& f) { f.write(bytes); });
}

} // namespace relray::io
