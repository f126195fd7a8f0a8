// libFuzzer target: the EXR reader behind `relray display`, `relray diff` and `render
// --resume` (io::read_exr, with its layout check io/exr_layout.h; issue 24 item 9).
//
// The reader takes a file name, so each input is written to one temporary file per
// process. It may only return an image or throw IoError with a one-line message. An
// accepted image has 1 to 8192^2 pixels and every channel holds one value per pixel.
// RELRAY_MEMORY_LIMIT is set to 256 MiB, so that a header the memory check lets through
// cannot make the reader allocate beyond libFuzzer's -rss_limit_mb: an allocation larger
// than the checks allow is a finding.
//
// Seed corpus fuzz/corpus/exr/ (11 KB in all), made with the tools of this repository:
//   render_zip.exr    relray render scenes/default.json --set camera.resolution=[8,4]
//                     --set render.spp=1 --reproducible (ZIP scanlines, relray's attributes)
//   tiled_1x1.exr     oiiotool --pattern fill:top=0.1,0.2,0.3,1:bottom=0.9,0.5,0.1,1 4x3 4
//                     -d half --tile 1 1 --compression none (8-byte tiles)
//   tiled_piz.exr     oiiotool --pattern checker:width=2:height=2 6x5 3 -d float
//                     --tile 4 4 --compression piz (edge tiles, PIZ)
//   rle_offset.exr    oiiotool --pattern fill:top=0,0,0:bottom=1,2,3 5x4 3 -d float
//                     --origin +3+2 --compression rle (a data window off the origin, RLE)
#include "fuzz_check.h"
#include "relray/io/exr.h"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

namespace {

std::string g_path;

} // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  setenv("RELRAY_MEMORY_LIMIT", "268435456", 1);
  const char* tmp = std::getenv("TMPDIR");
  g_path =
      std::string(tmp && *tmp ? tmp : "/tmp") + "/relray-exr-fuzz-" + std::to_string(::getpid()) + ".exr";
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FILE* f = std::fopen(g_path.c_str(), "wb");
  if (!f) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", g_path.c_str());
    std::abort();
  }
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  try {
    const relray::render::Image img = relray::io::read_exr(g_path);
    const std::size_t npix = std::size_t(img.width) * std::size_t(img.height);
    bool ok = img.width >= 1 && img.height >= 1 && npix <= 8192ull * 8192ull;
    for (const auto& c : img.channels)
      ok = ok && c.data.size() == npix;
    if (!ok) {
      std::fprintf(stderr, "fuzz: an accepted EXR of %dx%d pixels has a channel of another size\n", img.width,
                   img.height);
      std::abort();
    }
  } catch (const relray::io::IoError& e) {
    relray::fuzz::check_message(e.what());
  }
  return 0;
}
