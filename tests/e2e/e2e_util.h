// Helpers for end-to-end tests: run the real `relray` CLI as a subprocess and read its
// EXR back with OpenImageIO (not through relray's own io module).
#pragma once

#include <OpenImageIO/imageio.h>
#include <cstdint>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <sys/wait.h>
#include <vector>

namespace relray::e2e {

// Whether this build runs under AddressSanitizer, whose shadow memory needs more address
// space than a `ulimit -v` test allows.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kAsan = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kAsan = true;
#else
inline constexpr bool kAsan = false;
#endif
#else
inline constexpr bool kAsan = false;
#endif

struct RunResult {
  int exit_code = -1;
  std::string output; // stdout and stderr together
};

// Runs a shell command line, capturing its stdout and stderr together.
inline RunResult run_command(const std::string& command) {
  const std::string cmd = command + " 2>&1";
  RunResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) throw std::runtime_error("popen failed: " + cmd);
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0)
    r.output.append(buf.data(), n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// Runs `relray <args>` through the shell, capturing its output.
inline RunResult run_relray(const std::string& args) {
  return run_command(std::string(RELRAY_CLI) + " " + args);
}

// A fresh folder for one test under the build tree.
inline std::filesystem::path test_dir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::path(RELRAY_TEST_TMP) / "e2e" / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline std::filesystem::path write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
  return p;
}

inline std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

struct Exr {
  int width = 0, height = 0;
  std::map<std::string, std::vector<float>> channels;
  OIIO::ImageSpec spec;
  float at(const std::string& ch, int x, int y) const {
    return channels.at(ch)[size_t(y) * size_t(width) + size_t(x)];
  }
  bool has(const std::string& ch) const { return channels.count(ch) != 0; }
};

inline Exr read_exr(const std::filesystem::path& p) {
  auto in = OIIO::ImageInput::open(p.string());
  if (!in) throw std::runtime_error("cannot open " + p.string() + ": " + OIIO::geterror());
  Exr e;
  e.spec = in->spec();
  e.width = e.spec.width;
  e.height = e.spec.height;
  const int nc = e.spec.nchannels;
  std::vector<float> buf(size_t(e.width) * size_t(e.height) * size_t(nc));
  if (!in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, buf.data()))
    throw std::runtime_error("cannot read " + p.string());
  for (int c = 0; c < nc; ++c) {
    std::vector<float> v(size_t(e.width) * size_t(e.height));
    if (e.spec.channelformat(c) == OIIO::TypeDesc::UINT) {
      // An id channel: OIIO's conversion to FLOAT would normalise it (divide by 2^32 - 1),
      // so it is read as the integers it holds.
      std::vector<std::uint32_t> ids(v.size());
      if (!in->read_image(0, 0, c, c + 1, OIIO::TypeDesc::UINT, ids.data()))
        throw std::runtime_error("cannot read " + p.string());
      for (size_t i = 0; i < v.size(); ++i)
        v[i] = float(ids[i]);
    } else {
      for (size_t i = 0; i < v.size(); ++i)
        v[i] = buf[i * size_t(nc) + size_t(c)];
    }
    e.channels[e.spec.channelnames[size_t(c)]] = std::move(v);
  }
  return e;
}

// A minimal independent scene writer: the tests state the JSON they mean in full.
inline std::string vec3(double x, double y, double z) {
  std::ostringstream s;
  s.precision(17);
  s << "[" << x << ", " << y << ", " << z << "]";
  return s.str();
}

// The camera convention of docs/camera.md, implemented here independently of relray:
// image +x = forward x up, +y = up, pixel (i, j) from the top-left, centre (i+0.5, j+0.5),
// fov_deg spans the width.
struct PinholeConvention {
  std::array<double, 3> f, r, u;
  double tx, ty;
  int w, h;
  PinholeConvention(std::array<double, 3> fwd, std::array<double, 3> up, double fov_deg, int w_, int h_)
      : w(w_), h(h_) {
    auto norm = [](std::array<double, 3> a) {
      const double l = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
      return std::array<double, 3>{a[0] / l, a[1] / l, a[2] / l};
    };
    f = norm(fwd);
    const double d = up[0] * f[0] + up[1] * f[1] + up[2] * f[2];
    u = norm({up[0] - d * f[0], up[1] - d * f[1], up[2] - d * f[2]});
    r = {f[1] * u[2] - f[2] * u[1], f[2] * u[0] - f[0] * u[2], f[0] * u[1] - f[1] * u[0]};
    tx = std::tan(0.5 * fov_deg * M_PI / 180.0);
    ty = tx * double(h) / double(w);
  }
  std::array<double, 3> dir(double px, double py) const {
    const double sx = (2.0 * px / w - 1.0) * tx, sy = (1.0 - 2.0 * py / h) * ty;
    std::array<double, 3> d{f[0] + sx * r[0] + sy * u[0], f[1] + sx * r[1] + sy * u[1],
                            f[2] + sx * r[2] + sy * u[2]};
    const double l = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    return {d[0] / l, d[1] / l, d[2] / l};
  }
};

} // namespace relray::e2e
