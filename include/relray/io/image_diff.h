// Comparing two renders (`relray diff A.exr B.exr`, docs/diff.md): per-channel error
// statistics, and a statistical test of whether the two differ by more than their noise,
// in the style of Mitsuba's statistical render tests:
//
// - per pixel and channel, the t statistic of the difference of the two pixel means against
//   their standard errors (the stderr.R/G/B AOV): with stderr in both files and their
//   numbers of independent estimates known (relray:replicas, the replica means the stderr
//   comes from; else relray:spp), Student's two-sample t-test with the pooled variance and
//   na + nb - 2 degrees of freedom; otherwise Welch's t with Welch-Satterthwaite degrees of
//   freedom (normal where neither is known). A pixel's stderr is itself estimated from n
//   replicas, so a normal test would reject far too often. (eps max(|a|, |b|))^2, eps = 1e-6, is added to
//   every variance for the float32 rounding of the stored values. Two-sided p-values, Benjamini-Hochberg over
//   all tested pixel-channels at false-discovery rate level / 2 (local differences);
// - per channel, the sum of the differences over its standard error, sum(a - b) /
//   sqrt(sum(sa^2 + sb^2)), a normal test of the image mean (a global change too small for
//   any single pixel, such as 1 % of brightness, fails here);
// - per channel, where the two files are relray renders of equal spp and replicas (draws
//   of one pixel estimator under the hypothesis, so that b - a is symmetric about 0 in
//   every pixel), the exact sign test of the differing pixels: B as often higher as
//   lower. It needs no variance, and finds a global change (a 1 % brighter light raises
//   most pixels) that the image-mean test, dominated by the noisiest edges, may miss.
// The test passes when no part rejects: Bonferroni, the per-pixel part at level / 4, the
// image means at level / 2 and the sign test at level / 4, the last two divided among the
// channels.
// Without stderr in either file the comparison is a tolerance test on the relative error.
// A NaN or infinity in either file is a difference unless the other has the same there.
#pragma once

#include "relray/render/image.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace relray::io {

struct DiffOptions {
  std::vector<std::string> channels; // empty: R, G, B
  double threshold = 1e-2;           // relative error counted as "above threshold"
  double level = 0.01;               // false-discovery rate / test level of the Z-test
  // Tolerance test (no stderr, or forced): pass when at most this fraction of
  // pixel-channels has a relative error above `threshold`.
  double max_fraction = 0.0;
  bool force_tolerance = false;
};

struct ChannelDiff {
  std::string name;
  double mean_a = 0.0, mean_b = 0.0;
  double mean_difference = 0.0; // mean of b - a
  double rms_difference = 0.0;
  double max_relative = 0.0;   // max |a - b| / max(|a|, |b|) over pixels where either is not 0
  double fraction_above = 0.0; // of pixels whose relative error exceeds the threshold
  bool tested = false;         // stderr available for this channel
  // Pixels where either value is NaN or infinite: those not the same in both files differ
  // (counted here), and none enters the statistics (`finite` pixels do).
  std::uint64_t nonfinite_mismatches = 0;
  std::uint64_t finite = 0;
  double global_z = 0.0; // sum(a - b) / sqrt(sum(sa^2 + sb^2))
  double global_p = 1.0;
  // Pixels whose values differ beyond float rounding: how many are higher in B, how many
  // lower, and the exact two-sided sign test of the two (exchangeable files only).
  std::uint64_t sign_up = 0, sign_down = 0;
  double sign_p = 1.0;
};

struct DiffResult {
  int width = 0, height = 0;
  std::vector<ChannelDiff> channels;
  bool statistical = false;   // the Z-test was run (else the tolerance test)
  std::uint64_t tested = 0;   // pixel-channels in the per-pixel test
  std::uint64_t rejected = 0; // pixel-channels Benjamini-Hochberg rejects
  // Pixel-channels that differ while neither file shows any spread among their samples
  // (stderr 0): a single pixel cannot be tested; the image-mean test includes them.
  std::uint64_t indeterminate = 0;
  double min_p = 1.0;
  // Independent estimates behind each file's stderr, minus 1: relray:replicas - 1, or for
  // a file without it relray:spp - 1 (inf when neither is known).
  double dof_a = 0.0, dof_b = 0.0;
  bool replicas = false;     // both files state their replicas
  bool pooled = false;       // the pooled Student t-test was used (else Welch's)
  bool exchangeable = false; // both relray renders of equal spp and replicas: the sign test applies
  bool per_sample = false;   // the per-pixel test used sample_stderr
  std::uint64_t nonfinite_mismatches = 0; // over all channels
  bool pass = false;
  std::string verdict; // one line
  // W*H, for the difference image: the signed t (b - a over its standard error) of the
  // channel with the largest |t|, or in the tolerance test the signed relative error over
  // the threshold.
  std::vector<float> per_pixel;
};

// Throws IoError for a threshold, level or maximum fraction that is NaN or out of range.
void check_diff_options(const DiffOptions& options);

// Compares `a` and `b` (same size, the channels present in both). Throws IoError (naming
// `name_a`/`name_b`) for a size mismatch or a missing channel.
DiffResult diff_images(const render::Image& a, const render::Image& b, const DiffOptions& options,
                       const std::string& name_a, const std::string& name_b);

// Student's t two-sided tail probability P(|T| >= |t|) for `dof` degrees of freedom (the
// normal tail for dof = inf), via the regularised incomplete beta function.
double student_t_two_sided_p(double t, double dof);

// A false-colour PNG of `per_pixel`: black at 0, red where b > a and blue where b < a, at
// full intensity from |value| >= `full_scale` (square-root ramp below), written
// atomically. Throws IoError naming the file.
void write_diff_image(const DiffResult& r, double full_scale, const std::filesystem::path& path);

} // namespace relray::io
