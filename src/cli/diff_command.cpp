#include "diff_command.h"

#include "arguments.h"

#include "relray/io/exr.h"
#include "relray/util/message_text.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace relray::cli {

CLI::App* add_diff_subcommand(CLI::App& app, DiffArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "diff", "Compare two EXR renders: error statistics and a test of the difference against their noise");
  cmd->add_option("a", a.a, "First EXR (e.g. the reference)")->required();
  cmd->add_option("b", a.b, "Second EXR")->required();
  cmd->add_option("--channels", a.channels, "Channels to compare, comma-separated (default R,G,B)");
  cmd->add_option("--threshold", a.options.threshold,
                  "Relative error counted as above threshold, and the tolerance test's bound (default 0.01)")
      ->check(positive_number());
  cmd->add_option("--level", a.options.level,
                  "Level of the statistical test: false-discovery rate of the per-pixel part plus the image "
                  "means, half each (default 0.01)")
      ->check(number_in(1e-12, 0.5));
  cmd->add_option("--max-fraction", a.options.max_fraction,
                  "Tolerance test: the fraction of pixel-channels allowed above --threshold (default 0)")
      ->check(number_in(0.0, 1.0));
  cmd->add_flag("--tolerance-test", a.options.force_tolerance,
                "Use the tolerance test even where the files have stderr channels");
  cmd->add_option(
      "--diff-image", a.diff_image,
      "Write a false-colour PNG: red where B > A, blue where B < A (by |t|, or the relative error "
      "over --threshold)");
  cmd->add_option("--scale", a.scale, "Value at full colour in the difference image (default 5)")
      ->check(positive_number());
  return cmd;
}

int run_diff(const DiffArgs& args) {
  try {
    io::DiffOptions o = args.options;
    std::stringstream list(args.channels);
    for (std::string c; std::getline(list, c, ',');)
      if (!c.empty()) o.channels.push_back(c);
    io::check_diff_options(o); // NaN thresholds and levels, before any file is read
    if (!args.diff_image.empty() && std::filesystem::path(args.diff_image).extension() != ".png")
      throw io::IoError("--diff-image '" + args.diff_image + "': the name must end in .png");
    const render::Image a = io::read_exr(args.a), b = io::read_exr(args.b);
    const io::DiffResult r = io::diff_images(a, b, o, args.a, args.b);
    const auto count = [](double dof) {
      return std::isfinite(dof) ? std::to_string(long(dof)) : std::string("?");
    };
    const std::string method = !r.statistical
                                   ? (o.force_tolerance ? "tolerance test (--tolerance-test)"
                                                        : "tolerance test (no stderr channels)")
                                   : std::string(r.pooled ? "pooled Student t-test" : "Welch t-test") +
                                         " per pixel against " + (r.per_sample ? "sample_stderr" : "stderr") +
                                         "; image means against stderr (" +
                                         (r.replicas ? "replicas" : "spp") + " - 1 = " + count(r.dof_a) +
                                         ", " + count(r.dof_b) + ")" + (r.exchangeable ? "; sign test" : "");
    std::printf("%s vs %s: %dx%d, %s\n", util::printable(args.a).c_str(), util::printable(args.b).c_str(),
                r.width, r.height, method.c_str());
    std::printf("%-10s %13s %13s %13s %13s %13s %13s\n", "channel", "mean A", "mean B", "mean B-A", "rms B-A",
                "max rel err", "frac > thr");
    for (const io::ChannelDiff& c : r.channels)
      std::printf("%-10s %13.6g %13.6g %13.6g %13.6g %13.6g %13.6g\n", c.name.c_str(), c.mean_a, c.mean_b,
                  c.mean_difference, c.rms_difference, c.max_relative, c.fraction_above);
    std::printf("%s\n", r.verdict.c_str());
    if (!args.diff_image.empty()) {
      io::write_diff_image(r, args.scale, args.diff_image);
      std::printf("difference image (full colour at %g) -> %s\n", args.scale,
                  util::printable(args.diff_image).c_str());
    }
    return r.pass ? 0 : 1;
  } catch (const std::exception& e) {
    std::string msg = e.what();
    for (char& c : msg)
      if (c == '\n') c = ' ';
    std::fprintf(stderr, "relray: error: %s\n", msg.c_str());
    return 2;
  }
}

} // namespace relray::cli
