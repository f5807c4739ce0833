// Import throughput (MB/s of file read) and peak memory during import for the
// binary formats, on files of a few hundred MB that tsubu's own writers make in
// a temporary folder first: raw and NRRD volumes, binary VTK (volume and mesh),
// binary PLY and binary STL meshes.
//
//   build/bench/tsubu_import_bench --benchmark_repetitions=3
//
// peak_over_object = (peak RSS during the import - RSS before) / object size: the
// goal for binary formats is <= 1.2 (one copy of the data, not two).
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <malloc.h>
#include <unistd.h>
#include <zlib.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "support/bench_util.hpp"
#include "tsubu/core/array.hpp"
#include "tsubu/io/exporter.hpp"
#include "tsubu/io/importer.hpp"

namespace {

using namespace tsubu;

const std::filesystem::path& dir() {
  static const std::filesystem::path d = [] {
    auto p = std::filesystem::temp_directory_path() / "tsubu_import_bench";
    std::filesystem::create_directories(p);
    return p;
  }();
  return d;
}

// /proc/self/status fields in KiB; writing 5 to clear_refs resets VmHWM (Linux >= 4.0).
double status_mib(const char* field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(field, 0) == 0) return std::stod(line.substr(std::strlen(field) + 1)) / 1024.0;
  return 0.0;
}
void reset_peak() {
  std::ofstream("/proc/self/clear_refs") << "5";
}

constexpr unsigned kVolumeSide = 416;  // 416^3 floats = 275 MiB
constexpr unsigned kMeshSide = 2400;   // 5.8 M vertices, 11.5 M triangles

StructuredVolumeObject make_volume() {
  StructuredVolumeObject v;
  v.dims = glm::uvec3(kVolumeSide);
  Array<float> a(v.node_count());
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = float(i % 1000) * 0.001f;
  v.values = a;
  return v;
}

PolygonObject make_mesh() {
  PolygonObject m;
  const unsigned n = kMeshSide;
  m.positions = Array<glm::vec3>(std::size_t(n) * n);
  for (unsigned j = 0; j < n; ++j)
    for (unsigned i = 0; i < n; ++i)
      m.positions[std::size_t(j) * n + i] = {float(i), float(j), float((i * 7 + j * 3) % 11)};
  m.triangles = Array<glm::uvec3>(std::size_t(n - 1) * (n - 1) * 2);
  std::size_t t = 0;
  for (unsigned j = 0; j + 1 < n; ++j)
    for (unsigned i = 0; i + 1 < n; ++i) {
      const unsigned a = j * n + i;
      m.triangles[t++] = {a, a + 1, a + n};
      m.triangles[t++] = {a + 1, a + n + 1, a + n};
    }
  return m;
}

std::string base64(const unsigned char* p, std::size_t n) {
  static const char* d = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (std::size_t i = 0; i < n; i += 3) {
    const std::uint32_t w = std::uint32_t(p[i]) << 16 |
                            (i + 1 < n ? std::uint32_t(p[i + 1]) << 8 : 0u) |
                            (i + 2 < n ? std::uint32_t(p[i + 2]) : 0u);
    out += d[w >> 18 & 63];
    out += d[w >> 12 & 63];
    out += i + 1 < n ? d[w >> 6 & 63] : '=';
    out += i + 2 < n ? d[w & 63] : '=';
  }
  return out;
}

