// A headless OpenGL 4.5 core context through EGL, with no display and no window system.
//
// Tried in order: the EGL device platform (EGL_EXT_device_enumeration + EGL_EXT_platform_device; the device
// given by EglContextOptions::device, matched against the CUDA ordinal where the driver offers
// EGL_CUDA_DEVICE_NV, else each device in turn), then Mesa's surfaceless platform (llvmpipe on a machine without
// a GPU). When nothing works, BackendUnavailable lists every attempt and why it failed. Nothing is read from the
// environment.
#pragma once

#include <EGL/egl.h>

#include <optional>
#include <string>

namespace vantage {

struct EglContextOptions {
  std::optional<int> device;  // only this device (and no surfaceless fallback); any when unset
  bool require_gpu = false;   // refuse software renderers (llvmpipe, softpipe, swrast)
};

class EglContext {
 public:
  explicit EglContext(const EglContextOptions& options = {});
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  // Binds the context to the calling thread (cheap when it already is).
  void make_current() const;

  const std::string& vendor() const { return vendor_; }
  const std::string& renderer() const { return renderer_; }
  const std::string& version() const { return version_; }
  const std::string& platform() const { return platform_; }  // e.g. "EGL device 0 (NVIDIA)" or "Mesa surfaceless"
  bool is_software() const { return software_; }
  // "GL <version>, <vendor> <renderer>, <platform>": what every output names as the renderer in use.
  std::string summary() const;

 private:
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  std::string vendor_, renderer_, version_, platform_;
  bool software_ = false;
};

}  // namespace vantage
