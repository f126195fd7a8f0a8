#include "trace_command.h"

#include "arguments.h"
#include "interrupt.h"
#include "progress.h"
#include "relray/render/prepared_scene.h"
#include "relray/render/ray_batch.h"
#include "relray/scene/formats/ray_list_file.h"
#include "relray/scene/limits.h"
#include "relray/scene/scene_loader.h"
#include "relray/util/atomic_file.h"
#include "relray/util/decimal.h"
#include "relray/util/message_text.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string_view>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

namespace relray::cli {

namespace {

std::vector<double> parse_wavelengths(const std::string& s) {
  std::vector<double> out;
  std::stringstream list(s);
  for (std::string w; std::getline(list, w, ',');) {
    double v = 0.0;
    const auto r = std::from_chars(w.data(), w.data() + w.size(), v);
    if (w.empty() || r.ec != std::errc() || r.ptr != w.data() + w.size() || !(v > 0.0) || !std::isfinite(v) ||
        v > 1e9)
      throw std::runtime_error(
          "--wavelengths: expected observer wavelengths in nm, > 0, comma-separated (such as "
          "450,550,650), got '" +
          w + "'");
    out.push_back(v);
  }
  return out;
}

// "%.17g" (util/decimal.h: the same characters as printf, faster).
std::string g17(double v) {
  std::string s;
  util::append_g17(s, v);
  return s;
}

// CSV field: quoted, with quotes doubled (names are the scene's own strings).
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}

// The output rows of a chunk, written through a pointer into a buffer sized once per chunk
// (an append per number cost a copy and a length check each: a tenth of the command's CPU).
class RowText {
public:
  // `row_bound`: at most this many characters per row (RowText::bound).
  void start(std::size_t rows, std::size_t row_bound) {
    const std::size_t need = rows * row_bound;
    if (need > capacity_) {
      data_ = std::make_unique<char[]>(need);
      capacity_ = need;
    }
    end_ = data_.get();
  }
  std::string_view text() const { return {data_.get(), std::size_t(end_ - data_.get())}; }

  // A row's characters: 27 per number (%.17g writes at most 24, an integer at most 20,
  // and its comma) and the longest quoted names, object and material.
  static std::size_t bound(std::size_t wavelengths, std::size_t longest_names) {
    return 27 * (20 + wavelengths) + longest_names + 8;
  }

  void row(const scene::ObserverRay& r, const render::RayAnswer& a, const std::vector<std::string>& objects,
           const std::vector<std::string>& materials) {
    integer(r.line, true);
    for (double v :
         {r.t, r.position.x, r.position.y, r.position.z, r.direction.x, r.direction.y, r.direction.z,
          a.world.direction.x, a.world.direction.y, a.world.direction.z, a.world.doppler})
      number(v);
    put(a.hit ? ",1" : ",0");
    number(a.distance);
    integer(a.object);
    *end_++ = ',';
    put(a.object >= 0 ? objects[size_t(a.object)] : "\"\"");
    integer(a.material);
    *end_++ = ',';
    put(a.material >= 0 ? materials[size_t(a.material)] : "\"\"");
    for (double v : {a.xyz.x, a.xyz.y, a.xyz.z})
      number(v);
    for (double v : a.spectral_radiance)
      number(v);
    *end_++ = '\n';
  }

private:
  // "%.17g" (util/decimal.h: the same characters as printf, faster), after a comma.
  void number(double v) {
    *end_++ = ',';
    end_ = util::format_g17(end_, v);
  }
  // An integer, after a comma unless it is the row's first column.
  void integer(long long v, bool first = false) {
    if (!first) *end_++ = ',';
    end_ = std::to_chars(end_, end_ + 24, v).ptr;
  }
  void put(std::string_view t) {
    std::memcpy(end_, t.data(), t.size());
    end_ += t.size();
  }
  std::unique_ptr<char[]> data_;
  std::size_t capacity_ = 0;
  char* end_ = nullptr;
};

// Rows per task within a batch (TraceArgs::batch_rows: per batch read, answered and
// written at a time, the memory bound: a few MB of text at the default).
constexpr std::size_t kChunkRows = 512;

} // namespace

