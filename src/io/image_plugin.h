// The image plugin (private to src/io): librelray_oiio.so, built from src/io/oiio/, holds
// everything that needs OpenImageIO or OpenColorIO, so that a render that only writes EXR
// does not load their hundreds of shared libraries (docs/architecture.md, "Start-up").
// relray loads it with dlopen() the first time a display image, a difference image or a
// colour view is asked for.
//
// The interface is plain C: no C++ object, exception or allocation crosses the boundary.
// A function that can fail returns nullptr on success or a one-line error message (owned
// by the plugin, valid until the next call on the same thread).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

// Bumped whenever the table below changes; a plugin of another version is refused.
inline constexpr int kImagePluginVersion = 2;

extern "C" {

struct RelrayPluginAttribute {
  enum Type : int { String = 0, Int = 1, Double = 2 };
  const char* name;
  int type;
  const char* s;
  int i;
  double d;
};

struct RelrayImagePlugin {
  int version; // kImagePluginVersion
  // Encodes 8-bit interleaved RGB of width x height pixels in the format that `format`
  // names ("png", "jpeg", "tiff"), with the given metadata, in memory, and hands the
  // file's bytes to `emit(context, bytes, size)` once. The plugin writes no file: relray's
  // one writer (util/atomic_file.h) puts the bytes on disk, checking every write.
  const char* (*encode_rgb8)(const char* format, int width, int height, const unsigned char* rgb,
                             const RelrayPluginAttribute* attributes, int n_attributes,
                             void (*emit)(void* context, const unsigned char* bytes, std::size_t size),
                             void* context);
  // Calls `emit(context, view)` for each view of `display` in the OpenColorIO config file
  // `config`, in the config's order, after validating the config.
  const char* (*list_views)(const char* config, const char* display,
                            void (*emit)(void* context, const char* view), void* context);
  // A CPU processor from colour space `source` to `view` of `display`; *processor is
  // released with close_view.
  const char* (*open_view)(const char* config, const char* source, const char* display, const char* view,
                           void** processor);
  // Applies the processor in place to interleaved RGB floats.
  const char* (*apply_view)(const void* processor, float* rgb, std::size_t pixels);
  void (*close_view)(void* processor);
};

// The plugin's one exported symbol.
typedef const RelrayImagePlugin* (*RelrayImagePluginEntry)();
#define RELRAY_IMAGE_PLUGIN_ENTRY "relray_image_plugin"

} // extern "C"

namespace relray::io {

// The plugin's table, loaded on first use (thread-safe) and kept for the life of the
// process. Looks for librelray_oiio.so beside the executable (/proc/self/exe: the build
// tree), in <executable>/../lib/relray (an installed tree, wherever it was moved) and in
// the install prefix's lib/relray; a process that links the plugin (the test binary)
// uses it directly. Throws IoError saying where it looked.
const RelrayImagePlugin& image_plugin();

// The file's bytes of an 8-bit RGB image in `format` ("png", "jpeg", "tiff"), encoded by
// the plugin. Throws IoError with the plugin's message.
std::string encode_image(const char* format, int width, int height, const unsigned char* rgb,
                         const std::vector<RelrayPluginAttribute>& attributes = {});

} // namespace relray::io
