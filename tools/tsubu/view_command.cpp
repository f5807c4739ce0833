// `tsubu view`: a window that shows the framebuffer as it converges. The window
// is only a way to look: rendering is the same CPU path as `tsubu render`, run on
// a worker thread; the window blits each pass's running average with OpenGL.
#include <GLFW/glfw3.h>

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <iostream>
#include <mutex>
#include <thread>

#include "tools/tsubu/commands.hpp"
#include "tools/tsubu/orbit.hpp"
#include "tools/tsubu/scene_source.hpp"
#include "tsubu/io/image_io.hpp"

namespace tsubu::cli {

namespace {

struct ViewArgs {
  SceneArgs scene;
  std::string screenshot;
  bool exit_when_converged = false;
};

// What the worker thread renders and what it has shown so far.
class Refinement {
 public:
  Refinement(Scene scene, RenderOptions options) : scene_(std::move(scene)), options_(options) {}

  void start() {
    worker_ = std::thread([this] { run(); });
  }
  void stop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      quit_ = true;
    }
    changed_.notify_all();
    if (worker_.joinable()) worker_.join();
  }
  // Restarts refinement with a new camera, pass count or mode.
  void update(const Camera& camera, std::uint32_t passes, RenderMode mode) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      scene_.camera = camera;
      options_.passes = passes;
      options_.mode = mode;
      ++generation_;
      converged_ = false;
    }
    changed_.notify_all();
  }
  // The newest image, if there is one the window has not shown yet.
  bool take(Image& out, std::uint32_t& passes, bool& converged) {
    std::lock_guard<std::mutex> lock(mutex_);
    converged = converged_ && shown_generation_ == generation_;
    if (!fresh_) return false;
    out = latest_;
    passes = latest_passes_;
    fresh_ = false;
    return true;
  }

 private:
  void run() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!quit_) {
      const std::uint64_t gen = generation_;
      Scene scene = scene_;
      RenderOptions opt = options_;
      lock.unlock();
      opt.preview = [&](const Image& img, std::uint32_t done) {
        std::lock_guard<std::mutex> l(mutex_);
        if (generation_ != gen || quit_) return false;  // the view moved: start again
        latest_ = img;
        latest_passes_ = done;
        shown_generation_ = gen;
        fresh_ = true;
        return true;
      };
      try {
        render(scene, opt);
      } catch (const Error& e) {
        // A mode the scene cannot have (exact with particles): say why and
        // carry on in auto, so the window stays usable.
        std::cerr << "tsubu view: " << e.what() << "; using mode auto\n";
        lock.lock();
        if (generation_ == gen) {
          options_.mode = RenderMode::Auto;
          ++generation_;
        }
        continue;
      }
      lock.lock();
      if (generation_ == gen) converged_ = true;
      changed_.wait(lock, [&] { return quit_ || generation_ != gen; });
    }
  }

  Scene scene_;
  RenderOptions options_;
  std::thread worker_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::uint64_t generation_ = 0, shown_generation_ = ~std::uint64_t{0};
  bool quit_ = false, fresh_ = false, converged_ = false;
  Image latest_;
  std::uint32_t latest_passes_ = 0;
};

void blit(const Image& img) {
  // OpenGL's rows run bottom-up.
  const std::vector<std::uint8_t> px = img.to_rgba8();
  std::vector<std::uint8_t> flipped(px.size());
  const std::size_t row = std::size_t(img.width) * 4;
  for (int y = 0; y < img.height; ++y)
    std::copy_n(px.data() + std::size_t(y) * row, row,
                flipped.data() + std::size_t(img.height - 1 - y) * row);
  glRasterPos2f(-1.0f, -1.0f);
  glDrawPixels(img.width, img.height, GL_RGBA, GL_UNSIGNED_BYTE, flipped.data());
}

Image read_back(int w, int h) {
  std::vector<std::uint8_t> px(std::size_t(w) * h * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, px.data());
  Image img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::uint8_t* p = &px[(std::size_t(h - 1 - y) * w + x) * 4];
      img.color[std::size_t(y) * w + x] = glm::vec4(p[0], p[1], p[2], 255.0f) / 255.0f;
    }
  return img;
}

struct WindowState {
  Orbit orbit;
  Camera base;
  std::uint32_t passes = 16;
  RenderMode mode = RenderMode::Auto;
  bool dragging_left = false, dragging_right = false;
  double last_x = 0, last_y = 0;
  bool moved = false, screenshot_requested = false;
};

