// The image error of the structured-volume benchmark's frames (support/
// volume_scene.hpp: ML 256³, 512², step 1 voxel) against a fine-step reference,
// for tsubu and for the VTK peer at the same camera, size and transfer function.
//
// The reference is tsubu's exact renderer at step `--fine` (default 1/8 voxel)
// with early termination off and gradients by central differences at the
// sample. Every image is compared as the 8-bit PNG it is written to (VTK gives
// only 8-bit frames), RMSE over R, G and B in 8-bit units and PSNR in dB
// (peak 1). VTK's frames come from
//
//   xvfb-run -a -s "-screen 0 1024x768x24" /usr/bin/python3 bench/peers/vtk_volume.py
//       --threads 2 [--shade] --frames 0 --step S --save-frames 0,3      (S = 1 and 0.125)
//
// run in the same directory (TSUBU_PEER_OUT, default ./peer_out); a missing VTK
// image leaves its rows out. Run:
//
//   build/bench/tsubu_volume_error_bench [--dir peer_out] [--frames 0,3] [--fine 0.125]
//
// It prints a Markdown table and writes tsubu's images beside VTK's.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "support/bench_util.hpp"
#include "support/volume_scene.hpp"
#include "tsubu/io/image_io.hpp"

namespace {

using namespace tsubu;
using namespace tsubu::bench;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string dir;
  std::vector<int> frames{0, 3};
  float fine = 0.125f;
  int threads = 2;
};

std::string step_name(float step) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", double(step));
  return b;
}

// Renders frame f of the benchmark scene with `p`; writes it to `path` and
// returns the image as read back (8-bit, as the peer's).
Image render_png(const VolumeRenderParams& p, int f, int threads, const std::string& path,
                 double& ms) {
  Scene s = make_volume_scene(ml256_object(), std::make_shared<RayCastingRenderer>(p));
  set_frame(s, f);
  RenderOptions opt;
  opt.mode = RenderMode::Stochastic;  // the renderer's own exact frame
  opt.passes = 1;
  opt.threading.threads = threads;
  const auto t0 = Clock::now();
  const RenderResult r = render(s, opt);
  ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  write_image(path, r.image);
  return read_image(path);
}

struct Row {
  std::string image, against;
  double rmse8, psnr;
  double ms;  // render time, 0 for VTK's images
};

void add_row(std::vector<Row>& rows, const std::string& image, const Image& a,
             const std::string& against, const Image& ref, double ms) {
  const double mse = mse_rgb(a, ref);
  rows.push_back({image, against, std::sqrt(mse) * 255.0, psnr_db(a, ref), ms});
}

bool read_if(const std::string& path, Image& out) {
  if (!std::filesystem::exists(path)) return false;
  out = read_image(path);
  return out.width == kVolumeImageSize && out.height == kVolumeImageSize;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  const char* env = std::getenv("TSUBU_PEER_OUT");
  o.dir = env ? env : "peer_out";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool more = i + 1 < argc;
    if (a == "--dir" && more) {
      o.dir = argv[++i];
    } else if (a == "--frames" && more) {
      o.frames.clear();
      std::stringstream ss(argv[++i]);
      for (std::string t; std::getline(ss, t, ',');) o.frames.push_back(std::stoi(t));
    } else if (a == "--fine" && more) {
      o.fine = std::stof(argv[++i]);
    } else if (a == "--threads" && more) {
      o.threads = std::stoi(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "usage: %s [--dir peer_out] [--frames 0,3] [--fine 0.125] [--threads 2]\n",
                   argv[0]);
      return 2;
    }
  }
  std::filesystem::create_directories(o.dir);
  std::printf("CPU: %s; images in %s; reference: tsubu at step %s voxel, no early termination, "
              "gradients at the sample\n\n",
              cpu_model().c_str(), o.dir.c_str(), step_name(o.fine).c_str());
  std::printf("| frame | shading | image | against | RMSE (8-bit) | PSNR dB | ms |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- |\n");
  for (const bool shaded : {false, true}) {
    const std::string sh = shaded ? "_shaded" : "";
    for (const int f : o.frames) {
      const std::string fs = "_f" + std::to_string(f);
      std::vector<Row> rows;
      double ms = 0.0;
      VolumeRenderParams ref_p = ml_params(shaded, o.fine);
      ref_p.termination_alpha = 1.0f;
      ref_p.gradient = VolumeGradient::SampleDifferences;
      const std::string ref_name = "tsubu" + sh + "_ref_step" + step_name(o.fine) + fs + ".png";
      const Image ref = render_png(ref_p, f, o.threads, o.dir + "/" + ref_name, ms);
      // tsubu at the benchmark's settings (step 1, termination 0.99), with
      // each gradient when shaded, and at the fine step.
      std::vector<VolumeGradient> grads{VolumeGradient::SampleDifferences};
      if (shaded) grads.push_back(VolumeGradient::NodeDifferences);
      for (const float step : {1.0f, o.fine})
        for (const VolumeGradient g : grads) {
          VolumeRenderParams p = ml_params(shaded, step);
          p.gradient = g;
          const std::string gname =
              !shaded ? "" : g == VolumeGradient::NodeDifferences ? "_nodegrad" : "_samplegrad";
          const std::string name = "tsubu" + sh + gname + "_step" + step_name(step) + fs + ".png";
          const Image img = render_png(p, f, o.threads, o.dir + "/" + name, ms);
          add_row(rows, name, img, ref_name, ref, ms);
        }
      // VTK's frames, when the peer wrote them.
      Image vtk1, vtkf;
      const std::string v1 = "vtk_fixed_point" + sh + "_step1" + fs + ".png";
      const std::string vf = "vtk_fixed_point" + sh + "_step" + step_name(o.fine) + fs + ".png";
      const bool has1 = read_if(o.dir + "/" + v1, vtk1), hasf = read_if(o.dir + "/" + vf, vtkf);
      if (has1) add_row(rows, v1, vtk1, ref_name, ref, 0.0);
      if (hasf) add_row(rows, vf, vtkf, ref_name, ref, 0.0);
      if (has1 && hasf) add_row(rows, v1, vtk1, vf, vtkf, 0.0);
      for (const Row& r : rows)
        std::printf("| %d | %s | %s | %s | %.2f | %.2f | %.0f |\n", f, shaded ? "shaded" : "none",
                    r.image.c_str(), r.against.c_str(), r.rmse8, r.psnr, r.ms);
      std::fflush(stdout);
    }
  }
  return 0;
}