// The volume as VTK XML ImageData with appended data, laid out as VTK writes it
// (tsubu has no VTK XML writer): raw or base64 (header and data encoded
// separately), uncompressed (a UInt64 byte count) or in zlib blocks of 32 KiB
// (vtkZLibDataCompressor's header: block count, block size, last block size,
// compressed sizes; level 5).
void write_vti(const std::string& path, bool zlib, bool b64) {
  const auto v = make_volume();
  const auto* data = reinterpret_cast<const unsigned char*>(v.values.get_if<float>()->data());
  const std::uint64_t n = v.values.size() * sizeof(float);
  std::vector<std::uint64_t> header;
  std::string body;
  if (!zlib) {
    header = {n};
    body.assign(reinterpret_cast<const char*>(data), n);
  } else {
    constexpr std::uint64_t kBlock = 32768;
    const std::uint64_t blocks = (n + kBlock - 1) / kBlock;
    header = {blocks, kBlock, n % kBlock};
    std::vector<unsigned char> out(compressBound(kBlock));
    for (std::uint64_t b = 0; b < blocks; ++b) {
      const std::uint64_t len = std::min(kBlock, n - b * kBlock);
      uLongf got = uLongf(out.size());
      compress2(out.data(), &got, data + b * kBlock, uLong(len), 5);
      header.push_back(got);
      body.append(reinterpret_cast<const char*>(out.data()), got);
    }
  }
  std::ofstream f(path, std::ios::binary);
  const std::string e = "0 " + std::to_string(kVolumeSide - 1);
  f << "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" "
       "header_type=\"UInt64\""
    << (zlib ? " compressor=\"vtkZLibDataCompressor\"" : "") << ">\n<ImageData WholeExtent=\"" << e
    << " " << e << " " << e << "\">\n<Piece><PointData><DataArray type=\"Float32\" "
    << "Name=\"s\" format=\"appended\" offset=\"0\"/></PointData></Piece></ImageData>\n"
    << "<AppendedData encoding=\"" << (b64 ? "base64" : "raw") << "\">\n_";
  const auto* h = reinterpret_cast<const unsigned char*>(header.data());
  if (b64) {
    f << base64(h, header.size() * 8)
      << base64(reinterpret_cast<const unsigned char*>(body.data()), body.size());
  } else {
    f.write(reinterpret_cast<const char*>(h), std::streamsize(header.size() * 8));
    f.write(body.data(), std::streamsize(body.size()));
  }
  f << "\n</AppendedData>\n</VTKFile>\n";
}

std::string file(const std::string& name) {
  const std::string path = (dir() / name).string();
  if (std::filesystem::exists(path)) return path;
  if (name == "volume_zlib.vti" || name == "volume_b64.vti" || name == "volume_zlib_b64.vti") {
    write_vti(path, name.find("zlib") != std::string::npos, name.find("b64") != std::string::npos);
    return path;
  }
  if (name == "volume.vti") {
    // VTK XML ImageData with raw appended data, written the way VTK lays it out
    // (tsubu has no VTK XML writer): UInt64 byte count, then the floats.
    const auto v = make_volume();
    const std::uint64_t n = v.values.size() * sizeof(float);
    std::ofstream out(path, std::ios::binary);
    const std::string e = "0 " + std::to_string(kVolumeSide - 1);
    out << "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" "
           "header_type=\"UInt64\">\n<ImageData WholeExtent=\""
        << e << " " << e << " " << e << "\">\n<Piece><PointData><DataArray type=\"Float32\" "
        << "Name=\"s\" format=\"appended\" offset=\"0\"/></PointData></Piece></ImageData>\n"
        << "<AppendedData encoding=\"raw\">\n_";
    out.write(reinterpret_cast<const char*>(&n), 8);
    out.write(reinterpret_cast<const char*>(v.values.get_if<float>()->data()), std::streamsize(n));
    out << "\n</AppendedData>\n</VTKFile>\n";
    return path;
  }
  if (name == "volume.raw" || name == "volume.nrrd" || name == "volume.vtk") {
    const auto v = make_volume();
    if (name == "volume.raw") write_raw(path, v);
    if (name == "volume.nrrd") write_nrrd(path, v);
    if (name == "volume.vtk") write_vtk_legacy(path, v);
  } else {
    const auto m = make_mesh();
    if (name == "mesh.ply") write_ply(path, m);
    if (name == "mesh.stl") write_stl(path, m);
    if (name == "mesh.vtk") write_vtk_legacy(path, m);
  }
  return path;
}

std::size_t object_bytes(const Object& o) {
  return std::visit(
      [](const auto& x) -> std::size_t {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, StructuredVolumeObject>)
          return x.values.size() * size_of(x.values.type());
        else if constexpr (std::is_same_v<T, PolygonObject>)
          return x.positions.size() * sizeof(glm::vec3) + x.triangles.size() * sizeof(glm::uvec3);
        else
          return 0;
      },
      o);
}