int run_view(const CLI::App& cmd, const ViewArgs& a) {
  SceneFile f = load_scene(cmd, a.scene);
  if (!glfwInit()) throw std::runtime_error("cannot initialise GLFW (is there a display?)");
  const int w = f.scene.camera.width, h = f.scene.camera.height;
  glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
  GLFWwindow* win = glfwCreateWindow(w, h, "tsubu view", nullptr, nullptr);
  if (!win) {
    glfwTerminate();
    throw std::runtime_error("cannot open a window (is there a display?)");
  }
  glfwMakeContextCurrent(win);
  glfwSwapInterval(0);

  WindowState state;
  state.base = f.scene.camera;
  state.orbit = Orbit::from_camera(f.scene.camera);
  state.passes = f.options.passes;
  state.mode = f.options.mode;
  glfwSetWindowUserPointer(win, &state);
  glfwSetMouseButtonCallback(win, [](GLFWwindow* wn, int button, int action, int) {
    auto* s = static_cast<WindowState*>(glfwGetWindowUserPointer(wn));
    glfwGetCursorPos(wn, &s->last_x, &s->last_y);
    if (button == GLFW_MOUSE_BUTTON_LEFT) s->dragging_left = action == GLFW_PRESS;
    if (button == GLFW_MOUSE_BUTTON_RIGHT) s->dragging_right = action == GLFW_PRESS;
  });
  glfwSetCursorPosCallback(win, [](GLFWwindow* wn, double x, double y) {
    auto* s = static_cast<WindowState*>(glfwGetWindowUserPointer(wn));
    const double dx = x - s->last_x, dy = y - s->last_y;
    s->last_x = x;
    s->last_y = y;
    if (s->dragging_left) s->orbit.rotate(float(dx) * 0.01f, float(dy) * 0.01f);
    if (s->dragging_right) s->orbit.pan(float(dx), float(dy), s->base);
    s->moved = s->moved || s->dragging_left || s->dragging_right;
  });
  glfwSetScrollCallback(win, [](GLFWwindow* wn, double, double dy) {
    auto* s = static_cast<WindowState*>(glfwGetWindowUserPointer(wn));
    s->orbit.zoom(std::pow(0.9f, float(dy)));
    s->moved = true;
  });
  glfwSetKeyCallback(win, [](GLFWwindow* wn, int key, int, int action, int) {
    if (action != GLFW_PRESS) return;
    auto* s = static_cast<WindowState*>(glfwGetWindowUserPointer(wn));
    switch (key) {
      case GLFW_KEY_ESCAPE:
      case GLFW_KEY_Q:
        glfwSetWindowShouldClose(wn, GLFW_TRUE);
        break;
      case GLFW_KEY_EQUAL:
      case GLFW_KEY_KP_ADD:
        s->passes = std::min<std::uint32_t>(s->passes * 2, 1u << 20);
        s->moved = true;
        break;
      case GLFW_KEY_MINUS:
      case GLFW_KEY_KP_SUBTRACT:
        s->passes = std::max<std::uint32_t>(s->passes / 2, 1);
        s->moved = true;
        break;
      case GLFW_KEY_M:  // auto, stochastic, exact, hybrid, auto, ...
        s->mode = RenderMode((int(s->mode) + 1) % 4);
        s->moved = true;
        break;
      case GLFW_KEY_R:
        s->orbit = Orbit::from_camera(s->base);
        s->moved = true;
        break;
      case GLFW_KEY_S:
        s->screenshot_requested = true;
        break;
      default:
        break;
    }
  });

  Refinement refine(f.scene, f.options);
  refine.start();
  Image shown;
  bool have_frame = false;
  std::uint32_t shown_passes = 0;
  int status = 0;
  while (!glfwWindowShouldClose(win)) {
    glfwWaitEventsTimeout(0.02);
    if (state.moved) {
      state.moved = false;
      refine.update(state.orbit.camera(state.base), state.passes, state.mode);
    }
    bool converged = false;
    if (refine.take(shown, shown_passes, converged)) {
      have_frame = true;
      char title[128];
      std::snprintf(title, sizeof title, "tsubu view — %u/%u passes, mode %s", shown_passes,
                    state.passes, to_string(state.mode).c_str());
      glfwSetWindowTitle(win, title);
    }
    if (have_frame) {
      glClear(GL_COLOR_BUFFER_BIT);
      blit(shown);
      const bool save = state.screenshot_requested ||
                        (converged && !a.screenshot.empty() && a.exit_when_converged);
      if (save) {
        const std::string path = a.screenshot.empty() ? "tsubu_view.png" : a.screenshot;
        write_image(path, read_back(w, h));
        std::cerr << "wrote " << path << " (" << shown_passes << " passes)\n";
        state.screenshot_requested = false;
      }
      glfwSwapBuffers(win);
      if (converged && a.exit_when_converged) break;
    }
  }
  refine.stop();
  glfwDestroyWindow(win);
  glfwTerminate();
  return status;
}

}  // namespace

void add_view_command(CLI::App& app) {
  auto args = std::make_shared<ViewArgs>();
  CLI::App* cmd = app.add_subcommand(
      "view",
      "Show a scene in a window as it converges. Left drag: rotate; right drag: pan; wheel: zoom; "
      "+/-: double/halve passes; m: next mode (auto, stochastic, exact, hybrid); r: reset view; s: "
      "screenshot; q or Esc: quit");
  add_scene_options(*cmd, args->scene);
  cmd->add_option("--screenshot", args->screenshot,
                  "Where the s key (or --exit-when-converged) saves the window");
  cmd->add_flag("--exit-when-converged", args->exit_when_converged,
                "Close once all passes are shown (saving --screenshot first): for tests");
  cmd->callback([args, cmd] { run_guarded("view", [&] { return run_view(*cmd, *args); }); });
}

}  // namespace tsubu::cli