CLI::App* add_trace_subcommand(CLI::App& app, TraceArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "trace",
      "Answer a list of observer-frame rays exactly: world direction, D, hit, observed XYZ and spectra");
  cmd->add_option("scene", a.scene, "Scene file (relray-scene/1 JSON)")->required();
  cmd->add_option("--rays", a.rays, "Ray list CSV (relray-rays/1, docs/trace.md)")->required();
  cmd->add_option("-o,--output", a.output, "Output CSV")->required();
  cmd->add_option("--wavelengths", a.wavelengths,
                  "Observer wavelengths in nm for spectral radiance columns, comma-separated");
  cmd->add_option("--set", a.sets, "Override a scene key: path=value; repeatable")->take_all();
  cmd->add_option("--threads", a.threads, "Worker threads (default: all cores)")
      ->check(whole_number_in(1, 4096));
  cmd->add_flag("-q,--quiet", a.quiet, "No progress bar: only the summary line (docs/cli.md)");
  cmd->add_option("--batch-rows", a.batch_rows, "Rows per batch (for tests)")
      ->check(whole_number_in(1, 1 << 20))
      ->group("");
  return cmd;
}

int run_trace(const TraceArgs& args) {
  if (args.output.empty()) throw std::runtime_error("-o: expected an output file name, got an empty one");
  const std::vector<double> wavelengths = parse_wavelengths(args.wavelengths);
  std::vector<std::string> sets = args.sets;
  for (const std::string& s : render::RayTracer::scene_overrides())
    sets.push_back(s);
  const scene::Scene sc = scene::load_scene_file(args.scene, sets);
  scene::RayListReader reader(args.rays); // the header and column lines, checked now
  const std::filesystem::path out = std::filesystem::absolute(args.output);
  // Every direction of the observer, not the scene camera's view only.
  const render::PreparedScene prepared(sc, sc.camera.velocity.rapidity());
  const render::RayTracer tracer(prepared, sc.camera.velocity, wavelengths);
  std::vector<std::string> objects, materials;
  for (const scene::ObjectDesc& o : sc.objects)
    objects.push_back(quoted(o.name));
  for (const scene::MaterialDesc& m : sc.materials)
    materials.push_back(quoted(m.name));
  std::size_t longest_names = 2; // "" (names are held quoted)
  for (const std::string& o : objects)
    longest_names = std::max(longest_names, o.size());
  for (const std::string& m : materials)
    longest_names = std::max(longest_names, m.size());
  const std::size_t row_bound = RowText::bound(wavelengths.size(), 2 * longest_names);
  std::string head = "# relray-trace/1 scene " + args.scene + "; observer velocity: rapidity " +
                     g17(sc.camera.velocity.rapidity()) + " along [" + g17(sc.camera.velocity.direction().x) +
                     ", " + g17(sc.camera.velocity.direction().y) + ", " +
                     g17(sc.camera.velocity.direction().z) + "]; spectral: exact, " +
                     std::to_string(scene::kMaxSpectralSamples) + " nodes; effects " +
                     sc.render.effects.to_string() + "\n";
  head += "line,t,x,y,z,dx,dy,dz,world_dx,world_dy,world_dz,D,hit,distance,object,object_name,material,"
          "material_name,X,Y,Z";
  for (double w : wavelengths)
    head += ",L_" + g17(w) + "nm";
  head += "\n";

  std::uint64_t count = 0;
  std::optional<scene::RayListError> bad; // a ray list error met while writing
  render::FrameControl control;           // control.pixels_done: bytes of the list read
  std::error_code ec;
  const std::uintmax_t list_bytes = std::filesystem::file_size(args.rays, ec);
  tbb::task_arena arena(args.threads > 0 ? args.threads : tbb::task_arena::automatic);
  // A pipeline of batches: read (in order, this reader), answer (any thread, each batch's
  // chunks in parallel), write (in order). A batch is reused once it has been written, so
  // memory holds at most `tokens` batches whatever the list's length.
  struct Batch {
    scene::RayListReader::Rows rows;
    std::vector<RowText> text;                     // per chunk: its rows' output
    std::vector<std::string> error;                // per chunk: its first bad row
    std::optional<scene::RayListError> read_error; // the reader's, after these rows
    std::uint64_t bytes_read = 0;
  };
  const std::size_t batch_rows = std::size_t(args.batch_rows);
  const std::size_t tokens = 2 * std::size_t(arena.max_concurrency()) + 1;
  std::vector<Batch> ring(tokens);
  // Ctrl-C or SIGTERM: no new batch is read, and nothing is written (interrupt.h).
  bool interrupted = false;
  watch_interrupts(&control);
  try {
    const ProgressBar bar(control, ec ? 0 : std::uint64_t(list_bytes), progress_wanted(args.quiet), "trace ");
    util::write_file_atomically(out, [&](util::OutputFile& f) {
      f.write(head);
      std::size_t next = 0;
      bool ended = false;
      arena.execute([&] {
        tbb::parallel_pipeline(
            tokens,
            tbb::make_filter<void,
                             Batch*>(tbb::filter_mode::serial_in_order, [&](tbb::flow_control& fc) -> Batch* {
              if (control.stop.load()) interrupted = true;
              if (ended || interrupted) {
                fc.stop();
                return nullptr;
              }
              Batch& b = ring[next++ % tokens];
              b.read_error.reset();
              try {
                if (!reader.next(b.rows, batch_rows)) {
                  fc.stop();
                  return nullptr;
                }
              } catch (const scene::RayListError& e) {
                // Reported after the rows before it.
                b.rows.clear();
                b.read_error = e;
                ended = true;
              }
              b.bytes_read = reader.bytes_read();
              return &b;
            }) & tbb::make_filter<Batch*, Batch*>(tbb::filter_mode::parallel, [&](Batch* b) {
              const std::size_t n = b->rows.size(), chunks = (n + kChunkRows - 1) / kChunkRows;
              b->text.resize(std::max(b->text.size(), chunks));
              b->error.resize(b->text.size());
              // Each row's text depends on its ray alone: the same bytes on any
              // thread count and in any batch.
              tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t c) {
                const std::size_t first = c * kChunkRows, last = std::min(n, first + kChunkRows);
                RowText& text = b->text[c];
                text.start(last - first, row_bound);
                b->error[c].clear();
                scene::ObserverRay ray;
                for (std::size_t i = first; i < last; ++i) {
                  if (std::string why = reader.parse(b->rows, i, ray); !why.empty()) {
                    b->error[c] = std::move(why);
                    return;
                  }
                  text.row(ray, tracer.answer(ray), objects, materials);
                }
              });
              return b;
            }) & tbb::make_filter<Batch*, void>(tbb::filter_mode::serial_in_order, [&](Batch* b) {
              const std::size_t chunks = (b->rows.size() + kChunkRows - 1) / kChunkRows;
              for (std::size_t c = 0; c < chunks; ++c)
                if (!b->error[c].empty()) {
                  bad = scene::RayListError(b->error[c]);
                  throw *bad;
                }
              if (b->read_error) {
                bad = b->read_error;
                throw *bad;
              }
              for (std::size_t c = 0; c < chunks; ++c)
                f.write(b->text[c].text());
              count += b->rows.size();
              control.pixels_done.store(b->bytes_read);
            }));
      });
      if (interrupted) throw std::runtime_error("interrupted"); // the temporary is removed
    });
  } catch (const util::FileError& e) {
    watch_interrupts(nullptr);
    if (interrupted) {
      std::fprintf(stderr, "relray: interrupted (%s): nothing written\n",
                   signal_name(interrupt_signal()).c_str());
      return 128 + interrupt_signal();
    }
    if (bad) throw *bad; // the ray list's own message, not the output's name before it
    throw std::runtime_error(e.what());
  }
  watch_interrupts(nullptr);
  std::printf("traced %llu rays (%lld spectral nodes; XYZ of %d of %d smooth terms through closed forms, "
              "within %.2g of direct quadrature%s) -> %s\n",
              (unsigned long long)count, (long long)scene::kMaxSpectralSamples, tracer.closed_form_terms(),
              tracer.smooth_terms(), tracer.error_bound(),
              wavelengths.empty() ? "" : "; with spectral radiance", util::printable(args.output).c_str());
  return 0;
}

} // namespace relray::cli