void BM_Import(benchmark::State& state, const std::string& name) {
  const bool external = name.front() == '/';
  if (external && !std::filesystem::exists(name)) {
    state.SkipWithError("file not present");
    return;
  }
  const std::string path = external ? name : file(name);
  const double bytes = double(std::filesystem::file_size(path));
  ImportOptions o;
  if (name == "volume.raw") {
    o.raw.dims = glm::uvec3(kVolumeSide);
    o.raw.type = DataType::F32;
  }
  // Warm the page cache: the figure is the importer's, not the disk's.
  { ImportResult warm = import_file(path, o); }
  const double rss_before = status_mib("VmRSS:");
  reset_peak();
  double object_mib = 0;
  for (auto _ : state) {
    ImportResult r = import_file(path, o);
    object_mib = double(object_bytes(r.object)) / (1024.0 * 1024.0);
    benchmark::DoNotOptimize(r);
  }
  const double peak = status_mib("VmHWM:") - rss_before;
  state.SetBytesProcessed(std::int64_t(bytes) * state.iterations());
  state.counters["file_MiB"] = bytes / (1024.0 * 1024.0);
  // For compressed files the rate of the data made matters more than the file's.
  state.counters["object_MiB/s"] =
      benchmark::Counter(object_mib * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["object_MiB"] = object_mib;
  state.counters["peak_MiB"] = peak;
  state.counters["peak_over_object"] = object_mib > 0 ? peak / object_mib : 0.0;
}

// read() of the whole file into dst, as InputStream does for a large block.
bool read_all(const std::string& path, unsigned char* dst, std::size_t bytes) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  std::size_t done = 0;
  while (fd >= 0 && done < bytes) {
    const ssize_t got = ::read(fd, dst + done, bytes - done);
    if (got <= 0) break;
    done += std::size_t(got);
  }
  if (fd >= 0) ::close(fd);
  return done == bytes;
}

// The floor for any importer: a new buffer of the file's size allocated as an
// Array's storage is (uninitialised, on huge pages) and filled by one read()
// from the page cache. Nothing an importer does can be faster.
void BM_ReadBaseline(benchmark::State& state) {
  const std::string path = file("volume.raw");
  const std::size_t bytes = std::filesystem::file_size(path);
  for (auto _ : state) {
    ArrayStorage<unsigned char> buf(bytes);
    if (!read_all(path, buf.data(), bytes)) state.SkipWithError("short read");
    benchmark::DoNotOptimize(buf.data());
  }
  state.SetBytesProcessed(std::int64_t(bytes) * state.iterations());
}
BENCHMARK(BM_ReadBaseline)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

// The same read into 4 KiB pages (operator new, uninitialised): the difference
// to BM_ReadBaseline is what a page fault per 4 KiB costs on this machine.
void BM_ReadBaselineSmallPages(benchmark::State& state) {
  const std::string path = file("volume.raw");
  const std::size_t bytes = std::filesystem::file_size(path);
  for (auto _ : state) {
    auto buf = std::make_unique_for_overwrite<unsigned char[]>(bytes);
    if (!read_all(path, buf.get(), bytes)) state.SkipWithError("short read");
    benchmark::DoNotOptimize(buf.get());
  }
  state.SetBytesProcessed(std::int64_t(bytes) * state.iterations());
}
BENCHMARK(BM_ReadBaselineSmallPages)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

// memcpy from memory already mapped into a fresh huge-page buffer: the bound
// without the kernel (page-cache lookup, copy_to_user) in between.
void BM_CopyBound(benchmark::State& state) {
  const std::size_t bytes = std::filesystem::file_size(file("volume.raw"));
  ArrayStorage<unsigned char> src(bytes);
  std::memset(src.data(), 1, bytes);
  for (auto _ : state) {
    ArrayStorage<unsigned char> dst(bytes);
    std::memcpy(dst.data(), src.data(), bytes);
    benchmark::DoNotOptimize(dst.data());
  }
  state.SetBytesProcessed(std::int64_t(bytes) * state.iterations());
}
BENCHMARK(BM_CopyBound)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

BENCHMARK_CAPTURE(BM_Import, raw_f32_volume, std::string("volume.raw"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Import, nrrd_f32_volume, std::string("volume.nrrd"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Import, vtk_binary_f32_volume, std::string("volume.vtk"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Import, vti_appended_raw_f32_volume, std::string("volume.vti"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Import, vti_appended_base64_f32_volume, std::string("volume_b64.vti"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Import, vti_zlib_raw_f32_volume, std::string("volume_zlib.vti"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Import, vti_zlib_base64_f32_volume, std::string("volume_zlib_b64.vti"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Import, ply_binary_mesh, std::string("mesh.ply"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Import, vtk_binary_mesh, std::string("mesh.vtk"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Import, stl_binary_mesh, std::string("mesh.stl"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();
// Real data: the Stanford dragon as VTK 5.1 PolyData (OFFSETS/CONNECTIVITY, int64),
// written by VTK 9.1 from bench/data/dragon_vrip.ply (bench/fetch_data.sh); skipped if absent.
BENCHMARK_CAPTURE(BM_Import, vtk51_dragon, std::string(TSUBU_BENCH_DATA_DIR "/dragon.vtk"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  // A fixed mmap threshold: freed big blocks go back to the system, so the
  // peak measured for one import is not hidden by memory kept from the last.
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 20);
  benchmark::Initialize(&argc, argv);
  tsubu::bench::add_context();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
